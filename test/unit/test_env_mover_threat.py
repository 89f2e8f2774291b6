"""The training-only mover term: how soon a mover will come too close, and what it takes off the reward."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drl_nav.agents.config import AgentConfig, TrainerConfig
from drl_nav.agents.online import OnlineTrainer
from drl_nav.config import ConfigError
from drl_nav.env import NavEnv
from drl_nav.env.mover_threat import mover_threat
from drl_nav.env.shaping import ProgressShaping, TrainingReward

RADIUS, HORIZON, CLEARANCE = 0.25, 2.0, 0.3


def threat(robot, mover, velocity):
    """Threat for a robot (x, y, yaw, v) and one disc mover (x, y, r) moving at ``velocity``."""
    shapes = np.array([[mover[0], mover[1], 0.0, 0.0, mover[2]]])
    return mover_threat(*robot, RADIUS, shapes, np.array([velocity], dtype=float), HORIZON, CLEARANCE)


def test_a_mover_coming_head_on_threatens_from_when_it_will_come_within_the_clearance():
    # 2 m ahead at 1 m/s: within 0.25 + 0.2 + 0.3 m of the robot's centre after 1.25 s of the 2 s horizon.
    assert threat((0, 0, 0, 0), (2, 0, 0.2), (-1, 0)) == pytest.approx(1 - 1.25 / 2)
    assert threat((0, 0, 0, 0), (5, 0, 0.2), (-1, 0)) == 0.0  # 4.25 s away: beyond the horizon
    assert threat((0, 0, 0, 0), (2, 0, 0.2), (1, 0)) == 0.0  # moving away
    assert threat((0, 0, 0, 0), (0.5, 0, 0.2), (1, 0)) == 1.0  # within the clearance now, even moving away


def test_a_mover_passing_wide_does_not_threaten_and_the_robots_own_motion_counts():
    assert threat((0, 0, 0, 0), (2, 2, 0.2), (0, -1)) == 0.0  # passes 2 m to the side of a standing robot
    # The robot drives north at 1 m/s to (0, 2), which the mover reaches from the east at the same time.
    robot_north = (0, 0, math.pi / 2, 1.0)
    assert 0.0 < threat(robot_north, (2, 2, 0.2), (-1, 0)) < 0.5
    assert threat((0, 0, 0, 0), (2, 2, 0.2), (-1, 0)) == 0.0  # a standing robot is not in that mover's way


def test_a_box_counts_as_the_disc_round_it_and_no_movers_is_no_threat():
    box = np.array([[1.0, 0.0, 0.3, 0.4, 0.0]])  # the disc round it has radius 0.5: within 0.25 + 0.5 + 0.3 m
    assert mover_threat(0, 0, 0, 0, RADIUS, box, np.zeros((1, 2)), HORIZON, CLEARANCE) == 1.0
    assert mover_threat(0, 0, 0, 0, RADIUS, box + [0.1, 0, 0, 0, 0], np.zeros((1, 2)), HORIZON, CLEARANCE) == 0.0
    assert mover_threat(0, 0, 0, 0, RADIUS, np.zeros((0, 5)), np.zeros((0, 2)), HORIZON, CLEARANCE) == 0.0


def test_the_term_takes_c_times_the_threat_off_non_terminal_rewards_only():
    reward = TrainingReward(mover=2.0)
    assert not reward.is_paper_reward
    assert reward(0.3, False, 1.0, 1.0, mover_threat=0.5) == pytest.approx(0.3 - 1.0)
    assert reward(-100.0, True, 1.0, 1.0, mover_threat=1.0) == -100.0
    assert TrainingReward()(0.3, False, 1.0, 1.0, mover_threat=1.0) == pytest.approx(0.3)


def test_shaping_reads_the_movers_of_the_simulator_and_a_world_without_them_is_unchanged():
    def extra_rewards(world, mover):
        """Training reward less the paper's, a robot standing still through three episodes."""
        env = ProgressShaping(NavEnv.from_world(world, seed=0), TrainingReward(mover=mover))
        out = []
        for episode in range(3):
            env.reset(seed=20000 + episode)
            for _ in range(300):
                _, shaped, terminated, truncated, info = env.step(np.array([-1.0, 0.0]))
                out.append(shaped - info["paper_reward"])
                if terminated or truncated:
                    break
        return np.array(out)

    extra = extra_rewards("test4", 3.0)
    assert (extra <= 0).all() and (extra >= -3.0).all() and (extra < 0).sum() > 5  # movers come near
    assert np.allclose(extra_rewards("test4", 0.0), 0.0)
    assert np.allclose(extra_rewards("test1", 3.0), 0.0)


def test_the_term_is_refused_where_no_simulator_is_at_hand_and_out_of_range_values_are_refused(tmp_path):
    with pytest.raises(ConfigError, match="mover_penalty.*in-process training"):
        OnlineTrainer(AgentConfig(agent="td3"), TrainerConfig(mover_penalty=1.0), str(tmp_path / "run"))
    for field, value in (("mover_penalty", -1.0), ("mover_horizon", 0.0), ("mover_clearance", -0.1)):
        with pytest.raises(ValueError, match=field):
            TrainerConfig(**{field: value})
    assert TrainerConfig(mover_penalty=2.0).training_reward(0.99).mover == 2.0
