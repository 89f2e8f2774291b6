#!/usr/bin/env python3
"""Print the README's results tables (markdown) from an evaluate run's output.

    tools/results_table.py demo_output/eval/metrics.json          # the main table
    tools/results_table.py --noise demo_output/eval/noise.json    # success vs laser noise (evaluate --noise-sweep)

The columns are the main table's (``drl_nav.eval.outputs.report``), fewer of them: what fits a README.
"""
from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from drl_nav.eval.outputs.report import MAIN_HEADER, main_table_rows, markdown_table, noise_section, read_json  # noqa: E402

COLUMNS = ("agent", "world", "episodes", "success", "collision", "timeout", "R_ep", "N_step", "N_coll", "SPL")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("metrics", help="metrics.json (or, with --noise, noise.json) of python -m drl_nav evaluate")
    parser.add_argument("--noise", action="store_true", help="print the noise-robustness table of a noise.json")
    args = parser.parse_args()
    if args.noise:
        run = os.path.join(os.path.dirname(os.path.abspath(args.metrics)), "run.json")
        agents = read_json(run)["agents"] if os.path.isfile(run) else []
        print(noise_section(read_json(args.metrics), agents))
        return
    keep = [MAIN_HEADER.index(name) for name in COLUMNS]
    rows = [[row[k] for k in keep] for row in main_table_rows(read_json(args.metrics))]
    print(markdown_table(COLUMNS, rows))


if __name__ == "__main__":
    main()
