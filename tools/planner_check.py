"""Play models along a global path on development worlds, to choose the planner's settings without looking at
the generalization suite (docs/global_path.md).

The worlds are ``--worlds`` per family drawn from the development seeds (the top of TRAINING_SEEDS, see
``GeneralizationConfig.world_seeds``), ``--episodes`` each, plus test3 under the paper's protocol unless
``--no-test3``. Prints success / collision / timeout per family and overall for every model.

    python tools/planner_check.py --mode scan --model models/generalist/gru_attention_td3 [--set lookahead=1.5]

``--mode``: none (straight at the goal), map (the route on the world's map) or scan (no map, the laser's marks
only). ``--set KEY=VALUE`` overrides a GlobalPathConfig field (repeatable). ``--recovery`` adds the stuck-robot
recovery (:mod:`drl_nav.env.recovery`, its defaults).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile

import yaml

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from drl_nav.config import build_config  # noqa: E402
from drl_nav.env.global_path import GlobalPathConfig  # noqa: E402
from drl_nav.env.recovery import RecoveryConfig  # noqa: E402
from drl_nav.eval.suites.generalization import GeneralizationConfig, run_generalization  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--model", action="append", required=True)
    parser.add_argument("--mode", choices=("none", "map", "scan"), default="scan")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--worlds", type=int, default=8)
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--no-test3", action="store_true")
    parser.add_argument("--recovery", action="store_true", help="turn a stuck robot towards the goal")
    parser.add_argument("--out", default=None, help="keep the run's files here (default: a temporary folder)")
    args = parser.parse_args()
    values = {key: yaml.safe_load(value) for key, value in (item.split("=", 1) for item in args.set)}
    if args.mode == "scan":
        values.setdefault("use_map", False)
    global_path = None if args.mode == "none" else build_config(GlobalPathConfig, values, source="--set")
    config = GeneralizationConfig(worlds_per_family=args.worlds, episodes_per_world=args.episodes,
                                  paper_worlds=() if args.no_test3 else ("test3",), barn_worlds=None,
                                  world_seeds="development")
    out = args.out or tempfile.mkdtemp(prefix="planner_check_")
    metrics = run_generalization(args.model, out, config, progress=False, global_path=global_path,
                                 recovery=RecoveryConfig() if args.recovery else None)
    for agent, worlds in metrics.items():
        rows = {name: "%3.0f / %3.0f / %3.0f" % tuple(100 * m[k] for k in ("success_rate", "collision_rate",
                                                                           "timeout_rate"))
                for name, m in worlds.items() if isinstance(m, dict) and "success_rate" in m}
        print(json.dumps({"agent": agent, "mode": args.mode, "set": values, "recovery": args.recovery,
                          "success/collision/timeout %": rows}))


if __name__ == "__main__":
    main()
