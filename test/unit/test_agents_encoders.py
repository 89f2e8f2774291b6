"""The batched GRU (against torch.nn.GRU), padding that cannot leak, attention weights, joint encoding."""
from __future__ import annotations

import numpy as np
import pytest
import torch
from torch import nn

from drl_nav.agents.encoders import EncoderCall, GRUAttentionEncoder, GRUEncoder, encode_jointly
from drl_nav.agents.gru import stacked_gru

N, L, B, D, H = 3, 5, 4, 6, 7


pytestmark = pytest.mark.usefixtures("one_torch_thread")  # test/conftest.py


def reference_grus(dtype=torch.float64):
    torch.manual_seed(0)
    grus = [nn.GRU(D, H, batch_first=True).to(dtype) for _ in range(N)]
    params = [
        torch.stack([g.weight_ih_l0.t() for g in grus]), torch.stack([g.weight_hh_l0.t() for g in grus]),
        torch.stack([g.bias_ih_l0[None] for g in grus]), torch.stack([g.bias_hh_l0[None] for g in grus]),
    ]
    return grus, [p.detach().clone().requires_grad_() for p in params]


def test_forward_and_gradients_match_torch_gru():
    grus, params = reference_grus()
    x = torch.randn(N, L, B, D, dtype=torch.float64)
    hs = stacked_gru(x, torch.ones(N, L, B, 1, dtype=torch.float64), *params)
    reference = torch.stack([g(x[i].transpose(0, 1))[0].transpose(0, 1) for i, g in enumerate(grus)])
    torch.testing.assert_close(hs, reference)
    weights = torch.randn_like(hs)
    (hs * weights).sum().backward()
    (reference * weights).sum().backward()
    for i, g in enumerate(grus):
        torch.testing.assert_close(params[0].grad[i], g.weight_ih_l0.grad.t())
        torch.testing.assert_close(params[1].grad[i], g.weight_hh_l0.grad.t())
        torch.testing.assert_close(params[2].grad[i, 0], g.bias_ih_l0.grad)
        torch.testing.assert_close(params[3].grad[i, 0], g.bias_hh_l0.grad)


def test_gradcheck_with_left_padding():
    n, steps, batch, dim, hidden = 2, 4, 3, 3, 4
    gen = torch.Generator().manual_seed(0)
    shapes = [(n, dim, 3 * hidden), (n, hidden, 3 * hidden), (n, 1, 3 * hidden), (n, 1, 3 * hidden)]
    params = [torch.randn(s, generator=gen, dtype=torch.float64).requires_grad_() for s in shapes]
    x = torch.randn(n, steps, batch, dim, generator=gen, dtype=torch.float64)
    mask = torch.ones(n, steps, batch, 1, dtype=torch.float64)
    mask[:, :2, 0] = 0
    mask[:, :3, 1] = 0
    assert torch.autograd.gradcheck(lambda *p: stacked_gru(x, mask, *p), params)
    # Outputs of networks 1.. do not depend on the frozen network 0, so its zero gradient is exact too.
    assert torch.autograd.gradcheck(lambda *p: stacked_gru(x, mask, *p, n_frozen=1)[1:], params)


def test_frozen_networks_get_no_gradient_and_others_are_unchanged():
    _, params = reference_grus()
    x = torch.randn(N, L, B, D, dtype=torch.float64)
    mask = torch.ones(N, L, B, 1, dtype=torch.float64)
    stacked_gru(x, mask, *params, n_frozen=1)[:, -1].sum().backward()
    frozen = [p.grad.clone() for p in params]
    for p in params:
        p.grad = None
    stacked_gru(x, mask, *params)[:, -1].sum().backward()
    for f, p in zip(frozen, params):
        assert torch.count_nonzero(f[0]) == 0
        torch.testing.assert_close(f[1:], p.grad[1:])


def test_padding_does_not_leak_into_the_summary():
    grus, params = reference_grus()
    x = torch.randn(N, L, B, D, dtype=torch.float64)
    mask = torch.ones(N, L, B, 1, dtype=torch.float64)
    mask[:, :3] = 0  # two valid steps
    garbage = x.clone()
    garbage[:, :3] = 1e3 * torch.randn(N, 3, B, D, dtype=torch.float64)
    hs = stacked_gru(x, mask, *params)
    torch.testing.assert_close(hs, stacked_gru(garbage, mask, *params))
    assert torch.count_nonzero(hs[:, :3]) == 0  # h stays 0 through the padding
    for i, g in enumerate(grus):  # same as a GRU that only saw the valid suffix
        torch.testing.assert_close(hs[i, -1], g(x[i, 3:].transpose(0, 1))[1][0])


def make_encoders(cls, generator_seed=0):
    g = torch.Generator().manual_seed(generator_seed)
    if cls is GRUAttentionEncoder:
        return cls(1, D, H, 8, g), cls(2, D, H, 8, g)
    return cls(1, D, H, g), cls(2, D, H, g)


@pytest.mark.parametrize("cls", [GRUEncoder, GRUAttentionEncoder])
def test_joint_encoding_equals_separate_encoding(cls):
    one, two = make_encoders(cls)
    window, mask = torch.rand(B, L, D), torch.ones(B, L)
    mask[0, :2] = 0
    joint = encode_jointly([EncoderCall(one, window, mask), EncoderCall(two, window.flip(1), mask)])
    alone_one = encode_jointly([EncoderCall(one, window, mask)])[0]
    alone_two = encode_jointly([EncoderCall(two, window.flip(1), mask)])[0]
    torch.testing.assert_close(joint[0].memory, alone_one.memory)
    torch.testing.assert_close(joint[1].memory, alone_two.memory)
    member = encode_jointly([EncoderCall(two, window, mask, members=slice(1, 2))])[0]
    torch.testing.assert_close(member.memory[0], encode_jointly([EncoderCall(two, window, mask)])[0].memory[1])


def test_joint_encoding_routes_gradients_only_to_unfrozen_calls():
    one, two = make_encoders(GRUEncoder)
    window, mask = torch.rand(B, L, D), torch.ones(B, L)
    frozen, trained = encode_jointly([EncoderCall(two, window, mask, frozen=True), EncoderCall(one, window, mask)])
    (frozen.memory.sum() + trained.memory.sum()).backward()
    assert all(p.grad is None for p in two.parameters())
    assert all(p.grad is not None and torch.count_nonzero(p.grad) > 0 for p in one.parameters())


def test_attention_weights_sum_to_one_over_valid_steps_and_are_zero_on_padding():
    encoder = make_encoders(GRUAttentionEncoder)[0]
    window, mask = torch.rand(B, L, D), torch.ones(B, L)
    mask[0, :4] = 0
    mask[1, :2] = 0
    result = encode_jointly([EncoderCall(encoder, window, mask)])[0]
    weights = result.attention[0]  # (B, L)
    torch.testing.assert_close(weights.sum(1), torch.ones(B))
    assert torch.all(weights[mask == 0] == 0)
    assert torch.all(weights[mask == 1] > 0)
    np.testing.assert_allclose(weights[0, -1].item(), 1.0)
