"""Episode bags of a world with movers hold their markers and ground truth, with ROS's md5sums."""
from __future__ import annotations

import numpy as np
import pytest

from drl_nav.baselines.dwa import DWAPolicy
from drl_nav.eval.episodes.protocol import episode_plan
from drl_nav.eval.episodes.runner import WorldEnvs, run_episode
from drl_nav.eval.outputs.bags import bag_path, read_bag_messages, read_bag_summary
from drl_nav.sim.world import World

pytest.importorskip("rosbags")

STEPS = 8
# visualization_msgs/MarkerArray of noetic; drl_nav/MoverArray as genmsg computes it from msg/ (drl_nav.msg).
MARKER_ARRAY_MD5 = "d155b9ce5188fbaf89745847fd5882d7"


def test_a_test4_bag_holds_every_mover_at_every_step(tmp_path):
    world = World.load("test4")
    spec = episode_plan(world, episodes=1, seed=5)[0]
    path = bag_path(str(tmp_path), "dwa", "test4", spec.index)
    record = run_episode(WorldEnvs(world, max_steps=STEPS), DWAPolicy(), spec, bag_path=path)
    summary = read_bag_summary(path)["topics"]
    observations = summary["/scan"]["count"]
    assert observations == record.steps + 1
    assert summary["/movers"]["count"] == summary["/movers/ground_truth"]["count"] == observations
    assert summary["/movers"]["type"] == "visualization_msgs/msg/MarkerArray"
    assert summary["/movers"]["md5sum"] == MARKER_ARRAY_MD5
    assert summary["/movers/ground_truth"]["type"] == "drl_nav/msg/MoverArray"
    try:
        from drl_nav.msg import MoverArray
    except ImportError:
        MoverArray = None
    if MoverArray is not None:
        assert summary["/movers/ground_truth"]["md5sum"] == MoverArray._md5sum
    truth = read_bag_messages(path, "/movers/ground_truth")
    markers = read_bag_messages(path, "/movers")
    count = world.scenario.movers.count
    assert all(len(m.movers) == count for _, m in truth)
    assert all(len(m.markers) == count for _, m in markers)
    first, last = truth[0][1].movers, truth[-1][1].movers
    moved = [np.hypot(a.pose.x - b.pose.x, a.pose.y - b.pose.y) for a, b in zip(first, last)]
    assert max(moved) > 0.0
    # The first ground truth is the episode's movers at the reset.
    assert [(m.pose.x, m.pose.y) for m in first] == [(s.x, s.y) for s in record_movers(world, spec)]
    marker = markers[0][1].markers[0]
    assert marker.ns == "movers" and marker.header.frame_id == "map" and marker.type in (1, 3)


def record_movers(world, spec):
    envs = WorldEnvs(world, max_steps=STEPS)
    env = envs.get(spec.noise_std, spec.dropout)
    env.reset(seed=spec.seed)
    return env.episode.movers


def test_a_static_world_bag_has_no_mover_topics(tmp_path):
    world = World.load("test1")
    spec = episode_plan(world, episodes=1, seed=5)[0]
    path = bag_path(str(tmp_path), "dwa", "test1", spec.index)
    run_episode(WorldEnvs(world, max_steps=3), DWAPolicy(), spec, bag_path=path)
    topics = read_bag_summary(path)["topics"]
    assert "/movers" not in topics and "/movers/ground_truth" not in topics
