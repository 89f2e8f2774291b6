"""gazebo_env over a real roscore: env.launch (world + env) against NavEnv, realtime mode, goals, namespaces."""
from __future__ import annotations

import json
import sys
import time

import numpy as np
import pytest

from ros_fixtures import REPO_ROOT

pytestmark = pytest.mark.ros
PROBE = str(REPO_ROOT / "test" / "integration" / "probes" / "env_probe.py")
FAKE_ROBOT = str(REPO_ROOT / "test" / "integration" / "probes" / "env_fake_robot.py")

ROOM_YAML = """image: room.pgm
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
name: room
scenario:
  start: {start}
  goal: [4.0, 1.0]
  max_steps: 60
"""

# 5 x 5 m room with a 0.6 m block 1.25 m to the left of the start (1, 1) facing +x; the goal is 3 m ahead.
TURN_LEFT_INTO_BLOCK = [[-1.0, 1.0]] * 16 + [[1.0, 0.0]]  # v 0, omega 1 for 1.6 s, then full speed: collision
STRAIGHT_TO_GOAL = [[1.0, 0.0]]  # 1 m/s for 3 m: goal
SPIN_IN_PLACE = [[-1.0, -0.5]]  # until the step limit: timeout
SCRIPTS = [TURN_LEFT_INTO_BLOCK, STRAIGHT_TO_GOAL, SPIN_IN_PLACE]


def room_world(folder, start=(1.0, 1.0, 0.0)):
    """The room as a map_server world (YAML + PGM) in ``folder``; returns the YAML path."""
    import cv2

    image = np.full((100, 100), 254, dtype=np.uint8)  # 0.05 m cells, row 0 at the top (y = 5 m)
    image[:3, :] = image[-3:, :] = 0
    image[:, :3] = image[:, -3:] = 0
    image[38:50, 14:26] = 0  # x 0.7..1.3 m, y 2.5..3.1 m
    cv2.imwrite(str(folder / "room.pgm"), image)
    path = folder / "room.yaml"
    path.write_text(ROOM_YAML.format(start=list(start)))
    return str(path)


def probe(roscore, *args, timeout=90.0):
    result = roscore.run([sys.executable, PROBE] + [str(a) for a in args], timeout=timeout, check=False)
    assert result.returncode == 0, result.stderr[-3000:] + roscore.logs()
    return json.loads(result.stdout.strip().splitlines()[-1])


def run_script(roscore, tmp_path, scripts, episodes, after=0.5, prefix="/r1"):
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps({"actions": scripts, "episodes": episodes, "after": after}))
    return probe(roscore, "script", spec, "--prefix", prefix)


def navenv_transitions(env, scripts, seeds):
    """NavEnv driven as the probe drives gazebo_env: rows (episode, step, state, reward, terminated, truncated,
    outcome) and per episode (outcome, steps, return, path length)."""
    rows, results = [], []
    for index, seed in enumerate(seeds):
        episode = index + 1
        script = scripts[min(episode, len(scripts)) - 1]
        state, info = env.reset(seed=seed)
        rows.append((episode, 0, state, 0.0, False, False, "running"))
        step = 0
        while True:
            state, reward, terminated, truncated, info = env.step(script[min(step, len(script) - 1)])
            step += 1
            rows.append((episode, step, state, reward, terminated, truncated, info["outcome"]))
            if terminated or truncated:
                results.append((info["outcome"], step, info["episode_return"], info["path_length"]))
                break
    return rows, results


