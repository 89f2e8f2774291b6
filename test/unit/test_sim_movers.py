"""Moving obstacles: placement, motion models, collisions, the laser's view of them, seeding, and
that a world without them runs bit for bit as before they existed."""
from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pytest
from static_reference import REFERENCE_PATH, record_static_run

from drl_nav.config import ConfigError
from drl_nav.sim import RayCaster, ResetError, SimConfig, Simulator, World, WorldFileError, _raycast_c
from drl_nav.sim.mover_config import MoversConfig
from drl_nav.sim.movers import _pair_hits
from drl_nav.sim.raycast import cast_shapes_numpy

ROOM = """image: room.pgm
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
scenario:
  start: [1.0, 3.0, 0.0]
  goal: [5.0, 3.0]
  max_steps: 100
  movers:
{movers}
"""


def room(folder, movers="    count: 1", name="room"):
    """A 6 x 6 m room with 0.1 m walls and nothing in it but its movers."""
    pixels = np.full((120, 120), 254, np.uint8)
    pixels[:2, :] = pixels[-2:, :] = 0
    pixels[:, :2] = pixels[:, -2:] = 0
    cv2.imwrite(str(folder / "room.pgm"), pixels)
    path = folder / ("%s.yaml" % name)
    path.write_text(ROOM.format(movers=movers))
    return World.load(str(path))


def no_overlaps(sim):
    """Movers clear of each other, the map, their region, the keep-out discs and the robot."""
    movers = sim.movers
    sh = movers.shapes
    pairs = _pair_hits(sh[:, :2], sh[:, 2:4], sh[:, 4], sh[:, :2], sh[:, 2:4], sh[:, 4])
    np.fill_diagonal(pairs, False)
    assert not pairs.any()
    assert not any(movers.static.hits(*row) for row in sh)
    assert not movers.overlaps_disc(sim.pose.x, sim.pose.y, sim.config.robot.radius)
    xmin, ymin, xmax, ymax = movers.region
    ext = sh[:, 2:4] + sh[:, 4:5]
    assert (sh[:, 0] - ext[:, 0] >= xmin).all() and (sh[:, 0] + ext[:, 0] <= xmax).all()
    assert (sh[:, 1] - ext[:, 1] >= ymin).all() and (sh[:, 1] + ext[:, 1] <= ymax).all()
    for x, y, reach in movers._discs[:-1]:
        assert not movers.overlaps_disc(x, y, reach)


# ---------------------------------------------------------------------- static worlds unchanged
def test_a_world_without_movers_runs_bit_for_bit_as_recorded_before_movers():
    with open(REFERENCE_PATH) as handle:
        reference = json.load(handle)
    now = json.loads(json.dumps(record_static_run()))
    compiled = Simulator(World.load("test1"))._caster.backend == "c"  # the reference was recorded with C
    for old, new in zip(reference["episodes"], now["episodes"]):
        for key in ("seed", "start", "goal", "boxes", "poses", "contacts"):
            assert new[key] == old[key], key
        if compiled:
            assert new["scan_sha256_16"] == old["scan_sha256_16"]
        np.testing.assert_allclose(new["finite_range_sums"], old["finite_range_sums"], rtol=0, atol=1e-3)


def test_movers_leave_starts_goals_and_boxes_of_the_same_seed_unchanged():
    static = Simulator(World.load("test1"), rng=np.random.default_rng(5))
    moving = Simulator(World.load("test4"), rng=np.random.default_rng(5))
    for seed in (20000, 20001, None, 20002):
        a, b = static.reset(seed), moving.reset(seed)
        assert (a.start, a.goal, a.boxes) == (b.start, b.goal, b.boxes)
        assert len(b.movers) == 5 and not a.movers


# ---------------------------------------------------------------------- seeding
def test_movers_are_deterministic_per_seed_and_a_seeded_reset_equals_a_fresh_simulator():
    def run(sim, seed):
        sim.reset(seed)
        sim.set_command(0.4, 0.2)
        track = []
        for _ in range(150):
            sim.tick()
            track.append(sim.movers.positions)
        return np.array(track)

    world = World.load("test4")
    a = run(Simulator(world, rng=np.random.default_rng(0)), 31)
    b = run(Simulator(world, rng=np.random.default_rng(99)), 31)
    np.testing.assert_array_equal(a, b)
    fresh = Simulator(world, rng=np.random.default_rng(31))
    fresh.reset()
    seeded = Simulator(world, rng=np.random.default_rng(7))
    seeded.reset(31)
    assert fresh.episode.movers == seeded.episode.movers
    assert not np.array_equal(a, run(Simulator(world), 32))


