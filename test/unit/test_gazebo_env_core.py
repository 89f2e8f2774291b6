"""The gazebo_env core without a master: episodes, seeds, goals, resets, fed like the world node feeds it."""
from __future__ import annotations

import numpy as np
import pytest

from drl_nav.env import EnvConfig, NavEnv, action_to_velocity
from drl_nav.ros.env_core import IDLE, RUNNING, WAIT_RESET, EnvOutputs, GazeboEnvConfig, GazeboEnvCore
from drl_nav.sim import Simulator, World
from drl_nav.sim.types import Pose2D


def stamp_ns(seconds):
    """As ``rospy.Time.from_sec`` (the world node's stamps): whole seconds plus truncated nanoseconds."""
    secs = int(seconds)
    return secs * 1_000_000_000 + int((seconds - secs) * 1e9)


class Recorder(EnvOutputs):
    def __init__(self):
        self.states, self.results, self.starts, self.resets, self.warnings, self.infos = [], [], [], [], [], []

    def nav_state(self, data):
        self.states.append(data)

    def episode_result(self, data):
        self.results.append(data)

    def episode_started(self, data):
        self.starts.append(data)

    def request_reset(self, seed):
        self.resets.append(seed)

    def warn(self, key, message):
        self.warnings.append((key, message))

    def info(self, message):
        self.infos.append(message)


class FakeWorld:
    """What world_node does in lockstep, minus ROS: publish odom, contact, scan with one stamp."""

    def __init__(self, world, seed, core):
        self.sim = Simulator(world)
        self.core = core
        self.reset(seed)  # the world's own first episode, before the env listens

    def publish(self, touched, order="ocs"):
        stamp = stamp_ns(self.sim.time)
        for kind in order:
            if kind == "o":
                self.core.on_odom(stamp, self.sim.pose, self.sim.twist)
            elif kind == "c":
                self.core.on_contact(stamp, touched)
            else:
                self.core.on_scan(stamp, self.sim.scan())
        return stamp

    def reset(self, seed):
        episode = self.sim.reset(seed if seed >= 0 else None)
        self.core.on_goal(stamp_ns(self.sim.time), episode.goal)  # the latched /goal announcement
        return self.publish(False), episode.goal

    def answer_reset(self, seed):
        stamp, goal = self.reset(seed)
        self.core.on_reset(stamp, goal)

    def command(self, action):
        command = action_to_velocity(action, EnvConfig())
        self.publish(self.sim.step_control(command.v, command.omega), order="sco")


def make_core(max_steps=30, **params):
    recorder = Recorder()
    core = GazeboEnvCore(GazeboEnvConfig(**params), EnvConfig(), max_steps, recorder)
    return core, recorder


def run_lockstep(world, core, recorder, fake, actions, episodes):
    """Drive the core like an agent would: answer each running state, let the world answer resets."""
    core.start()
    while len(recorder.results) < episodes:
        if recorder.resets:
            fake.answer_reset(recorder.resets.pop(0))
            continue
        state = recorder.states[-1]
        assert state.outcome == "running"
        fake.command(actions(state.episode, state.step))


def test_lockstep_stream_matches_navenv_with_the_same_seed():
    world = World.load("train")
    core, recorder = make_core(max_steps=25, first_seed=5)
    fake = FakeWorld(world, 5, core)

    def actions(episode, step):
        return [0.6, 0.4] if episode % 2 else [-0.2, -0.7]

    run_lockstep(world, core, recorder, fake, actions, episodes=3)
    env = NavEnv(world, EnvConfig(max_steps=25), seed=5)
    expected = []
    for episode in (1, 2, 3):
        state, _ = env.reset()
        expected.append((episode, 0, state, 0.0, False, False, "running"))
        step = 0
        while True:
            state, reward, terminated, truncated, info = env.step(actions(episode, step))
            step += 1
            expected.append((episode, step, state, reward, terminated, truncated, info["outcome"]))
            if terminated or truncated:
                break
    got = [(s.episode, s.step, s.state, s.reward, s.terminated, s.truncated, s.outcome) for s in recorder.states]
    assert len(got) >= len(expected)
    for want, have in zip(expected, got):
        assert want[:2] == have[:2]
        np.testing.assert_allclose(have[2], want[2], atol=1e-6)
        assert want[3:] == have[3:]
    assert [r.seed for r in recorder.results] == [5, -1, -1]
    assert [r.steps for r in recorder.results] == [e[1] for e in expected if e[4] or e[5]]


