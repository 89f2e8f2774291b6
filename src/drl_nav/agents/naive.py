"""Straightforward implementations, kept only as speed references for :mod:`drl_nav.agents.bench`.

It is what one writes first: ``nn.GRU`` per network, separate Q1 and Q2 modules, every network runs its own pass
over its own window, the actor loss back-propagates through the critic's GRU, per-tensor Adam and a Python loop
for the soft update.  Same sizes, same maths as :class:`drl_nav.agents.td3.TD3` with ``share_critic_encoder``
False, but padded steps are only zeroed (not masked).  :class:`LeanMLPTD3` is sfujim/TD3 itself, the
reference for the MLP agent.  Neither is used for training.
"""
from __future__ import annotations

import copy
from typing import Sequence

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from drl_nav.agents.config import AgentConfig
from drl_nav.agents.td3 import Batch, TrainStats


class NaiveRecurrentNet(nn.Module):
    """GRU over the zero-padded window (optionally with attention) beside a current-input path."""

    def __init__(self, state_dim: int, in_dim: int, out_dim: int, hidden: int, hidden_sizes: Sequence[int],
                 attention_size: int = 0) -> None:
        super().__init__()
        self.gru = nn.GRU(state_dim, hidden, batch_first=True)
        self.attention = nn.Sequential(nn.Linear(hidden, attention_size), nn.Tanh(),
                                       nn.Linear(attention_size, 1, bias=False)) if attention_size else None
        self.current = nn.Linear(in_dim, hidden_sizes[0])
        layers, width = [], hidden_sizes[0] + hidden
        for size in hidden_sizes[1:]:
            layers += [nn.Linear(width, size), nn.ReLU()]
            width = size
        self.post = nn.Sequential(*layers, nn.Linear(width, out_dim))

    def forward(self, window: Tensor, mask: Tensor, current: Tensor) -> Tensor:
        outputs, last = self.gru(window)
        if self.attention is None:
            memory = last[0]
        else:
            scores = self.attention(outputs).squeeze(-1).masked_fill(mask == 0, float("-inf"))
            memory = (torch.softmax(scores, dim=1).unsqueeze(-1) * outputs).sum(1)
        return self.post(torch.cat([memory, F.relu(self.current(current))], dim=1))


class NaiveGRUTD3:
    """sfujim-style TD3 with recurrent actor and two separate recurrent critics."""

    def __init__(self, config: AgentConfig, state_dim: int = 24, action_dim: int = 2, seed: int = 0,
                 attention: bool = False) -> None:
        torch.manual_seed(seed)
        c = config
        att = c.attention_size if attention else 0
        self.actor = NaiveRecurrentNet(state_dim, state_dim, action_dim, c.gru_hidden, c.hidden_sizes, att)
        self.critic1 = NaiveRecurrentNet(state_dim, state_dim + action_dim, 1, c.gru_hidden, c.hidden_sizes, att)
        self.critic2 = NaiveRecurrentNet(state_dim, state_dim + action_dim, 1, c.gru_hidden, c.hidden_sizes, att)
        self.actor_target = copy.deepcopy(self.actor)
        self.critic1_target = copy.deepcopy(self.critic1)
        self.critic2_target = copy.deepcopy(self.critic2)
        self.actor_optimizer = torch.optim.Adam(self.actor.parameters(), lr=c.actor_lr)
        self.critic_optimizer = torch.optim.Adam(
            list(self.critic1.parameters()) + list(self.critic2.parameters()), lr=c.critic_lr)
        self.config = c
        self.total_it = 0

    def train(self, batch: Batch) -> TrainStats:
        c = self.config
        self.total_it += 1
        state, next_state = batch.obs[:, -1], batch.next_obs[:, -1]
        with torch.no_grad():
            noise = (torch.randn_like(batch.action) * c.policy_noise).clamp(-c.noise_clip, c.noise_clip)
            next_action = (torch.tanh(self.actor_target(batch.next_obs, batch.next_mask, next_state))
                           + noise).clamp(-1, 1)
            next_sa = torch.cat([next_state, next_action], 1)
            target_q1 = self.critic1_target(batch.next_obs, batch.next_mask, next_sa)
            target_q2 = self.critic2_target(batch.next_obs, batch.next_mask, next_sa)
            target_q = batch.reward + (1 - batch.terminated) * c.gamma * torch.min(target_q1, target_q2)
        sa = torch.cat([state, batch.action], 1)
        current_q1 = self.critic1(batch.obs, batch.mask, sa)
        current_q2 = self.critic2(batch.obs, batch.mask, sa)
        critic_loss = F.mse_loss(current_q1, target_q) + F.mse_loss(current_q2, target_q)
        self.critic_optimizer.zero_grad()
        critic_loss.backward()
        self.critic_optimizer.step()
        actor_loss = float("nan")
        if self.total_it % c.policy_delay == 0:
            action = torch.tanh(self.actor(batch.obs, batch.mask, state))
            loss = -self.critic1(batch.obs, batch.mask, torch.cat([state, action], 1)).mean()
            self.actor_optimizer.zero_grad()
            loss.backward()
            self.actor_optimizer.step()
            actor_loss = loss.item()
            for net, target in ((self.critic1, self.critic1_target), (self.critic2, self.critic2_target),
                                (self.actor, self.actor_target)):
                for p, tp in zip(net.parameters(), target.parameters()):
                    tp.data.copy_(c.tau * p.data + (1 - c.tau) * tp.data)
        return TrainStats(critic_loss.item(), actor_loss, current_q1.mean().item())


