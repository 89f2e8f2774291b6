"""The evaluation's files: ``metrics.json``/``.csv``, ``episodes.csv``, ``trajectories.json``, ``report.md``.

``report.md`` is rebuilt from the files in OUT alone (``metrics.json``, ``run.json``, and
``noise.json`` when a noise sweep ran), so :func:`write_report` can be rerun at any time.
"""
from __future__ import annotations

import csv
import json
import math
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence

from ..episodes.policies import agent_label
from ..episodes.records import EPISODE_COLUMNS, EpisodeRecord
from ..metrics.aggregate import Metrics
from .paper_results import (
    PAPER_FIGURES,
    PAPER_FIXED_WORLDS,
    PAPER_TABLE_NAMES,
    PAPER_TEST1,
    PAPER_TEST1_EPISODES,
    REWARD_NOTE,
)

METRIC_COLUMNS = (
    "n_episodes", "success_rate", "collision_rate", "timeout_rate", "n_success", "n_coll", "n_timeout",
    "mean_return", "std_return", "mean_steps", "std_steps", "mean_steps_to_goal", "spl", "mean_path_length",
    "mean_shortest_path_length", "mean_abs_omega", "min_clearance", "worst_clearance", "noise_std", "dropout",
)
"""Scalar columns of ``metrics.csv`` (then ``nominal_*`` and ``repeats_*`` for fixed worlds)."""
NOMINAL_COLUMNS = ("outcome", "steps", "return", "collision", "path_length", "spl")
REPEAT_COLUMNS = ("n_episodes", "success_rate", "collision_rate", "mean_steps", "std_steps", "mean_return",
                  "std_return", "noise_std")


def _clean(value: Any) -> Any:
    """JSON-safe: NaN and infinities become None."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


def write_json(path: str, data: Any) -> str:
    with open(path, "w") as handle:
        json.dump(_clean(data), handle, indent=2, sort_keys=False)
        handle.write("\n")
    return path


def read_json(path: str) -> Any:
    with open(path) as handle:
        return json.load(handle)


def write_metrics_csv(path: str, metrics: Metrics) -> str:
    """One row per agent x world."""
    header = ["agent", "world"] + list(METRIC_COLUMNS) + ["nominal_" + c for c in NOMINAL_COLUMNS] + \
        ["repeats_" + c for c in REPEAT_COLUMNS]
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for agent, worlds in metrics.items():
            for world, m in worlds.items():
                nominal, repeats = m.get("nominal", {}), m.get("repeats", {})
                row = [agent, world] + [m.get(c) for c in METRIC_COLUMNS] + [nominal.get(c) for c in NOMINAL_COLUMNS] \
                    + [repeats.get(c) for c in REPEAT_COLUMNS]
                writer.writerow(["" if v is None else v for v in _clean(row)])
    return path


def write_episodes_csv(path: str, records: Sequence[EpisodeRecord]) -> str:
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(EPISODE_COLUMNS))
        writer.writeheader()
        for record in records:
            writer.writerow(_clean(record.to_row()))
    return path


def write_trajectories(path: str, records: Sequence[EpisodeRecord]) -> str:
    return write_json(path, [r.trajectory_dict() for r in records])


# ---------------------------------------------------------------------- tables
def _fmt(value: Any, digits: int = 2, percent: bool = False) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if percent:
        return "%.0f %%" % (100.0 * value)
    if isinstance(value, int):
        return str(value)
    return "%.*f" % (digits, value)


MAIN_HEADER = ("agent", "world", "episodes", "success", "collision", "timeout", "R_ep", "N_step", "N_step (goal)",
               "N_coll", "SPL", "path (m)", "|omega| (rad/s)", "min clear (m)")


def main_table_rows(metrics: Metrics, labels: Optional[Mapping[str, str]] = None) -> List[List[str]]:
    """The main table, one row per agent x world, as strings."""
    labels = labels or {}
    rows = []
    for agent, worlds in metrics.items():
        for world, m in worlds.items():
            rows.append([
                labels.get(agent, agent_label(agent)), world, _fmt(m["n_episodes"]),
                _fmt(m["success_rate"], percent=True), _fmt(m["collision_rate"], percent=True),
                _fmt(m["timeout_rate"], percent=True), _fmt(m["mean_return"]), _fmt(m["mean_steps"], 1),
                _fmt(m["mean_steps_to_goal"], 1), _fmt(m["n_coll"]), _fmt(m["spl"]), _fmt(m["mean_path_length"]),
                _fmt(m["mean_abs_omega"], 3), _fmt(m["min_clearance"], 3),
            ])
    return rows


def format_main_table(metrics: Metrics, labels: Optional[Mapping[str, str]] = None) -> str:
    """The main table as aligned plain text (for stdout)."""
    rows = [list(MAIN_HEADER)] + main_table_rows(metrics, labels)
    widths = [max(len(row[k]) for row in rows) for k in range(len(MAIN_HEADER))]
    lines = ["  ".join(cell.ljust(w) if k < 2 else cell.rjust(w) for k, (cell, w) in enumerate(zip(row, widths)))
             for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A GitHub-flavoured Markdown table; a '|' in a cell (as in '|omega|') is escaped, else it would split the
    cell and the header would no longer match the delimiter row (no table at all)."""
    def cells(values: Sequence[str]) -> str:
        return "| " + " | ".join(str(v).replace("|", "\\|") for v in values) + " |"

    lines = [cells(header), "|" + "|".join("---" for _ in header) + "|"] + [cells(row) for row in rows]
    return "\n".join(lines)


