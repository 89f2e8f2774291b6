"""History encoders: the only part in which TD3, GRU-TD3 and GRU-Attention TD3 differ.

An encoder turns a window of states (B, L, D) with its validity mask (B, L) into a memory summary per network.
Every encoder holds ``n`` independent copies of its weights (a leading ensemble axis), so that the twin critics
can own one encoder each yet run as one batched computation.

``encode_jointly`` runs several encoders of the same kind (e.g. the target actor's, the target critic's and the
critic's) as a single batched GRU pass: at these sizes a CPU update is dominated by the number of operations, so
one pass over 3 networks costs far less than 3 passes.
"""
from __future__ import annotations

import math
from typing import List, NamedTuple, Optional, Sequence, Tuple

import torch
from torch import Tensor, nn

from drl_nav.agents.gru import stacked_gru


def uniform_(tensor: Tensor, fan_in: int, generator: torch.Generator) -> None:
    """PyTorch's default Linear/GRU initialisation, U(-1/sqrt(fan_in), 1/sqrt(fan_in)), from ``generator``."""
    bound = 1.0 / math.sqrt(fan_in)
    with torch.no_grad():
        tensor.uniform_(-bound, bound, generator=generator)


class EncodedHistory(NamedTuple):
    """Output of one encoder call."""

    memory: Optional[Tensor]
    """(n, B, out_dim) memory summary, or None for the memoryless 'td3' encoder."""
    attention: Optional[Tensor]
    """(n, B, L) attention weights over the window (gru_attention_td3 only), zero on padded steps."""


class EncoderCall(NamedTuple):
    """One request to :func:`encode_jointly`."""

    encoder: HistoryEncoder
    window: Tensor
    """(B, L, D) states, oldest first, the current state last."""
    mask: Tensor
    """(B, L) 1.0 for valid steps; the valid steps must be a suffix (left padding)."""
    frozen: bool = False
    """No gradient to this encoder's weights (e.g. the critic inside the actor loss)."""
    members: Optional[slice] = None
    """Only these ensemble members (e.g. slice(0, 1) for the first critic); default all."""


class HistoryEncoder(nn.Module):
    """Base class; ``out_dim`` is the width of the memory summary (0: no memory path)."""

    out_dim = 0

    def __init__(self, n: int) -> None:
        super().__init__()
        self.n = n


class CurrentStateEncoder(HistoryEncoder):
    """'td3': no memory path; the head sees only the current state (an MLP on the 24 state values)."""

    @staticmethod
    def encode_group(calls: Sequence[EncoderCall]) -> List[EncodedHistory]:
        return [EncodedHistory(None, None) for _ in calls]


class GRUEncoder(HistoryEncoder):
    """'gru_td3': a GRU over the window; the summary is its last hidden state (that of the current step)."""

    def __init__(self, n: int, state_dim: int, hidden: int, generator: torch.Generator) -> None:
        super().__init__(n)
        self.out_dim = hidden
        self.w_ih = nn.Parameter(torch.empty(n, state_dim, 3 * hidden))
        self.w_hh = nn.Parameter(torch.empty(n, hidden, 3 * hidden))
        self.b_ih = nn.Parameter(torch.empty(n, 1, 3 * hidden))
        self.b_hh = nn.Parameter(torch.empty(n, 1, 3 * hidden))
        for p in (self.w_ih, self.w_hh, self.b_ih, self.b_hh):
            uniform_(p, hidden, generator)

    def gru_params(self) -> Tuple[Tensor, ...]:
        return self.w_ih, self.w_hh, self.b_ih, self.b_hh

    def readout_params(self) -> Tuple[Tensor, ...]:
        return ()

    @staticmethod
    def readout(hs: Tensor, mask: Tensor, params: Sequence[Tensor]) -> Tuple[Tensor, Optional[Tensor]]:
        """(N, L, B, H) hidden states -> (N, B, H) summary and optional (N, B, L) weights."""
        return hs[:, -1], None

    @classmethod
    def encode_group(cls, calls: Sequence[EncoderCall]) -> List[EncodedHistory]:
        grad = torch.is_grad_enabled()
        trainable = [grad and not c.frozen and c.encoder.w_hh.requires_grad for c in calls]
        order = sorted(range(len(calls)), key=lambda i: trainable[i])  # frozen networks first
        xs, masks, params, counts = [], [], [], []
        for i in order:
            call = calls[i]
            own = list(call.encoder.gru_params() + call.encoder.readout_params())
            if call.members is not None:
                own = [p[call.members] for p in own]
            if not trainable[i] and own[0].requires_grad:
                own = [p.detach() for p in own]
            params.append(own)
            n_i = own[0].shape[0]
            counts.append(n_i)
            batch, steps = call.mask.shape
            xs.append(call.window.transpose(0, 1).unsqueeze(0).expand(n_i, steps, batch, -1))
            masks.append(call.mask.t().reshape(1, steps, batch, 1).expand(n_i, steps, batch, 1))
        stacked = [torch.cat(group) if len(order) > 1 else group[0] for group in zip(*params)]
        n_frozen = sum(n for n, i in zip(counts, order) if not trainable[i])
        x = torch.cat(xs) if len(xs) > 1 else xs[0].contiguous()
        mask = torch.cat(masks) if len(masks) > 1 else masks[0]
        hs = stacked_gru(x, mask, *stacked[:4], n_frozen=n_frozen)
        memory, attention = cls.readout(hs, mask, stacked[4:])
        results: List[Optional[EncodedHistory]] = [None] * len(calls)
        start = 0
        for n_i, i in zip(counts, order):
            part = slice(start, start + n_i)
            results[i] = EncodedHistory(memory[part], None if attention is None else attention[part])
            start += n_i
        return results  # type: ignore[return-value]