def test_reset_seeds_follow_the_schedule():
    config = GazeboEnvConfig(first_seed=4)
    assert [config.seed_of_reset(n) for n in (1, 2, 3)] == [4, -1, -1]
    config = GazeboEnvConfig(first_seed=4, episode_seeds=[7, 8])
    assert [config.seed_of_reset(n) for n in (1, 2, 3)] == [7, 8, -1]


def test_the_reset_observation_may_arrive_after_the_answer():
    world = World.load("train")
    core, recorder = make_core()
    core.start()
    assert core.phase == WAIT_RESET and recorder.resets == [-1]
    sim = Simulator(world)
    episode = sim.reset(3)
    stamp = stamp_ns(sim.time)
    core.on_reset(stamp, episode.goal)
    assert recorder.states == []
    core.on_scan(stamp - 1, sim.scan())  # an older stamp never starts the episode
    core.on_odom(stamp - 1, sim.pose, sim.twist)
    core.on_contact(stamp - 1, False)
    assert recorder.states == []
    core.on_odom(stamp, sim.pose, sim.twist)
    core.on_contact(stamp, False)
    core.on_scan(stamp, sim.scan())
    assert [(s.episode, s.step, s.outcome) for s in recorder.states] == [(1, 0, "running")]
    assert recorder.states[0].distance_to_goal == pytest.approx(sim.distance_to_goal())


def test_world_goal_announcements_are_not_new_episodes():
    world = World.load("train")
    core, recorder = make_core(first_seed=1)
    fake = FakeWorld(world, 1, core)
    core.start()
    fake.answer_reset(recorder.resets.pop())
    # The world's announcement of the goal (same stamp as the reset) arrives late, and the old latched one.
    core.on_goal(recorder.states[-1].stamp, fake.sim.episode.goal)
    core.on_goal(1, (0.0, 0.0))
    assert len(recorder.starts) == 1 and core.phase == RUNNING


def test_a_goal_mid_episode_starts_a_new_episode_at_the_next_observation():
    world = World.load("train")
    core, recorder = make_core(first_seed=1)
    fake = FakeWorld(world, 1, core)
    core.start()
    fake.answer_reset(recorder.resets.pop())
    fake.command([0.0, 0.0])
    assert recorder.states[-1].step == 1
    core.on_goal(0, (5.0, 5.0))  # unstamped, as `rostopic pub` sends it
    assert len(recorder.states) == 2  # no extra state: the agent's command is still in flight
    fake.command([0.0, 0.0])
    state = recorder.states[-1]
    assert (state.episode, state.step, state.reward) == (2, 0, 0.0)
    pose = fake.sim.pose
    assert state.distance_to_goal == pytest.approx(np.hypot(5.0 - pose.x, 5.0 - pose.y))
    assert recorder.starts[-1].source == "goal" and recorder.results == []


def test_without_auto_reset_a_goal_starts_from_the_latest_observation():
    world = World.load("train")
    core, recorder = make_core(auto_reset=False, use_contact=False)
    core.start()
    sim = Simulator(world)
    sim.reset(2)
    for _ in range(3):
        stamp = stamp_ns(sim.time)
        core.on_scan(stamp, sim.scan())
        core.on_odom(stamp, sim.pose, sim.twist)
        sim.step_control(0.0, 0.0)
    assert core.phase == IDLE and recorder.states == [] and recorder.resets == []
    assert core.waiting_for.startswith("waiting for a goal")
    core.on_goal(0, (1.0, 1.0))
    assert [(s.episode, s.step) for s in recorder.states] == [(1, 0)]
    assert recorder.states[0].stamp == stamp
    # The episode ends (here: a step limit of 1) and the node waits for the next goal: no reset.
    core.config.max_episodes = 0
    core.tracker.max_steps = 1
    stamp = stamp_ns(sim.time)
    core.on_scan(stamp, sim.scan())
    core.on_odom(stamp, sim.pose, sim.twist)
    assert recorder.results[-1].outcome == "timeout" and core.phase == IDLE and recorder.resets == []