# ---------------------------------------------------------------------- motion
@pytest.mark.parametrize("world", ["test4", "crossing", "train_movers"])
def test_movers_never_overlap_anything_and_keep_moving(world):
    sim = Simulator(World.load(world), rng=np.random.default_rng(1))
    sim.reset(3)
    start = sim.movers.positions
    sim.set_command(0.0, 0.0)  # a standing robot: movers come to it
    travelled = np.zeros(sim.movers.count)
    last = start
    for k in range(900):
        sim.tick()
        now = sim.movers.positions
        travelled += np.hypot(*(now - last).T)
        last = now
        if k % 30 == 0:
            no_overlaps(sim)
    no_overlaps(sim)
    assert (travelled > 1.0).all()  # 30 s at >= 0.1 m/s, less the ticks spent turning


def test_bounce_reflects_off_a_wall_and_keeps_its_speed(tmp_path):
    sim = Simulator(room(tmp_path, "    count: 1\n    shape: disc\n    motion: bounce\n    radius_range: [0.2, 0.2]"))
    sim.reset(0)
    sim.movers.set_mover(0, 3.0, 5.0, 0.0, 0.5)  # heading for the top wall's face at y = 5.9
    ys = []
    for _ in range(150):
        sim.tick()
        ys.append(sim.movers.shapes[0, 1])
    assert max(ys) <= 5.9 - 0.2 + 1e-9 and max(ys) > 5.9 - 0.2 - 0.02
    assert ys[-1] < max(ys) and sim.movers.velocity[0, 1] == pytest.approx(-0.5)
    assert sim.movers.velocity[0, 0] == 0.0


def test_patrol_goes_back_and_forth_between_its_waypoints(tmp_path):
    movers = "    count: 1\n    motion: patrol\n    speed_range: [0.6, 0.6]\n    region: [2.0, 0.5, 4.0, 5.5]"
    sim = Simulator(room(tmp_path, movers))
    sim.reset(2)
    route = sim.movers.routes[0]
    assert route.shape == (2, 2) and np.hypot(*(route[1] - route[0])) >= 1.0
    visits = []
    for _ in range(int(4 * np.hypot(*(route[1] - route[0])) / 0.6 * 30) + 60):
        sim.tick()
        for j, point in enumerate(route):
            if np.allclose(sim.movers.shapes[0, :2], point, atol=1e-9) and (not visits or visits[-1] != j):
                visits.append(j)
    assert visits[:4] == [1, 0, 1, 0]


def test_patrol_loop_visits_its_waypoints_in_order(tmp_path):
    movers = ("    count: 1\n    motion: patrol\n    patrol_points: 3\n    patrol_loop: true\n"
              "    speed_range: [0.8, 0.8]\n    region: [2.0, 0.5, 4.5, 5.5]")
    sim = Simulator(room(tmp_path, movers))
    sim.reset(4)
    route = sim.movers.routes[0]
    assert route.shape == (3, 2)
    visits = []
    for _ in range(1500):
        sim.tick()
        for j, point in enumerate(route):
            if np.allclose(sim.movers.shapes[0, :2], point, atol=1e-9) and (not visits or visits[-1] != j):
                visits.append(j)
    assert visits[:4] == [1, 2, 0, 1]


def test_random_walk_keeps_its_speed_and_turn_rate_bounds(tmp_path):
    movers = ("    count: 3\n    motion: random_walk\n    speed_range: [0.2, 0.5]\n    turn_rate_max: 0.8\n"
              "    shape: disc\n    radius_range: [0.15, 0.15]")
    sim = Simulator(room(tmp_path, movers))
    sim.reset(1)
    headings = []
    for _ in range(600):
        sim.tick()
        speed = np.hypot(*sim.movers.velocity.T)
        assert (speed >= 0.2 - 1e-9).all() and (speed <= 0.5 + 1e-9).all()
        assert (np.abs(sim.movers._turn_rate) <= 0.8 + 1e-12).all()
        headings.append(np.arctan2(sim.movers.velocity[:, 1], sim.movers.velocity[:, 0]))
    assert np.std(np.unwrap(np.array(headings), axis=0), axis=0).min() > 0.1  # they do turn