class LeanMLPTD3:
    """sfujim/TD3 as published (nn.Linear layers, Q1 and Q2 as separate layer stacks), with fused Adam.

    The reference for the MLP agent's speed: ``td3`` should run at least as fast.
    """

    def __init__(self, config: AgentConfig, state_dim: int = 24, action_dim: int = 2, seed: int = 0) -> None:
        torch.manual_seed(seed)
        c = config

        def mlp(in_dim: int, out_dim: int) -> nn.Sequential:
            layers, width = [], in_dim
            for size in c.hidden_sizes:
                layers += [nn.Linear(width, size), nn.ReLU()]
                width = size
            return nn.Sequential(*layers, nn.Linear(width, out_dim))

        self.actor, self.q1, self.q2 = mlp(state_dim, action_dim), mlp(state_dim + action_dim, 1), mlp(
            state_dim + action_dim, 1)
        self.targets = [copy.deepcopy(m) for m in (self.actor, self.q1, self.q2)]
        self.actor_optimizer = torch.optim.Adam(self.actor.parameters(), lr=c.actor_lr, fused=True)
        self.critic_optimizer = torch.optim.Adam(list(self.q1.parameters()) + list(self.q2.parameters()),
                                                 lr=c.critic_lr, fused=True)
        self.config = c
        self.total_it = 0

    def train(self, batch: Batch) -> TrainStats:
        c = self.config
        self.total_it += 1
        state, next_state = batch.obs[:, -1], batch.next_obs[:, -1]
        actor_t, q1_t, q2_t = self.targets
        with torch.no_grad():
            noise = (torch.randn_like(batch.action) * c.policy_noise).clamp(-c.noise_clip, c.noise_clip)
            next_action = (torch.tanh(actor_t(next_state)) + noise).clamp(-1, 1)
            next_sa = torch.cat([next_state, next_action], 1)
            target_q = batch.reward + (1 - batch.terminated) * c.gamma * torch.min(q1_t(next_sa), q2_t(next_sa))
        sa = torch.cat([state, batch.action], 1)
        current_q1 = self.q1(sa)
        critic_loss = F.mse_loss(current_q1, target_q) + F.mse_loss(self.q2(sa), target_q)
        self.critic_optimizer.zero_grad()
        critic_loss.backward()
        self.critic_optimizer.step()
        actor_loss = float("nan")
        if self.total_it % c.policy_delay == 0:
            loss = -self.q1(torch.cat([state, torch.tanh(self.actor(state))], 1)).mean()
            self.actor_optimizer.zero_grad()
            loss.backward()
            self.actor_optimizer.step()
            actor_loss = loss.item()
            with torch.no_grad():
                for net, target in zip((self.actor, self.q1, self.q2), self.targets):
                    for p, tp in zip(net.parameters(), target.parameters()):
                        tp.mul_(1 - c.tau).add_(p, alpha=c.tau)
        return TrainStats(critic_loss.item(), actor_loss, current_q1.mean().item())
