"""LeanAdam gives exactly torch's fused Adam: same parameters, same state_dict, interchangeable checkpoints."""
import copy

import pytest
import torch

from drl_nav.agents.optim import LeanAdam, make_adam

pytestmark = pytest.mark.skipif(not hasattr(torch, "_fused_adam_"), reason="torch without fused CPU Adam")


def params(seed):
    g = torch.Generator().manual_seed(seed)
    return [torch.randn(5, 3, generator=g).requires_grad_(), torch.randn(3, generator=g).requires_grad_()]


def run(optimizer, ps, steps, seed=1, start=0):
    g = torch.Generator().manual_seed(seed)
    for i in range(start, steps):
        x = torch.randn(7, 5, generator=g)
        loss = ((x @ ps[0] + ps[1]).tanh() ** 2).sum()
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        if i == 4:
            for group in optimizer.param_groups:
                group["lr"] = 3e-4  # a changed learning rate is honoured
        optimizer.step()


def test_lean_adam_matches_fused_torch_adam_bit_for_bit():
    lean_ps, torch_ps = params(0), params(0)
    lean, reference = make_adam(lean_ps, 1e-2), torch.optim.Adam(torch_ps, lr=1e-2, fused=True)
    assert isinstance(lean, LeanAdam)
    run(lean, lean_ps, 12)
    run(reference, torch_ps, 12)
    for a, b in zip(lean_ps, torch_ps):
        assert torch.equal(a, b)
    for a, b in zip(lean.state.values(), reference.state.values()):
        assert all(torch.equal(a[k], b[k]) for k in ("exp_avg", "exp_avg_sq", "step"))


def test_state_dict_round_trips_between_lean_and_torch_adam():
    ps = params(0)
    lean = LeanAdam(ps, 1e-2)
    run(lean, ps, 6)
    # continue in a torch Adam loaded from LeanAdam's state, and in LeanAdam loaded from torch's
    torch_ps, lean_ps = [p.detach().clone().requires_grad_() for p in ps], [p.detach().clone().requires_grad_()
                                                                           for p in ps]
    reference = torch.optim.Adam(torch_ps, lr=1e-2, fused=True)
    reference.load_state_dict(copy.deepcopy(lean.state_dict()))
    again = LeanAdam(lean_ps, 1e-2)
    again.load_state_dict(copy.deepcopy(reference.state_dict()))
    run(reference, torch_ps, 12, start=6)
    run(again, lean_ps, 12, start=6)
    for a, b in zip(torch_ps, lean_ps):
        assert torch.equal(a, b)
