"""Smoke runs of the real entry points (python -m drl_nav ...) for a few hundred steps."""
from __future__ import annotations

import csv
import json
import subprocess
import sys

import pytest

from ros_fixtures import REPO_ROOT

RECIPE = "trainer:\n  eval_episodes: 2\n  select_episodes: 2\nagent:\n  start_steps: 100\n  buffer_size: 5000\n"


def run(*args, timeout=300):
    result = subprocess.run([sys.executable, "-m", "drl_nav"] + [str(a) for a in args], cwd=str(REPO_ROOT),
                            capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-3000:]
    return result.stdout


@pytest.mark.slow
def test_train_then_resume_then_evaluate(tmp_path):
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text(RECIPE)
    out = tmp_path / "run"
    run("train", "--agent", "gru_attention_td3", "--epochs", 1, "--epoch-steps", 200, "--out", out,
        "--config", recipe, "--no-progress")
    text = run("train", "--agent", "gru_attention_td3", "--epochs", 2, "--epoch-steps", 200, "--out", out,
               "--config", recipe, "--no-progress", "--resume")
    # The last line is training_summary's, in the words of train.launch's "agent_node: finished: ..." line.
    assert text.splitlines()[-1].startswith("trained gru_attention_td3 in %s: 2 epochs, final R_epoch " % out), text
    rows = list(csv.DictReader(open(out / "log.csv")))
    assert [int(r["epoch"]) for r in rows] == [1, 2] and int(rows[-1]["env_steps"]) == 400
    assert (out / "checkpoints" / "best.pt").is_file() and "commit" in (out / "config.yaml").read_text()
    text = run("evaluate", "--model", out, "--model", "dwa", "--world", "test1", "--episodes", 3, "--out",
               tmp_path / "eval", "--no-progress", "--jobs", 1)
    metrics = json.loads((tmp_path / "eval" / "metrics.json").read_text())
    assert set(metrics) == {"gru_attention_td3", "dwa"} and metrics["dwa"]["test1"]["n_episodes"] == 3
    assert "report.md" in text or (tmp_path / "eval" / "report.md").is_file()


@pytest.mark.slow
def test_experiment_trains_and_evaluates_each_seed(tmp_path):
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text(RECIPE)
    out = tmp_path / "exp"
    text = run("experiment", "--agents", "td3", "--seeds", "0,1", "--epochs", 1, "--epoch-steps", 150,
               "--world", "test1", "--episodes", 2, "--config", recipe, "--jobs", 1, "--out", out)
    summary = json.loads((out / "experiment.json").read_text())["summary"]
    assert summary["td3"]["test1"]["success_rate"][2] == 2  # two seeds aggregated
    assert "±" in text and (out / "runs" / "td3" / "seed_1" / "log.csv").is_file()
    # A second call over more seeds reuses what is done: seed 0's evaluation is not repeated.
    metrics = out / "eval" / "seed_0" / "td3" / "metrics.json"
    stamp = metrics.stat().st_mtime_ns
    run("experiment", "--agents", "td3", "--seeds", "0,2", "--epochs", 1, "--epoch-steps", 150,
        "--world", "test1", "--episodes", 2, "--config", recipe, "--jobs", 1, "--out", out)
    assert metrics.stat().st_mtime_ns == stamp
    assert json.loads((out / "experiment.json").read_text())["seeds"] == [0, 2]


def test_bench_sim_prints_ticks_per_second():
    figures = json.loads(run("bench", "sim", "--seconds", 0.5, "--json"))
    assert figures["ticks_per_s"] > 0 and figures["beams"] == 180


def test_worlds_render_writes_a_png(tmp_path):
    run("worlds", "render", "test3", "--out", tmp_path / "t3.png")
    assert (tmp_path / "t3.png").stat().st_size > 10_000


# ---------------------------------------------------------------------- user errors
def run_failing(*args, timeout=120):
    result = subprocess.run([sys.executable, "-m", "drl_nav"] + [str(a) for a in args], cwd=str(REPO_ROOT),
                            capture_output=True, text=True, timeout=timeout)
    assert result.returncode != 0, result.stdout[-2000:]
    return result


def test_worlds_list_names_each_world_with_its_movers_in_columns(capsys):
    from drl_nav import cli

    with pytest.raises(SystemExit) as exited:
        cli.main(["worlds", "list"])
    assert exited.value.code == 0
    lines = {line.split()[0]: line for line in capsys.readouterr().out.splitlines()}
    assert "movers 0 " in lines["test1"] and "movers 5 " in lines["test4"]
    assert "movers 5 (keep 0.3 m from the robot)" in lines["test4_reactive"]
    assert len({line.index("worlds") for line in lines.values()}) == 1  # the paths start in one column