def _agents_in_order(run: Mapping[str, Any], metrics: Metrics) -> List[Dict[str, str]]:
    agents = run.get("agents") or [{"name": a, "kind": a, "label": agent_label(a)} for a in metrics]
    return [a for a in agents if a["name"] in metrics]


def test1_section(world: str, metrics: Metrics, agents: Sequence[Mapping[str, str]]) -> str:
    header = ("agent", "episodes", "N_coll (ours)", "N_coll (paper, of %d)" % PAPER_TEST1_EPISODES, "success",
              "timeout", "R_ep mean (ours)", "R_ep mean of 10-episode blocks (paper)", "SPL")
    rows = []
    for agent in agents:
        m = metrics[agent["name"]].get(world)
        if m is None:
            continue
        paper = PAPER_TEST1.get(agent["kind"], {})
        rows.append([agent["label"], _fmt(m["n_episodes"]), _fmt(m["n_coll"]), _fmt(paper.get("n_coll")),
                     _fmt(m["success_rate"], percent=True), _fmt(m["timeout_rate"], percent=True),
                     _fmt(m["mean_return"]), _fmt(paper.get("mean_block_reward")), _fmt(m["spl"])])
    return markdown_table(header, rows)


def fixed_world_section(world: str, metrics: Metrics, agents: Sequence[Mapping[str, str]]) -> str:
    paper_table = PAPER_FIXED_WORLDS.get(world, {})
    header = ("agent", "N_step (ours)", "R_ep (ours)", "collision (ours)", "outcome", "SPL",
              "N_step (paper)", "R_ep (paper)", "collision (paper)",
              "repeats: success", "repeats: N_step mean +- sd", "repeats: R_ep mean +- sd")
    rows = []
    for agent in agents:
        m = metrics[agent["name"]].get(world)
        if m is None:
            continue
        nominal = m.get("nominal") or {}
        repeats = m.get("repeats") or {}
        paper = paper_table.get(agent["kind"], {})
        spread_steps = "%s +- %s" % (_fmt(repeats.get("mean_steps"), 1), _fmt(repeats.get("std_steps"), 1)) \
            if repeats else "-"
        spread_return = "%s +- %s" % (_fmt(repeats.get("mean_return")), _fmt(repeats.get("std_return"))) \
            if repeats else "-"
        rows.append([agent["label"], _fmt(nominal.get("steps")), _fmt(nominal.get("return")),
                     _fmt(nominal.get("collision")), nominal.get("outcome", "-"), _fmt(nominal.get("spl")),
                     _fmt(paper.get("steps")), _fmt(paper.get("reward")), _fmt(paper.get("collision")),
                     "%s of %s" % (_fmt(repeats.get("success_rate"), percent=True), _fmt(repeats.get("n_episodes")))
                     if repeats else "-", spread_steps, spread_return])
    return markdown_table(header, rows)


def noise_section(noise: Mapping[str, Any], agents: Sequence[Mapping[str, str]]) -> str:
    results = noise["results"]
    settings = sorted({(r["noise_std"], r["dropout"]) for rows in results.values() for r in rows},
                      key=lambda s: (s[1], s[0]))
    header = ["agent"] + ["sigma %g m, dropout %g %%" % (s, 100 * p) for s, p in settings]
    labels = {a["name"]: a["label"] for a in agents}
    rows = []
    for name, entries in results.items():
        by_setting = {(r["noise_std"], r["dropout"]): r for r in entries}
        rows.append([labels.get(name, agent_label(name))] + [
            "%s (%s coll.)" % (_fmt(by_setting[s]["success_rate"], percent=True),
                               _fmt(by_setting[s]["collision_rate"], percent=True)) if s in by_setting else "-"
            for s in settings])
    text = ("Success rate (collision rate) in `%s` over %d episodes per setting (seeds %d..%d, the same episodes "
            "for every agent and setting; the noise is the only difference).\n\n"
            % (noise["world"], noise["episodes"], noise["seed"], noise["seed"] + noise["episodes"] - 1))
    return text + markdown_table(header, rows)


FIGURE_GROUPS = (
    ("training_", "Training curves (paper Figs 8-11)"),
    ("_block_rewards", "Mean reward per block of 10 test episodes (paper Fig 12)"),
    ("_collisions", "Collision episodes (paper Fig 13)"),
    ("trajectory_", "Trajectories, one agent per figure (paper Figs 14-16, 18-20)"),
    ("trajectories_", "Trajectories of several agents on one map (paper Figs 17, 21)"),
    ("noise_", "Noise robustness"),
)
"""(part of the file name, heading) of the figure groups in report.md."""


