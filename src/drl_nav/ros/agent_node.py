"""The agent node: a trained (or training) TD3 / GRU-TD3 / GRU-Attention TD3 policy, or the DWA baseline,
behind ROS topics."""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from typing import Any, Dict, Tuple

import numpy as np
import rospy
from geometry_msgs.msg import Twist
from std_msgs.msg import Float32MultiArray

from ..agents.checkpoint import CheckpointError
from ..agents.policy import HistoryPolicy
from ..baselines.dwa import DWAConfig, DWAPolicy
from ..checkpoint_paths import resolve_checkpoint
from ..config import ConfigError, build_config, require_ints
from ..env.action import action_to_velocity
from ..env.config import EnvConfig
from ..env.recovery import RecoveryConfig, StuckRecovery
from ..eval.episodes.policies import checkpoint_global_path
from .launch_end import end_launch
from .params import read_config
from .readiness import announce_ready
from .scan_fed_policy import ScanFedPolicy
from .shared_limits import apply_limits, read_robot_limits
from .shutdown import quiet_at_shutdown, shutdown_when_launcher_exits

MODES = ("test", "train")
BASELINE = "dwa"
"""The ``~agent`` that runs the DWA baseline (test mode, no ``~model``)."""
DEFAULT_AGENT = "gru_attention_td3"
"""The agent an empty ``~agent`` trains (train mode), and whose shipped model an empty ``~model`` runs."""


@dataclass
class AgentNodeConfig:
    """The agent node's ``~params``."""

    mode: str = "test"
    """``test``: run a checkpoint without noise; ``train``: learn online (exploration, replay, updates)."""
    agent: str = ""
    """td3, gru_td3 or gru_attention_td3 (test mode: a checkpoint of another agent is refused), or dwa (the DWA
    baseline on the scan and state, test mode, no ``~model``); empty: the agent that ``~model``'s checkpoint
    holds (test mode), gru_attention_td3 (train mode)."""
    model: str = ""
    """Checkpoint file (``.pt``), model directory (its ``checkpoints/best.pt``, else ``last.pt``) or a shipped
    model's name (see :mod:`drl_nav.checkpoint_paths`), test mode; empty: the shipped model of ``~agent``
    (gru_attention_td3's when ``~agent`` is empty too); unused by ``~agent dwa``."""
    episodes: int = 0
    """End the launch (as Ctrl-C would; only this node under rosrun) after this many episodes; 0 = never."""
    log_episodes: bool = True
    """Test mode: log each finished episode at INFO; false: at DEBUG, as world_node's and gazebo_env's
    ``~log_episodes`` (test.launch's ``verbose`` sets all three)."""
    max_speed: float = 1.0
    """Safety cap on the commanded linear speed, m/s (below the env's v_max on a real robot)."""
    stop_at_episode_end: bool = False
    """Publish a zero Twist when an episode ends (on for a real robot whose driver keeps the last command;
    off in simulation, where a lockstep world would take one more step)."""
    recovery: bool = False
    """Test mode, a learned agent: turn the robot in place towards the goal (or the route's waypoint) when it has
    stood nearly still for a while, then hand back to the policy (:mod:`drl_nav.env.recovery`, its defaults; as
    ``evaluate --recovery``)."""
    env: Dict[str, Any] = field(default_factory=dict)
    """drl_nav.env.EnvConfig overrides; must match the gazebo_env node's (v_max, omega_max)."""
    dwa: Dict[str, Any] = field(default_factory=dict)
    """``~agent dwa``: drl_nav.baselines.DWAConfig overrides (``evaluate --ros`` passes the evaluation's); an
    unknown key or a bad value is an error whatever the agent."""
    seed: int = 0
    """Train mode: seed of the networks, exploration and replay sampling."""
    epochs: int = 10
    """Train mode: epochs to train; the node shuts down after the last one."""
    epoch_steps: int = 5000
    """Train mode: env steps per epoch."""
    eval_episodes: int = 10
    """Train mode: noise-free episodes after each epoch; their mean return is R_epoch."""
    select_episodes: int = 50
    """Train mode: further noise-free episodes after R_epoch's that choose best.pt (success rate, then mean
    return), as ``TrainerConfig.select_episodes`` in-process; 0 = choose on R_epoch's episodes."""
    resume: bool = False
    """Train mode: continue the run in ``out`` from its checkpoints/last.pt (learner, replay, RNG states)."""
    out: str = "train_output"
    """Train mode: run directory (log.csv, config.yaml, checkpoints/)."""
    agent_config: Dict[str, Any] = field(default_factory=dict)
    """Train mode: drl_nav.agents.AgentConfig overrides (the agent name comes from ~agent)."""

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError("mode must be one of %s, got '%s'" % (", ".join(MODES), self.mode))
        if self.mode == "train" and not self.agent:
            self.agent = DEFAULT_AGENT
        if not self.max_speed > 0:  # also refuses NaN
            raise ValueError("max_speed must be > 0 m/s, got %r" % self.max_speed)
        require_ints(self, (("episodes", 0), ("seed", 0), ("epochs", 1), ("epoch_steps", 1), ("eval_episodes", 1),
                            ("select_episodes", 0)))


