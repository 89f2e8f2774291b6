"""evaluate() end to end on a few short episodes: metrics files, figures, report.md, the printed table."""
from __future__ import annotations

import csv
import json
import math

import pytest

from drl_nav.eval import evaluate, format_main_table
from drl_nav.eval.outputs.charts import moving_average, read_training_log

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
METRIC_KEYS = {"success_rate", "collision_rate", "timeout_rate", "mean_return", "mean_steps", "spl", "n_coll",
               "n_episodes", "mean_path_length", "mean_abs_omega", "min_clearance"}


@pytest.fixture(scope="module")
def evaluation(tmp_path_factory):
    from drl_nav.agents.config import AgentConfig
    from drl_nav.agents.td3 import TD3

    root = tmp_path_factory.mktemp("eval")
    models = []
    for seed, agent in enumerate(("td3", "gru_attention_td3")):
        folder = root / agent
        (folder / "checkpoints").mkdir(parents=True)
        TD3(AgentConfig(agent=agent), 24, 2, seed=seed).save(str(folder / "checkpoints" / "best.pt"))
        rows = "\n".join("%d,%.2f,0.5" % (e, -100 + 3 * e + (-1) ** e * 10) for e in range(1, 31))
        (folder / "log.csv").write_text("epoch,R_epoch,success_rate\n" + rows + "\n")
        models.append(str(folder))
    out = root / "out"
    metrics = evaluate(models, "test1,test2", episodes=2, seed=5, out=str(out), max_steps=25,
                       noise_sweep_episodes=1, print_table=False, progress=False)
    return out, metrics


def test_metrics_schema_has_every_agent_and_world(evaluation):
    out, metrics = evaluation
    assert list(metrics) == ["td3", "gru_attention_td3", "dwa"]
    on_disk = json.loads((out / "metrics.json").read_text())
    for agent in metrics:
        assert list(on_disk[agent]) == ["test1", "test2"]
        for world in ("test1", "test2"):
            assert METRIC_KEYS <= set(on_disk[agent][world])
            assert on_disk[agent][world]["n_episodes"] == 2
        assert on_disk[agent]["test2"]["nominal"]["steps"] >= 1
        assert on_disk[agent]["test2"]["repeats"]["noise_std"] == pytest.approx(0.02)


def test_csv_files_have_one_row_per_agent_world_and_episode(evaluation):
    out, _ = evaluation
    with open(out / "metrics.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [(r["agent"], r["world"]) for r in rows] == [
        (a, w) for a in ("td3", "gru_attention_td3", "dwa") for w in ("test1", "test2")]
    with open(out / "episodes.csv") as handle:
        episodes = list(csv.DictReader(handle))
    assert len(episodes) == 12

    def seeds_of(agent, world):
        return [r["seed"] for r in episodes if (r["agent"], r["world"]) == (agent, world)]

    assert seeds_of("td3", "test1") == seeds_of("dwa", "test1") == ["5", "6"]


def test_figures_exist_and_are_png(evaluation):
    out, _ = evaluation
    expected = [
        "training_td3.png", "training_gru_attention_td3.png", "training_moving_averages.png",
        "test1_block_rewards.png", "test1_collisions.png", "trajectory_td3_test1.png", "trajectory_dwa_test2.png",
        "trajectory_gru_attention_td3_test2.png", "trajectories_test1.png", "trajectories_test2.png",
        "trajectories_td3_vs_gru_attention_td3_test2.png", "noise_robustness.png",
    ]
    for name in expected:
        data = (out / name).read_bytes()
        assert data.startswith(PNG_SIGNATURE) and len(data) > 5000, name


def test_report_has_the_tables_beside_the_paper(evaluation):
    out, _ = evaluation
    report = (out / "report.md").read_text()
    for text in ("| agent | world | episodes | success |", "Test world I beside the paper", "Table 3",
                 "| DWA |", "| GRU-Attention TD3 |", "82.48", "not comparable", "Noise robustness",
                 "![test1_collisions](test1_collisions.png)"):
        assert text in report, text
    assert "Table 4" not in report  # test3 was not evaluated


def test_noise_sweep_covers_every_agent_and_setting(evaluation):
    out, _ = evaluation
    noise = json.loads((out / "noise.json").read_text())
    assert noise["world"] == "test1"
    assert set(noise["results"]) == {"td3", "gru_attention_td3", "dwa"}
    settings = {(r["noise_std"], r["dropout"]) for r in noise["results"]["dwa"]}
    assert settings == {(s, p) for s in (0.0, 0.05, 0.1, 0.2) for p in (0.0, 0.05)}


def test_main_table_lists_every_row(evaluation):
    _, metrics = evaluation
    table = format_main_table(metrics)
    lines = table.splitlines()
    assert lines[0].split()[:3] == ["agent", "world", "episodes"]
    assert len(lines) == 2 + 6
    assert sum("DWA" in line for line in lines) == 2


def test_moving_average_and_training_log(tmp_path):
    assert moving_average([1, 2, 3, 4], 2).tolist() == [1.0, 1.5, 2.5, 3.5]
    (tmp_path / "log.csv").write_text("epoch,R_epoch\n1,2.0\n2,4.0\n")
    log = read_training_log(str(tmp_path / "log.csv"))
    assert log["epoch"].tolist() == [1.0, 2.0] and log["reward"].tolist() == [2.0, 4.0]
    (tmp_path / "bad.csv").write_text("epoch,loss\n1,2.0\n")
    with pytest.raises(ValueError, match="epoch-reward column"):
        read_training_log(str(tmp_path / "bad.csv"))
    assert math.isfinite(moving_average([5.0], 10)[0])
