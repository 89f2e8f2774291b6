"""cpu_settings: torch threads and denormal flushing for the body only."""
import pytest
import torch

from drl_nav.agents.cpu import cpu_settings


def denormal_survives() -> bool:
    return bool((torch.tensor([1e-39], dtype=torch.float32) * 1.5).item() != 0.0)


def test_flushes_denormals_inside_and_restores_after():
    if not torch.set_flush_denormal(False):
        pytest.skip("this CPU cannot flush denormals")
    threads = torch.get_num_threads()
    assert denormal_survives()
    with cpu_settings(1, flush_denormal=True):
        assert torch.get_num_threads() == 1
        assert not denormal_survives()
    assert denormal_survives()
    assert torch.get_num_threads() == threads


def test_leaves_denormals_alone_when_off():
    with cpu_settings(1, flush_denormal=False):
        assert denormal_survives()
