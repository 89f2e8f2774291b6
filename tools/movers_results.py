#!/usr/bin/env python3
"""Static vs dynamic: success and collisions per agent, from ``evaluate`` outputs (a table and a chart).

Usage::

    python tools/movers_results.py --pair test1:test4 --pair crossing_static:crossing \\
        --metrics RUN_A/metrics.json --metrics RUN_B/metrics.json --chart docs/images/movers_static_vs_dynamic.png

Each ``--pair STATIC:DYNAMIC`` names two worlds of the metrics files (the same layout without and
with movers).  Prints a markdown table: per agent and pair, success and collision rates in both
worlds, and the gain of GRU-TD3 and GRU-Attention TD3 over TD3 in success (percentage points).
A second model of one agent (``evaluate``'s ``td3@generalist``) is a row of its own, and its gains are
taken over the TD3 of the same suffix (generalists against the TD3 generalist).
"""
from __future__ import annotations

import argparse
import json
import sys
from typing import Dict, List, Optional, Sequence, Tuple

AGENTS = ("td3", "gru_td3", "gru_attention_td3", "dwa")
LABELS = {"td3": "TD3", "gru_td3": "GRU-TD3", "gru_attention_td3": "GRU-Attention TD3", "dwa": "DWA"}


def merged_metrics(paths: Sequence[str]) -> Dict[str, Dict[str, dict]]:
    """agent -> world -> metrics, over every metrics.json given."""
    merged: Dict[str, Dict[str, dict]] = {}
    for path in paths:
        with open(path) as handle:
            for agent, worlds in json.load(handle).items():
                merged.setdefault(agent, {}).update(worlds)
    return merged


def split_name(name: str) -> Tuple[str, str]:
    """'td3@generalist' -> ('td3', 'generalist'); 'td3' -> ('td3', '')."""
    kind, _, suffix = name.partition("@")
    return kind, suffix


def ordered_names(metrics: Dict[str, Dict[str, dict]]) -> List[str]:
    """The metrics' agents of a known kind: by suffix (plain names first), then in :data:`AGENTS` order."""
    names = [n for n in metrics if split_name(n)[0] in AGENTS]
    return sorted(names, key=lambda n: (split_name(n)[1], AGENTS.index(split_name(n)[0])))


def label(name: str) -> str:
    kind, suffix = split_name(name)
    return LABELS.get(kind, kind) + (" (%s)" % suffix if suffix else "")


def table(metrics: Dict[str, Dict[str, dict]], pairs: Sequence[Tuple[str, str]]) -> str:
    lines = ["| agent | worlds (static / dynamic) | episodes | success static | success dynamic "
             "| collisions static | collisions dynamic |", "|---|---|---|---|---|---|---|"]
    names = ordered_names(metrics)
    for static, dynamic in pairs:
        for name in names:
            worlds = metrics.get(name, {})
            if static not in worlds or dynamic not in worlds:
                continue
            a, b = worlds[static], worlds[dynamic]
            lines.append("| %s | %s / %s | %d / %d | %.0f %% | %.0f %% | %.0f %% | %.0f %% |" % (
                label(name), static, dynamic, a["n_episodes"], b["n_episodes"],
                100 * a["success_rate"], 100 * b["success_rate"], 100 * a["collision_rate"],
                100 * b["collision_rate"]))
    lines += ["", "| gain in success over TD3 (points) | static | dynamic |", "|---|---|---|"]
    for static, dynamic in pairs:
        for name in names:
            kind, suffix = split_name(name)
            if kind not in ("gru_td3", "gru_attention_td3"):
                continue
            td3 = "td3@" + suffix if suffix else "td3"
            try:
                gains = [100 * (metrics[name][w]["success_rate"] - metrics[td3][w]["success_rate"])
                         for w in (static, dynamic)]
            except KeyError:
                continue
            lines.append("| %s, %s / %s | %+.0f | %+.0f |" % (label(name), static, dynamic, gains[0], gains[1]))
    return "\n".join(lines)


def chart(metrics: Dict[str, Dict[str, dict]], pairs: Sequence[Tuple[str, str]], path: str,
          title: str = "Success and collisions: left bar static, right bar with movers") -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(1, len(pairs), figsize=(5.5 * len(pairs), 3.8), squeeze=False)
    for ax, (static, dynamic) in zip(axes[0], pairs):
        agents = [a for a in ordered_names(metrics) if static in metrics[a] and dynamic in metrics[a]]
        x = np.arange(len(agents))
        for offset, world, what in ((-0.2, static, "static"), (0.2, dynamic, "with movers")):
            success = [100 * metrics[a][world]["success_rate"] for a in agents]
            collision = [100 * metrics[a][world]["collision_rate"] for a in agents]
            ax.bar(x + offset, success, 0.38, color="#9ecae1" if world == static else "#3182bd",
                   label="success, %s" % what)
            ax.bar(x + offset, collision, 0.38, bottom=success, color="#fc9272" if world == static else "#de2d26",
                   label="collisions, %s" % what)
        ax.set_xticks(x)
        ax.set_xticklabels([label(a).replace("Attention ", "Attention\n").replace(" (", "\n(") for a in agents],
                           fontsize=8)
        ax.set_ylim(0, 105)
        ax.set_ylabel("% of episodes")
        ax.set_title("%s (static) vs %s (movers)" % (static, dynamic), fontsize=10)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0.08, 1, 0.95))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--metrics", action="append", required=True, help="an evaluate OUT/metrics.json; repeatable")
    parser.add_argument("--pair", action="append", required=True, help="STATIC:DYNAMIC world names; repeatable")
    parser.add_argument("--chart", default=None, help="also write the bar chart here (PNG)")
    parser.add_argument("--title", default=None, help="the chart's title")
    args = parser.parse_args(argv)
    pairs: List[Tuple[str, str]] = [tuple(p.split(":", 1)) for p in args.pair]  # type: ignore[misc]
    metrics = merged_metrics(args.metrics)
    print(table(metrics, pairs))
    if args.chart:
        extra = {} if args.title is None else {"title": args.title}
        print("wrote %s" % chart(metrics, pairs, args.chart, **extra), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
