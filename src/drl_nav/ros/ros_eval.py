"""``evaluate --ros``: the test protocol played through the real nodes instead of in-process.

One private roscore serves the whole evaluation.  For each agent, world and sensor-noise setting,
``test.launch`` runs the world node (lockstep), gazebo_env (resetting with the plan's seeds) and the
agent node in test mode: a learned agent's checkpoint, or the DWA baseline (``agent:=dwa``, no model, the
evaluation's :class:`~drl_nav.baselines.dwa.DWAConfig` as ``~dwa``); this process listens to
``r1/nav_state``, ``odom`` and ``r1/episode_result`` and turns each finished episode into the same
:class:`EpisodeRecord` as the in-process runner.  Metrics that need the map (the shortest path, the
clearance) use the episode that the same seed draws in-process: start, goal and boxes are the same by
construction.
"""
from __future__ import annotations

import os
import threading
import time
from collections import defaultdict
from typing import Any, Dict, List, Sequence, Tuple

import numpy as np
import yaml

from ..baselines.dwa import DWAConfig
from ..checkpoint_paths import resolve_checkpoint
from ..config import UserError, config_to_dict
from ..eval.episodes.policies import DWA_SPEC
from ..eval.episodes.protocol import EpisodeSpec
from ..eval.episodes.records import EpisodeRecord
from ..eval.episodes.runner import WorldEnvs
from ..eval.metrics.clearance import min_footprint_clearance
from .launcher import PrivateRosMaster

ROBOT = "r1"
"""Namespace of the robot's topics in the evaluated launch (test.launch's ``robot``)."""
EPISODE_TIMEOUT_S = 120.0
"""Wall seconds an episode may take over ROS before the run is abandoned with an error."""


class RosEvaluationError(UserError, RuntimeError):
    """The nodes of an ``evaluate --ros`` run stopped before its episodes were done (the CLI prints it in one line)."""


def launch_errors(log: str) -> str:
    """The launch's FATAL and ERROR lines, whole (roslaunch's colour codes removed), as ``: a; b``."""
    from .run_launch import ANSI

    lines = []
    for line in log.splitlines():
        line = ANSI.sub("", line).strip()
        if line.startswith(("[FATAL]", "[ERROR]")) or "process has died" in line:
            lines.append(line)
    return (": " + "; ".join(lines)) if lines else ""


def dwa_argument(config: DWAConfig) -> str:
    """test.launch's ``dwa`` argument for ``config``: a YAML flow mapping of the fields that differ from the
    defaults (``{}`` for the defaults), which agent_node reads back into a DWAConfig (``~dwa``)."""
    defaults = config_to_dict(DWAConfig())
    changed = {key: value for key, value in config_to_dict(config).items() if value != defaults[key]}
    return yaml.safe_dump(changed, default_flow_style=True, width=float("inf")).strip()


def agent_arguments(agent: Any) -> Dict[str, object]:
    """test.launch's arguments that choose ``agent``: DWA with its settings, or a learned agent's checkpoint
    (absolute: the nodes run in ROS_HOME, not here)."""
    if agent.kind == DWA_SPEC:
        return {"agent": DWA_SPEC, "dwa": dwa_argument(agent.policy.config)}
    return {"agent": agent.kind, "model": os.path.abspath(resolve_checkpoint(agent.model))}


