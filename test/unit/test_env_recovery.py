"""The stuck-robot recovery: a robot that stands still turns towards the goal, then the policy drives again."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drl_nav.env.config import EnvConfig
from drl_nav.env.recovery import RecoveryConfig, StuckRecovery
from drl_nav.env.state import ANGLE, LINEAR_VELOCITY
from drl_nav.eval.episodes import parallel
from drl_nav.eval.episodes.protocol import EpisodeSpec
from drl_nav.eval.episodes.runner import WorldEnvs, run_episode
from drl_nav.sim.world import World

STILL = np.array([-1.0, 0.0])
"""The action that stands still: v = 0, omega = 0."""


def state(speed: float, bearing: float) -> np.ndarray:
    """A state with measured forward speed ``speed`` (m/s, v_max 1) and the goal ``bearing`` rad to the left."""
    values = np.full(24, 0.5, dtype=np.float32)
    values[LINEAR_VELOCITY] = speed
    values[ANGLE] = (bearing + math.pi) / (2.0 * math.pi)
    return values


def test_a_robot_that_drives_keeps_the_policy_action():
    rescue = StuckRecovery()
    for _ in range(200):
        action = rescue.filter(state(0.3, 2.0), np.array([0.2, -0.4]))
        assert action.tolist() == [0.2, -0.4]
    assert rescue.recoveries == 0


@pytest.mark.parametrize("bearing, turn", [(1.5, 1.0), (-2.5, -1.0)])
def test_a_stuck_robot_turns_in_place_towards_the_goal(bearing, turn):
    config = RecoveryConfig(window=10, min_speed=0.05)
    rescue = StuckRecovery(config)
    actions = [rescue.filter(state(0.0, bearing), STILL) for _ in range(12)]
    assert [a.tolist() for a in actions[:9]] == [STILL.tolist()] * 9  # the window is not full yet
    assert actions[9].tolist() == [-1.0, turn]  # the 10th still state: stuck, turn towards the goal
    assert actions[10].tolist() == [-1.0, turn]
    assert rescue.recoveries == 1 and rescue.turning


def test_the_turn_ends_when_the_goal_is_ahead_and_the_watch_starts_again():
    config = RecoveryConfig(window=5, min_speed=0.05, align_angle=0.3)
    rescue = StuckRecovery(config)
    bearing = 1.0
    for _ in range(5):
        action = rescue.filter(state(0.0, bearing), STILL)
    assert action[1] == 1.0
    while action[1] == 1.0:  # the robot turns 0.1 rad a step towards the goal
        bearing -= 0.1
        action = rescue.filter(state(0.0, bearing), STILL)
    assert abs(bearing) <= 0.3 + 1e-9 and not rescue.turning
    assert action.tolist() == STILL.tolist()
    # The policy has a full window again before the next recovery.
    assert [rescue.filter(state(0.0, bearing), STILL).tolist() for _ in range(4)] == [STILL.tolist()] * 4
    assert rescue.filter(state(0.0, 2.0), STILL).tolist() == [-1.0, 1.0]
    assert rescue.recoveries == 2


def test_a_turn_that_cannot_align_gives_up_after_max_turn_steps():
    rescue = StuckRecovery(RecoveryConfig(window=3, min_speed=0.05, max_turn_steps=4))
    actions = [rescue.filter(state(0.0, -2.0), STILL).tolist() for _ in range(8)]
    assert actions == [STILL.tolist()] * 2 + [[-1.0, -1.0]] * 4 + [STILL.tolist()] * 2


def test_the_speed_is_read_in_m_per_s_through_v_max():
    """At v_max 0.5 a state's v of 0.06 is 0.03 m/s: under a 0.04 m/s threshold."""
    slow = StuckRecovery(RecoveryConfig(window=3, min_speed=0.04), EnvConfig(v_max=0.5))
    fast = StuckRecovery(RecoveryConfig(window=3, min_speed=0.04), EnvConfig(v_max=1.0))
    assert [slow.filter(state(0.06, 1.0), STILL)[1] for _ in range(3)][-1] == 1.0
    assert [fast.filter(state(0.06, 1.0), STILL)[1] for _ in range(3)][-1] == 0.0


def test_a_stuck_robot_already_facing_the_goal_gets_no_turn_and_a_fresh_window():
    rescue = StuckRecovery(RecoveryConfig(window=3, min_speed=0.05, align_angle=0.3))
    actions = [rescue.filter(state(0.0, 0.2), STILL).tolist() for _ in range(6)]
    assert actions == [STILL.tolist()] * 6 and rescue.recoveries == 0 and not rescue.turning
    # The goal moves off to the side (a new waypoint): the next full window of standing still turns.
    actions = [rescue.filter(state(0.0, 1.0), STILL).tolist() for _ in range(3)]
    assert actions == [STILL.tolist()] * 2 + [[-1.0, 1.0]] and rescue.recoveries == 1