def test_an_odometry_jump_restarts_the_episode_toward_the_same_goal():
    world = World.load("train")
    core, recorder = make_core(first_seed=1)
    fake = FakeWorld(world, 1, core)
    core.start()
    fake.answer_reset(recorder.resets.pop())
    goal = fake.sim.episode.goal
    fake.sim.pose = Pose2D(fake.sim.pose.x + 1.5, fake.sim.pose.y, fake.sim.pose.yaw)  # teleported
    fake.command([-1.0, 0.0])
    assert recorder.warnings[-1][0] == "odom_jump"
    state = recorder.states[-1]
    assert (state.episode, state.step) == (2, 0) and recorder.starts[-1].goal == goal


def test_max_episodes_stops_resetting():
    world = World.load("train")
    core, recorder = make_core(max_steps=3, first_seed=1, max_episodes=2)
    fake = FakeWorld(world, 1, core)
    run_lockstep(world, core, recorder, fake, lambda episode, step: [-1.0, 0.0], episodes=2)
    assert recorder.resets == [] and core.phase == IDLE
    assert [r.outcome for r in recorder.results] == ["timeout", "timeout"]
    assert core.waiting_for is None


def test_realtime_ticks_give_one_state_per_control_period_with_contact_since_the_last():
    world = World.load("train")
    core, recorder = make_core(first_seed=1)
    core.start()
    sim = Simulator(world)
    episode = sim.reset(1)
    stamp = stamp_ns(sim.time)
    core.on_goal(stamp, episode.goal)
    core.on_odom(stamp, sim.pose, sim.twist)
    core.on_contact(stamp, False)
    core.on_scan(stamp, sim.scan())
    core.on_reset(stamp, episode.goal)  # the answer comes after the first observation
    for tick in range(1, 13):
        sim.tick()
        stamp = stamp_ns(sim.time)
        core.on_scan(stamp, sim.scan())
        core.on_contact(stamp, tick == 4)  # one tick of contact, between two states
        core.on_odom(stamp, sim.pose, sim.twist)
    steps = [(s.step, s.outcome) for s in recorder.states]
    assert steps[:3] == [(0, "running"), (1, "running"), (2, "collision")]
    gaps = [b.stamp - a.stamp for a, b in zip(recorder.states, recorder.states[1:])]
    assert all(abs(g - 100_000_000) <= 1 for g in gaps[:2])


def test_bad_inputs_warn_and_never_raise():
    world = World.load("train")
    core, recorder = make_core(first_seed=1)
    fake = FakeWorld(world, 1, core)
    core.start()
    fake.answer_reset(recorder.resets.pop())
    sim = fake.sim
    stamp = stamp_ns(sim.time + 0.1)
    core.on_odom(stamp, Pose2D(float("nan"), 0.0, 0.0), sim.twist)
    core.on_goal(0, (float("inf"), 1.0))
    narrow = sim.scan()
    narrow.ranges = narrow.ranges[:10]  # covers 9 degrees: cannot give 20 sectors over 180
    core.on_scan(stamp, narrow)
    keys = {key for key, _ in recorder.warnings}
    assert {"odom_not_finite", "goal_not_finite", "scan_geometry"} <= keys
    assert len(recorder.states) == 1


