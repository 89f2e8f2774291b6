"""The TD3 learner: target computation, twin minimum, smoothing, delayed and soft updates, the three variants."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from drl_nav.agents import AGENT_NAMES, TD3, AgentConfig, Batch, make_agent, polyak_update
from drl_nav.agents.bench import fill_random_replay
from drl_nav.agents.encoders import CurrentStateEncoder, GRUAttentionEncoder, GRUEncoder, encode_jointly
from drl_nav.config import ConfigError, build_config

SMALL = dict(hidden_sizes=(32, 32), gru_hidden=16, attention_size=8, history_length=4, batch_size=16)


pytestmark = pytest.mark.usefixtures("one_torch_thread")  # test/conftest.py


def small_learner(agent: str, seed: int = 0, **overrides) -> TD3:
    return TD3(AgentConfig(agent=agent, **{**SMALL, **overrides}), seed=seed)


def random_batch(learner: TD3, seed: int = 0, size: int = 16) -> Batch:
    rng = np.random.default_rng(seed)
    replay = fill_random_replay(300, 24, 2, rng, episode_length=7)
    return Batch.from_replay(replay.sample(size, learner.history_length, rng))


def params(module) -> list:
    return [p.detach().clone() for p in module.parameters()]


def changed(before, module) -> bool:
    return any(not torch.equal(a, b) for a, b in zip(before, module.parameters()))


@pytest.mark.parametrize("agent", AGENT_NAMES)
def test_target_uses_terminated_only_and_the_twin_minimum(agent):
    learner = small_learner(agent)
    batch = random_batch(learner)
    terminated = torch.zeros_like(batch.terminated)
    terminated[::2] = 1.0  # half the batch terminal; truncation is not even part of the batch
    batch = batch._replace(terminated=terminated)
    noise = torch.zeros_like(batch.action)
    target = learner.target_q(batch, noise)
    # Independent computation of min(Q1', Q2') at the target policy's action.
    with torch.no_grad():
        next_obs = learner.features(batch.next_obs)  # what the networks read of the states
        sub = learner._policy_call(learner.actor_target, learner.critic_target, next_obs, batch.next_mask)
        from drl_nav.agents.encoders import EncoderCall, encode_jointly

        next_pi = encode_jointly([sub])[0].memory
        next_q = encode_jointly([EncoderCall(learner.critic_target.encoder, next_obs, batch.next_mask)])[0]
        state = next_obs[:, -1]
        action = learner.actor_target.policy(next_pi, state).clamp(-1, 1)
        q = learner.critic_target.q_values(next_q.memory, state, action)
    torch.testing.assert_close(target[::2], batch.reward[::2])  # terminal: no bootstrap
    expected = batch.reward + 0.99 * torch.minimum(q[0], q[1])
    torch.testing.assert_close(target[1::2], expected[1::2])
    assert not torch.allclose(q[0], q[1])  # the two heads really differ, so the minimum matters


def test_target_policy_smoothing_noise_is_clipped():
    learner = small_learner("td3", policy_noise=10.0, noise_clip=0.5)
    noise = learner.smoothing_noise((1000, 2))
    assert noise.abs().max() <= 0.5
    assert (noise.abs() == 0.5).float().mean() > 0.9
    gentle = small_learner("td3").smoothing_noise((20000, 2))
    assert gentle.abs().max() <= 0.5
    assert abs(gentle.std().item() - 0.2 * 0.987) < 0.01  # N(0, 0.2) barely touched by the clip


@pytest.mark.parametrize("agent", AGENT_NAMES)
def test_delayed_actor_and_target_updates_every_second_update(agent):
    learner = small_learner(agent)
    batch = random_batch(learner)
    for it in range(1, 5):
        actor, critic = params(learner.actor), params(learner.critic)
        actor_t, critic_t = params(learner.actor_target), params(learner.critic_target)
        stats = learner.train(batch)
        assert changed(critic, learner.critic)
        policy_step = it % 2 == 0
        assert changed(actor, learner.actor) == policy_step
        assert changed(actor_t, learner.actor_target) == policy_step
        assert changed(critic_t, learner.critic_target) == policy_step
        assert np.isnan(stats.actor_loss) != policy_step
        assert np.isfinite(stats.critic_loss) and np.isfinite(stats.mean_q)
    assert learner.total_it == 4


def test_soft_update_math():
    gen = torch.Generator().manual_seed(0)
    online = [torch.randn(3, 4, generator=gen), torch.randn(5, generator=gen)]
    target = [torch.randn(3, 4, generator=gen), torch.randn(5, generator=gen)]
    expected = [0.005 * p + 0.995 * t for p, t in zip(online, target)]
    polyak_update(online, target, 0.005)
    for t, e in zip(target, expected):
        torch.testing.assert_close(t, e)


def test_targets_follow_the_online_networks_by_tau():
    learner = small_learner("gru_td3")
    before_target, before_online = params(learner.critic_target), params(learner.critic)
    learner.train(random_batch(learner))
    learner.train(random_batch(learner, seed=1))  # policy step: soft update
    for t0, t1, p in zip(before_target, learner.critic_target.parameters(), learner.critic.parameters()):
        torch.testing.assert_close(t1, 0.995 * t0 + 0.005 * p.detach())
    assert changed(before_online, learner.critic)


def test_the_three_variants_differ_only_in_the_encoder():
    learners = {name: make_agent(name) for name in AGENT_NAMES}
    assert {type(lr) for lr in learners.values()} == {TD3}
    kinds = {name: type(lr.critic.encoder) for name, lr in learners.items()}
    assert kinds == {"td3": CurrentStateEncoder, "gru_td3": GRUEncoder, "gru_attention_td3": GRUAttentionEncoder}
    heads = {name: [tuple(p.shape) for p in lr.critic.head.parameters()] for name, lr in learners.items()}
    memory = {"td3": 0, "gru_td3": 64, "gru_attention_td3": 64}
    # Identical heads apart from the width of the joined memory summary (input: 25 features + 2 actions).
    for name, shapes in heads.items():
        width = 128 + memory[name]
        assert shapes == [(2, 27, 128), (2, 1, 128), (2, width, 128), (2, 1, 128), (2, 128, 1), (2, 1, 1)]
    assert learners["td3"].history_length == 1
    assert learners["gru_td3"].history_length == learners["gru_attention_td3"].history_length == 8


@pytest.mark.parametrize("agent", AGENT_NAMES)
@pytest.mark.parametrize("shared", [True, False])
def test_actions_are_bounded_and_deterministic(agent, shared):
    learner = small_learner(agent, share_actor_encoder=shared, share_critic_encoder=shared)
    window = np.random.default_rng(0).random((learner.history_length, 24), dtype=np.float32)
    action = learner.select_action(window)
    assert action.shape == (2,) and action.dtype == np.float32
    assert np.all(np.abs(action) <= 1.0)
    np.testing.assert_array_equal(action, learner.select_action(window))
    learner.train(random_batch(learner))
    learner.train(random_batch(learner, seed=1))


def test_attention_weights_are_exposed_for_a_window():
    learner = small_learner("gru_attention_td3")
    window = np.random.default_rng(0).random((4, 24), dtype=np.float32)
    mask = np.array([0, 0, 1, 1], dtype=np.float32)
    weights = learner.attention_weights(window, mask)
    assert weights.shape == (4,)
    np.testing.assert_allclose(weights.sum(), 1.0, rtol=1e-6)
    assert np.all(weights[:2] == 0)
    learner.select_action(window)
    np.testing.assert_array_equal(learner.last_attention, learner.attention_weights(window))
    assert small_learner("gru_td3").attention_weights(window) is None


def test_same_seed_same_weights_and_updates():
    a, b = small_learner("gru_attention_td3", seed=3), small_learner("gru_attention_td3", seed=3)
    for x, y in zip(a.critic.parameters(), b.critic.parameters()):
        assert torch.equal(x, y)
    batch = random_batch(a)
    for _ in range(2):
        np.testing.assert_equal(tuple(a.train(batch)), tuple(b.train(batch)))  # nan == nan here
    assert not torch.equal(next(small_learner("gru_td3", seed=4).critic.parameters()),
                           next(small_learner("gru_td3", seed=3).critic.parameters()))


def test_config_validation_and_exploration_schedule():
    with pytest.raises(ConfigError, match="did you mean 'batch_size'"):
        build_config(AgentConfig, {"batchsize": 3})
    with pytest.raises(ConfigError, match="agent must be one of"):
        build_config(AgentConfig, {"agent": "ddpg"})
    config = build_config(AgentConfig, {"hidden_sizes": [64, 64], "gamma": 1})
    assert config.hidden_sizes == (64, 64) and config.gamma == 1.0
    c = AgentConfig()
    assert c.exploration_std(0) == c.expl_noise_start
    assert c.exploration_std(c.start_steps + c.expl_noise_decay_steps // 2) == pytest.approx(0.125)
    assert c.exploration_std(10 ** 9) == c.expl_noise_end


def test_navigation_features_spread_near_ranges_and_encode_the_goal_angle():
    from drl_nav.agents.td3 import navigation_features

    state = torch.full((3, 24), 0.5)
    state[0, 0], state[1, 0], state[2, 0] = 0.025, 0.05, 1.0  # sector 0 at 0.25 m, 0.5 m and 10 m
    state[:, 20] = torch.tensor([0.01, 0.1, 1.0])  # goal at 0.1 m, 1 m, 10 m
    state[:, 21] = torch.tensor([0.5, 0.75, 0.25])  # goal ahead, 90 degrees left, 90 degrees right
    f = navigation_features(state)
    assert f.shape == (3, 25)
    assert float(f[1, 0] - f[0, 0]) == pytest.approx(np.log(2) / np.log(100), rel=1e-5)  # 0.15, not 0.025
    assert f[2, 0] == pytest.approx(1.0) and f[0, 20] == pytest.approx(0.0, abs=1e-6)
    torch.testing.assert_close(f[:, 21], torch.tensor([0.0, 1.0, -1.0]), atol=1e-6, rtol=0)  # sin phi
    torch.testing.assert_close(f[:, 22], torch.tensor([1.0, 0.0, 0.0]), atol=1e-6, rtol=0)  # cos phi
    torch.testing.assert_close(f[:, 23:], state[:, 22:])  # v and omega unchanged
    plain = small_learner("td3", navigation_features=False)
    assert plain.features(state) is state


@pytest.mark.parametrize("agent", AGENT_NAMES)
def test_preactivation_penalty_keeps_the_actor_out_of_the_tanh_tails(agent):
    """The actor term lambda * mean(u^2) pulls the pre-tanh output u towards 0; lambda = 0 leaves TD3 as it is."""
    batch = random_batch(small_learner(agent))
    sizes = {}
    for penalty in (0.0, 1.0):
        learner = small_learner(agent, actor_preactivation_penalty=penalty, actor_lr=0.01)
        with torch.no_grad():  # start saturated: u about +-8, where the tanh passes under 0.1 % of the gradient
            learner.actor.head.out.bias.add_(torch.tensor([8.0, -8.0]))
        for _ in range(60):
            learner.train(batch)
        with torch.no_grad():
            features = learner.features(batch.obs)
            call = learner._policy_call(learner.actor, learner.critic, features, batch.mask)
            memory = encode_jointly([call])[0].memory
            u = learner.actor.preactivation(memory, features[:, -1])
            torch.testing.assert_close(torch.tanh(u), learner.actor.policy(memory, features[:, -1]))
        sizes[penalty] = float(u.abs().mean())
    assert sizes[1.0] < 0.5 * sizes[0.0], sizes
