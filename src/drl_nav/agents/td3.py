"""TD3 (Fujimoto et al. 2018), one learner for all three agents; only the plugged-in encoder differs.

Follows sfujim/TD3: twin critics with the minimum of the two in the target, target-policy smoothing (clipped
noise), actor and target networks updated every ``policy_delay`` critic updates, soft target updates.  The one
difference is where the actor step sits in the delay cycle (see :meth:`TD3.train`); it lets one batched pass
encode every network's history, which is what makes the recurrent agents fast on a CPU.
"""
from __future__ import annotations

import copy
from typing import Any, Dict, NamedTuple, Optional, Sequence

import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor

from drl_nav.agents.checkpoint import FORMAT, CheckpointError, load_checkpoint, save_atomic
from drl_nav.agents.config import AgentConfig
from drl_nav.agents.encoders import EncoderCall, encode_jointly, make_encoder
from drl_nav.agents.networks import Actor, TwinCritic
from drl_nav.agents.optim import make_adam
from drl_nav.agents.replay import ReplaySample
from drl_nav.config import build_config, config_to_dict

_RECURRENT_KEYS = ("hidden_sizes", "navigation_features", "history_length", "gru_hidden", "share_critic_encoder",
                   "share_actor_encoder")
ARCHITECTURE_KEYS = {
    "td3": ("hidden_sizes", "navigation_features"),
    "gru_td3": _RECURRENT_KEYS,
    "gru_attention_td3": _RECURRENT_KEYS + ("attention_size",),
}
"""Per agent, the config fields that must match between a checkpoint and the learner it is loaded into."""


class Batch(NamedTuple):
    """A training batch as tensors: B windows of L states (see :class:`~drl_nav.agents.replay.ReplaySample`)."""

    obs: Tensor
    mask: Tensor
    action: Tensor
    reward: Tensor
    """(B, 1)"""
    next_obs: Tensor
    next_mask: Tensor
    terminated: Tensor
    """(B, 1) 1.0 where the next state is terminal; truncation is deliberately absent (it bootstraps)."""

    @classmethod
    def from_replay(cls, sample: ReplaySample) -> Batch:
        t = torch.from_numpy
        return cls(t(sample.obs), t(sample.obs_mask), t(sample.action), t(sample.reward).unsqueeze(1),
                   t(sample.next_obs), t(sample.next_mask), t(sample.terminated).unsqueeze(1))


LOG_RANGE_FLOOR = 0.01
"""Normalised range below which the log range inputs are clipped (0.1 m at the 10 m laser scale)."""


def navigation_features(window: Tensor) -> Tensor:
    """The network input of a (..., D) window of paper states (D = n_sectors + 4), one value longer:

    - the sectors and the goal distance x mapped to 1 + log(max(x, floor)) / log(1 / floor) (still in [0, 1]);
    - the goal angle, (phi + pi) / (2 pi) in the state, as sin(phi) and cos(phi);
    - v and omega as they are.
    """
    n_ranges = window.shape[-1] - 3
    ranges = window[..., :n_ranges].clamp(min=LOG_RANGE_FLOOR).log().div_(-np.log(LOG_RANGE_FLOOR)).add_(1.0)
    angle = window[..., n_ranges:n_ranges + 1].mul(2.0 * np.pi).sub_(np.pi)
    return torch.cat([ranges, torch.sin(angle), torch.cos(angle), window[..., n_ranges + 1:]], dim=-1)


class TrainStats(NamedTuple):
    """Scalars of one update; ``actor_loss`` is nan on updates without a (delayed) actor step."""

    critic_loss: float
    actor_loss: float
    mean_q: float


def polyak_update(params: Sequence[Tensor], target_params: Sequence[Tensor], tau: float) -> None:
    """Soft update in place: target <- tau * param + (1 - tau) * target."""
    with torch.no_grad():
        if hasattr(torch, "_foreach_lerp_"):
            torch._foreach_lerp_(list(target_params), list(params), tau)
        else:  # pragma: no cover - old torch
            for p, tp in zip(params, target_params):
                tp.lerp_(p, tau)


