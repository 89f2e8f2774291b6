"""A GRU over short masked windows, for several networks at once, with a hand-written backward pass.

Why not ``torch.nn.GRU``: at the sizes used here (batch 64, 8 steps, hidden 64) a CPU update is dominated by
per-operation overhead, not arithmetic.  This module runs N independent GRUs (e.g. the target actor, both target
critics and both online critics) as one batched recurrence (``torch.baddbmm`` over a network axis), and its
backward pass folds every element-wise gate derivative into coefficient tensors computed once for all steps, so the
reverse-time loop costs three operations per step.  The maths is exactly PyTorch's GRU
(gate order r, z, n; ``n = tanh(W_in x + b_in + r * (W_hn h + b_hn))``; ``h' = (1 - z) * n + z * h``).

Masking: ``h_t = m_t * h'_t``.  Windows are left-padded (the valid steps are a suffix ending at the current step),
so every padded step sees ``h = 0`` before and after it, and the first valid step starts from ``h = 0`` exactly as a
fresh GRU would: padding cannot leak into the summary, whatever the padded inputs hold.

Shapes are time-major: ``L`` steps, ``N`` networks, ``B`` batch, ``D`` input, ``H`` hidden.
"""
from __future__ import annotations

from typing import Any, Optional, Tuple

import torch
from torch import Tensor


def gru_forward(
    x: Tensor, mask: Tensor, w_ih: Tensor, w_hh: Tensor, b_ih: Tensor, b_hh: Tensor, save: bool = False
) -> Tuple[Tensor, Optional[Tuple[Tensor, Tensor, Tensor]]]:
    """Run N GRUs over ``x`` (L, N, B, D) with ``mask`` (L, N, B, 1); return hidden states (L, N, B, H).

    Weights are laid out for right-multiplication: ``w_ih`` (N, D, 3H), ``w_hh`` (N, H, 3H), biases (N, 1, 3H).
    With ``save`` the gate activations needed by :class:`StackedGRUFunction` are returned too.
    """
    steps, n_nets, batch, _ = x.shape
    hidden = w_hh.shape[1]
    two_h = 2 * hidden
    # Input projections of every step at once; only the recurrent part stays in the time loop.  The r, z parts
    # of b_hh are added here too (a broadcast bias in the per-step baddbmm costs more than the matmul itself).
    gi = torch.matmul(x, w_ih).add_(b_ih)
    gi[..., :two_h] += b_hh[..., :two_h]
    b_hn = b_hh[..., two_h:]
    hs = x.new_empty(steps, n_nets, batch, hidden)
    if save:
        rz_all = x.new_empty(steps, n_nets, batch, two_h)
        n_all = x.new_empty(steps, n_nets, batch, hidden)
        ghn_all = x.new_empty(steps, n_nets, batch, hidden)
    h = x.new_zeros(n_nets, batch, hidden)
    for t in range(steps):
        gh = torch.bmm(h, w_hh)
        gi_t = gi[t]
        if save:
            rz = torch.add(gi_t[..., :two_h], gh[..., :two_h], out=rz_all[t]).sigmoid_()
            ghn = torch.add(gh[..., two_h:], b_hn, out=ghn_all[t])
            n = torch.addcmul(gi_t[..., two_h:], rz[..., :hidden], ghn, out=n_all[t]).tanh_()
        else:
            rz = torch.add(gi_t[..., :two_h], gh[..., :two_h]).sigmoid_()
            n = torch.addcmul(gi_t[..., two_h:], rz[..., :hidden], gh[..., two_h:].add_(b_hn)).tanh_()
        h = torch.mul(torch.lerp(n, h, rz[..., hidden:]), mask[t], out=hs[t])
    if not save:
        return hs, None
    return hs, (rz_all, n_all, ghn_all)


