"""Episodes played by worker processes give the same records, in the same order, as one process."""
from __future__ import annotations

import os

import pytest

from drl_nav.eval import evaluate
from drl_nav.eval.episodes.parallel import EpisodePlayer, play_tasks, resolve_jobs, split_plan
from drl_nav.eval.episodes.policies import load_agents
from drl_nav.eval.episodes.protocol import episode_plan
from drl_nav.eval.suites.noise_sweep import sweep_agents
from drl_nav.sim.world import World

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MODELS = [os.path.join(ROOT, "models", name) for name in ("td3", "gru_attention_td3")]


def test_split_plan_keeps_every_episode_once_in_order():
    plan = episode_plan(World.load("test1"), 21)
    for jobs, chunks in ((1, 1), (2, 4), (3, 6), (8, 11)):  # about two chunks per worker
        tasks = split_plan(0, "w", plan, jobs)
        assert [s for t in tasks for s in t.episodes] == plan
        assert len(tasks) == chunks


def test_resolve_jobs():
    assert resolve_jobs(3) == 3
    assert resolve_jobs(0) == resolve_jobs(None) == max(1, os.cpu_count() or 1)


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    outs = {}
    for jobs in (1, 2):
        out = tmp_path_factory.mktemp("jobs%d" % jobs)
        evaluate(MODELS, "test1,test2", episodes=5, out=str(out), max_steps=120, figures=False, print_table=False,
                 progress=False, record_bags=True, jobs=jobs)
        outs[jobs] = out
    return outs


@pytest.mark.slow
@pytest.mark.parametrize("name", ["episodes.csv", "metrics.json", "trajectories.json"])
def test_two_workers_write_the_same_results_as_one_process(both, name):
    one, two = ((both[j] / name).read_text() for j in (1, 2))
    assert one.replace(str(both[1]), "OUT") == two.replace(str(both[2]), "OUT")


@pytest.mark.slow
def test_two_workers_write_every_bag(both):
    for jobs in (1, 2):
        bags = sorted(p.relative_to(both[jobs]) for p in both[jobs].glob("bags/*/*/*.bag"))
        assert len(bags) == 3 * 2 * 5  # td3, gru_attention_td3, dwa x test1, test2 x 5 episodes
    assert sorted(p.relative_to(both[1]) for p in both[1].glob("bags/*/*/*.bag")) == bags


def test_noise_sweep_on_two_workers_matches_one_process():
    world = World.load("test1")
    agents = load_agents(MODELS[:1] + ["dwa"])
    kwargs = dict(episodes=3, noise_levels=(0.0, 0.2), dropouts=(0.05,), max_steps=80)
    one = sweep_agents(agents, world, **kwargs)
    two = sweep_agents(agents, world, jobs=2, models=MODELS[:1] + ["dwa"], **kwargs)
    assert one == two
    assert [r["noise_std"] for r in one["td3"]] == [0.0, 0.2]


def test_in_process_player_needs_no_workers():
    world = World.load("test1")
    agents = load_agents(["dwa"])
    plan = episode_plan(world, 2)
    records = play_tasks(split_plan(0, world.path, plan, 1), EpisodePlayer(agents, 30), ["dwa"], jobs=1)
    assert [r.index for r in records[0]] == [0, 1]


@pytest.mark.parametrize("jobs", [1, 2])
def test_each_plan_is_reported_once_with_its_records_as_it_finishes(jobs):
    from drl_nav.eval.episodes.parallel import play_plans

    world = World.load("test1")
    agents = load_agents(["dwa"])
    player = EpisodePlayer(agents, max_steps=20, worlds={world.name: world})
    plans = [(0, world.path, episode_plan(world, n, seed=7)) for n in (3, 1, 5)]
    heard = []
    played = play_plans(plans, player, ["dwa"], jobs=jobs, on_plan_done=lambda i, rs: heard.append((i, rs)))
    assert sorted(i for i, _ in heard) == [0, 1, 2]
    assert {i: [r.index for r in rs] for i, rs in heard} == {i: [r.index for r in rs] for i, rs in enumerate(played)}
    assert [len(rs) for rs in played] == [3, 1, 5]


def test_evaluate_prints_a_line_per_agent_and_world_as_each_is_played(tmp_path, capsys):
    evaluate(["dwa"], "test1,test2", episodes=2, out=str(tmp_path), max_steps=10, figures=False, print_table=False,
             noise_sweep_episodes=1, jobs=1)
    err = capsys.readouterr().err.splitlines()
    assert [line.split(":")[1].strip() for line in err if line.startswith("evaluate:")] == [
        "[1/2] DWA in test1", "[2/2] DWA in test2"]
    assert sum(line.startswith("noise sweep: DWA:") for line in err) == 1
