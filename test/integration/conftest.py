"""Fixtures shared by the launch-file tests."""
from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def gru_att_model(tmp_path_factory):
    """An untrained GRU-Attention TD3 in a model directory (checkpoints/best.pt), as a shipped model is laid out."""
    from drl_nav.agents.config import AgentConfig
    from drl_nav.agents.td3 import TD3

    model_dir = tmp_path_factory.mktemp("models") / "gru_attention_td3"  # bags are named after it (no agent:=)
    (model_dir / "checkpoints").mkdir(parents=True)
    TD3(AgentConfig(agent="gru_attention_td3"), 24, 2, seed=0).save(str(model_dir / "checkpoints" / "best.pt"))
    return str(model_dir)
