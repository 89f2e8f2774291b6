"""Adam for small networks: ``torch.optim.Adam(fused=True)`` without its per-step Python bookkeeping.

At the sizes of this project an update's optimizer step is mostly Python: torch's Adam re-collects every
parameter's state and regroups the tensors on each call (about 0.25 ms of a 2-5 ms update on this CPU).
:class:`LeanAdam` collects them once and then calls the same fused kernel with the same arguments, so the numbers
are identical to ``torch.optim.Adam(fused=True)`` and so is the ``state_dict`` (checkpoints are interchangeable).
Anything outside the plain case (a closure, several parameter groups, AMSGrad, weight decay, a parameter without a
gradient, uninitialised state) takes torch's own path.
"""
from __future__ import annotations

from typing import Any, Callable, List, Optional, Tuple

import torch
from torch import Tensor


class LeanAdam(torch.optim.Adam):
    """Fused Adam whose :meth:`step` and :meth:`zero_grad` skip the per-call regrouping (see the module doc)."""

    def __init__(self, params: List[Tensor], lr: float) -> None:
        super().__init__(params, lr=lr, fused=True)
        self._state_lists: Optional[Tuple[List[Tensor], List[Tensor], List[Tensor]]] = None

    def load_state_dict(self, state_dict: Any) -> None:
        super().load_state_dict(state_dict)
        self._state_lists = None  # the state tensors were replaced

    def zero_grad(self, set_to_none: bool = True) -> None:
        if not set_to_none or len(self.param_groups) != 1:
            super().zero_grad(set_to_none)
            return
        for p in self.param_groups[0]["params"]:
            p.grad = None

    def _plain_group(self) -> Optional[dict]:
        if len(self.param_groups) != 1:
            return None
        group = self.param_groups[0]
        plain = (not group["amsgrad"] and group["weight_decay"] == 0 and not group.get("decoupled_weight_decay")
                 and not group["differentiable"] and not isinstance(group["lr"], Tensor))
        return group if plain else None

    @torch.no_grad()
    def step(self, closure: Optional[Callable[[], float]] = None) -> Optional[float]:  # type: ignore[override]
        group = self._plain_group() if closure is None else None
        if group is None:
            return super().step(closure)
        params = group["params"]
        grads = [p.grad for p in params]
        if self._state_lists is None:
            states = [self.state.get(p) for p in params]
            if any(g is None for g in grads) or any(not s for s in states):
                return super().step()  # first step (state initialisation) or a missing gradient
            self._state_lists = ([s["exp_avg"] for s in states], [s["exp_avg_sq"] for s in states],
                                 [s["step"] for s in states])
        elif any(g is None for g in grads):
            return super().step()
        exp_avgs, exp_avg_sqs, steps = self._state_lists
        beta1, beta2 = group["betas"]
        torch._foreach_add_(steps, 1)
        torch._fused_adam_(params, grads, exp_avgs, exp_avg_sqs, [], steps, amsgrad=False, lr=group["lr"],
                           beta1=beta1, beta2=beta2, weight_decay=0.0, eps=group["eps"],
                           maximize=group["maximize"], grad_scale=None, found_inf=None)
        return None


def make_adam(params: List[Tensor], lr: float) -> torch.optim.Optimizer:
    """:class:`LeanAdam` where torch has the fused CPU kernel (2.4 and later), else plain Adam."""
    if hasattr(torch, "_fused_adam_"):
        try:
            return LeanAdam(params, lr)
        except (TypeError, RuntimeError):  # pragma: no cover - a torch without fused CPU Adam
            pass
    return torch.optim.Adam(params, lr=lr)
