"""Every figure of an evaluation, written as PNG files into OUT (file names in :func:`make_figures`)."""
from __future__ import annotations

import os
from typing import Dict, List, Mapping, Sequence

from ...sim.world import World
from ..episodes.policies import EvaluatedAgent
from ..episodes.records import EpisodeRecord
from ..metrics.aggregate import block_means
from . import charts
from .colours import hex_to_bgr
from .out_dir import FIGURE_NAMES
from .paper_results import PAPER_TEST1
from .trajectories import PathStyle, agent_world_figure, draw_episode_figure, episode_caption, save_png

PAIR_KINDS = ("td3", "gru_attention_td3")
"""The two agents the paper overlays in Figs 17 and 21."""


def make_figures(out: str, records: Sequence[EpisodeRecord], agents: Sequence[EvaluatedAgent],
                 worlds: Mapping[str, World], moving_average_window: int = 10, block: int = 10,
                 goal_tolerance: float = 0.1, robot_radius: float = 0.25) -> List[str]:
    """Write all figures and return their paths.

    * ``training_<agent>.png``: epoch reward and moving average (Figs 8-10), for models with a ``log.csv``;
    * ``training_moving_averages.png``: all moving averages (Fig 11);
    * ``<world>_block_rewards.png`` and ``<world>_collisions.png`` for random worlds (Figs 12-13);
    * ``trajectory_<agent>_<world>.png``: the nominal episode (fixed worlds) or the first 4 episodes;
    * ``trajectories_<world>.png``: every agent's path in episode 0 on one map;
    * ``trajectories_td3_vs_gru_attention_td3_<world>.png``: the paper's overlay (Figs 17, 21), when both ran.
    """
    os.makedirs(out, exist_ok=True)
    written = training_figures(out, agents, moving_average_window)
    by_agent_world: Dict[str, Dict[str, List[EpisodeRecord]]] = {}
    for record in records:
        by_agent_world.setdefault(record.world, {}).setdefault(record.agent, []).append(record)
    labels = {a.name: a.label for a in agents}
    colours = {a.label: a.colour for a in agents}
    for world_name, per_agent in by_agent_world.items():
        world = worlds[world_name]
        fixed = any(not r.nominal for rs in per_agent.values() for r in rs)
        if not fixed:
            blocks = {labels[a]: block_means(rs, block) for a, rs in per_agent.items()}
            paper_means = {labels[a.name]: PAPER_TEST1[a.kind]["mean_block_reward"] for a in agents
                           if a.kind in PAPER_TEST1 and a.name in per_agent} if world_name == "test1" else None
            written.append(charts.plot_block_rewards(blocks, colours, os.path.join(out, FIGURE_NAMES["block_rewards"]
                                                                                   % world_name), block, world_name,
                                                     paper_means))
            counts = {labels[a]: sum(r.collision for r in rs) for a, rs in per_agent.items()}
            totals = {labels[a]: len(rs) for a, rs in per_agent.items()}
            paper_counts = {labels[a.name]: PAPER_TEST1[a.kind]["n_coll"] for a in agents
                            if a.kind in PAPER_TEST1 and a.name in per_agent} if world_name == "test1" else None
            written.append(charts.plot_collisions(counts, totals, colours, os.path.join(
                out, FIGURE_NAMES["collisions"] % world_name), world_name, paper_counts))
        for agent in agents:
            rs = per_agent.get(agent.name)
            if not rs:
                continue
            image = agent_world_figure(world, rs, agent.label, hex_to_bgr(agent.colour), goal_tolerance=goal_tolerance,
                                       robot_radius=robot_radius)
            written.append(save_png(image, os.path.join(out, FIGURE_NAMES["trajectory"] % (_safe(agent.name),
                                                                                       world_name))))
        written += overlay_figures(out, world, per_agent, agents, goal_tolerance, robot_radius)
    return written


def training_figures(out: str, agents: Sequence[EvaluatedAgent], window: int = 10) -> List[str]:
    """Figs 8-11 from the models' ``log.csv`` files (nothing for agents without one)."""
    written, logs = [], {}
    for agent in agents:
        if not agent.training_log:
            continue
        log = charts.read_training_log(agent.training_log)
        logs[agent.label] = log
        written.append(charts.plot_training_curve(log, agent.label, agent.colour, os.path.join(
            out, FIGURE_NAMES["training"] % _safe(agent.name)), window))
    if logs:
        colours = {a.label: a.colour for a in agents}
        written.append(charts.plot_training_comparison(logs, colours, os.path.join(out, FIGURE_NAMES["training_all"]),
                                                       window))
    return written


def overlay_figures(out: str, world: World, per_agent: Mapping[str, Sequence[EpisodeRecord]],
                    agents: Sequence[EvaluatedAgent], goal_tolerance: float, robot_radius: float) -> List[str]:
    """Episode 0 of every agent on one map, and TD3 vs GRU-Attention TD3 alone (the paper's overlay)."""
    def first(agent: EvaluatedAgent):
        rs = sorted(per_agent.get(agent.name, []), key=lambda r: r.index)
        return rs[0] if rs and rs[0].index == 0 else None

    styles = [PathStyle("%s: %s" % (a.label, episode_caption(first(a))), hex_to_bgr(a.colour), first(a))
              for a in agents if first(a) is not None]
    written = []
    what = "nominal episode" if any(not r.nominal for rs in per_agent.values() for r in rs) else "episode 0"
    if len(styles) >= 2:
        image = draw_episode_figure(world, styles, "All agents in %s, %s" % (world.name, what), goal_tolerance,
                                    robot_radius)
        written.append(save_png(image, os.path.join(out, FIGURE_NAMES["overlay"] % world.name)))
    by_kind: Dict[str, PathStyle] = {}  # one model of each kind, the plain-named one (two TD3s are no pair)
    for agent, style in zip([a for a in agents if first(a) is not None], styles):
        if agent.kind not in by_kind or agent.name == agent.kind:
            by_kind[agent.kind] = style
    pair = [by_kind[kind] for kind in PAIR_KINDS if kind in by_kind]
    if len(pair) == 2:
        image = draw_episode_figure(world, pair, "TD3 vs GRU-Attention TD3 in %s, %s" % (world.name, what),
                                    goal_tolerance, robot_radius)
        written.append(save_png(image, os.path.join(out, FIGURE_NAMES["paper_overlay"]
                                                    % world.name)))
    return written


def _safe(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "_-" else "_" for ch in name)
