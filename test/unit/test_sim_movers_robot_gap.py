"""Movers that see the robot (``movers.robot_gap``): they keep the gap from its footprint, never run
into it, move off when the robot comes close, and do so alike in the compiled and the numpy step."""
from __future__ import annotations

import numpy as np
import pytest
from test_sim_movers import room
from test_sim_movers_spec import BACKENDS, use_backend

from drl_nav.sim import Simulator, World, WorldFileError
from drl_nav.sim.mover_config import MoversConfig
from drl_nav.sim.types import Pose2D

DISC = "\n    shape: disc\n    radius_range: [0.2, 0.2]\n    clearance: 0.0"


def gap_to_robot(sim, k=0):
    """Distance from disc mover ``k``'s edge to the robot's footprint, m."""
    x, y, _, _, r = sim.movers.shapes[k]
    return float(np.hypot(x - sim.pose.x, y - sim.pose.y)) - r - sim.config.robot.radius


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_mover_that_sees_the_robot_keeps_its_gap_and_turns_back(backend, monkeypatch, tmp_path):
    use_backend(backend, monkeypatch)
    sim = Simulator(room(tmp_path, "    count: 1\n    robot_gap: 0.3" + DISC))
    sim.reset(0)
    sim.movers.set_mover(0, 2.0, 3.0, -0.6, 0.0)  # from the east, towards the robot standing at (1, 3)
    sim.set_command(0.0, 0.0)
    gaps = []
    for _ in range(60):
        sim.tick()
        assert not sim.in_contact
        gaps.append(gap_to_robot(sim))
    assert 0.3 <= min(gaps) < 0.3 + 0.6 * sim.config.dt  # it came within one tick of the gap
    assert sim.movers.velocity[0, 0] > 0.0 and gaps[-1] > 1.0  # and went back east


def test_the_same_mover_blind_to_the_robot_runs_into_it(tmp_path):
    sim = Simulator(room(tmp_path, "    count: 1" + DISC))
    sim.reset(0)
    sim.movers.set_mover(0, 2.0, 3.0, -0.6, 0.0)
    sim.set_command(0.0, 0.0)
    contacts = 0
    for _ in range(60):
        sim.tick()
        contacts += sim.in_contact
    assert contacts == 1


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_mover_the_robot_comes_close_to_moves_off_instead_of_freezing(backend, monkeypatch, tmp_path):
    use_backend(backend, monkeypatch)
    sim = Simulator(room(tmp_path, "    count: 1\n    robot_gap: 0.3" + DISC))
    sim.reset(0)
    sim.pose = Pose2D(3.0, 3.0, 0.0)
    sim.movers.set_mover(0, 3.0 + 0.25 + 0.2 + 0.1, 3.0, -0.4, 0.0)  # 0.1 m from the footprint, closing in
    sim.set_command(0.0, 0.0)
    for _ in range(20):
        sim.tick()
        assert not sim.in_contact
    assert gap_to_robot(sim) > 0.3  # it turned and left the gap, the robot standing where it was
    # A mover moving past the robot inside the gap (its distance not shrinking) goes on past it.
    sim.movers.set_mover(0, 3.0, 3.0 + 0.25 + 0.2 + 0.1, 0.4, 0.0)
    sim.tick()
    assert sim.movers.shapes[0, 0] == pytest.approx(3.0 + 0.4 * sim.config.dt)


@pytest.mark.parametrize("world", ["test4_reactive", "crossing_reactive"])
def test_a_standing_robot_among_reactive_movers_is_never_hit(world):
    sim = Simulator(World.load(world), rng=np.random.default_rng(1))
    for seed in (20000, 20001, 20002):
        sim.reset(seed)
        sim.set_command(0.0, 0.0)
        for _ in range(900):  # 30 s of 30 Hz ticks, test4's 300 steps
            sim.tick()
            assert not sim.in_contact
    assert sim.movers.config.robot_gap == 0.3


def test_reactive_worlds_start_every_episode_as_their_blind_twins():
    for name in ("test4", "crossing"):
        blind = Simulator(World.load(name), rng=np.random.default_rng(5))
        seeing = Simulator(World.load(name + "_reactive"), rng=np.random.default_rng(5))
        for seed in (20000, 20001, None):
            assert blind.reset(seed) == seeing.reset(seed)


def test_robot_gap_must_be_positive(tmp_path):
    for bad in (0.0, -0.1):
        with pytest.raises(ValueError, match="robot_gap"):
            MoversConfig(count=1, robot_gap=bad)
    with pytest.raises(WorldFileError, match="robot_gap"):
        room(tmp_path, "    count: 1\n    robot_gap: 0")


def test_a_library_built_before_robot_gap_is_not_called_for_the_movers():
    """An older libdrl_nav_raycast.so (no drl_nav_movers_abi, or another version) takes fewer arguments: the
    movers then move with numpy instead of calling it wrongly."""
    from drl_nav.sim import _raycast_c

    class OldLibrary:
        drl_nav_movers_step = drl_nav_movers_steer = drl_nav_movers_overlap_disc = object()

    class OtherVersion(OldLibrary):
        @staticmethod
        def drl_nav_movers_abi():
            return _raycast_c.MOVERS_ABI - 1

    assert _raycast_c._movers_function(OldLibrary()) is None
    assert _raycast_c._movers_function(OtherVersion()) is None