def test_with_a_global_path_the_stream_matches_navenv_steered_the_same_way():
    from drl_nav.env.global_path import GlobalPathConfig

    world = World.load("test3")  # corridors with a dead end: the route and the goal's bearing differ
    core, recorder = make_core(max_steps=20, first_seed=3, global_path=True)
    core.on_map(world.grid)  # as the latched /map arrives
    fake = FakeWorld(world, 3, core)

    def actions(episode, step):
        return [0.5, 0.3 if episode == 1 else -0.3]

    run_lockstep(world, core, recorder, fake, actions, episodes=2)
    guided = NavEnv(world, EnvConfig(max_steps=20), seed=3, global_path=GlobalPathConfig())
    plain = NavEnv(world, EnvConfig(max_steps=20), seed=3)
    expected, straight = [], []
    for episode in (1, 2):
        expected.append(guided.reset()[0])
        straight.append(plain.reset()[0])
        for step in range(20):
            expected.append(guided.step(actions(episode, step))[0])
            straight.append(plain.step(actions(episode, step))[0])
    got = [s.state for s in recorder.states][:len(expected)]
    np.testing.assert_allclose(np.array(got), np.array(expected), atol=1e-6)
    assert not np.allclose(np.array(got)[:, -3], np.array(straight)[:, -3])  # the goal angle is the waypoint's
    assert core.route is not None and core.route.goal == tuple(fake.sim.episode.goal)


def test_a_scan_only_global_path_needs_no_map_and_matches_navenv():
    from drl_nav.env.global_path import GlobalPathConfig

    world = World.load("test3")
    core, recorder = make_core(max_steps=30, first_seed=3, global_path=True,
                               global_path_config={"use_map": False})
    core.on_map(world.grid)  # a map is ignored: the route knows only what the laser has seen
    fake = FakeWorld(world, 3, core)
    run_lockstep(world, core, recorder, fake, lambda episode, step: [0.5, 0.2], episodes=1)
    assert recorder.warnings == []
    env = NavEnv(world, EnvConfig(max_steps=30), seed=3, global_path=GlobalPathConfig(use_map=False))
    expected = [env.reset()[0]] + [env.step([0.5, 0.2])[0] for _ in range(30)]
    got = [s.state for s in recorder.states][:len(expected)]
    np.testing.assert_allclose(np.array(got), np.array(expected), atol=1e-6)
    assert core.route is not None and core.route.marked.any()


def test_a_global_path_without_a_map_warns_and_steers_at_the_goal():
    world = World.load("train")
    core, recorder = make_core(max_steps=5, first_seed=1, global_path=True)
    fake = FakeWorld(world, 1, core)
    run_lockstep(world, core, recorder, fake, lambda episode, step: [0.0, 0.0], episodes=1)
    assert [key for key, _ in recorder.warnings] == ["no_map"]
    assert core.route is None
    env = NavEnv(world, EnvConfig(max_steps=5), seed=1)
    np.testing.assert_allclose(recorder.states[0].state, env.reset()[0], atol=1e-6)


def test_an_unknown_global_path_key_is_refused_with_the_keys():
    with pytest.raises(ValueError, match="lookahed.*lookahead"):
        GazeboEnvConfig(global_path=True, global_path_config={"lookahed": 3.0})


def test_the_planner_config_is_built_once_and_only_with_a_global_path():
    from drl_nav.env.global_path import GlobalPathConfig

    config = GazeboEnvConfig(global_path=True, global_path_config={"use_map": False, "lookahead": 1.5})
    assert config.planner == GlobalPathConfig(use_map=False, lookahead=1.5)
    assert config.planner is config.planner
    assert GazeboEnvConfig(global_path_config={"use_map": False}).planner is None


def test_a_new_map_mid_episode_replans_the_running_route():
    world = World.load("test3")
    core, recorder = make_core(max_steps=50, first_seed=3, global_path=True)
    core.on_map(world.grid)
    fake = FakeWorld(world, 3, core)
    core.start()
    fake.answer_reset(recorder.resets.pop(0))
    assert core.phase == RUNNING
    old = core.route
    before = old.waypoint(fake.sim.pose.x, fake.sim.pose.y)
    from drl_nav.sim.occupancy import OccupancyGrid

    values = world.grid.values.copy()
    row, col = world.grid.world_to_cell(*before)
    values[max(row - 12, 0):row + 12, max(col - 12, 0):col + 12] = 100  # a wall where the route ran
    closed = OccupancyGrid(values, world.grid.resolution, world.grid.origin)
    core.on_map(closed)  # as a SLAM node's next map arrives
    assert core.route is not old and core.route.goal == old.goal
    assert core.tracker.waypoint == core.route.guide
    assert core.route.waypoint(fake.sim.pose.x, fake.sim.pose.y) != before