def wait_for_subscriber(publisher: rospy.Publisher) -> None:
    """Block (wall clock: sim time stands still in lockstep) until the world listens to our commands.

    In lockstep the world moves only on a command, and the latched step 0 arrives as soon as nav_state
    is subscribed; a first command sent before the world is connected would be lost and stall the run.
    """
    while publisher.get_num_connections() == 0 and not rospy.is_shutdown():
        rospy.loginfo_throttle(5.0, "agent_node: waiting for a subscriber of %s" % publisher.resolved_name)
        time.sleep(0.05)


def warm_up(policy: HistoryPolicy) -> None:
    """One action on a zero state, then forget it: torch's first call is slow, an episode's first step is not."""
    policy.act(np.zeros(policy.learner.state_dim, dtype=np.float32))
    policy.reset()


class AgentNode:
    """Answers every live NavState with one velocity command from the policy."""

    def __init__(self, config: AgentNodeConfig, policy: HistoryPolicy, env_config: EnvConfig) -> None:
        from drl_nav.msg import NavState

        self.config = config
        self.policy = policy
        self.env_config = env_config
        self._episode = None
        self._episodes_done = 0
        self.recovery = None
        """The stuck-robot recovery (``~recovery``, a learned agent), else None."""
        if config.recovery and not isinstance(policy, ScanFedPolicy):
            self.recovery = StuckRecovery(RecoveryConfig(), env_config)
        from drl_nav.msg import EpisodeResult

        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1, tcp_nodelay=True)
        self.attention_pub = rospy.Publisher("attention", Float32MultiArray, queue_size=1)
        wait_for_subscriber(self.cmd_pub)
        # Episodes are counted from EpisodeResult: a NavState may be dropped (queue of 1), a result is not.
        self.result_sub = rospy.Subscriber("episode_result", EpisodeResult, self._on_result, queue_size=10)
        self.state_sub = rospy.Subscriber("nav_state", NavState, self._on_state, queue_size=1, tcp_nodelay=True)

    def announce_ready(self, description: str) -> None:
        """Tell gazebo_env (``~wait_for_agent``) that episodes may start: every topic is connected."""
        announce_ready([self.cmd_pub, self.result_sub, self.state_sub] + list(getattr(self.policy, "subscribers", [])),
                       "agent_node", description)

    def _on_result(self, msg) -> None:
        self._episodes_done += 1
        log = rospy.loginfo if self.config.log_episodes else rospy.logdebug
        log("agent_node: episode %d ended: %s after %d steps" % (msg.episode, msg.outcome, msg.steps))
        if self.config.episodes and self._episodes_done == self.config.episodes:
            with quiet_at_shutdown():
                self.cmd_pub.publish(Twist())
            end_launch("agent_node", "%d episodes done" % self._episodes_done)

    def _on_state(self, msg) -> None:
        with quiet_at_shutdown():
            self._act_on(msg)

    def _act_on(self, msg) -> None:
        """Answer one NavState with a cmd_vel (a stop at an episode's end, if so configured)."""
        if msg.episode != self._episode or msg.step == 0:
            self._episode = msg.episode
            self.policy.reset()  # a new episode: forget the history
            if self.recovery is not None:
                self.recovery.reset()
        if msg.terminated or msg.truncated:
            if self.config.stop_at_episode_end:
                self.cmd_pub.publish(Twist())
            return
        state = np.asarray(msg.state, dtype=np.float32)
        if isinstance(self.policy, ScanFedPolicy):  # DWA: the state and the scan of its stamp
            action = self.policy.act(state, msg.header.stamp.to_nsec())
        else:
            action = self.policy.act(state)
        if self.recovery is not None:
            turning = self.recovery.turning
            action = self.recovery.filter(state, action)
            if self.recovery.turning and not turning:
                rospy.loginfo("agent_node: episode %d: stuck at step %d, turning towards the goal"
                              % (msg.episode, msg.step))
        command = action_to_velocity(action, self.env_config)
        if not command.valid:
            rospy.logwarn_throttle(5.0, "agent_node: the policy returned a non-finite action; stopping")
        twist = Twist()
        twist.linear.x = min(command.v, self.config.max_speed)
        twist.angular.z = command.omega
        self.cmd_pub.publish(twist)
        attention = self.policy.attention
        if attention is not None and self.attention_pub.get_num_connections():
            self.attention_pub.publish(Float32MultiArray(data=attention.tolist()))


