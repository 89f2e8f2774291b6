#!/usr/bin/env python3
"""Print the README's results table (markdown) from an evaluate run's metrics.json.

    tools/results_table.py demo_output/eval/metrics.json

The columns are the main table's (``drl_nav.eval.report``), fewer of them: what fits a README.
"""
from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from drl_nav.eval.report import MAIN_HEADER, main_table_rows, markdown_table, read_json  # noqa: E402

COLUMNS = ("agent", "world", "episodes", "success", "collision", "timeout", "R_ep", "N_step", "N_coll", "SPL")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("metrics", help="metrics.json of python -m drl_nav evaluate")
    args = parser.parse_args()
    keep = [MAIN_HEADER.index(name) for name in COLUMNS]
    rows = [[row[k] for k in keep] for row in main_table_rows(read_json(args.metrics))]
    print(markdown_table(COLUMNS, rows))


if __name__ == "__main__":
    main()
