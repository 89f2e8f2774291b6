"""tools/movers_results.py: the static-vs-dynamic table, with a second model of each agent (the generalists)
as rows of their own and their gains taken over the TD3 of the same suffix."""
from __future__ import annotations

import json
import subprocess
import sys

from ros_fixtures import REPO_ROOT


def world(success, collision, n=100):
    return {"success_rate": success, "collision_rate": collision, "n_episodes": n}


def test_generalist_rows_and_gains_over_their_own_td3(tmp_path):
    metrics = {
        "td3": {"test1": world(0.87, 0.08), "test4": world(0.65, 0.28)},
        "gru_attention_td3": {"test1": world(0.92, 0.0), "test4": world(0.77, 0.19)},
        "td3@generalist": {"test1": world(0.86, 0.02), "test4": world(0.71, 0.19)},
        "gru_attention_td3@generalist": {"test1": world(0.90, 0.01), "test4": world(0.80, 0.10)},
        "dwa": {"test1": world(0.76, 0.0)},
    }
    path = tmp_path / "metrics.json"
    path.write_text(json.dumps(metrics))
    chart = tmp_path / "chart.png"
    result = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "movers_results.py"), "--metrics", str(path),
                             "--pair", "test1:test4", "--chart", str(chart), "--title", "t"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    rows = [line for line in lines if "test1 / test4 | 100" in line]
    assert [r.split(" | ")[0] for r in rows] == ["| TD3", "| GRU-Attention TD3", "| TD3 (generalist)",
                                               "| GRU-Attention TD3 (generalist)"]  # DWA lacks test4
    assert "| GRU-Attention TD3, test1 / test4 | +5 | +12 |" in lines
    assert "| GRU-Attention TD3 (generalist), test1 / test4 | +4 | +9 |" in lines
    assert chart.stat().st_size > 10_000
