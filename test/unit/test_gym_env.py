"""NavEnv registered as the Gymnasium environments drl_nav/Nav-v0 and drl_nav/NavMix-v0: spaces, the env checker,
seeding, SB3."""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from ros_fixtures import SRC_DIR

gymnasium = pytest.importorskip("gymnasium")

from drl_nav.env import NavEnv  # noqa: E402
from drl_nav.env.gym_env import ENV_ID, MIX_ENV_ID, GymNavEnv, GymWorldMixEnv  # noqa: E402


def test_make_builds_the_env_with_the_papers_spaces():
    env = gymnasium.make(ENV_ID, world="test1")
    assert ENV_ID == "drl_nav/Nav-v0" and isinstance(env.unwrapped, GymNavEnv)
    assert env.observation_space == gymnasium.spaces.Box(0.0, 1.0, (24,), np.float32)
    assert env.action_space == gymnasium.spaces.Box(-1.0, 1.0, (2,), np.float32)
    assert env.unwrapped.nav.world.name == "test1"


def test_passes_the_gymnasium_env_checker():
    from gymnasium.utils.env_checker import check_env

    check_env(gymnasium.make(ENV_ID, world="test1").unwrapped, skip_render_check=True)
    check_env(gymnasium.make(ENV_ID, world="test4", render_mode="rgb_array").unwrapped)  # its render check too


def test_rgb_array_frames_show_the_robot_moving_and_the_movers_and_change_no_numbers():
    from drl_nav.sim.render import ROBOT_COLOUR, mover_colour

    def play(render_mode):
        env = gymnasium.make(ENV_ID, world="test4", render_mode=render_mode, noise_std=0.02)
        obs, _ = env.reset(seed=3)
        frames, states = [env.render()], [obs]
        for _ in range(8):
            obs, *_ = env.step(np.array([1.0, 0.3], dtype=np.float32))
            frames.append(env.render())
            states.append(obs)
        return frames, np.array(states)

    frames, states = play("rgb_array")
    plain_frames, plain_states = play(None)
    assert np.array_equal(states, plain_states) and plain_frames == [None] * 9  # rendering draws no noise
    first = frames[0]
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    for colour in (mover_colour("disc"), ROBOT_COLOUR):  # BGR constants, the frame is RGB
        assert np.all(first == colour[::-1], axis=2).any()
    assert not np.array_equal(frames[0], frames[-1])
    assert gymnasium.make(ENV_ID, world="test4").metadata["render_fps"] == 10.0
    with pytest.raises(ValueError, match="renders only rgb_array"):  # (gymnasium.make wraps "human" itself)
        GymNavEnv(world="test1", render_mode="ansi")
    with pytest.raises(RuntimeError, match="before the first reset"):
        GymNavEnv(world="test1", render_mode="rgb_array").render()  # (gymnasium.make enforces it too)


def run_python(code: str) -> str:
    """``code`` in a fresh interpreter that finds drl_nav (after any sourced devel space, as in conftest.py)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [env.get("PYTHONPATH"), str(SRC_DIR)]))
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-2000:]
    return result.stdout.split()[-1]


def test_one_line_make_imports_the_module():
    """``module:id`` lets Gymnasium import drl_nav's registration itself, in a fresh interpreter."""
    code = ("import gymnasium; env = gymnasium.make('drl_nav.env.gym_env:drl_nav/Nav-v0', world='test2'); "
            "print(env.unwrapped.nav.world.name)")
    assert run_python(code) == "test2"


def test_the_core_does_not_import_gymnasium():
    code = "import sys, drl_nav.env, drl_nav.agents, drl_nav.eval; print('gymnasium' in sys.modules)"
    assert run_python(code) == "False"