def figures_section(out: str) -> List[str]:
    """Markdown embedding every PNG in OUT, grouped as in :data:`FIGURE_GROUPS`."""
    names = sorted(name for name in os.listdir(out) if name.endswith(".png"))
    lines: List[str] = []
    used = set()
    for part, heading in FIGURE_GROUPS:
        chosen = [n for n in names if part in n and n not in used]
        if part == "trajectory_":
            chosen = [n for n in chosen if n.startswith("trajectory_")]
        if not chosen:
            continue
        used.update(chosen)
        lines += ["### %s" % heading, ""] + ["![%s](%s)" % (n[:-4], n) for n in chosen] + [""]
    rest = [n for n in names if n not in used]
    if rest:
        lines += ["### Other figures", ""] + ["![%s](%s)" % (n[:-4], n) for n in rest] + [""]
    return lines


def protocol_paragraph(run: Mapping[str, Any]) -> str:
    """How the episodes of this run were drawn, in words."""
    protocol = run.get("protocol", {})
    sentences = [
        "Protocol: a world with random start, goal or boxes gets %s episodes; a world with fixed start and goal "
        "gets one nominal noise-free episode (the paper's Tables 3-4) and %s repeats with laser noise sigma = %s m "
        "that differ only in the noise seed." % (protocol.get("random_world_episodes"),
                                                 protocol.get("fixed_world_repeats"), protocol.get("repeat_noise_std"))]
    if run.get("episodes") is not None:
        sentences.append("This run: %s episodes per world (in a fixed world the first is the nominal one)."
                         % run["episodes"])
    if run.get("max_steps") is not None:
        sentences.append("Step limit lowered to %s." % run["max_steps"])
    if run.get("noise_std") is not None or run.get("dropout") is not None:
        sentences.append("This run sets the sensor noise of every episode: sigma = %s m, dropout = %s."
                         % (run.get("noise_std"), run.get("dropout")))
    return " ".join(sentences)


def write_report(out: str) -> str:
    """Rebuild ``OUT/report.md`` from ``metrics.json``, ``run.json`` and ``noise.json`` (if present)."""
    metrics = read_json(os.path.join(out, "metrics.json"))
    run_path = os.path.join(out, "run.json")
    run = read_json(run_path) if os.path.isfile(run_path) else {}
    noise_path = os.path.join(out, "noise.json")
    noise = read_json(noise_path) if os.path.isfile(noise_path) else None
    agents = _agents_in_order(run, metrics)
    labels = {a["name"]: a["label"] for a in agents}
    parts = ["# Evaluation report", ""]
    if run:
        parts += [
            "Agents: %s. Worlds: %s. Episode seeds start at %s (episode i of a world uses seed %s + i, the same for "
            "every agent). No exploration noise." % (
                ", ".join("%s (`%s`)" % (a["label"], a.get("model") or a["name"]) for a in agents),
                ", ".join("`%s`" % w["name"] for w in run.get("worlds", [])), run.get("seed"), run.get("seed")),
            "",
            protocol_paragraph(run),
            "",
        ]
    parts += [
        "## All agents and worlds", "",
        "Rates are of the episodes; R_ep is the mean return; N_step the mean steps (and, for successes, steps to "
        "the goal); N_coll the collision episodes; SPL = mean(S_i l_i / max(p_i, l_i)) with l_i the 8-connected "
        "shortest path on the map inflated by the robot radius; |omega| the mean commanded |omega| (smoothness); "
        "min clear the mean over episodes of the smallest gap between footprint and obstacle.", "",
        markdown_table(MAIN_HEADER, main_table_rows(metrics, labels)), "",
    ]
    worlds = list(dict.fromkeys(w for a in metrics.values() for w in a))
    for world in worlds:
        if world == "test1":
            parts += ["## Test world I beside the paper (3.4.1, %s)" % PAPER_FIGURES["test1"], "",
                      test1_section(world, metrics, agents), ""]
        elif world in PAPER_FIXED_WORLDS:
            parts += ["## Test world %s beside the paper (%s, %s)" % ("II" if world == "test2" else "III",
                                                                       PAPER_TABLE_NAMES[world], PAPER_FIGURES[world]),
                      "", "Ours: the nominal noise-free episode; repeats: the noisy repeats.", "",
                      fixed_world_section(world, metrics, agents), ""]
    parts += ["Note: %s The DWA baseline is ours (the paper has none), hence '-' in its paper columns." % REWARD_NOTE,
              ""]
    if noise is not None:
        parts += ["## Noise robustness (beyond the paper)", "", noise_section(noise, agents), ""]
    figures = figures_section(out)
    if figures:
        parts += ["## Figures", ""] + figures
    path = os.path.join(out, "report.md")
    with open(path, "w") as handle:
        handle.write("\n".join(parts))
    return path
