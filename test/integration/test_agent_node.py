"""agent_node refuses a checkpoint it cannot run, naming the file and what it expected."""
from __future__ import annotations

import pytest

from drl_nav.agents.config import AgentConfig
from drl_nav.agents.td3 import TD3

pytestmark = pytest.mark.ros


def test_mismatched_missing_and_corrupt_checkpoints_end_the_node_clearly(roscore, tmp_path):
    mlp = tmp_path / "mlp.pt"
    TD3(AgentConfig(agent="td3"), 24, 2, seed=0).save(str(mlp))
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"not a checkpoint")
    cases = [
        (mlp, "expected agent 'gru_attention_td3', found 'td3'"),
        (tmp_path / "missing.pt", "missing.pt"),
        (corrupt, "corrupt.pt"),
    ]
    for path, message in cases:
        node = roscore.launch("agent_node", {"mode": "test", "agent": "gru_attention_td3", "model": str(path)},
                              name="agent_%s" % path.stem)
        assert node.wait(timeout=60) != 0
        output = node.output()
        assert message in output and str(path.name) in output, output[-2000:]
