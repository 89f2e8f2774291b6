"""ProgressShaping's stall rule: a training episode whose robot stands still too long ends, terminated."""
from __future__ import annotations

import numpy as np
import pytest

from drl_nav.agents.config import TrainerConfig
from drl_nav.env.shaping import ProgressShaping, TrainingReward
from drl_nav.env.state import ANGULAR_VELOCITY, LINEAR_VELOCITY


class StandStillEnv:
    """States whose v and omega are the commanded action's: action (-1, 0) stands still."""

    def reset(self, seed=None):
        return self._state(0.0, 0.0), {"distance_to_goal": 3.0}

    def step(self, action):
        v, omega = (float(action[0]) + 1.0) / 2.0, float(action[1])
        return self._state(v, omega), 0.0, False, False, {"distance_to_goal": 3.0}

    @staticmethod
    def _state(v, omega):
        state = np.full(24, 0.5, dtype=np.float32)
        state[LINEAR_VELOCITY], state[ANGULAR_VELOCITY] = v, (omega + 1.0) / 2.0
        return state


STILL, SLOW_TURN, DRIVE = (-1.0, 0.0), (-1.0, 0.1), (0.0, 0.0)


def play(env, actions):
    env.reset()
    return [env.step(np.array(a)) for a in actions]


def test_standing_still_for_stall_steps_ends_the_episode_with_the_penalty():
    env = ProgressShaping(StandStillEnv(), TrainingReward(stall_steps=3, stall_penalty=20.0))
    steps = play(env, [STILL, STILL, STILL])
    assert [s[2] for s in steps] == [False, False, True] and steps[-1][3] is False
    assert steps[-1][1] == -20.0 and steps[-1][4]["outcome"] == "stall"


def test_moving_or_turning_restarts_the_count_and_the_rule_is_off_by_default():
    env = ProgressShaping(StandStillEnv(), TrainingReward(stall_steps=3, stall_penalty=20.0))
    assert not any(s[2] for s in play(env, [STILL, STILL, DRIVE, STILL, STILL, SLOW_TURN, STILL, STILL]))
    env = ProgressShaping(StandStillEnv(), TrainingReward(progress=1.0))
    assert not any(s[2] for s in play(env, [STILL] * 50))
    assert not TrainingReward(stall_steps=3).is_paper_reward


def test_the_trainer_config_reaches_the_rule_and_ros_training_refuses_it(tmp_path):
    reward = TrainerConfig(stall_steps=30, stall_penalty=5.0).training_reward(0.99)
    assert (reward.stall_steps, reward.stall_penalty) == (30, 5.0)
    from drl_nav.agents.config import AgentConfig
    from drl_nav.agents.online import OnlineTrainer
    from drl_nav.config import ConfigError

    with pytest.raises(ConfigError, match="stall_steps"):
        OnlineTrainer(AgentConfig(), TrainerConfig(stall_steps=30), str(tmp_path))
