"""``evaluate --ros`` plays the protocol through the real nodes and gets the in-process outcomes (DWA: those of
DWA on the scans as a LaserScan carries them)."""
from __future__ import annotations

import csv
import glob
import io
import json
import os
import subprocess
import sys

import numpy as np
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


DWA_SETTINGS = {"horizon": 2.0}
"""A non-default DWA: in test1 (seeds 20000, 20001) it reaches both goals, where the default times out once."""

EVALUATE_DWA = """
import json, sys
from drl_nav.baselines.dwa import DWAConfig
from drl_nav.eval import evaluate
evaluate(["dwa"], "test1", episodes=2, out=sys.argv[1], ros=sys.argv[2] == "ros", figures=False, print_table=False,
         progress=False, dwa_config=DWAConfig(**json.loads(sys.argv[3])))
"""


def in_process_dwa_on_laser_scans(settings, seeds):
    """In-process DWA episodes in test1, each scan handed to DWA as a LaserScan carries it over ROS (float32
    ranges and angles, centred as agent_node's scan subscriber centres it): ``[(outcome, steps, return)]``."""
    import rospy
    from rospy.numpy_msg import numpy_msg
    from sensor_msgs.msg import LaserScan

    from drl_nav.baselines.dwa import DWAConfig, DWAPolicy
    from drl_nav.eval.episodes.protocol import EpisodeSpec
    from drl_nav.eval.episodes.runner import WorldEnvs, run_episode
    from drl_nav.ros import conversions
    from drl_nav.ros.env_sync import centre_float32_scan
    from drl_nav.sim.world import World

    class LaserScanDWA(DWAPolicy):
        def act(self, obs, info):
            wire = io.BytesIO()
            conversions.scan_to_msg(info["scan"], rospy.Time(0), "laser").serialize(wire)
            received = numpy_msg(LaserScan)()
            received.deserialize_numpy(wire.getvalue(), np)
            return super().act(obs, {"scan": centre_float32_scan(conversions.msg_to_scan(received))})

    envs = WorldEnvs(World.load("test1"))
    played = []
    for seed in seeds:
        spec = EpisodeSpec(index=0, seed=seed, noise_std=0.0, dropout=0.0, nominal=True)
        record = run_episode(envs, LaserScanDWA(DWAConfig(**settings)), spec)
        played.append((record.outcome, record.steps, record.episode_return))
    return played


def test_evaluate_over_ros_plays_dwa_through_agent_node_with_its_config(tmp_path):
    """DWA runs through test.launch agent:=dwa, the evaluation's DWAConfig passed as agent_node's ~dwa."""
    out = str(tmp_path / "dwa_over_ros")
    ros_tmp = tmp_path / "ros_tmp"  # where evaluate's private roscore keeps its logs (tempfile.mkdtemp)
    ros_tmp.mkdir()
    result = subprocess.run([sys.executable, "-c", EVALUATE_DWA, out, "ros", json.dumps(DWA_SETTINGS)],
                            env=dict(os.environ, TMPDIR=str(ros_tmp)), capture_output=True, text=True, timeout=600,
                            cwd=str(REPO_ROOT))
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-3000:]
    rows = episodes(out)
    assert [int(row["seed"]) for row in rows] == [20000, 20001]
    # The launch played them: agent_node ran DWA with the settings, gazebo_env ended both episodes.
    (log_path,) = glob.glob(str(ros_tmp / "drl_nav_ros_*" / "test.log"))
    with open(log_path) as handle:
        log = handle.read()
    assert "agent_node: dwa policy from the DWA baseline (~dwa {'horizon': 2.0})" in log, log[-3000:]
    assert log.count("gazebo_env: episode 1:") == 1 and log.count("gazebo_env: episode 2:") == 1, log[-3000:]
    # They are the episodes of that DWA on the scans as ROS carries them (float32: DWA's choices can flip on
    # the rounding, so its in-process episodes on float64 scans may differ), and the settings changed them.
    expected = in_process_dwa_on_laser_scans(DWA_SETTINGS, [20000, 20001])
    for row, (outcome, steps, episode_return) in zip(rows, expected):
        assert (row["outcome"], int(row["steps"])) == (outcome, steps), (row, expected)
        assert float(row["return"]) == pytest.approx(episode_return, abs=1e-3)  # float32 in EpisodeResult
    assert in_process_dwa_on_laser_scans({}, [20000, 20001]) != expected