def assert_same_transitions(seen, rows, results):
    states = [s for s in seen["states"] if s[0] <= len(results)]
    assert len(states) == len(rows), (len(states), len(rows))
    for (episode, step, state, reward, terminated, truncated, outcome), got in zip(rows, states):
        where = "episode %d step %d" % (episode, step)
        assert got[:2] == [episode, step], where
        np.testing.assert_allclose(np.array(got[2]), state, atol=1e-5, rtol=0, err_msg=where)
        assert got[3] == np.float32(reward), where
        assert got[4:7] == [terminated, truncated, outcome], where
    assert len(seen["results"]) == len(results)
    for (outcome, steps, episode_return, path_length), got in zip(results, seen["results"]):
        assert (got["outcome"], got["steps"]) == (outcome, steps)
        assert got["episode_return"] == pytest.approx(episode_return, abs=1e-4)
        assert got["path_length"] == pytest.approx(path_length, abs=1e-4)
        assert got["terminated"] == (outcome != "timeout") and got["truncated"] == (outcome == "timeout")


def test_lockstep_matches_navenv_through_collision_goal_and_timeout(roscore, tmp_path):
    from drl_nav.env import NavEnv

    world = room_world(tmp_path)
    noise = {"noise_std": 0.02, "dropout": 0.05}  # the world's RNG draws must line up too
    roscore.launch("env.launch", dict(world=world, mode="lockstep", seed=4, max_steps=40, **noise))
    seen = run_script(roscore, tmp_path, SCRIPTS, episodes=3)
    env = NavEnv.from_world(world, seed=4, max_steps=40, **noise)
    rows, results = navenv_transitions(env, SCRIPTS, seeds=[None, None, None])
    assert [r[0] for r in results] == ["collision", "goal", "timeout"]
    assert_same_transitions(seen, rows, results)
    assert [r["seed"] for r in seen["results"]] == [4, -1, -1]
    first = seen["results"][0]
    assert first["start"] == pytest.approx([1.0, 1.0, 0.0]) and first["goal"] == pytest.approx([4.0, 1.0])
    assert first["sim_duration"] == pytest.approx(0.1 * first["steps"], abs=1e-6)
    # After the last episode the env reset the world: step 0 of episode 4 followed (and waits for its action).
    assert [s[:2] for s in seen["states"] if s[0] == 4] == [[4, 0]]


def test_seeded_episodes_match_navenv_in_the_train_world(roscore, tmp_path):
    from drl_nav.env import NavEnv

    seeds = [11, 22, 33]
    roscore.launch("env.launch", dict(world="train", seed=0, episode_seeds=json.dumps(seeds), max_episodes=3,
                                      max_steps=25))
    scripts = [[[0.4, 0.3]], [[0.9, -0.2]], [[-0.5, 1.0]]]
    seen = run_script(roscore, tmp_path, scripts, episodes=3, after=1.0)
    rows, results = navenv_transitions(NavEnv.from_world("train", max_steps=25), scripts, seeds=seeds)
    assert_same_transitions(seen, rows, results)
    assert [r["seed"] for r in seen["results"]] == seeds
    assert max(s[0] for s in seen["states"]) == 3  # max_episodes: no fourth reset


def test_realtime_mode_gives_one_state_per_control_period(roscore, tmp_path):
    world = room_world(tmp_path, start=(1.0, 3.8, 0.0))  # facing the right wall, 3.6 m away, at 1 m/s
    launch = roscore.launch("env.launch", dict(world=world, mode="realtime", real_time_factor=2.0, seed=1))
    seen = probe(roscore, "listen", 3.0, "--action", 1.0, 0.0)
    states = seen["states"]
    assert len(states) > 20, launch.output()[-3000:]
    for a, b in zip(states, states[1:]):
        if b[0] == a[0]:  # within one episode: consecutive steps, 0.1 s of sim time apart
            assert b[1] == a[1] + 1
            assert b[8] - a[8] == pytest.approx(0.1, abs=2e-3)
    span = states[-1][8] - states[0][8]
    assert len(states) / span == pytest.approx(10.0, rel=0.15)
    # Driving into the wall ends the episode as a collision; the env resets and goes on.
    assert "collision" in [s[6] for s in states], [s[:2] + s[6:7] for s in states]
    assert max(s[0] for s in states) >= 2