def test_reset_forgets_the_watch():
    rescue = StuckRecovery(RecoveryConfig(window=3, min_speed=0.05))
    for _ in range(3):
        rescue.filter(state(0.0, 1.0), STILL)
    assert rescue.turning
    rescue.reset()
    assert not rescue.turning and rescue.recoveries == 0
    assert rescue.filter(state(0.0, 1.0), STILL).tolist() == STILL.tolist()


@pytest.mark.parametrize("values, message", [
    ({"window": 0}, "window must be an integer >= 1"),
    ({"max_turn_steps": 2.5}, "max_turn_steps must be an integer >= 1"),
    ({"min_speed": -0.1}, "min_speed must be >= 0"),
    ({"align_angle": 0.0}, "align_angle must be in (0, pi)"),
    ({"align_angle": 4.0}, "align_angle must be in (0, pi)"),
])
def test_bad_settings_are_refused(values, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        RecoveryConfig(**values)


class StandStill:
    """A policy that never moves: the deadlock the recovery is for."""

    name = "still"

    def reset(self) -> None:
        pass

    def act(self, obs, info):
        return STILL


def bearing_to_goal(record, yaw: float) -> float:
    """The goal's bearing (rad, wrapped) from the end of ``record``'s path at ``yaw``."""
    x, y = record.final_xy
    bearing = math.atan2(record.goal[1] - y, record.goal[0] - x) - yaw
    return math.atan2(math.sin(bearing), math.cos(bearing))


def test_an_episode_with_recovery_turns_the_robot_to_face_the_goal():
    envs = WorldEnvs(World.load("train"), max_steps=120)
    spec = EpisodeSpec(index=0, seed=2, noise_std=0.0, dropout=0.0, nominal=True)  # the goal is behind the start
    without = run_episode(envs, StandStill(), spec)
    assert without.recoveries == 0 and without.outcome == "timeout"
    assert abs(bearing_to_goal(without, envs.get(0.0, 0.0).simulator.pose.yaw)) > 2.5
    config = RecoveryConfig()
    played = run_episode(envs, StandStill(), spec, recovery=config)
    assert played.outcome == "timeout" and played.recoveries >= 1
    assert abs(bearing_to_goal(played, envs.get(0.0, 0.0).simulator.pose.yaw)) <= config.align_angle + 0.15
    assert played.to_row()["recoveries"] == played.recoveries


def test_workers_play_with_the_players_recovery():
    config = RecoveryConfig(window=20)
    parallel._start_worker(["dwa"], None, None, 1, {}, config)
    try:
        assert parallel._WORKER.recovery == config
    finally:
        parallel._WORKER = None


def test_evaluate_recovery_reaches_the_players_and_is_recorded(tmp_path, monkeypatch):
    """``evaluate --recovery``: run.json holds the config; ``--ros`` with it is refused before anything runs."""
    import json

    from drl_nav import cli
    from ros_fixtures import REPO_ROOT

    model = str(REPO_ROOT / "models" / "td3")
    out = tmp_path / "e"
    with pytest.raises(SystemExit) as exited:
        cli.main(["evaluate", "--model", model, "--world", "test2", "--episodes", "1", "--no-baseline",
                  "--recovery", "--no-progress", "--jobs", "1", "--out", str(out)])
    assert exited.value.code == 0
    saved = json.loads((out / "run.json").read_text())
    assert saved["recovery"] == {"window": 40, "min_speed": 0.04, "align_angle": 0.3, "max_turn_steps": 70}
    assert "recoveries" in (out / "episodes.csv").read_text().splitlines()[0].split(",")
    monkeypatch.delenv(cli.DEBUG_ENV, raising=False)
    with pytest.raises(SystemExit) as exited:
        cli.main(["evaluate", "--model", model, "--world", "test2", "--ros", "--recovery", "--no-progress",
                  "--out", str(tmp_path / "r")])
    assert exited.value.code == 1
    assert not (tmp_path / "r").exists()


def test_the_suite_records_its_recovery(tmp_path):
    import json

    from drl_nav.eval.suites.registry import SuiteOptions, get_suite
    from ros_fixtures import REPO_ROOT

    config = RecoveryConfig(window=5)
    options = SuiteOptions(models=(str(REPO_ROOT / "models" / "td3"),), out=str(tmp_path / "s"), baseline=False,
                           jobs=1, max_steps=20, progress=False, recovery=config,
                           extra={"worlds_per_family": 1, "families": ["pillars"], "paper_worlds": [],
                                  "worlds": "none"})
    get_suite("generalization").run(options)
    saved = json.loads((tmp_path / "s" / "generalization.json").read_text())
    assert saved["config"]["recovery"]["window"] == 5