# ---------------------------------------------------------------------- collisions
def test_a_mover_running_into_a_standing_robot_is_a_contact(tmp_path):
    sim = Simulator(room(tmp_path, "    count: 1\n    shape: disc\n    radius_range: [0.2, 0.2]\n    clearance: 0.0"))
    sim.reset(0)
    sim.movers.set_mover(0, 2.0, 3.0, -0.6, 0.0)  # from the east, towards the robot at (1, 3)
    sim.set_command(0.0, 0.0)
    contacts = []
    for _ in range(60):
        sim.tick()
        contacts.append(sim.in_contact)
    assert any(contacts) and sim.pose.x == 1.0  # the robot never moved
    gap = sim.movers.shapes[0, 0] - 0.2 - (1.0 + 0.25)
    assert gap >= 0.0 and sim.movers.velocity[0, 0] > 0.0  # stopped short of it, and turned back
    assert sim.step_control(0.0, 0.0) in (False, True)


def test_a_robot_driving_into_a_mover_stalls_with_contact(tmp_path):
    sim = Simulator(room(tmp_path, "    count: 1\n    shape: box\n    size_range: [0.4, 0.4]\n    clearance: 0.0"))
    sim.reset(0)
    sim.movers.set_mover(0, 2.0, 3.0, 0.0, 0.0)  # a standing box, face at x = 1.8
    assert sim.footprint_collides(1.5501, 3.0) and not sim.footprint_collides(1.5499, 3.0)
    touched = any(sim.step_control(1.0, 0.0) for _ in range(10))
    assert touched and sim.pose.x <= 1.55 and sim.twist.v == 0.0


# ---------------------------------------------------------------------- the laser
def test_the_laser_sees_a_disc_and_a_box_exactly(tmp_path):
    sim = Simulator(room(tmp_path, "    count: 2\n    clearance: 0.0"))
    sim.reset(0)
    sim.movers.shapes[0] = (3.0, 3.0, 0.0, 0.0, 0.3)  # a disc ahead of the robot at (1, 3), facing +x
    sim.movers.shapes[1] = (1.0, 4.5, 0.25, 0.2, 0.0)  # a box to its left
    ranges = sim.scan().ranges
    angles = sim.beam_angles

    def disc_range(angle):  # nearer root of |p + t d - c| = r, p - c = (-2, 0)
        b = -2.0 * math.cos(angle)
        return -b - math.sqrt(b * b - (4.0 - 0.09))

    ahead = np.flatnonzero(np.abs(angles) < 0.1)
    assert ahead.size > 5
    for k in ahead:
        assert ranges[k] == pytest.approx(disc_range(angles[k]), abs=1e-5)
    left = int(np.argmin(np.abs(angles - math.pi / 2)))
    assert ranges[left] == pytest.approx((4.5 - 0.2 - 3.0) / math.sin(angles[left]), abs=1e-5)


def test_compiled_and_numpy_ray_casting_against_shapes_agree(monkeypatch):
    monkeypatch.delenv(_raycast_c.PURE_PYTHON_ENV, raising=False)
    compiled = _raycast_c.cast_shapes_function()
    if compiled is None:
        pytest.skip("libdrl_nav_raycast.so with drl_nav_cast_shapes not built (make setup)")
    rng = np.random.default_rng(0)
    caster = RayCaster(np.zeros((10, 10), bool), 0.1, beam_angles=np.linspace(-math.pi, math.pi, 360, endpoint=False),
                       max_range=6.0)
    assert caster.shapes_backend == "c"
    hits = 0
    for _ in range(200):
        n = int(rng.integers(1, 12))
        discs = rng.random(n) < 0.5
        shapes = np.zeros((n, 5))
        shapes[:, :2] = rng.uniform(-5, 5, (n, 2))
        shapes[:, 2:4] = np.where(discs[:, None], 0.0, rng.uniform(0.05, 0.8, (n, 2)))
        shapes[:, 4] = np.where(discs, rng.uniform(0.05, 0.8, n), 0.0)
        x, y, heading = (float(v) for v in rng.uniform(-3, 3, 3))
        start = np.where(rng.random(360) < 0.3, rng.uniform(0, 6, 360), np.inf)
        got = caster.cast_shapes(x, y, heading, shapes, start.copy())
        want = cast_shapes_numpy(x, y, heading, caster._cos, caster._sin, shapes, 6.0, start.copy())
        np.testing.assert_array_equal(got, want)
        hits += int((got < start).sum())
    assert hits > 5000
    # Axis-parallel beams along a box's face and a sensor inside a shape.
    box = np.array([[2.0, 0.0, 0.5, 0.5, 0.0], [0.0, 3.0, 0.0, 0.0, 1.0]])
    for x, y in ((0.0, 0.5), (0.0, 0.0), (2.0, 0.0), (0.0, 3.0)):
        got = caster.cast_shapes(x, y, 0.0, box, np.full(360, np.inf))
        want = cast_shapes_numpy(x, y, 0.0, caster._cos, caster._sin, box, 6.0, np.full(360, np.inf))
        np.testing.assert_array_equal(got, want)
    inside = caster.cast_shapes(2.0, 0.0, 0.0, box, np.full(360, np.inf))
    assert (inside == 0.0).all()


