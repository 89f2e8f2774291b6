"""A GRU over short masked windows, for several networks at once, with a hand-written backward pass.

Why not ``torch.nn.GRU``: at the sizes used here (batch 64, 8 steps, hidden 64) a CPU update is dominated by
per-operation overhead, not arithmetic.  This module runs N independent GRUs (e.g. the target actor, both target
critics and both online critics) as one batched recurrence (``torch.baddbmm`` over a network axis), and its
backward pass folds every element-wise gate derivative into coefficient tensors computed once for all steps, so the
reverse-time loop costs three operations per step.  The maths is exactly PyTorch's GRU
(gate order r, z, n; ``n = tanh(W_in x + b_in + r * (W_hn h + b_hn))``; ``h' = (1 - z) * n + z * h``).

Masking: on a padded step the update gate is forced to z = 1 (its pre-activation set to +inf), so that step keeps
``h_t = h_{t-1}`` exactly and contributes no gradient (every gate derivative carries a (1 - z) factor).  Windows are
left-padded (the valid steps are a suffix ending at the current step), so h stays 0 through the padding and the
first valid step starts from h = 0 exactly as a fresh GRU would: padding cannot leak into the summary, whatever the
padded inputs hold.  This costs one operation per pass instead of one per step.

Shapes are network-major: ``N`` networks, ``L`` steps, ``B`` batch, ``D`` input, ``H`` hidden.
"""
from __future__ import annotations

from typing import Any, Optional, Tuple

import torch
from torch import Tensor


def gru_forward(
    x: Tensor, mask: Tensor, w_ih: Tensor, w_hh: Tensor, b_ih: Tensor, b_hh: Tensor, save: bool = False
) -> Tuple[Tensor, Optional[Tuple[Tensor, Tensor, Tensor]]]:
    """Run N GRUs over ``x`` (N, L, B, D) with ``mask`` (N, L, B, 1); return hidden states (N, L, B, H).

    Weights are laid out for right-multiplication: ``w_ih`` (N, D, 3H), ``w_hh`` (N, H, 3H), biases (N, 1, 3H).
    With ``save`` the gate activations needed by :class:`StackedGRUFunction` are returned too.
    """
    n_nets, steps, batch, in_dim = x.shape
    hidden = w_hh.shape[1]
    two_h = 2 * hidden
    # Input projections of every step at once; only the recurrent part stays in the time loop.  The r, z parts
    # of b_hh are added here too (a broadcast bias inside the per-step matmul costs more than the matmul).
    bias = torch.cat([b_ih[..., :two_h] + b_hh[..., :two_h], b_ih[..., two_h:]], dim=-1)
    gi = torch.bmm(x.reshape(n_nets, steps * batch, in_dim), w_ih).add_(bias).view(n_nets, steps, batch, -1)
    gi[..., hidden:two_h].masked_fill_(mask == 0, float("inf"))  # z = 1 on padded steps: h_t = h_{t-1}
    b_hn = b_hh[..., two_h:]
    # Every per-step view is made once here (one unbind per tensor), so the loop runs 7 operations per step.
    gh = x.new_empty(steps, n_nets, batch, 3 * hidden)  # time-major: bmm writes a contiguous block per step
    hs = x.new_empty(n_nets, steps, batch, hidden)
    rz = x.new_empty(n_nets, steps, batch, two_h)
    n = x.new_empty(n_nets, steps, batch, hidden)
    gi_rz, gi_n = gi[..., :two_h].unbind(1), gi[..., two_h:].unbind(1)
    gh_t, gh_rz, gh_n = gh.unbind(0), gh[..., :two_h].unbind(0), gh[..., two_h:].unbind(0)
    rz_t, r_t, z_t = rz.unbind(1), rz[..., :hidden].unbind(1), rz[..., hidden:].unbind(1)
    n_t, hs_t = n.unbind(1), hs.unbind(1)
    h = x.new_zeros(n_nets, batch, hidden)
    for t in range(steps):
        torch.bmm(h, w_hh, out=gh_t[t])
        gh_n[t].add_(b_hn)
        torch.add(gi_rz[t], gh_rz[t], out=rz_t[t]).sigmoid_()
        torch.addcmul(gi_n[t], r_t[t], gh_n[t], out=n_t[t]).tanh_()
        h = torch.lerp(n_t[t], h, z_t[t], out=hs_t[t])
    if not save:
        return hs, None
    return hs, (rz, n, gh[..., two_h:].transpose(0, 1))