class GRUAttentionEncoder(GRUEncoder):
    """'gru_attention_td3': the same GRU, then attention over all its hidden states.

    score_t = v . tanh(W h_t + b); padded steps get score -inf; weights = softmax over the window; the summary is
    the weighted sum of the hidden states.
    """

    def __init__(self, n: int, state_dim: int, hidden: int, attention_size: int,
                 generator: torch.Generator) -> None:
        super().__init__(n, state_dim, hidden, generator)
        self.w_att = nn.Parameter(torch.empty(n, hidden, attention_size))
        self.b_att = nn.Parameter(torch.empty(n, 1, attention_size))
        self.v_att = nn.Parameter(torch.empty(n, attention_size, 1))
        uniform_(self.w_att, hidden, generator)
        uniform_(self.b_att, hidden, generator)
        uniform_(self.v_att, attention_size, generator)

    def readout_params(self) -> Tuple[Tensor, ...]:
        return self.w_att, self.b_att, self.v_att

    @staticmethod
    def readout(hs: Tensor, mask: Tensor, params: Sequence[Tensor]) -> Tuple[Tensor, Optional[Tensor]]:
        w_att, b_att, v_att = params
        n_nets, steps, batch, hidden = hs.shape
        flat = hs.reshape(n_nets, steps * batch, hidden)
        scores = torch.bmm(torch.tanh(torch.bmm(flat, w_att).add_(b_att)), v_att).view(n_nets, steps, batch, 1)
        weights = torch.softmax(scores.masked_fill(mask == 0, float("-inf")), dim=1)
        memory = (weights * hs).sum(1)
        return memory, weights.view(n_nets, steps, batch).transpose(1, 2)


def encode_jointly(calls: Sequence[EncoderCall]) -> List[EncodedHistory]:
    """Encode several windows with encoders of one kind in one batched pass; results in call order."""
    kinds = {type(c.encoder) for c in calls}
    if len(kinds) != 1:
        raise ValueError("encode_jointly needs encoders of one kind, got %s" % sorted(k.__name__ for k in kinds))
    return kinds.pop().encode_group(calls)  # type: ignore[attr-defined]


ENCODERS = {"td3": CurrentStateEncoder, "gru_td3": GRUEncoder, "gru_attention_td3": GRUAttentionEncoder}
"""Registry: the encoder class that defines each agent."""


def make_encoder(agent: str, n: int, state_dim: int, gru_hidden: int, attention_size: int,
                 generator: torch.Generator) -> HistoryEncoder:
    """The encoder that defines ``agent`` ('td3', 'gru_td3' or 'gru_attention_td3'), with ``n`` members."""
    if agent not in ENCODERS:
        raise ValueError("unknown agent '%s'; known: %s" % (agent, ", ".join(ENCODERS)))
    cls = ENCODERS[agent]
    if cls is CurrentStateEncoder:
        return cls(n)
    if cls is GRUAttentionEncoder:
        return cls(n, state_dim, gru_hidden, attention_size, generator)
    return cls(n, state_dim, gru_hidden, generator)
