"""``python -m drl_nav bench ros``: control steps per second through a real roscore (a benchmark, not a test).

A private roscore, ``env.launch`` (world node in lockstep + gazebo_env) and the constant agent
(:mod:`drl_nav.ros.constant_agent`): each step is cmd_vel -> world (3 ticks, one scan) -> scan, odom,
contact -> gazebo_env -> NavState -> agent, over TCP between three processes.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from typing import Dict, Optional, Sequence

from .launcher import PrivateRosMaster


def bench_ros(steps: int = 2000, world: str = "train", seed: int = 0, action: Sequence[float] = (0.0, 0.0),
              timeout: float = 300.0, log_dir: Optional[str] = None) -> Dict[str, object]:
    """Run ``steps`` control steps of a constant-action agent over ROS; return the figures.

    ``action`` (in [-1, 1]^2; the default drives straight at 0.5 m/s, so episodes end in collisions
    and resets are part of the measurement).  Returns ``steps_per_s`` (NavStates per wall second,
    each episode's step 0 included), ``transitions_per_s`` (steps >= 1 only), ``step_ms_median`` and
    ``step_ms_p99`` (wall time between two NavStates), ``steps``, ``episodes``, ``seconds``, and the
    setup: ``world``, ``mode``, ``startup_s`` (roscore + launch until the first NavState).
    ``log_dir``: where the roscore and the nodes log (default: a new temporary directory).
    """
    started = time.time()
    with PrivateRosMaster(log_dir) as master:
        master.launch("env.launch", {"world": world, "mode": "lockstep", "seed": seed})
        out = os.path.join(master.log_dir, "constant_agent.json")
        cmd = [sys.executable, "-m", "drl_nav.ros.constant_agent", "--steps", str(steps), "--timeout", str(timeout),
               "--out", out, "--action", str(float(action[0])), str(float(action[1]))]
        agent = master.start(cmd, "constant_agent")
        try:
            agent.wait(timeout=timeout + 60.0)
        except subprocess.TimeoutExpired:
            pass
        if not os.path.exists(out):
            raise RuntimeError("the constant agent reported nothing; logs in %s:\n%s\n%s"
                               % (master.log_dir, master.log("constant_agent")[-2000:], master.log("env")[-3000:]))
        with open(out) as handle:
            figures = json.load(handle)
        if not figures.get("finished"):
            raise RuntimeError("the constant agent timed out after %d of %d steps; logs in %s:\n%s"
                               % (figures.get("steps", 0), steps, master.log_dir, master.log("env")[-3000:]))
    figures.update(world=world, mode="lockstep", seed=seed, action=[float(a) for a in action],
                   startup_s=figures.pop("first_state_time") - started)
    figures.pop("finished", None)
    return figures


if __name__ == "__main__":
    print(json.dumps(bench_ros(steps=int(sys.argv[1]) if len(sys.argv) > 1 else 2000), indent=2, sort_keys=True))
