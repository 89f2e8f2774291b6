"""tools/seed_table.py: mean ± sd over seeds evaluated one by one, from the evaluation files the suite and the
docs write, with each run's training cost."""
from __future__ import annotations

import json
import subprocess
import sys

from ros_fixtures import REPO_ROOT


def family(success, collision):
    return {"success_rate": success, "collision_rate": collision, "n_episodes": 100}


def run_dir(path, epochs):
    path.mkdir()
    (path / "log.csv").write_text("epoch,env_steps,wall_time_s\n%d,%d,%.1f\n" % (epochs, epochs * 10000, epochs * 60.0))
    return path


def test_mean_sd_over_suite_files_of_both_layouts(tmp_path):
    suite = tmp_path / "generalization.json"   # evaluate --suite's own file
    suite.write_text(json.dumps({"config": {}, "metrics": {"gru_td3": {"office": family(0.5, 0.1)}}}))
    docs = tmp_path / "docs.json"             # a docs results file
    docs.write_text(json.dumps({"note": "n", "suite": {"gru_td3": {"office": family(0.7, 0.0)}}}))
    runs = [run_dir(tmp_path / "seed_0", 100), run_dir(tmp_path / "seed_1", 80)]
    out = tmp_path / "table"
    result = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "seed_table.py"), "--out", str(out),
                             "0:%s:%s" % (runs[0], suite), "1:%s:%s" % (runs[1], docs)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "| gru_td3 | office | 2 | 60 ± 14 % | 5 ± 7 % |" in result.stdout
    data = json.loads((tmp_path / "table.json").read_text())
    mean, sd, n = data["summary"]["gru_td3"]["office"]["success_rate"]
    assert (round(mean, 6), round(sd, 4), n) == (0.6, 0.1414, 2)
    assert data["training"]["gru_td3/seed_1"] == {"epochs": 80, "env_steps": 800000, "wall_time_s": 4800.0}
    assert (tmp_path / "table.md").read_text() == result.stdout[:-1]  # print adds a newline


def test_a_seed_given_twice_is_refused(tmp_path):
    result = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "seed_table.py"), "--out",
                             str(tmp_path / "t"), "0:a:b", "0:c:d"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "seed is given twice" in result.stderr