def test_transitions_are_navenvs_and_a_timeout_truncates():
    env = gymnasium.make(ENV_ID, world="train", max_steps=5).unwrapped
    nav = NavEnv.from_world("train", seed=7, max_steps=5)
    observation, info = env.reset(seed=7)
    expected, _ = nav.reset(7)
    np.testing.assert_array_equal(observation, expected)
    assert env.observation_space.contains(observation) and info["scan_ranges"].shape == (180,)
    action = np.array([-1.0, 0.0], dtype=np.float32)  # standing still: no goal, no collision
    for step in range(5):
        observation, reward, terminated, truncated, info = env.step(action)
        nav_obs, nav_reward, nav_terminated, nav_truncated, _ = nav.step(action)
        np.testing.assert_array_equal(observation, nav_obs)
        assert (reward, terminated, truncated) == (nav_reward, nav_terminated, nav_truncated)
        assert isinstance(reward, float) and terminated is False and truncated is (step == 4)
    assert info["outcome"] == "timeout"


def test_sb3_td3_trains_a_few_hundred_steps(tmp_path):
    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.noise import NormalActionNoise

    env = gymnasium.make(ENV_ID, world="train")
    model = sb3.TD3("MlpPolicy", env, learning_starts=100, buffer_size=1000, batch_size=32, seed=0, device="cpu",
                    policy_kwargs={"net_arch": [32, 32]},
                    action_noise=NormalActionNoise(np.zeros(2), 0.1 * np.ones(2)))
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(total_timesteps=300)
    assert model.num_timesteps == 300 and model.replay_buffer.size() == 300
    # 200 gradient steps after the 100 random ones: actor and critics have moved.
    assert all(not np.array_equal(b.numpy(), a.detach().numpy()) for b, a in zip(before, model.policy.parameters()))
    model.save(tmp_path / "td3")
    action, _ = sb3.TD3.load(tmp_path / "td3", device="cpu").predict(env.reset(seed=0)[0], deterministic=True)
    assert action.shape == (2,) and np.all(np.abs(action) <= 1.0)


def test_the_mix_env_draws_a_new_world_per_episode_and_replays_a_seed():
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make(MIX_ENV_ID).unwrapped  # the generalist recipe's worlds
    assert isinstance(env, GymWorldMixEnv) and env.observation_space == gymnasium.spaces.Box(0.0, 1.0, (24,),
                                                                                          np.float32)
    check_env(env, skip_render_check=True)
    frame = gymnasium.make(MIX_ENV_ID, render_mode="rgb_array")
    frame.reset(seed=1)
    assert frame.render().ndim == 3

    def episodes(seed, count=12):
        first = env.reset(seed=seed)
        infos = [first[1]] + [env.reset()[1] for _ in range(count - 1)]
        return [(info["world_family"], info["world"], info["episode_seed"]) for info in infos], first[0]

    drawn, observation = episodes(3)
    again, observation_again = episodes(3)
    assert drawn == again and np.array_equal(observation, observation_again)
    assert len({world for _, world, _ in drawn}) >= 10  # one world per episode (episodes_per_world 1)
    assert {"office", "corridors", "maze", "pillars", "open"} & {family for family, _, _ in drawn}
    _, _, terminated, truncated, info = env.step(np.zeros(2, dtype=np.float32))
    assert info["world"] == drawn[-1][1] and not (terminated and truncated)
    assert episodes(4)[0] != drawn


def test_the_mix_env_takes_a_worlds_section_or_a_recipe(tmp_path):
    only_mazes = gymnasium.make(MIX_ENV_ID, worlds={"families": {"maze": {"weight": 1.0}}}, max_steps=20).unwrapped
    families = {only_mazes.reset(seed=s)[1]["world_family"] for s in range(4)}
    assert families == {"maze"} and only_mazes.mix.max_steps == 20
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text("worlds:\n  families: {pillars: {weight: 1.0}}\n")
    assert gymnasium.make(MIX_ENV_ID, worlds=str(recipe)).unwrapped.reset(seed=0)[1]["world_family"] == "pillars"
    from drl_nav.config import ConfigError

    (tmp_path / "no_worlds.yaml").write_text("trainer: {epochs: 1}\n")
    with pytest.raises(ConfigError, match="no worlds: section"):
        GymWorldMixEnv(worlds=str(tmp_path / "no_worlds.yaml"))
    with pytest.raises(ConfigError, match="config file not found"):
        GymWorldMixEnv(worlds="no_such_recipe")
