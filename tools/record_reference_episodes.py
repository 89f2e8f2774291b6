#!/usr/bin/env python3
"""Write test/data/reference_episodes.json: the recorded episodes of drl_nav.eval.episodes.reference_episodes.

    tools/record_reference_episodes.py [--out test/data/reference_episodes.json]

Rerun it only when a change is meant to alter what the shipped models do (then regenerate the README's
table with `make demo` too); the file also records the numerics it was played with (CPU, library versions).
"""
from __future__ import annotations

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from drl_nav.eval.episodes.policies import numerics_description  # noqa: E402
from drl_nav.eval.episodes.reference_episodes import play_reference_episodes  # noqa: E402

DEFAULT_OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "test", "data", "reference_episodes.json")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default=DEFAULT_OUT, help="JSON file to write")
    args = parser.parse_args()
    episodes = play_reference_episodes()
    with open(args.out, "w") as handle:
        json.dump({"episodes": episodes, "numerics": numerics_description()}, handle, indent=1)
        handle.write("\n")
    for e in episodes:
        print("%s %s seed %d: %s after %d steps, return %.6f" % (
            e["model"], e["world"], e["seed"], e["outcome"], e["steps"], e["return"]))
    print("wrote %s" % os.path.normpath(args.out))


if __name__ == "__main__":
    main()