def test_a_goal_on_move_base_simple_goal_starts_an_episode_toward_it(roscore, tmp_path):
    world = room_world(tmp_path)
    roscore.launch("env.launch", dict(world=world, mode="lockstep", seed=1))
    roscore.wait_for_topic("/r1/nav_state")
    seen = probe(roscore, "goal", 2.0, 4.0, "/move_base_simple/goal")
    first, last = seen["states"][0], seen["states"][-1]
    assert first[:2] == [1, 0] and first[7] == pytest.approx(3.0, abs=1e-5)  # start (1, 1), world goal (4, 1)
    assert last[:2] == [2, 0] and last[6] == "running" and last[3] == 0.0
    assert last[7] == pytest.approx(np.hypot(2.0 - 1.0, 4.0 - 1.0), abs=1e-4)  # robot still at (1, 1)
    marker = roscore.echo_once("/r1/goal_marker")
    assert marker["header"]["frame_id"] == "map" and marker["pose"]["position"]["x"] == pytest.approx(2.0)
    path = roscore.echo_once("/r1/path")  # latched: the new episode's path, its start so far
    assert path["header"]["frame_id"] == "map" and len(path["poses"]) == 1
    assert path["poses"][0]["pose"]["position"]["x"] == pytest.approx(1.0)


def test_runs_under_a_namespace_with_remapped_topics(roscore, tmp_path):
    world = room_world(tmp_path)
    wrapper = tmp_path / "sim1.launch"
    wrapper.write_text("""<launch>
  <group ns="sim1">
    <remap from="scan" to="laser/scan"/>
    <include file="$(find drl_nav)/launch/env.launch">
      <arg name="world" value="%s"/>
      <arg name="seed" value="4"/>
      <arg name="max_steps" value="40"/>
    </include>
  </group>
</launch>
""" % world)
    roscore.launch(str(wrapper))
    # The node advertises its topics one after another: wait for each, then check that nothing leaked.
    for topic in ("/sim1/laser/scan", "/sim1/r1/nav_state", "/sim1/r1/episode_result", "/sim1/r1/path"):
        roscore.wait_for_topic(topic)
    topics = dict(roscore.master.getPublishedTopics(""))
    assert "/scan" not in topics and "/sim1/scan" not in topics
    seen = run_script(roscore, tmp_path, [STRAIGHT_TO_GOAL], episodes=1, prefix="/sim1/r1")
    assert seen["results"][0]["outcome"] == "goal" and seen["results"][0]["steps"] == 30


def test_a_robot_with_only_scan_and_odom_and_bad_input(roscore, tmp_path):
    """No world, no contact, no reset service: goals from rviz, laser collisions; bad messages only warn."""
    env = roscore.launch("gazebo_env", {"auto_reset": False, "use_contact": False, "sync_tolerance": 0.02,
                                        "env/laser_collision_range": 0.3, "warn_period": 0.5})
    roscore.wait_for_node("/gazebo_env")
    result = roscore.run([sys.executable, FAKE_ROBOT], timeout=90, check=False)
    assert result.returncode == 0, result.stderr[-3000:] + roscore.logs()
    seen = json.loads(result.stdout.strip().splitlines()[-1])
    assert env.is_running()
    states = seen["states"]
    assert states[0][:2] == [1, 0] and states[0][7] == pytest.approx(2.0, abs=1e-3)
    assert states[-1][6] == "collision" and states[-1][4] is True  # the wall came within 0.3 m
    steps = [s[1] for s in states if s[0] == states[-1][0]]
    assert steps == list(range(len(steps)))
    assert [r["outcome"] for r in seen["results"]][-1] == "collision"
    time.sleep(0.5)
    log = env.output()
    for warning in ("waiting for a goal", "no finite range", "beam count changed", "odometry jumped",
                    "dropped stale"):
        assert warning in log, log[-4000:]
    assert "Traceback" not in log


def test_unknown_param_suggests_the_nearest_key(roscore):
    node = roscore.launch("gazebo_env", {"auto_resett": False})
    assert node.wait(timeout=30) != 0
    assert "did you mean 'auto_reset'" in node.output()
