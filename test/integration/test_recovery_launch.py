"""test.launch recovery:=true: agent_node turns a stuck robot towards the goal exactly as the in-process
evaluation's recovery does, and the episode that deadlocked without it reaches the goal."""
from __future__ import annotations

import pytest
from test_launch_hardening import results, wait_for_end

from ros_fixtures import REPO_ROOT

pytestmark = pytest.mark.ros
ROUTED = REPO_ROOT / "models" / "generalist_scan_route" / "td3"
PILLARS_SEED, EPISODE_SEED = 1000030021, 40001
"""A pillar world of the generalization suite, and an episode in which the shipped model stands still."""


def in_process(world_path, recovery):
    from drl_nav.env.global_path import GlobalPathConfig
    from drl_nav.env.recovery import RecoveryConfig
    from drl_nav.eval.episodes.policies import LearnedPolicy
    from drl_nav.eval.episodes.protocol import EpisodeSpec
    from drl_nav.eval.episodes.runner import WorldEnvs, guided, run_episode
    from drl_nav.sim.world import World

    envs = WorldEnvs(World.load(world_path), overrides=guided(GlobalPathConfig(use_map=False)))
    spec = EpisodeSpec(index=0, seed=EPISODE_SEED, noise_std=0.0, dropout=0.0, nominal=True)
    record = run_episode(envs, LearnedPolicy.from_model_dir(str(ROUTED)), spec,
                         recovery=RecoveryConfig() if recovery else None)
    return record.outcome, record.steps, record.recoveries


def test_recovery_frees_a_deadlocked_robot_over_ros_as_in_process(roscore, tmp_path):
    if not (ROUTED / "checkpoints" / "best.pt").is_file():
        pytest.skip("no shipped generalist_scan_route td3 model")
    from drl_nav.sim.families import generate_world

    world = generate_world("pillars", PILLARS_SEED).write(str(tmp_path))
    stuck = in_process(world, recovery=False)
    assert stuck[0] == "timeout" and stuck[2] == 0
    outcome, steps, turns = in_process(world, recovery=True)
    assert outcome == "goal" and turns >= 1
    launch = roscore.launch("test.launch", dict(world=world, model=ROUTED, episodes=1, mode="lockstep",
                                                global_path="scan", episode_seeds="[%d]" % EPISODE_SEED,
                                                recovery=True))
    assert wait_for_end(launch, roscore, 150) == 0
    log = launch.output()
    (_, ros_outcome, ros_steps, _, _, _), = results(log)
    assert (ros_outcome, ros_steps) == (outcome, steps)
    assert log.count("turning towards the goal") == turns
