"""``experiment``'s contract without training: the jobs it refuses up front, and how its table shows one seed."""
from __future__ import annotations

import json
import os
import socket
import subprocess
import sys

import pytest

from drl_nav.config import ConfigError
from drl_nav.experiment import format_summary, run_experiment, summarise
from ros_fixtures import REPO_ROOT


@pytest.mark.parametrize("agents, seeds, repeated", [(["td3", "td3"], [0], "td3"), (["td3"], [1, 0, 1], "1")])
def test_a_repeated_agent_or_seed_is_refused_before_any_job(tmp_path, agents, seeds, repeated):
    # Two jobs of one (agent, seed) would train in one run directory, at the same time on Ray.
    with pytest.raises(ConfigError, match="named once, got %s twice" % repeated):
        run_experiment(agents, seeds, str(tmp_path / "exp"), epochs=1, epoch_steps=10, backend="local",
                       progress=False, print_table=False)
    assert not (tmp_path / "exp").exists()


def metrics(success):
    return {"td3": {"test1": {"success_rate": success, "collision_rate": 1 - success, "mean_return": 10 * success,
                              "spl": success / 2}}}


def test_one_seed_has_no_sd_in_the_json_nor_in_the_table():
    summary = summarise({0: metrics(0.8)})
    assert summary["td3"]["test1"]["success_rate"] == [0.8, None, 1]
    row = format_summary(summary, [0]).splitlines()[2]
    assert "±" not in row and row == "| td3 | test1 | 1 | 80 % | 20 % | 8.0 | 0.40 |"


def test_two_seeds_give_the_sample_sd_and_the_row_says_how_many_seeds():
    summary = summarise({0: metrics(0.8), 1: metrics(0.6)})
    mean, sd, n = summary["td3"]["test1"]["success_rate"]
    assert (n, round(mean, 6), round(sd, 6)) == (2, 0.7, round(0.2 / 2 ** 0.5, 6))
    assert format_summary(summary, [0, 1]).splitlines()[2].startswith("| td3 | test1 | 2 | 70 ± 14 % |")


def closed_port():
    """A local TCP port nothing listens on."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_an_unreachable_ray_address_is_one_clear_error_at_once(tmp_path):
    pytest.importorskip("ray")
    address = "127.0.0.1:%d" % closed_port()
    command = [sys.executable, "-m", "drl_nav", "experiment", "--agents", "td3", "--seeds", "0", "--epochs", "1",
               "--epoch-steps", "10", "--backend", "ray", "--ray-address", address, "--out", str(tmp_path / "exp")]
    # Without the check, ray.init retries the head for minutes, printing only warnings.
    result = subprocess.run(command, cwd=str(REPO_ROOT), capture_output=True, text=True, timeout=90)
    assert result.returncode == 1, result.stderr[-2000:]
    assert "error: cannot reach the Ray cluster at %s" % address in result.stderr
    assert "Traceback" not in result.stderr and not (tmp_path / "exp" / "runs").exists()


def test_an_evaluation_killed_after_its_metrics_leaves_no_stale_key(tmp_path, monkeypatch):
    import importlib

    evaluate_module = importlib.import_module("drl_nav.eval.evaluate")  # the module (drl_nav.eval re-exports the
    # function under the same name)
    from drl_nav.experiment_jobs import ExperimentJob, ExperimentSettings, cached_metrics, evaluate_job

    job = ExperimentJob("td3", 0)
    first = ExperimentSettings(out=str(tmp_path), worlds="test1", episodes=2)
    run_dir, eval_dir = job.run_dir(first), job.eval_dir(first)

    def fake_evaluate(models, worlds, episodes, out, **kwargs):
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, "metrics.json"), "w") as handle:
            json.dump({"td3": {worlds: {"success_rate": episodes / 10}}}, handle)
        if episodes == 3:
            raise KeyboardInterrupt  # killed while writing its report, after metrics.json
        return json.load(open(os.path.join(out, "metrics.json")))

    monkeypatch.setattr(evaluate_module, "evaluate", fake_evaluate)
    assert evaluate_job(job, first)["td3"]["test1"]["success_rate"] == 0.2
    with pytest.raises(KeyboardInterrupt):
        evaluate_job(job, ExperimentSettings(out=str(tmp_path), worlds="test1", episodes=3))
    # The 3-episode metrics now in metrics.json are not taken for the 2-episode evaluation.
    assert cached_metrics(eval_dir, [run_dir], "test1", 2) is None


def test_a_run_of_another_recipe_is_not_reported_as_resumable():
    failed = [{"job": "td3/seed_0", "agent": "td3", "seed": 0,
               "error": "train: CheckpointError: checkpoint x/last.pt: config differs from the run being resumed: "
                        "agent.start_steps expected 50 found 2000"}]
    text = format_summary({}, [0], failed)
    assert "another recipe or other flags" in text and "use another --out" in text
    plain = format_summary({}, [0], [dict(failed[0], error="train: killed")])
    assert "run the same command again to resume them" in plain and "another --out" not in plain