class TD3:
    """The learner: ``select_action``, ``train``, ``save``, ``load`` (as in sfujim/TD3)."""

    def __init__(self, config: AgentConfig, state_dim: int = 24, action_dim: int = 2, seed: int = 0) -> None:
        self.config = config
        self.agent = config.agent
        self.state_dim = state_dim
        self.action_dim = action_dim
        # One generator seeds the initial weights and then draws the target-policy smoothing noise.
        self.generator = torch.Generator().manual_seed(int(seed))
        critic_members = 1 if config.share_critic_encoder else 2
        feature_dim = self.feature_dim
        self.critic = TwinCritic(self._encoder(critic_members), feature_dim, action_dim, config.hidden_sizes,
                                 self.generator)
        own_encoder = None if config.share_actor_encoder else self._encoder(1)
        self.actor = Actor(own_encoder, self.critic.encoder.out_dim, feature_dim, action_dim, config.hidden_sizes,
                           self.generator)
        self.actor_target = copy.deepcopy(self.actor).requires_grad_(False)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self._actor_params = list(self.actor.parameters())
        self._critic_params = list(self.critic.parameters())
        self._actor_target_params = list(self.actor_target.parameters())
        self._critic_target_params = list(self.critic_target.parameters())
        self.actor_optimizer = make_adam(self._actor_params, config.actor_lr)
        self.critic_optimizer = make_adam(self._critic_params, config.critic_lr)
        self.total_it = 0
        self.last_attention: Optional[np.ndarray] = None
        """(L,) attention weights of the last :meth:`select_action` (gru_attention_td3), else None."""

    @property
    def feature_dim(self) -> int:
        """Width of what the networks read per state (see :meth:`features`)."""
        return self.state_dim + 1 if self.config.navigation_features else self.state_dim

    def features(self, window: Tensor) -> Tensor:
        """What the networks read of a state window: :func:`navigation_features` when
        ``navigation_features``, else the window unchanged."""
        return navigation_features(window) if self.config.navigation_features else window

    def _batch_features(self, batch: Batch) -> Batch:
        return batch._replace(obs=self.features(batch.obs), next_obs=self.features(batch.next_obs))

    def _encoder(self, n: int):
        c = self.config
        return make_encoder(c.agent, n, self.feature_dim, c.gru_hidden, c.attention_size, self.generator)

    @property
    def history_length(self) -> int:
        """Window length this learner trains and acts on (1 for 'td3')."""
        return 1 if self.critic.encoder.out_dim == 0 else self.config.history_length

    def _policy_call(self, actor: Actor, critic: TwinCritic, window: Tensor, mask: Tensor) -> EncoderCall:
        """The encoder call whose summary ``actor`` reads: its own, or Q1's (detached) when shared."""
        if actor.encoder is not None:
            return EncoderCall(actor.encoder, window, mask)
        return EncoderCall(critic.encoder, window, mask, frozen=True, members=slice(0, 1))

    def select_action(self, window: np.ndarray, mask: Optional[np.ndarray] = None) -> np.ndarray:
        """Deterministic action in [-1, 1]^A for a (L, D) window (oldest first) or a (D,) state."""
        window = np.asarray(window, dtype=np.float32)
        if window.ndim == 1:
            window = window[None]
        if mask is None:
            mask = np.ones(window.shape[0], dtype=np.float32)
        with torch.inference_mode():
            w = self.features(torch.from_numpy(window).unsqueeze(0))
            m = torch.from_numpy(np.asarray(mask, dtype=np.float32)).unsqueeze(0)
            encoded = encode_jointly([self._policy_call(self.actor, self.critic, w, m)])[0]
            action = self.actor.policy(encoded.memory, w[:, -1])[0].numpy()
        self.last_attention = None if encoded.attention is None else encoded.attention[0, 0].numpy()
        return action

    def attention_weights(self, window: np.ndarray, mask: Optional[np.ndarray] = None) -> Optional[np.ndarray]:
        """The policy's (L,) attention weights over ``window`` (None for agents without attention)."""
        self.select_action(window, mask)
        return self.last_attention

    def smoothing_noise(self, shape: Sequence[int]) -> Tensor:
        """Target policy smoothing noise: N(0, policy_noise^2), clipped to [-noise_clip, noise_clip]."""
        c = self.config
        noise = torch.randn(tuple(shape), generator=self.generator).mul_(c.policy_noise)
        return noise.clamp_(-c.noise_clip, c.noise_clip)

    def _target(self, batch: Batch, next_pi_memory: Optional[Tensor], next_q_memory: Optional[Tensor],
                noise: Tensor) -> Tensor:
        c = self.config
        next_state = batch.next_obs[:, -1]
        with torch.no_grad():
            # Select action according to the target policy and add clipped noise (target policy smoothing)
            next_action = (self.actor_target.policy(next_pi_memory, next_state) + noise).clamp_(-1.0, 1.0)
            # Compute the target Q value: r + gamma * (1 - terminated) * min(Q1', Q2'); truncation bootstraps
            target_q = self.critic_target.q_values(next_q_memory, next_state, next_action).min(dim=0).values
            return torch.addcmul(batch.reward, batch.terminated.mul(-c.gamma).add_(c.gamma), target_q)

    def target_q(self, batch: Batch, noise: Optional[Tensor] = None) -> Tensor:
        """The TD target (B, 1) of ``batch`` with its own encoder pass (for tests and diagnostics)."""
        batch = self._batch_features(batch)
        with torch.no_grad():
            calls = [EncoderCall(self.critic_target.encoder, batch.next_obs, batch.next_mask)]
            calls.append(self._policy_call(self.actor_target, self.critic_target, batch.next_obs,
                                           batch.next_mask))
            next_q, next_pi = encode_jointly(calls)
            if noise is None:
                noise = self.smoothing_noise(batch.action.shape)
            return self._target(batch, next_pi.memory, next_q.memory, noise)

    def train(self, batch: Batch) -> TrainStats:
        """One critic update, and every ``policy_delay``-th call an actor and target update.

        Every network summarises its window in one batched pass, and one backward pass serves both losses.  So
        that all summaries come from the same weights, the actor is updated against the critic as it stands
        *before* this call's critic step (sfujim/TD3 steps the critic first): the actor still follows the
        latest critic once every ``policy_delay`` critic updates, one critic step earlier in the cycle.
        """
        c = self.config
        batch = self._batch_features(batch)
        self.total_it += 1
        update_policy = self.total_it % c.policy_delay == 0
        state = batch.obs[:, -1]
        own_actor_encoder = self.actor.encoder is not None

        # Summarise the histories in one pass: target networks read the next windows, the others the current
        calls = [EncoderCall(self.critic_target.encoder, batch.next_obs, batch.next_mask),
                 EncoderCall(self.critic.encoder, batch.obs, batch.mask)]
        if own_actor_encoder:
            calls.append(EncoderCall(self.actor_target.encoder, batch.next_obs, batch.next_mask))
            if update_policy:
                calls.append(EncoderCall(self.actor.encoder, batch.obs, batch.mask))
        encoded = encode_jointly(calls)
        next_q_memory, q_memory = encoded[0].memory, encoded[1].memory
        if own_actor_encoder:
            next_pi_memory = encoded[2].memory
            pi_memory = encoded[3].memory if update_policy else None
        else:  # the actor reads Q1's summary; no gradient flows from the actor into it
            next_pi_memory = None if next_q_memory is None else next_q_memory[:1]
            pi_memory = None if q_memory is None else q_memory[:1].detach()

        target_q = self._target(batch, next_pi_memory, next_q_memory, self.smoothing_noise(batch.action.shape))

        # Get current Q estimates
        current_q = self.critic.q_values(q_memory, state, batch.action)
        # Compute critic loss: MSE(Q1, y) + MSE(Q2, y) (one mean over both heads, times two)
        critic_loss = 2.0 * F.mse_loss(current_q, target_q.expand_as(current_q))
        loss = critic_loss
        actor_loss = None
        # Delayed policy updates
        if update_policy:
            # Compute actor loss -Q1(s, pi(s)) through a frozen Q1: its gradient reaches the actor only
            q1_memory = None if q_memory is None else q_memory[:1].detach()
            preactivation = self.actor.preactivation(pi_memory, state)
            action = torch.tanh(preactivation)
            actor_loss = -self.critic.q1(q1_memory, state, action, frozen=True).mean()
            loss = critic_loss + actor_loss
            if c.actor_preactivation_penalty > 0.0:  # keep the tanh out of saturation (see AgentConfig)
                loss = loss + c.actor_preactivation_penalty * preactivation.square().mean()
            self.actor_optimizer.zero_grad(set_to_none=True)
        # Optimize the critic (and the actor): the two losses share no parameters
        self.critic_optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.critic_optimizer.step()
        if update_policy:
            self.actor_optimizer.step()
            # Update the frozen target models
            polyak_update(self._critic_params, self._critic_target_params, c.tau)
            polyak_update(self._actor_params, self._actor_target_params, c.tau)
        with torch.no_grad():
            scalars = [critic_loss, current_q[0].mean()] + ([] if actor_loss is None else [actor_loss])
            values = torch.stack(scalars).tolist()
        return TrainStats(values[0], values[2] if actor_loss is not None else float("nan"), values[1])

    # ----------------------------------------------------------------------------------------------- checkpoints
    def state_dict(self) -> Dict[str, Any]:
        """Networks, target networks, optimizers, update counter and noise generator state."""
        return {
            "actor": self.actor.state_dict(), "actor_target": self.actor_target.state_dict(),
            "critic": self.critic.state_dict(), "critic_target": self.critic_target.state_dict(),
            "actor_optimizer": self.actor_optimizer.state_dict(),
            "critic_optimizer": self.critic_optimizer.state_dict(),
            "total_it": self.total_it, "generator": self.generator.get_state(),
        }

    def load_state_dict(self, state: Dict[str, Any]) -> None:
        for name in ("actor", "actor_target", "critic", "critic_target", "actor_optimizer", "critic_optimizer"):
            getattr(self, name).load_state_dict(state[name])
        self.total_it = int(state["total_it"])
        self.generator.set_state(state["generator"])

    def save(self, path: str, extra: Optional[Dict[str, Any]] = None) -> None:
        """Write an atomic checkpoint; ``extra`` (e.g. trainer and replay state) is stored beside the learner."""
        save_atomic({
            "format": FORMAT, "agent": self.agent, "config": config_to_dict(self.config),
            "state_dim": self.state_dim, "action_dim": self.action_dim,
            "learner": self.state_dict(), "extra": extra or {},
        }, path)

    def load(self, path: str) -> Dict[str, Any]:
        """Restore from ``path``; return its ``extra`` dict.  A checkpoint of another agent or architecture
        raises :class:`CheckpointError`."""
        return self.restore(load_checkpoint(path), path)

    def restore(self, payload: Dict[str, Any], path: str) -> Dict[str, Any]:
        """Like :meth:`load` for a payload already read with :func:`load_checkpoint` (``path`` for messages)."""
        check_compatible(payload, path, self.agent, self.config, self.state_dim, self.action_dim)
        try:
            self.load_state_dict(payload["learner"])
        except (KeyError, RuntimeError, ValueError) as exc:
            raise CheckpointError(
                "checkpoint %s: cannot restore the %s learner (%s)" % (path, self.agent, exc)) from exc
        return payload.get("extra", {})

    def warm_start(self, path: str) -> None:
        """Take the networks (actor, critic and both targets) of the checkpoint at ``path``; the optimizers and
        the update counter stay as they are.  Its agent and architecture must match, the history length aside."""
        payload = load_checkpoint(path)
        check_compatible(payload, path, self.agent, self.config, self.state_dim, self.action_dim,
                         ignore=("history_length",))
        try:
            for name in ("actor", "actor_target", "critic", "critic_target"):
                getattr(self, name).load_state_dict(payload["learner"][name])
        except (KeyError, RuntimeError, ValueError) as exc:
            raise CheckpointError("checkpoint %s: cannot start the %s learner from it (%s)"
                                  % (path, self.agent, exc)) from exc

    @classmethod
    def from_checkpoint(cls, path: str, agent: Optional[str] = None) -> TD3:
        """Build the learner a checkpoint describes (for deployment); ``agent`` is the expected agent name."""
        payload = load_checkpoint(path)
        found = payload.get("agent")
        if agent is not None and agent != found:
            raise CheckpointError("checkpoint %s: expected agent '%s', found '%s'" % (path, agent, found))
        try:
            config = build_config(AgentConfig, payload["config"], source="%s: config" % path)
            learner = cls(config, int(payload["state_dim"]), int(payload["action_dim"]))
        except (KeyError, ValueError) as exc:
            raise CheckpointError("checkpoint %s: invalid learner description (%s)" % (path, exc)) from exc
        learner.restore(payload, path)
        return learner


def check_compatible(payload: Dict[str, Any], path: str, agent: str, config: AgentConfig, state_dim: int,
                     action_dim: int, ignore: Sequence[str] = ()) -> None:
    """Raise :class:`CheckpointError` naming expected vs found if ``payload`` cannot load into this learner
    (``ignore``: architecture keys allowed to differ)."""
    found_agent = payload.get("agent")
    if found_agent != agent:
        raise CheckpointError("checkpoint %s: expected agent '%s', found '%s'" % (path, agent, found_agent))
    expected = config_to_dict(config)
    found = payload.get("config", {})
    wrong = ["%s expected %r found %r" % (k, expected[k], found.get(k)) for k in ARCHITECTURE_KEYS[agent]
             if k not in ignore and found.get(k) != expected[k]]
    if payload.get("state_dim") != state_dim or payload.get("action_dim") != action_dim:
        wrong.append("state/action size expected %d/%d found %s/%s" % (
            state_dim, action_dim, payload.get("state_dim"), payload.get("action_dim")))
    if wrong:
        raise CheckpointError("checkpoint %s (agent '%s'): %s" % (path, agent, "; ".join(wrong)))