class RosEvaluation:
    """A roscore and a listening node for a whole ``evaluate --ros`` run (use as a context manager)."""

    def __enter__(self) -> RosEvaluation:
        self.master = PrivateRosMaster().__enter__()
        import rospy
        from nav_msgs.msg import Odometry

        from drl_nav.msg import EpisodeResult, NavState

        rospy.init_node("drl_nav_evaluate", anonymous=True, disable_signals=True)
        self._lock = threading.Lock()
        self._reset_buffers()
        self._subs = [rospy.Subscriber("odom", Odometry, self._on_odom, queue_size=10000),
                      rospy.Subscriber(ROBOT + "/nav_state", NavState, self._on_state, queue_size=10000),
                      rospy.Subscriber(ROBOT + "/episode_result", EpisodeResult, self._on_result, queue_size=1000)]
        return self

    def __exit__(self, *exc) -> None:
        import rospy

        rospy.signal_shutdown("evaluation done")
        self.master.__exit__(*exc)

    def _reset_buffers(self) -> None:
        with self._lock:
            self._odom: Dict[Tuple[int, int], Tuple[float, float, float]] = {}
            self._states: Dict[int, List[Tuple[int, Tuple[int, int]]]] = defaultdict(list)
            self._results: List[Any] = []

    def _on_odom(self, msg) -> None:
        stamp = (msg.header.stamp.secs, msg.header.stamp.nsecs)
        with self._lock:
            self._odom[stamp] = (msg.pose.pose.position.x, msg.pose.pose.position.y, msg.twist.twist.angular.z)

    def _on_state(self, msg) -> None:
        with self._lock:
            self._states[msg.episode].append((msg.step, (msg.header.stamp.secs, msg.header.stamp.nsecs)))

    def _on_result(self, msg) -> None:
        with self._lock:
            self._results.append(msg)

    def run(self, envs: WorldEnvs, agent: Any, plan: Sequence[EpisodeSpec]) -> List[EpisodeRecord]:
        """Play ``plan`` for ``agent`` (a learned policy or the DWA baseline) in ``envs.world`` through the nodes."""
        records: List[EpisodeRecord] = []
        groups: Dict[Tuple[float, float], List[EpisodeSpec]] = {}
        for spec in plan:
            groups.setdefault((spec.noise_std, spec.dropout), []).append(spec)
        for (noise_std, dropout), specs in groups.items():
            self._reset_buffers()
            # The nodes run in ROS_HOME, not here: every path they get is absolute.
            launch = self.master.launch("test.launch", dict(agent_arguments(agent), **{
                "world": os.path.abspath(envs.world.path), "robot": ROBOT,
                "episodes": len(specs), "mode": "lockstep", "noise_std": noise_std, "dropout": dropout,
                "episode_seeds": "[%s]" % ",".join(str(s.seed) for s in specs),
                "max_steps": envs.max_steps or 0,
            }))
            deadline = time.time() + EPISODE_TIMEOUT_S * len(specs)
            while True:
                with self._lock:
                    finished = len(self._results)
                if finished >= len(specs):
                    break
                if launch.poll() is not None or time.time() > deadline:
                    why = "the launch ended" if launch.poll() is not None else "timed out"
                    raise RosEvaluationError(
                        "evaluate --ros: %s in %s stopped after %d of %d episodes (%s)%s; full log: %s"
                        % (agent.label, envs.world.name, finished, len(specs), why,
                           launch_errors(self.master.log("test")), self.master.log_path("test")))
                time.sleep(0.05)
            time.sleep(0.2)  # the last odom and states of the episode arrive before its result is acted on
            with self._lock:
                results, states, odom = list(self._results), dict(self._states), dict(self._odom)
            records += [self._record(envs, agent, spec, result, states, odom)
                        for spec, result in zip(specs, results)]
            try:
                launch.wait(timeout=30)
            except Exception:  # noqa: BLE001 - the master's shutdown ends it
                pass
        return records

    @staticmethod
    def _record(envs: WorldEnvs, agent: Any, spec: EpisodeSpec, result: Any, states: dict, odom: dict
                ) -> EpisodeRecord:
        if int(result.seed) != int(spec.seed):
            raise RuntimeError("evaluate --ros: expected the episode of seed %d, got seed %d"
                               % (spec.seed, result.seed))
        steps = sorted(states.get(result.episode, []))
        poses = [odom[stamp] for _, stamp in steps if stamp in odom]
        xs = np.asarray([p[0] for p in poses])
        ys = np.asarray([p[1] for p in poses])
        omegas = [abs(p[2]) for p in poses[1:]]
        env = envs.get(spec.noise_std, spec.dropout)
        env.reset(seed=spec.seed)  # the same draw as the world node's: start, goal and boxes
        episode = env.episode
        return EpisodeRecord(
            agent=agent.name, world=envs.world.name, index=spec.index, seed=spec.seed, nominal=spec.nominal,
            noise_std=spec.noise_std, dropout=spec.dropout, outcome=result.outcome, steps=int(result.steps),
            episode_return=float(result.episode_return), path_length=float(result.path_length),
            shortest_path_length=envs.shortest_paths.length(env),
            mean_abs_omega=float(np.mean(omegas)) if omegas else 0.0,
            min_clearance=min_footprint_clearance(env.simulator.blocked, envs.world.grid,
                                                  env.sim_config.robot.radius, xs, ys) if len(xs) else float("nan"),
            start=(episode.start.x, episode.start.y, episode.start.yaw), goal=tuple(episode.goal),
            xs=xs, ys=ys, boxes=tuple(episode.boxes), bag=None,
        )
