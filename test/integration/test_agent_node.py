"""agent_node refuses a checkpoint it cannot run, naming the file and what it expected, and a bad parameter."""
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


@pytest.mark.parametrize("params, message", [
    ({"max_speed": -1.0}, "max_speed must be > 0 m/s, got -1.0"),
    ({"episodes": -2}, "episodes must be an integer >= 0, got -2"),
    ({"mode": "train", "epochs": 0}, "epochs must be an integer >= 1, got 0"),
])
def test_bad_params_end_the_node_naming_the_param(roscore, params, message):
    node = roscore.launch("agent_node", dict(params, agent="td3"))
    assert node.wait(timeout=60) == 1
    assert message in node.output(), node.output()[-3000:]
