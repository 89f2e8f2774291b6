#!/usr/bin/env python3
"""SIGKILL a real ``python -m drl_nav train`` at seeded random moments, resume it each time, compare with a run
that was never interrupted: the log rows (wall-time columns aside) and every network of last.pt and best.pt.

    tools/kill_resume_soak.py --kills 15 --out /tmp/soak      # prints the kills and whether the runs match

Exit status 0 when the resumed run equals the uninterrupted one, 1 otherwise.
"""
from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import torch

from drl_nav.agents.checkpoint import load_checkpoint
from drl_nav.agents.runlog import WALL_TIME_COLUMNS, read_log_csv

RECIPE = ("agent:\n  start_steps: 100\n  buffer_size: 5000\n  hidden_sizes: [32, 32]\n  batch_size: 16\n"
          "trainer:\n  eval_episodes: 1\n  select_episodes: 1\n")
"""A small recipe: each epoch takes a second or two, so a kill can land anywhere in it."""


def train_command(out: str, epochs: int, recipe: str, agent: str, resume: bool) -> list:
    return [sys.executable, "-m", "drl_nav", "train", "--agent", agent, "--epochs", str(epochs),
            "--epoch-steps", "300", "--seed", "4", "--config", recipe, "--out", out, "--no-progress"] + (
        ["--resume"] if resume else [])


def rows_without_wall_time(path: str) -> list:
    if not os.path.exists(path):
        return []
    return [{k: v for k, v in row.items() if k not in WALL_TIME_COLUMNS} for row in read_log_csv(path)]


def same_networks(a_dir: str, b_dir: str) -> bool:
    for name in ("last.pt", "best.pt"):
        a = load_checkpoint(os.path.join(a_dir, "checkpoints", name))["learner"]
        b = load_checkpoint(os.path.join(b_dir, "checkpoints", name))["learner"]
        for net in ("actor", "critic", "actor_target", "critic_target"):
            if any(not torch.equal(a[net][key], b[net][key]) for key in a[net]):
                return False
    return True


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kills", type=int, default=15, help="SIGKILLs to deliver (default 15)")
    parser.add_argument("--epochs", type=int, default=8, help="epochs of 300 env steps (default 8)")
    parser.add_argument("--agent", default="td3", help="td3, gru_td3 or gru_attention_td3 (default td3)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the kill moments (default 0)")
    parser.add_argument("--out", required=True, help="a scratch folder (replaced)")
    args = parser.parse_args()
    shutil.rmtree(args.out, ignore_errors=True)
    os.makedirs(args.out)
    recipe = os.path.join(args.out, "recipe.yaml")
    with open(recipe, "w") as handle:
        handle.write(RECIPE)
    full, killed = os.path.join(args.out, "full"), os.path.join(args.out, "killed")
    start = time.monotonic()
    subprocess.run(train_command(full, args.epochs, recipe, args.agent, False), check=True,
                   stdout=subprocess.DEVNULL)
    epoch_s = (time.monotonic() - start) / args.epochs
    rng = np.random.default_rng(args.seed)
    kills, restarts, epochs_at_kill = 0, 0, []
    while True:
        resume = restarts > 0
        process = subprocess.Popen(train_command(killed, args.epochs, recipe, args.agent, resume),
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        restarts += 1
        if kills < args.kills:
            # Past the interpreter's and torch's start-up, then anywhere within about two epochs.
            time.sleep(float(rng.uniform(0.5, 2.0 * epoch_s + 2.0)))
            if process.poll() is None:
                process.send_signal(signal.SIGKILL)
                process.wait()
                kills += 1
                epochs_at_kill.append(len(rows_without_wall_time(os.path.join(killed, "log.csv"))))
        if process.wait() == 0:
            break
    rows_match = rows_without_wall_time(os.path.join(killed, "log.csv")) == rows_without_wall_time(
        os.path.join(full, "log.csv"))
    nets_match = same_networks(full, killed)
    leftovers = [p for p in os.listdir(os.path.join(killed, "checkpoints")) if p.endswith(".tmp")]
    print("%s, %d epochs: %d SIGKILLs over %d starts; log rows %s, networks of last.pt and best.pt %s, "
          "%d .tmp files left; epochs logged at each kill: %s" % (
              args.agent, args.epochs, kills, restarts, "identical" if rows_match else "DIFFER",
              "identical" if nets_match else "DIFFER", len(leftovers), epochs_at_kill))
    return 0 if rows_match and nets_match and not leftovers else 1


if __name__ == "__main__":
    sys.exit(main())
