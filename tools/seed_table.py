#!/usr/bin/env python3
"""Mean ± sd over seeds of suite evaluations made one by one (``evaluate --suite``), as ``experiment`` writes it.

    python tools/seed_table.py --out docs/results/generalist_gru_attention_td3_seeds \\
        0:runs/generalist/gru_attention_td3/seed_0:docs/results/generalist_gru_attention_td3.json \\
        1:runs/generalist/gru_attention_td3/seed_1:runs/suite_gru_att_seed_1/generalization.json \\
        2:runs/generalist/gru_attention_td3/seed_2:runs/suite_gru_att_seed_2/generalization.json

Each argument is ``SEED:RUN_DIR:RESULTS``: the seed, its run (or shipped model) folder, whose ``log.csv`` gives
the training cost, and its evaluation: a suite's ``generalization.json`` (``metrics``), a ``metrics.json``, or
a docs results file with a ``suite`` section.  Writes ``OUT.json`` (``seeds``, ``agents``, ``summary``,
``training``: the layout of ``experiment.json``) and ``OUT.md``, and prints the table.  Use it where the seeds
were trained by separate ``train`` calls; ``experiment`` does the same for runs it trained itself.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Dict, List, Tuple

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from drl_nav.experiment import format_summary, summarise  # noqa: E402
from drl_nav.experiment_jobs import training_cost  # noqa: E402


def parse_entry(text: str) -> Tuple[int, str, str]:
    parts = text.split(":")
    if len(parts) != 3 or not parts[0].strip().lstrip("-").isdigit():
        raise argparse.ArgumentTypeError("expected SEED:RUN_DIR:RESULTS, got '%s'" % text)
    return int(parts[0]), parts[1], parts[2]


def read_metrics(path: str) -> Dict[str, dict]:
    """{agent: {world: metrics}} of one evaluation file."""
    with open(path) as handle:
        data = json.load(handle)
    for key in ("metrics", "suite"):
        if isinstance(data.get(key), dict):
            return data[key]
    return data


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("entries", nargs="+", type=parse_entry, metavar="SEED:RUN_DIR:RESULTS")
    parser.add_argument("--out", required=True, help="output path without extension (.json and .md are written)")
    args = parser.parse_args()
    seeds: List[int] = [seed for seed, _, _ in args.entries]
    if len(set(seeds)) != len(seeds):
        parser.error("a seed is given twice: %s" % ", ".join(str(s) for s in seeds))
    per_seed = {seed: read_metrics(results) for seed, _, results in args.entries}
    agents = sorted({agent for metrics in per_seed.values() for agent in metrics})
    training = {"%s/seed_%d" % ("+".join(agents), seed): training_cost(run) for seed, run, _ in args.entries}
    summary = summarise(per_seed)
    with open(args.out + ".json", "w") as handle:
        json.dump({"seeds": seeds, "agents": agents, "suite": "generalization", "summary": summary,
                   "training": training, "failed": [],
                   "sources": {str(seed): {"run": run, "results": results} for seed, run, results in args.entries}},
                  handle, indent=2)
    text = format_summary(summary, seeds)
    with open(args.out + ".md", "w") as handle:
        handle.write(text)
    print(text)


if __name__ == "__main__":
    main()
