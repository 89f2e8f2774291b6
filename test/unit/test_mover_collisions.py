"""tools/mover_collisions.py: which test raised the contact flag, as the simulator decides it (not changed)."""
from __future__ import annotations

import importlib.util

from test_sim_movers import room

from drl_nav.sim import Simulator
from ros_fixtures import REPO_ROOT

spec = importlib.util.spec_from_file_location("mover_collisions", str(REPO_ROOT / "tools" / "mover_collisions.py"))
mover_collisions = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mover_collisions)


def probed(tmp_path, movers):
    sim = Simulator(room(tmp_path, movers))
    probe = mover_collisions.ContactProbe(sim)
    sim.reset(0)
    probe.arm()
    return sim, probe


def test_a_mover_from_behind_a_standing_robot(tmp_path):
    sim, probe = probed(tmp_path, "    count: 1\n    shape: disc\n    radius_range: [0.2, 0.2]\n    clearance: 0.0")
    sim.movers.set_mover(0, 0.5, 3.2, 0.6, 0.0)  # west of the robot at (1, 3), which faces east
    for _ in range(20):
        sim.step_control(0.0, 0.0)
    hit = probe.last
    assert hit["kind"] == "mover into robot" and hit["v"] == 0.0
    assert abs(hit["bearing_deg"]) > 150 and abs(hit["mover_speed"] - 0.6) < 1e-9  # before it turned back


def test_the_robot_driving_into_a_standing_box(tmp_path):
    sim, probe = probed(tmp_path, "    count: 1\n    shape: box\n    size_range: [0.4, 0.4]\n    clearance: 0.0")
    sim.movers.set_mover(0, 2.0, 3.0, 0.0, 0.0)
    assert any(sim.step_control(1.0, 0.0) for _ in range(10))
    assert probe.last["kind"] == "robot into mover" and abs(probe.last["bearing_deg"]) < 1e-6


def test_the_robot_driving_into_a_wall(tmp_path):
    sim, probe = probed(tmp_path, "    count: 1\n    shape: disc\n    radius_range: [0.2, 0.2]\n    clearance: 0.0")
    sim.movers.set_mover(0, 3.0, 5.0, 0.0, 0.0)
    sim.pose = type(sim.pose)(5.5, 1.0, 0.0)  # 0.25 m footprint, the east wall's face at x = 5.9
    assert any(sim.step_control(1.0, 0.0) for _ in range(10))
    assert probe.last["kind"] == "robot into wall"
