"""Measure ``torch.compile`` of a recurrent agent's TD3 losses against the eager update (docs/performance.md).

The compiled path computes the same critic and actor losses as :meth:`drl_nav.agents.td3.TD3.train` with a plain
functional GRU (standard operations, so that AOTAutograd can derive and inductor can fuse the backward pass);
the backward pass, the fused Adam step and the soft target updates stay eager.  It needs the default recipe's
shared encoders (``share_critic_encoder``, ``share_actor_encoder``).  Both learners start from the same weights;
the script prints the largest loss difference on one batch, then CPU ms per update of each, interleaved in
rounds, on one thread.

    python tools/bench_compile.py --agent gru_attention_td3 [--rounds 4] [--updates 200]
"""
from __future__ import annotations

import argparse
import time

import numpy as np
import torch
import torch.nn.functional as F

from drl_nav.agents.bench import fill_random_replay
from drl_nav.agents.config import AgentConfig
from drl_nav.agents.encoders import EncoderCall, encode_jointly
from drl_nav.agents.td3 import TD3, Batch, polyak_update


def plain_gru(x, mask, w_ih, w_hh, b_ih, b_hh):
    """Hidden states (N, L, B, H) of N GRUs over x (N, L, B, D); a padded step keeps h."""
    n, steps, batch, in_dim = x.shape
    hidden = w_hh.shape[1]
    gi = (torch.bmm(x.reshape(n, steps * batch, in_dim), w_ih) + b_ih).view(n, steps, batch, 3 * hidden)
    h = x.new_zeros(n, batch, hidden)
    states = []
    for t in range(steps):
        gh = torch.bmm(h, w_hh) + b_hh
        r = torch.sigmoid(gi[:, t, :, :hidden] + gh[..., :hidden])
        z = torch.sigmoid(gi[:, t, :, hidden:2 * hidden] + gh[..., hidden:2 * hidden])
        candidate = torch.tanh(gi[:, t, :, 2 * hidden:] + r * gh[..., 2 * hidden:])
        h = torch.where(mask[:, t] > 0, (1 - z) * candidate + z * h, h)
        states.append(h)
    return torch.stack(states, 1)


def encode(encoder, window, mask, attention: bool):
    n = encoder.w_ih.shape[0]
    x = window.transpose(0, 1).unsqueeze(0).expand(n, -1, -1, -1)
    m = mask.t().unsqueeze(0).unsqueeze(-1).expand(n, -1, -1, 1)
    hs = plain_gru(x, m, encoder.w_ih, encoder.w_hh, encoder.b_ih, encoder.b_hh)
    if not attention:
        return hs[:, -1]
    _, steps, batch, hidden = hs.shape
    flat = hs.reshape(n, steps * batch, hidden)
    scores = torch.bmm(torch.tanh(torch.bmm(flat, encoder.w_att) + encoder.b_att), encoder.v_att)
    weights = torch.softmax(scores.view(n, steps, batch, 1).masked_fill(m == 0, float("-inf")), dim=1)
    return (weights * hs).sum(1)


def loss_function(learner: TD3):
    """The update's total loss of ``learner`` as a function of the batch, the smoothing noise and the phase."""
    c = learner.config
    attention = c.agent == "gru_attention_td3"

    def losses(obs, mask, action, reward, next_obs, next_mask, terminated, noise, update_policy: bool):
        obs, next_obs = learner.features(obs), learner.features(next_obs)
        state, next_state = obs[:, -1], next_obs[:, -1]
        with torch.no_grad():
            next_memory = encode(learner.critic_target.encoder, next_obs, next_mask, attention)
            next_action = (learner.actor_target.policy(next_memory[:1], next_state) + noise).clamp(-1.0, 1.0)
            target_q = learner.critic_target.q_values(next_memory, next_state, next_action).min(dim=0).values
            target = reward + (1.0 - terminated) * c.gamma * target_q
        memory = encode(learner.critic.encoder, obs, mask, attention)
        current_q = learner.critic.q_values(memory, state, action)
        loss = 2.0 * F.mse_loss(current_q, target.expand_as(current_q))
        if update_policy:
            pi_memory = memory[:1].detach()
            preactivation = learner.actor.preactivation(pi_memory, state)
            loss = loss - learner.critic.q1(pi_memory, state, torch.tanh(preactivation), frozen=True).mean()
            if c.actor_preactivation_penalty > 0.0:
                loss = loss + c.actor_preactivation_penalty * preactivation.square().mean()
        return loss

    return losses


class CompiledUpdate:
    """``train(batch)`` of ``learner`` with the compiled losses (the same phases, noise stream and optimizers)."""

    def __init__(self, learner: TD3) -> None:
        self.learner = learner
        self.losses = torch.compile(loss_function(learner), dynamic=False)

    def train(self, batch: Batch) -> None:
        lr, c = self.learner, self.learner.config
        lr.total_it += 1
        update_policy = lr.total_it % c.policy_delay == 0
        loss = self.losses(*batch, lr.smoothing_noise(batch.action.shape), update_policy)
        lr.actor_optimizer.zero_grad(set_to_none=True)
        lr.critic_optimizer.zero_grad(set_to_none=True)
        loss.backward()
        lr.critic_optimizer.step()
        if update_policy:
            lr.actor_optimizer.step()
            polyak_update(lr._critic_params, lr._critic_target_params, c.tau)
            polyak_update(lr._actor_params, lr._actor_target_params, c.tau)


def cpu_ms_per_update(train, batches, updates: int) -> float:
    start = time.thread_time()
    for i in range(updates):
        train(batches[i % len(batches)])
    return (time.thread_time() - start) / updates * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agent", default="gru_attention_td3", choices=["gru_td3", "gru_attention_td3"])
    parser.add_argument("--rounds", type=int, default=4)
    parser.add_argument("--updates", type=int, default=200)
    args = parser.parse_args()
    torch.set_num_threads(1)
    config = AgentConfig(agent=args.agent)
    rng = np.random.default_rng(0)
    replay = fill_random_replay(5000, 24, 2, rng)
    batches = [Batch.from_replay(replay.sample(config.batch_size, config.history_length, rng)) for _ in range(50)]
    eager, compiled = TD3(config, 24, 2, 0), CompiledUpdate(TD3(config, 24, 2, 0))

    batch = batches[0]
    window = eager.features(batch.obs)
    hand_written = encode_jointly([EncoderCall(eager.critic.encoder, window, batch.mask)])[0].memory
    plain = encode(eager.critic.encoder, window, batch.mask, config.agent == "gru_attention_td3")
    noise = torch.zeros_like(batch.action)
    reference = loss_function(eager)(*batch, noise, False)
    start = time.perf_counter()
    value = compiled.losses(*batch, noise, False)
    print("compile (critic phase): %.1f s" % (time.perf_counter() - start))
    print("largest difference: plain vs hand-written GRU summary %.1e, compiled vs eager loss %.1e"
          % (float((plain - hand_written).abs().max()), float((value - reference).detach().abs())))
    for train in (compiled.train, eager.train):  # warm up, including the second compiled graph
        cpu_ms_per_update(train, batches, 10)
    for k in range(args.rounds):
        fast, slow = (cpu_ms_per_update(t, batches, args.updates) for t in (compiled.train, eager.train))
        print("round %d: compiled %.2f ms, eager %.2f ms per update (%.2fx)" % (k, fast, slow, slow / fast))


if __name__ == "__main__":
    main()
