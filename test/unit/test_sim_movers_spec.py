"""Moving obstacles against their spec, at its edges: seeding under older numpy, a patrol mover
blocked as it lands on a waypoint, a scripted mover faster than its speed range, and the
placement errors."""
from __future__ import annotations

import numpy as np
import pytest
from test_sim_movers import room

from drl_nav.sim import ResetError, Simulator, World, _raycast_c
from drl_nav.sim.types import Pose2D

BACKENDS = ["compiled", "numpy"]


def use_backend(backend, monkeypatch):
    """Select the movers' compiled or numpy step (skips where the library is not built)."""
    if backend == "numpy":
        monkeypatch.setenv(_raycast_c.PURE_PYTHON_ENV, "1")
        return
    monkeypatch.delenv(_raycast_c.PURE_PYTHON_ENV, raising=False)
    if _raycast_c.movers_functions() is None:
        pytest.skip("libdrl_nav_raycast.so with drl_nav_movers_step not built (make setup)")


class _BitGeneratorBefore125:
    """A bit generator as numpy < 1.25 (Python 3.8's, ROS Noetic's) shows it: no public ``seed_seq``."""

    def __init__(self, inner):
        self._inner = inner

    def __getattr__(self, name):
        if name == "seed_seq":
            raise AttributeError(name)
        return getattr(self._inner, name)


class _GeneratorBefore125:
    """``np.random.default_rng(seed)`` with the bit generator of numpy < 1.25."""

    def __init__(self, seed):
        self._inner = np.random.default_rng(seed)
        self.bit_generator = _BitGeneratorBefore125(self._inner.bit_generator)

    def __getattr__(self, name):
        return getattr(self._inner, name)


def test_movers_of_an_unseeded_reset_follow_the_simulators_seed_under_numpy_before_1_25():
    world = World.load("test4")
    seeded = Simulator(world, rng=np.random.default_rng(7)).reset(31).movers
    old_numpy = [Simulator(world, rng=_GeneratorBefore125(31)).reset().movers for _ in range(2)]
    assert old_numpy[0] == old_numpy[1] == seeded


def _disc_mover_room(backend, monkeypatch, tmp_path, movers, speed):
    """A reset simulator of the test room with discs of 0.2 m at ``speed`` m/s and the ``movers`` keys given."""
    use_backend(backend, monkeypatch)
    movers += ("\n    shape: disc\n    radius_range: [0.2, 0.2]\n    speed_range: [%g, %g]\n    clearance: 0.0"
               % (speed, speed))
    sim = Simulator(room(tmp_path, movers))
    sim.reset(0)
    return sim


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_patrol_mover_blocked_as_it_lands_on_its_waypoint_turns_back(backend, monkeypatch, tmp_path):
    sim = _disc_mover_room(backend, monkeypatch, tmp_path, "    count: 1\n    motion: patrol", 0.5)
    mover = sim.movers
    first, second = mover.routes[0]
    along = (second - first) / np.hypot(*(second - first))
    x, y = second - 0.01 * along  # one tick short of its waypoint
    mover.set_mover(0, x, y, *(0.5 * along))
    # A standing robot that the landing move (not the mover where it is) would overlap.
    robot = second + (0.2 + sim.config.robot.radius - 0.002) * along
    sim.pose = Pose2D(float(robot[0]), float(robot[1]), 0.0)
    sim.set_command(0.0, 0.0)
    contacts = 0
    for _ in range(30):
        sim.tick()
        contacts += sim.in_contact
    assert contacts == 1  # it ran into the robot once, then left, instead of trying again every tick
    np.testing.assert_array_equal(mover._targets[0], first)
    assert np.hypot(*(mover.shapes[0, :2] - second)) > 0.4


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_scripted_mover_faster_than_its_speed_range_stops_short_of_the_robot(backend, monkeypatch, tmp_path):
    sim = _disc_mover_room(backend, monkeypatch, tmp_path, "    count: 2", 0.1)
    sim.pose = Pose2D(3.0, 1.5, 0.0)  # away from the start's keep-out disc: only the robot can stop it
    sim.set_command(0.0, 0.0)
    sim.movers.set_mover(0, 3.0, 4.5, 0.0, -3.0)  # 3 m/s, at the robot
    sim.movers.set_mover(1, 5.0, 5.0, 0.0, 0.0)
    contact = False
    for _ in range(40):
        sim.tick()
        contact = contact or sim.in_contact
        assert not sim.movers.overlaps_disc(sim.pose.x, sim.pose.y, sim.config.robot.radius)
    assert contact and sim.movers.shapes[0, 1] > 1.5


@pytest.mark.parametrize("movers, message", [
    ("    count: 1\n    region: [2.0, 2.0, 2.2, 2.2]", "every shape drawn was wider or taller than movers.region"),
    ("    count: 1\n    motion: patrol\n    region: [2.0, 2.0, 2.8, 2.8]", "no route from it .* at least 1 m"),
    ("    count: 60", "of 60 in 300 tries: none was clear of the map, the start, the goal and the other movers"),
])
def test_movers_that_cannot_be_placed_fail_with_the_reason(movers, message, tmp_path):
    with pytest.raises(ResetError, match=message):
        Simulator(room(tmp_path, movers)).reset(0)
