#!/usr/bin/env python3
"""A bar chart of success over seeds: the mean per column, the seeds' sd as error bars.

    python tools/seed_chart.py docs/results/generalist_td3_seeds.json \\
        docs/results/generalist_gru_attention_td3_seeds.json --out docs/images/generalist_seeds.png

Each input is an ``experiment.json`` or a ``tools/seed_table.py`` output (``summary``: agent -> world ->
metric -> [mean, sd, n]).  Columns: the suite's families, ``overall``, the paper worlds and ``barn``, as found.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from typing import List, Sequence

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

ORDER = ("office", "corridors", "maze", "pillars", "open", "overall", "test1", "test2", "test3", "barn")
"""Column order (others follow, sorted)."""


def columns_of(summaries: Sequence[dict]) -> List[str]:
    worlds = {world for summary in summaries for agent in summary.values() for world in agent}
    return [c for c in ORDER if c in worlds] + sorted(worlds - set(ORDER))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("tables", nargs="+", help="experiment.json or seed_table.py outputs")
    parser.add_argument("--out", required=True, help="the PNG to write")
    parser.add_argument("--title", default="Success over seeds (mean; error bars: sd over the seeds)")
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from drl_nav.eval.episodes.policies import AGENT_LABELS
    from drl_nav.eval.outputs.colours import agent_colour

    tables = []
    for path in args.tables:
        with open(path) as handle:
            tables.append(json.load(handle))
    series = [(agent, table) for table in tables for agent in table["summary"]]
    columns = columns_of([table["summary"] for table in tables])
    x = np.arange(len(columns))
    width = 0.8 / max(1, len(series))
    fig, ax = plt.subplots(figsize=(max(8.0, 1.0 * len(columns) + 2.0), 4.5))
    for i, (agent, table) in enumerate(series):
        summary = table["summary"][agent]
        means = [100.0 * summary[c]["success_rate"][0] if c in summary else np.nan for c in columns]
        sds = [100.0 * summary[c]["success_rate"][1] if c in summary and summary[c]["success_rate"][1] is not None
               else np.nan for c in columns]  # no sd (one seed): no error bar
        seeds = max((summary[c]["success_rate"][2] for c in columns if c in summary), default=0)
        offset = (i - (len(series) - 1) / 2) * width
        colour = agent_colour(agent, i)
        # the bars of an sd over bimodal seeds (a world solved by some seeds, failed by others) stop at 0 and 100
        errors = [[min(sd, m) for m, sd in zip(means, sds)], [min(sd, 100.0 - m) for m, sd in zip(means, sds)]]
        ax.bar(x + offset, means, width, yerr=errors, capsize=2, color=colour, alpha=0.85,
               label="%s (%d seed%s)" % (AGENT_LABELS.get(agent, agent), seeds, "" if seeds == 1 else "s"))
    ax.set_xticks(x)
    ax.set_xticklabels(columns)
    ax.set_ylim(0, 110)
    ax.set_ylabel("success rate (%)")
    ax.set_title(args.title, fontsize=10)
    if "overall" in columns:
        ax.axvline(columns.index("overall") + 0.5, color="#999999", linewidth=0.8, linestyle=":")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    plt.close(fig)
    print("wrote %s" % args.out)


if __name__ == "__main__":
    main()
