#!/usr/bin/env python3
"""CPU time of one training epoch, per component: updates, actions, env steps, replay sampling (a profile).

Usage::

    python tools/profile_epoch.py --agent gru_td3                      # the recipe, trained weights
    python tools/profile_epoch.py --agent gru_td3 --batch-size 256 --train-every 4

It loads the shipped model's best.pt (learner and optimizer state) into a fresh trainer, runs one recipe epoch
(5,000 env steps in the training world, updates from the first step, then the evaluation and selection
episodes) with ``async_evaluation`` off, and prints JSON: the CPU time (``time.thread_time``, steady on a shared
machine) and wall time of each component and of the whole epoch.  docs/performance.md quotes it.
"""
from __future__ import annotations

import argparse
import collections
import json
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from drl_nav.agents.checkpoint import load_checkpoint  # noqa: E402
from drl_nav.agents.config import AgentConfig, TrainerConfig  # noqa: E402
from drl_nav.agents.policy import HistoryPolicy  # noqa: E402
from drl_nav.agents.replay import SequenceReplayBuffer  # noqa: E402
from drl_nav.agents.td3 import TD3  # noqa: E402
from drl_nav.agents.trainer import Trainer  # noqa: E402
from drl_nav.env import NavEnv  # noqa: E402
from drl_nav.package_files import shipped_dir  # noqa: E402

COMPONENTS = ((TD3, "train", "update"), (HistoryPolicy, "act", "act"), (NavEnv, "step", "env_step"),
              (SequenceReplayBuffer, "sample", "replay_sample"))


def timed(owner, name: str, key: str, cpu: dict, wall: dict) -> None:
    """Replace ``owner.name`` by a wrapper that adds its CPU and wall time to ``cpu[key]`` and ``wall[key]``."""
    method = getattr(owner, name)

    def wrapper(*args, **kwargs):
        cpu_start, wall_start = time.thread_time(), time.perf_counter()
        try:
            return method(*args, **kwargs)
        finally:
            cpu[key] += time.thread_time() - cpu_start
            wall[key] += time.perf_counter() - wall_start

    setattr(owner, name, wrapper)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agent", default="gru_td3", choices=("td3", "gru_td3", "gru_attention_td3"))
    parser.add_argument("--batch-size", type=int, default=AgentConfig.batch_size)
    parser.add_argument("--train-every", type=int, default=AgentConfig.train_every)
    parser.add_argument("--fresh", action="store_true", help="fresh networks instead of the shipped weights")
    args = parser.parse_args()
    cpu, wall = collections.defaultdict(float), collections.defaultdict(float)
    for owner, name, key in COMPONENTS:
        timed(owner, name, key, cpu, wall)
    agent_config = AgentConfig(agent=args.agent, start_steps=0, batch_size=args.batch_size,
                               train_every=args.train_every)
    with tempfile.TemporaryDirectory(prefix="drl_nav-profile-") as run_dir:
        trainer = Trainer(agent_config, TrainerConfig(epochs=1, progress=False),
                          lambda: NavEnv.from_world("train", seed=0), run_dir)
        if not args.fresh:
            model = os.path.join(shipped_dir("models"), args.agent, "checkpoints", "best.pt")
            trainer.learner.load_state_dict(load_checkpoint(model)["learner"])
            trainer.learner.total_it = 0
        cpu_start, wall_start = time.thread_time(), time.perf_counter()
        trainer.run()
        row = trainer.rows[-1]
    print(json.dumps({"agent": args.agent, "batch_size": args.batch_size, "train_every": args.train_every,
                      "cpu_total_s": time.thread_time() - cpu_start, "wall_total_s": time.perf_counter() - wall_start,
                      "cpu_s": dict(cpu), "wall_s": dict(wall), "updates": row["updates"],
                      "eval_episode_length": row["eval_episode_length"]}, indent=1))


if __name__ == "__main__":
    main()