def test_a_user_error_is_one_line_naming_file_and_key_and_exits_1(tmp_path):
    world = tmp_path / "bad.yaml"
    world.write_text((REPO_ROOT / "worlds" / "train.yaml").read_text().replace("count: 5", "count: 2.5"))
    (tmp_path / "train.pgm").write_bytes((REPO_ROOT / "worlds" / "train.pgm").read_bytes())
    result = run_failing("worlds", "render", world, "--out", tmp_path / "bad.png")
    assert result.returncode == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert lines[0] == ("python -m drl_nav: error: %s: key 'scenario.boxes.count': expected an integer, "
                        "got 2.5 (a number)" % world)
    # --debug, anywhere on the line, shows the traceback
    debug = run_failing("worlds", "render", world, "--out", tmp_path / "bad.png", "--debug")
    assert debug.returncode == 1 and "Traceback" in debug.stderr and "WorldFileError" in debug.stderr


def test_a_missing_config_file_is_named_as_a_config_file(tmp_path):
    missing = tmp_path / "recipe.yaml"
    result = run_failing("train", "--agent", "td3", "--out", tmp_path / "run", "--config", missing)
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert result.stderr.strip() == "python -m drl_nav: error: config file not found: %s" % missing


def test_a_negative_seed_is_refused_by_the_parser(tmp_path):
    result = run_failing("worlds", "render", "train", "--out", tmp_path / "x.png", "--seed", "-1")
    assert result.returncode == 2 and "argument --seed: expected an integer >= 0, got '-1'" in result.stderr
    assert "Traceback" not in result.stderr and not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("args, message", [
    (("worlds", "generate", "--family", "maze", "--seed", "-1"), "argument --seed: expected an integer >= 0, got '-1'"),
    (("worlds", "generate", "--family", "maze", "--count", "0"), "argument --count: expected an integer >= 1, got '0'"),
    (("experiment", "--seeds", "0,-1"), "argument --seeds: expected comma-separated integers >= 0, got '0,-1'"),
    (("experiment", "--seeds", "a"), "argument --seeds: expected comma-separated integers >= 0, got 'a'"),
    (("experiment", "--epochs", "0"), "argument --epochs: expected an integer >= 1, got '0'"),
    (("evaluate", "--suite", "generalization", "--runs", "0"), "argument --runs: expected an integer >= 1, got '0'"),
])
def test_bad_counts_and_seeds_are_refused_by_the_parser(tmp_path, args, message):
    result = run_failing(*args, "--out", tmp_path / "out")
    assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr, result.stderr
    assert not (tmp_path / "out").exists()


def test_in_process_errors_map_to_one_line(tmp_path, capsys, monkeypatch):
    from drl_nav import cli

    monkeypatch.delenv(cli.DEBUG_ENV, raising=False)
    with pytest.raises(SystemExit) as exited:
        cli.main(["evaluate", "--model", str(tmp_path / "nothing"), "--world", "test1", "--out", str(tmp_path / "e"),
                  "--no-baseline", "--no-progress"])
    assert exited.value.code == 1
    assert capsys.readouterr().err.strip() == (
        "python -m drl_nav: error: model %s: no such checkpoint or model directory" % (tmp_path / "nothing"))
    # A bug is not a user error: its traceback is kept.
    monkeypatch.setattr(cli, "cmd_worlds_list", lambda args: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        cli.main(["worlds", "list"])


def test_bag_episodes_limits_the_recorded_bags(tmp_path):
    """The demo records bags of the first few episodes only (its output stays small)."""
    from drl_nav.eval.evaluate import evaluate

    evaluate(["dwa"], worlds="test1", episodes=3, record_bags=True, bag_episodes=1, out=str(tmp_path),
             max_steps=20, figures=False, print_table=False, progress=False)
    bags = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*.bag"))
    assert bags == ["bags/dwa/test1/episode_000.bag"]


def test_evaluate_refuses_bags_over_ros_before_starting_anything(tmp_path, capsys, monkeypatch):
    """Every episode of ``--ros`` runs in the nodes (DWA's too), which write no bags here: one line, no output."""
    from drl_nav import cli

    monkeypatch.delenv(cli.DEBUG_ENV, raising=False)
    with pytest.raises(SystemExit) as exited:
        cli.main(["evaluate", "--model", "dwa", "--world", "test1", "--ros", "--record-bags",
                  "--out", str(tmp_path / "e"), "--no-progress"])
    assert exited.value.code == 1
    assert "record_bags: evaluate --ros plays every episode through the nodes" in capsys.readouterr().err
    assert not (tmp_path / "e").exists()