def route_check(checkpoint: str, trained_route: Dict[str, Any], env_global_path: Any,
                env_use_map: Any) -> Tuple[bool, str]:
    """(whether to warn, the line to log) for a checkpoint trained along ``trained_route`` (its run's
    ``global_path`` section), given the sibling gazebo_env's ``global_path`` and ``global_path_config/use_map``
    parameters (``env_global_path`` None: no such parameter, e.g. gazebo_env started by hand elsewhere)."""
    mode = "true" if trained_route.get("use_map", True) else "scan"
    needs = ("%s was trained along a global path (global_path:=%s): its goal components must be the route's "
             "waypoint" % (checkpoint, mode))
    if env_global_path is None:
        return True, needs + "; no gazebo_env beside this node to check, so run it with global_path:=%s" % mode
    if not env_global_path:
        return True, needs + ", but gazebo_env runs without one: run it with global_path:=%s" % mode
    env_mode = "true" if env_use_map else "scan"
    if env_mode != mode:
        return True, needs + (", but gazebo_env runs with global_path:=%s: run it with global_path:=%s"
                               % (env_mode, mode))
    return False, needs + ", as gazebo_env does"


def main() -> None:
    """Run the agent node.

    Names are relative; the launch files remap them into the robot's namespace (robot:=r1: /r1/cmd_vel...).
    Subscribes: nav_state (drl_nav/NavState): the 24-value state; a new episode number (or step 0)
      clears the history; a terminated or truncated state gets no command. ~agent dwa also: scan
      (sensor_msgs/LaserScan), paired with each state by stamp.
    Publishes: cmd_vel (geometry_msgs/Twist): linear.x = (a0 + 1) / 2 m/s (capped at ~max_speed),
      angular.z = a1 rad/s; attention (std_msgs/Float32MultiArray): GRU-Att's weights over the history;
      agent_ready (std_msgs/String, latched): the policy is loaded and every topic connected.
    Params: ~mode (test|train, "test"), ~agent (str, "": the checkpoint's), ~model (checkpoint .pt,
      model dir or shipped model's name, test mode; "": the shipped model of ~agent), ~episodes (int: end
      the launch after this many; 0 = never), ~log_episodes (bool, true: each finished episode at INFO;
      false: at DEBUG), ~max_speed (m/s, 1.0), ~recovery (bool, false: turn a stuck robot towards the goal,
      drl_nav.env.recovery),
      ~env (dict of EnvConfig overrides), ~dwa (dict of DWAConfig overrides, ~agent dwa; {} = the defaults);
      robot_limits (parent namespace, see drl_nav.ros.shared_limits):
      v_max and omega_max shared with world_node and gazebo_env (a different ~env/v_max is an error).
    """
    rospy.init_node("agent_node")
    shutdown_when_launcher_exits()
    try:
        config = read_config(AgentNodeConfig)
        env = apply_limits(read_robot_limits(), config.env, {"v_max": "v_max", "omega_max": "omega_max"},
                           rospy.get_name(), prefix="env/")
        env_config = build_config(EnvConfig, env, source="%s ~env" % rospy.get_name())
        dwa_config = build_config(DWAConfig, config.dwa, source="%s ~dwa" % rospy.get_name())
        if config.mode == "train" and config.agent == BASELINE:
            raise ConfigError("~agent dwa runs in test mode only (it does not learn)")
        if config.mode == "train":
            from .agent_training import run_training_node

            run_training_node(config, env_config)
            return
        if config.agent == BASELINE:
            policy = ScanFedPolicy(DWAPolicy(dwa_config, env_config))
            checkpoint = "the DWA baseline" + (" (~dwa %s)" % config.dwa if config.dwa else "")
        else:
            checkpoint = resolve_checkpoint(config.model or config.agent or DEFAULT_AGENT, "~model")
            policy = HistoryPolicy.from_checkpoint(checkpoint, config.agent or None)
            config.agent = policy.learner.agent
            route = checkpoint_global_path(checkpoint)
            if route is not None:
                namespace = rospy.get_namespace()
                warn, line = route_check(checkpoint, route,
                                         rospy.get_param(namespace + "gazebo_env/global_path", None),
                                         rospy.get_param(namespace + "gazebo_env/global_path_config/use_map", True))
                (rospy.logwarn if warn else rospy.loginfo)("agent_node: " + line)
    except (CheckpointError, ConfigError, ValueError) as exc:
        rospy.logfatal("agent_node: %s" % exc)
        sys.exit(1)
    if isinstance(policy, HistoryPolicy):
        warm_up(policy)
    node = AgentNode(config, policy, env_config)
    rospy.loginfo("agent_node: %s policy from %s" % (config.agent, checkpoint))
    node.announce_ready("%s from %s" % (config.agent, checkpoint))
    rospy.spin()
