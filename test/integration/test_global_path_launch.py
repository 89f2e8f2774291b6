"""test.launch global_path:=true: gazebo_env plans on the latched /map, steers the agent along the route exactly
as the in-process evaluation does, and publishes the route for rviz and the bags; global_path:=scan does the
same with no map."""
from __future__ import annotations

import pytest
import yaml
from test_launch_hardening import results, wait_for_end

from ros_fixtures import REPO_ROOT

pytestmark = pytest.mark.ros
GENERALIST = REPO_ROOT / "models" / "generalist" / "gru_attention_td3"


def in_process(world_name, model, global_path, use_map=True):
    from drl_nav.env.global_path import GlobalPathConfig
    from drl_nav.eval.episodes.policies import LearnedPolicy
    from drl_nav.eval.episodes.protocol import episode_plan
    from drl_nav.eval.episodes.runner import WorldEnvs, guided, run_episode
    from drl_nav.sim.world import World

    world = World.load(world_name)
    spec = episode_plan(world, episodes=1, seed=0)[0]
    envs = WorldEnvs(world, overrides=guided(GlobalPathConfig(use_map=use_map) if global_path else None))
    record = run_episode(envs, LearnedPolicy.from_model_dir(str(model)), spec)
    return record.outcome, record.steps


def test_a_lockstep_test3_episode_along_the_global_path_matches_in_process_and_records_the_route(roscore, tmp_path):
    if not (GENERALIST / "checkpoints" / "best.pt").is_file():
        pytest.skip("no shipped generalist gru_attention_td3 model")
    reference = in_process("test3", GENERALIST, global_path=True)
    assert reference != in_process("test3", GENERALIST, global_path=False)  # the route changes the episode
    bag_dir = tmp_path / "bags"
    launch = roscore.launch("test.launch", dict(world="test3", model=GENERALIST, episodes=1, mode="lockstep",
                                                global_path=True, record=True, bag_dir=bag_dir))
    assert wait_for_end(launch, roscore, 150) == 0
    (_, outcome, steps, _, _, _), = results(launch.output())
    assert (outcome, steps) == reference
    bags = list(bag_dir.glob("*.bag"))
    assert len(bags) == 1, list(tmp_path.rglob("*.bag*"))
    info = yaml.safe_load(roscore.run(["rosbag", "info", "--yaml", str(bags[0])]).stdout)
    counts = {topic["topic"]: topic["messages"] for topic in info["topics"]}
    assert counts.get("/r1/global_plan", 0) >= 2, counts  # at the start and at the end, at least


def test_global_path_scan_plans_with_no_map_exactly_as_in_process(roscore):
    if not (GENERALIST / "checkpoints" / "best.pt").is_file():
        pytest.skip("no shipped generalist gru_attention_td3 model")
    reference = in_process("test3", GENERALIST, global_path=True, use_map=False)
    assert reference != in_process("test3", GENERALIST, global_path=True)  # the map changes the route
    launch = roscore.launch("test.launch", dict(world="test3", model=GENERALIST, episodes=1, mode="lockstep",
                                                global_path="scan"))
    assert wait_for_end(launch, roscore, 150) == 0
    (_, outcome, steps, _, _, _), = results(launch.output())
    assert (outcome, steps) == reference
