"""Actor and twin critic: an encoder (the agent's history path) plugged into one fully connected head.

The head has the LSTM-TD3 (Meng et al. 2021) shape: a current-feature path (the current state, plus the action
for critics) beside the memory path over the history, concatenated before the remaining layers.  With the
memoryless 'td3' encoder it is exactly the sfujim/TD3 MLP.  Layers carry a leading ensemble axis so that both Q
heads run as one batched matmul.
"""
from __future__ import annotations

from typing import Optional, Sequence

import torch
from torch import Tensor, nn

from drl_nav.agents.encoders import HistoryEncoder, uniform_


class EnsembleLinear(nn.Module):
    """``n`` independent linear layers: (n, B, in) or shared (B, in) -> (n, B, out).

    ``members`` picks a subset; ``frozen`` uses detached weights (gradients reach the input only).
    """

    def __init__(self, n: int, in_dim: int, out_dim: int, generator: torch.Generator) -> None:
        super().__init__()
        self.weight = nn.Parameter(torch.empty(n, in_dim, out_dim))
        self.bias = nn.Parameter(torch.empty(n, 1, out_dim))
        uniform_(self.weight, in_dim, generator)
        uniform_(self.bias, in_dim, generator)

    def forward(self, x: Tensor, members: Optional[slice] = None, frozen: bool = False) -> Tensor:
        weight, bias = self.weight, self.bias
        if members is not None:
            weight, bias = weight[members], bias[members]
        if frozen:
            weight, bias = weight.detach(), bias.detach()
        if weight.shape[0] == 1:  # one network: a plain addmm is the cheapest call
            return torch.addmm(bias[0], x.reshape(-1, x.shape[-1]), weight[0]).view(1, -1, weight.shape[-1])
        if x.dim() == 2:  # an explicit expand + bmm is cheaper than matmul's broadcasting, forward and backward
            x = x.expand(weight.shape[0], -1, -1)
        return torch.bmm(x, weight) + bias


class EnsembleHead(nn.Module):
    """Current-feature path -> concat(memory, features) -> hidden layers -> output, for ``n`` networks."""

    def __init__(self, n: int, in_dim: int, memory_dim: int, hidden_sizes: Sequence[int], out_dim: int,
                 generator: torch.Generator) -> None:
        super().__init__()
        self.n = n
        self.current = EnsembleLinear(n, in_dim, hidden_sizes[0], generator)
        width = hidden_sizes[0] + memory_dim
        layers = []
        for size in hidden_sizes[1:]:
            layers.append(EnsembleLinear(n, width, size, generator))
            width = size
        self.hidden = nn.ModuleList(layers)
        self.out = EnsembleLinear(n, width, out_dim, generator)

    def forward(self, x: Tensor, memory: Optional[Tensor], members: Optional[slice] = None,
                frozen: bool = False) -> Tensor:
        """``x`` (B, in) shared by all members; ``memory`` (1 or n, B, M) or None; returns (n, B, out)."""
        h = torch.relu(self.current(x, members, frozen))
        if memory is not None:
            h = torch.cat([memory.expand(h.shape[0], -1, -1), h], dim=-1)
        for layer in self.hidden:
            h = torch.relu(layer(h, members, frozen))
        return self.out(h, members, frozen)


class Actor(nn.Module):
    """Deterministic policy pi(memory, state) -> action in [-1, 1]^A.

    ``encoder`` is the actor's own history encoder, or None when it reads the critic's summary
    (``AgentConfig.share_actor_encoder``); ``memory_dim`` is that summary's width.
    """

    def __init__(self, encoder: Optional[HistoryEncoder], memory_dim: int, state_dim: int, action_dim: int,
                 hidden_sizes: Sequence[int], generator: torch.Generator) -> None:
        super().__init__()
        self.encoder = encoder
        self.head = EnsembleHead(1, state_dim, memory_dim, hidden_sizes, action_dim, generator)

    def preactivation(self, memory: Optional[Tensor], state: Tensor) -> Tensor:
        """The policy's output before the tanh squashing, (B, A)."""
        return self.head(state, memory)[0]

    def policy(self, memory: Optional[Tensor], state: Tensor) -> Tensor:
        """Action (B, A) from the history summary (1, B, M) and the current state (B, D)."""
        return torch.tanh(self.preactivation(memory, state))


class TwinCritic(nn.Module):
    """Q1 and Q2 as one module: two independent heads over one shared (or one per head) history encoder."""

    def __init__(self, encoder: HistoryEncoder, state_dim: int, action_dim: int, hidden_sizes: Sequence[int],
                 generator: torch.Generator) -> None:
        super().__init__()
        self.encoder = encoder
        self.head = EnsembleHead(2, state_dim + action_dim, encoder.out_dim, hidden_sizes, 1, generator)

    def q_values(self, memory: Optional[Tensor], state: Tensor, action: Tensor) -> Tensor:
        """(2, B, 1): Q1 and Q2 of (history, state, action)."""
        return self.head(torch.cat([state, action], dim=-1), memory)

    def q1(self, memory: Optional[Tensor], state: Tensor, action: Tensor, frozen: bool = False) -> Tensor:
        """(B, 1): Q1 only (the actor loss); ``memory`` is Q1's summary; ``frozen``: no gradient to the head."""
        return self.head(torch.cat([state, action], dim=-1), memory, members=slice(0, 1), frozen=frozen)[0]

