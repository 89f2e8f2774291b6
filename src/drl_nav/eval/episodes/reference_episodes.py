"""Recorded test episodes of the shipped models: the check that evaluation still plays them bit for bit.

``tools/record_reference_episodes.py`` plays :data:`REFERENCE_EPISODES` and writes what they gave into
``test/data/reference_episodes.json``; ``test/unit/test_eval_reference_episodes.py`` plays them again and
compares.  A difference means that something changed what an agent sees or does (the simulator, the state,
the networks' arithmetic, the library versions, or the CPU's float rounding: see docs/reliability.md), and
that the README's results table may no longer be what ``make demo`` prints.
"""
from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple

from ...checkpoint_paths import shipped_model_dir
from ...sim.world import World
from .parallel import EpisodePlayer, play_plans
from .policies import load_agents, pin_eval_numerics
from .protocol import episode_plan

REFERENCE_EPISODES: Tuple[Tuple[str, str, int], ...] = (
    ("td3", "test1", 20008),
    ("td3", "test1", 20003),
    ("gru_attention_td3", "test1", 20008),
)
"""(shipped model, world, reset seed) of each recorded episode: short ones (30 to 80 steps), a collision among
them, and the recurrent agent with attention; seeds of the test protocol (episode i of test1 is 20000 + i)."""


def play_reference_episodes(episodes: Sequence[Tuple[str, str, int]] = REFERENCE_EPISODES, jobs: int = 1,
                            torch_threads: Optional[int] = 1) -> List[Dict[str, Any]]:
    """Play each (model, world, seed) as ``evaluate`` does (its agents, envs, numerics and workers); one dict
    per episode: its key, outcome, steps, return, path length and final position (m)."""
    models = sorted({model for model, _, _ in episodes})
    specs = [shipped_model_dir(m) for m in models]
    agents = load_agents(specs)
    pin_eval_numerics(torch_threads)
    worlds = {name: World.load(name) for name in sorted({w for _, w, _ in episodes})}
    player = EpisodePlayer(agents, worlds=worlds)
    plans = [(models.index(model), worlds[world].path, episode_plan(worlds[world], 1, seed))
             for model, world, seed in episodes]
    played = play_plans(plans, player, specs, jobs=jobs, torch_threads=torch_threads)
    return [{
        "model": model, "world": world, "seed": seed, "outcome": record.outcome, "steps": record.steps,
        "return": record.episode_return, "path_length": record.path_length,
        "final_x": float(record.xs[-1]), "final_y": float(record.ys[-1]),
    } for (model, world, seed), (record,) in zip(episodes, played)]