class StackedGRUFunction(torch.autograd.Function):
    """Autograd wrapper of :func:`gru_forward`; the first ``n_frozen`` networks get no weight gradients."""

    @staticmethod
    def forward(ctx: Any, x, mask, w_ih, w_hh, b_ih, b_hh, n_frozen: int):  # type: ignore[override]
        hs, saved = gru_forward(x, mask, w_ih, w_hh, b_ih, b_hh, save=True)
        ctx.n_frozen = n_frozen
        ctx.save_for_backward(x, mask, w_hh, hs, *saved)
        return hs

    @staticmethod
    def backward(ctx: Any, grad_hs: Tensor):  # type: ignore[override]
        f = ctx.n_frozen
        x, mask, hs, rz, n, ghn, u = (t[:, f:] for t in (*ctx.saved_tensors[:2], *ctx.saved_tensors[3:], grad_hs))
        w_hh_t = ctx.saved_tensors[2][f:].transpose(1, 2)
        steps, n_nets, batch, hidden = hs.shape
        r, z = rz[..., :hidden], rz[..., hidden:]
        h_prev = torch.cat([hs.new_zeros(1, n_nets, batch, hidden), hs[:-1]])
        # Gate derivatives per unit of dL/dh_t, for all steps at once (mask folded in: h_t = m_t * h'_t).
        one_minus_z = 1.0 - z
        c_n = one_minus_z.mul(1.0 - n * n).mul_(mask)  # d a_n
        c_z = (h_prev - n).mul_(z).mul_(one_minus_z).mul_(mask)  # d a_z
        c_r = c_n * ghn * r * (1.0 - r)  # d a_r
        c_gi = torch.stack([c_r, c_z, c_n], dim=3)  # (L, N, B, 3, H): gate order r, z, n
        c_gh = torch.stack([c_r, c_z, c_n * r], dim=3)
        c_h = z * mask  # direct path h_{t-1} -> h_t
        # Back-propagation through time: u_t = dL/dh_t accumulates the recurrent path in place.
        u = u.clone(memory_format=torch.contiguous_format)
        d_gh = torch.empty_like(c_gh)
        for t in range(steps - 1, -1, -1):
            u_t = u[t]
            torch.mul(u_t.unsqueeze(2), c_gh[t], out=d_gh[t])
            if t > 0:
                u[t - 1].add_(torch.baddbmm(u_t * c_h[t], d_gh[t].view(n_nets, batch, 3 * hidden), w_hh_t))
        d_gi = (u.unsqueeze(3) * c_gi).view(steps, n_nets, batch, 3 * hidden)
        d_gh = d_gh.view(steps, n_nets, batch, 3 * hidden)
        g_w_hh = torch.einsum("lnbh,lnbk->nhk", h_prev, d_gh)
        g_w_ih = torch.einsum("lnbd,lnbk->ndk", x, d_gi)
        g_b_hh = d_gh.sum((0, 2)).unsqueeze(1)
        g_b_ih = d_gi.sum((0, 2)).unsqueeze(1)
        if f:
            g_w_ih, g_w_hh, g_b_ih, g_b_hh = (
                torch.cat([g.new_zeros((f,) + g.shape[1:]), g]) for g in (g_w_ih, g_w_hh, g_b_ih, g_b_hh)
            )
        return None, None, g_w_ih, g_w_hh, g_b_ih, g_b_hh, None


def stacked_gru(
    x: Tensor, mask: Tensor, w_ih: Tensor, w_hh: Tensor, b_ih: Tensor, b_hh: Tensor, n_frozen: int = 0
) -> Tensor:
    """Hidden states (L, N, B, H) of N GRUs; gradients flow to the weights of networks ``n_frozen`` .. N-1.

    Without autograd (``torch.no_grad``/``inference_mode``, or all weights frozen) the plain forward runs.
    """
    needs_grad = torch.is_grad_enabled() and n_frozen < x.shape[1] and w_hh.requires_grad
    if not needs_grad:
        return gru_forward(x, mask, w_ih, w_hh, b_ih, b_hh)[0]
    return StackedGRUFunction.apply(x, mask, w_ih, w_hh, b_ih, b_hh, n_frozen)
