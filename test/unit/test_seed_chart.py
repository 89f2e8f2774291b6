"""tools/seed_chart.py: a chart of mean ± sd success over seeds from seed tables and experiment files."""
from __future__ import annotations

import json
import subprocess
import sys

from ros_fixtures import REPO_ROOT


def table(agent, rates):
    return {"seeds": [0, 1, 2], "summary": {agent: {world: {"success_rate": [mean, sd, n]}
                                                    for world, (mean, sd, n) in rates.items()}}}


def test_a_chart_of_two_agents_from_two_files(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps(table("td3", {"office": (0.58, 0.06, 3), "overall": (0.77, 0.04, 3),
                                          "test3": (0.67, 0.58, 3)})))
    b.write_text(json.dumps(table("gru_td3", {"office": (0.47, None, 1), "barn": (0.66, None, 1)})))
    out = tmp_path / "chart.png"
    result = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "seed_chart.py"), str(a), str(b), "--out",
                             str(out)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert out.stat().st_size > 10_000