class StackedGRUFunction(torch.autograd.Function):
    """Autograd wrapper of :func:`gru_forward`; the first ``n_frozen`` networks get no weight gradients."""

    @staticmethod
    def forward(ctx: Any, x, mask, w_ih, w_hh, b_ih, b_hh, n_frozen: int):  # type: ignore[override]
        hs, saved = gru_forward(x, mask, w_ih, w_hh, b_ih, b_hh, save=True)
        ctx.n_frozen = n_frozen
        ctx.save_for_backward(x, w_hh, hs, *saved)
        return hs

    @staticmethod
    def backward(ctx: Any, grad_hs: Tensor):  # type: ignore[override]
        f = ctx.n_frozen
        x, w_hh, hs, rz, n, ghn = (t[f:] for t in ctx.saved_tensors)
        n_nets, steps, batch, hidden = hs.shape
        in_dim = x.shape[-1]
        rows = steps * batch
        r, z = rz[..., :hidden], rz[..., hidden:]
        h_prev = torch.cat([hs.new_zeros(n_nets, 1, batch, hidden), hs[:, :-1]], dim=1)
        # Gate derivatives per unit of dL/dh_t, for all steps at once (zero on padded steps, where z = 1).
        one_minus_z = torch.rsub(z, 1.0)
        c_n = torch.addcmul(one_minus_z, one_minus_z * n, n, value=-1.0)  # d a_n = (1 - z)(1 - n^2)
        c_z = (h_prev - n).mul_(z).mul_(one_minus_z)  # d a_z = (h_prev - n) z (1 - z)
        c_r = torch.addcmul(r, r, r, value=-1.0).mul_(ghn).mul_(c_n)  # d a_r = r (1 - r) ghn d a_n
        # d (W_hn h + b_hn) = r d a_n; the three coefficients side by side, in the layout of the r, z, n gates
        coef = torch.stack([c_r, c_z, c_n * r], dim=3)  # (N, L, B, 3, H)
        c_h = z  # direct path h_{t-1} -> h_t
        w_hh_t = w_hh.transpose(1, 2)
        # Back-propagation through time: u_t = dL/dh_t, accumulated in place from t = L-1 down to 0.
        u = grad_hs[f:].clone(memory_format=torch.contiguous_format)
        d_gh = hs.new_empty(n_nets, steps, batch, 3, hidden)
        u_t, u_gates_t = u.unbind(1), u.unsqueeze(3).unbind(1)
        d_gh_t, d_gh_flat_t = d_gh.unbind(1), d_gh.view(n_nets, steps, batch, 3 * hidden).unbind(1)
        coef_t, c_h_t = coef.unbind(1), c_h.unbind(1)
        for t in range(steps - 1, -1, -1):
            torch.mul(u_gates_t[t], coef_t[t], out=d_gh_t[t])  # the r, z and n gate gradients in one operation
            if t > 0:
                torch.baddbmm(torch.addcmul(u_t[t - 1], u_t[t], c_h_t[t]), d_gh_flat_t[t], w_hh_t, out=u_t[t - 1])
        # Gradients w.r.t. gate pre-activations: r and z parts are shared by both projections.
        d_gh = d_gh.view(n_nets, rows, 3 * hidden)
        d_gi = torch.cat([d_gh[..., :2 * hidden], (u * c_n).view(n_nets, rows, hidden)], dim=-1)
        g_w_hh = torch.bmm(h_prev.view(n_nets, rows, hidden).transpose(1, 2), d_gh)
        g_w_ih = torch.bmm(x.reshape(n_nets, rows, in_dim).transpose(1, 2), d_gi)
        g_b_hh = d_gh.sum(1, keepdim=True)
        g_b_ih = d_gi.sum(1, keepdim=True)
        if f:
            g_w_ih, g_w_hh, g_b_ih, g_b_hh = (
                torch.cat([g.new_zeros((f,) + g.shape[1:]), g]) for g in (g_w_ih, g_w_hh, g_b_ih, g_b_hh)
            )
        return None, None, g_w_ih, g_w_hh, g_b_ih, g_b_hh, None


def stacked_gru(
    x: Tensor, mask: Tensor, w_ih: Tensor, w_hh: Tensor, b_ih: Tensor, b_hh: Tensor, n_frozen: int = 0
) -> Tensor:
    """Hidden states (N, L, B, H) of N GRUs; gradients flow to the weights of networks ``n_frozen`` .. N-1.

    Without autograd (``torch.no_grad``/``inference_mode``, or all weights frozen) the plain forward runs.
    """
    needs_grad = torch.is_grad_enabled() and n_frozen < x.shape[0] and w_hh.requires_grad
    if not needs_grad:
        return gru_forward(x, mask, w_ih, w_hh, b_ih, b_hh)[0]
    return StackedGRUFunction.apply(x, mask, w_ih, w_hh, b_ih, b_hh, n_frozen)