def test_scans_with_movers_keep_the_rep117_conventions_and_the_noise_model(tmp_path):
    from drl_nav.sim import LaserConfig

    world = room(tmp_path, "    count: 4")
    config = SimConfig(laser=LaserConfig(noise_std=0.02, dropout=0.05))
    a, b = Simulator(world, config), Simulator(world, config)
    a.reset(8)
    b.reset(8)
    for _ in range(5):
        a.tick()
        b.tick()
    ranges = a.scan().ranges
    np.testing.assert_array_equal(ranges, b.scan().ranges)
    assert np.isnan(ranges).any() and (ranges[np.isfinite(ranges)] <= 10.0).all()


# ---------------------------------------------------------------------- scenario
def test_the_movers_section_is_typed_and_checked(tmp_path):
    with pytest.raises(WorldFileError, match="did you mean 'speed_range'"):
        room(tmp_path, "    count: 2\n    speed_rage: [0.1, 0.2]")
    with pytest.raises(WorldFileError, match="motion must be one of"):
        room(tmp_path, "    count: 2\n    motion: teleport")
    with pytest.raises((ValueError, ConfigError)):
        MoversConfig(speed_range=(0.5, 0.1))
    assert World.load("test4").scenario.movers.count == 5
    assert World.load("test1").scenario.movers.count == 0


def test_movers_that_cannot_be_placed_fail_the_reset_with_the_world_name(tmp_path):
    crowd = "    count: 40\n    shape: disc\n    radius_range: [0.4, 0.4]\n    region: [2.0, 2.0, 4.0, 4.0]"
    world = room(tmp_path, crowd)
    with pytest.raises(ResetError, match="room"):
        Simulator(world).reset(0)


@pytest.mark.parametrize("world", ["test4", "crossing", "test4_reactive", "crossing_reactive"])
def test_compiled_and_numpy_movers_move_alike_bit_for_bit(world, monkeypatch):
    monkeypatch.delenv(_raycast_c.PURE_PYTHON_ENV, raising=False)
    if _raycast_c.movers_functions() is None:
        pytest.skip("libdrl_nav_raycast.so with drl_nav_movers_step not built (make setup)")

    def run(pure):
        if pure:
            monkeypatch.setenv(_raycast_c.PURE_PYTHON_ENV, "1")
        else:
            monkeypatch.delenv(_raycast_c.PURE_PYTHON_ENV, raising=False)
        sim = Simulator(World.load(world), rng=np.random.default_rng(3))
        sim.reset(7)
        assert (sim.movers._step_c is None) == pure
        sim.set_command(0.5, 0.4)
        shapes, velocities, contacts = [], [], []
        for k in range(600):
            sim.tick()
            if sim.in_contact and k % 50 == 0:
                sim.set_command(0.5, -0.4)
            shapes.append(sim.movers.shapes.copy())
            velocities.append(sim.movers.velocity.copy())
            contacts.append(sim.in_contact)
        return np.array(shapes), np.array(velocities), contacts

    compiled, numpy_path = run(False), run(True)
    np.testing.assert_array_equal(compiled[0], numpy_path[0])
    np.testing.assert_array_equal(compiled[1], numpy_path[1])
    assert compiled[2] == numpy_path[2]


def test_a_fixed_start_and_goal_world_with_movers_gets_the_random_world_protocol(tmp_path):
    from drl_nav.eval.episodes.protocol import episode_plan, is_fixed_world

    world = room(tmp_path, "    count: 2")  # fixed start and goal, no boxes, but movers
    assert not is_fixed_world(world)
    plan = episode_plan(world, episodes=5)
    assert [spec.seed for spec in plan] == [plan[0].seed + i for i in range(5)] and all(s.nominal for s in plan)
