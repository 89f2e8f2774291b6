"""``evaluate --ros`` plays the protocol through the real nodes and gets the in-process outcomes."""
from __future__ import annotations

import csv
import os
import subprocess
import sys

import pytest

from ros_fixtures import REPO_ROOT

pytestmark = pytest.mark.ros


def episodes(out):
    with open(os.path.join(out, "episodes.csv")) as handle:
        return list(csv.DictReader(handle))


def evaluate_cli(tmp_path, model, world, name, *extra):
    out = str(tmp_path / name)
    subprocess.run([sys.executable, "-m", "drl_nav", "evaluate", "--model", str(model), "--world", world,
                    "--episodes", "3", "--no-baseline", "--no-progress", "--out", out] + list(extra),
                   check=True, capture_output=True, text=True, timeout=600, cwd=str(REPO_ROOT))
    return episodes(out)


@pytest.mark.parametrize("world", ["test1", "test2"])
def test_evaluate_over_ros_gives_the_in_process_outcomes(tmp_path, world):
    model = REPO_ROOT / "models" / "td3"
    if not (model / "MANIFEST").is_file():
        pytest.skip("no shipped td3 model")
    # test1: random episodes; test2: the nominal episode and two with laser noise (the noise comes from the seed).
    in_process = evaluate_cli(tmp_path, model, world, "in_process")
    over_ros = evaluate_cli(tmp_path, model, world, "over_ros", "--ros")
    assert len(over_ros) == len(in_process) == 3
    for a, b in zip(in_process, over_ros):
        for key in ("seed", "noise_std", "outcome", "steps", "path_length", "shortest_path_length", "final_x",
                    "final_y"):
            assert a[key] == b[key], (key, a, b)
        assert float(a["return"]) == pytest.approx(float(b["return"]), abs=1e-3)  # float32 in EpisodeResult
        assert float(a["min_clearance"]) == pytest.approx(float(b["min_clearance"]), abs=1e-6)


def test_evaluate_over_ros_takes_a_relative_model_path(tmp_path):
    """The nodes run in ROS_HOME; ``--model models/td3`` (relative to here, as in the README) must still load."""
    if not (REPO_ROOT / "models" / "td3" / "MANIFEST").is_file():
        pytest.skip("no shipped td3 model")
    out = str(tmp_path / "relative")
    relative = os.path.join("models", "td3")
    result = subprocess.run([sys.executable, "-m", "drl_nav", "evaluate", "--ros", "--model", relative,
                             "--world", "test2", "--episodes", "1", "--no-baseline", "--no-progress", "--out", out],
                            capture_output=True, text=True, timeout=300, cwd=str(REPO_ROOT))
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-3000:]
    (row,) = episodes(out)
    assert row["outcome"] in ("goal", "collision", "timeout") and int(row["steps"]) > 0
