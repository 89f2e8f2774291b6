#!/usr/bin/env python3
"""Copy a finished training run into models/<agent>/ (or models/<track>/<agent>/) with a MANIFEST that pins how
it was made.

    tools/ship_model.py RUN_DIR --command "python -m drl_nav train ..." [--track generalist] [--note "..."]

The MANIFEST records the train command, seed, commit and wall time from the run's own files
(for a warm-started run also the model it started from and that model's cost), the cores it
had, and two success rates measured here with fixed seeds: 20 noise-free episodes in the
training world (seeds 30000..30019) and 20 in test1 (seeds 20000..20019, the evaluation
protocol's first 20), along the global route the run was trained along, if any.
test/unit/test_shipped_models.py re-measures the test1 figure, so a model that no longer matches the code
is caught.
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys

import torch
import yaml

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from drl_nav.agents.policy import HistoryPolicy  # noqa: E402
from drl_nav.agents.rollout import evaluate  # noqa: E402
from drl_nav.agents.runlog import read_config_yaml, read_log_csv  # noqa: E402
from drl_nav.agents.trainer import best_row  # noqa: E402
from drl_nav.env import NavEnv  # noqa: E402
from drl_nav.eval.episodes.policies import checkpoint_global_path  # noqa: E402
from drl_nav.training import recipe_global_path  # noqa: E402

TRAIN_SEED, TEST1_SEED, EPISODES = 30000, 20000, 20


def success_rate(checkpoint: str, world: str, seed: int, episodes: int = EPISODES) -> float:
    """Success of ``checkpoint`` on ``episodes`` seeded episodes of ``world``, along the global route it was trained
    along if any (its run's ``global_path`` section), as a user must deploy it."""
    torch.set_num_threads(1)
    policy = HistoryPolicy.from_checkpoint(checkpoint)
    route = recipe_global_path({"global_path": checkpoint_global_path(checkpoint)})
    env = NavEnv.from_world(world, seed=seed, global_path=route)
    return evaluate(policy, env, episodes, seed).rates()["success_rate"]


def warm_start_cost(config: dict, models: str) -> dict:
    """For a run started from another checkpoint (``trainer.init_from``): which one, and for a shipped model its
    MANIFEST's env steps and wall time, the cost that came before this run's own ``env_steps`` and
    ``wall_time_s``."""
    init = config.get("init_checkpoint")
    if not init:
        return {}
    path = str(init["path"])
    parts = path.split("/")
    entry = {"init_from": path, "init_sha256": init["sha256"]}
    if parts[0] != "models" or parts[-2] != "checkpoints":
        return entry
    with open(os.path.join(models, *parts[1:-2], "MANIFEST")) as handle:
        first = yaml.safe_load(handle)
    entry.update({"init_env_steps": int(first["env_steps"]), "init_wall_time_s": float(first["wall_time_s"])})
    return entry


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir")
    parser.add_argument("--command", required=True, help="the exact train command that produced the run")
    parser.add_argument("--note", default="", help="how the run went, if not in one go (kept in the MANIFEST)")
    parser.add_argument("--track", default="", help="a subfolder of models/ (e.g. 'generalist'); default: the paper's")
    parser.add_argument("--cores", type=int, default=2, help="CPU cores the run had (shared or not: say so in --note)")
    parser.add_argument("--models", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "models"))
    args = parser.parse_args()
    config = read_config_yaml(os.path.join(args.run_dir, "config.yaml"))
    agent = config["agent"]["agent"]
    rows = read_log_csv(os.path.join(args.run_dir, "log.csv"))
    best = best_row(rows)  # the epoch whose checkpoint is best.pt
    target = os.path.normpath(os.path.join(args.models, args.track, agent))
    os.makedirs(os.path.join(target, "checkpoints"), exist_ok=True)
    checkpoint = os.path.join(target, "checkpoints", "best.pt")
    shutil.copyfile(os.path.join(args.run_dir, "checkpoints", "best.pt"), checkpoint)
    for name in ("config.yaml", "log.csv"):
        shutil.copyfile(os.path.join(args.run_dir, name), os.path.join(target, name))
    manifest = {
        "agent": agent,
        "train_command": args.command,
        "seed": config["trainer"]["seed"],
        "commit": config.get("commit", "unknown"),
        "epochs": len(rows),
        "env_steps": int(float(rows[-1]["env_steps"])),
        "wall_time_s": round(float(rows[-1]["wall_time_s"]), 1),
        "best_epoch": int(float(best["epoch"])),
        "best_R_epoch": round(float(best["R_epoch"]), 2),
        "best_epoch_success": float(best["success_rate"]),
        "best_epoch_select_success": float(best.get("select_success_rate", "nan") or "nan"),
        "train_success_20": success_rate(checkpoint, "train", TRAIN_SEED),
        "train_success_seeds": "%d..%d" % (TRAIN_SEED, TRAIN_SEED + EPISODES - 1),
        "test1_success_20": success_rate(checkpoint, "test1", TEST1_SEED),
        "test1_success_seeds": "%d..%d" % (TEST1_SEED, TEST1_SEED + EPISODES - 1),
    }
    if config.get("global_path") is not None:
        manifest["global_path"] = config["global_path"]  # deploy along this route (evaluate --global-path scan...)
    if config.get("commits"):
        manifest["commits"] = config["commits"]  # the commit of each resumed piece, from_epoch first
    manifest.update(warm_start_cost(config, args.models))
    manifest["cores"] = args.cores
    if args.note:
        manifest["note"] = args.note
    with open(os.path.join(target, "MANIFEST"), "w") as handle:
        yaml.safe_dump(manifest, handle, sort_keys=False)
    print(yaml.safe_dump(manifest, sort_keys=False))


if __name__ == "__main__":
    main()
