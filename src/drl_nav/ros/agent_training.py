"""The agent node's train mode: the same learner as ``python -m drl_nav train``, fed by NavState.

What it prints matches the in-process command: one line per epoch (the in-process progress line), one
"finished" line with the run's summary, and after Ctrl-C one "interrupted" line saying where training stopped
and which ``last.pt`` a ``resume:=true`` continues from; the node then exits with status 130, as the
in-process command does.
"""
from __future__ import annotations

import os
import sys
import threading
import warnings

import numpy as np
import rospy
from geometry_msgs.msg import Twist
from rospy.core import is_shutdown_requested

from ..agents.config import AgentConfig, TrainerConfig
from ..agents.online import OnlineTrainer
from ..agents.runlog import progress_line, training_summary
from ..config import build_config, config_to_dict
from ..env.action import action_to_velocity
from ..env.config import EnvConfig
from ..training import read_stored_run_config
from .agent_node import wait_for_subscriber
from .launch_end import EXIT_INTERRUPTED, end_launch, log_interrupted
from .readiness import announce_ready
from .shutdown import quiet_at_shutdown

STOP_WAIT_S = 10.0
"""Wall seconds Ctrl-C waits for a state being handled (an epoch's checkpoints being written) to finish."""


def build_trainer(config, env_config: EnvConfig) -> OnlineTrainer:
    """The online trainer of the node's ``~params``; its warnings (a run too short to learn) are logged."""
    trainer_values = {"seed": config.seed, "epochs": config.epochs, "steps_per_epoch": config.epoch_steps,
                      "eval_episodes": config.eval_episodes, "select_episodes": config.select_episodes,
                      "progress": False}
    agent_values = dict(config.agent_config, agent=config.agent)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        trainer = OnlineTrainer(build_config(AgentConfig, agent_values, source="~agent_config"),
                                build_config(TrainerConfig, trainer_values, source="~trainer"),
                                os.path.abspath(os.path.expanduser(config.out)),
                                extra_config={"trained_over": "ros", "env": config_to_dict(env_config)},
                                sector_range_scale=env_config.sector_range_scale, omega_max=env_config.omega_max,
                                resume=config.resume, read_stored_config=read_stored_run_config)
    for warning in caught:
        rospy.logwarn("agent_node: %s" % warning.message)
    return trainer


class TrainingNode:
    """Answers every NavState with the trainer's action; logs each epoch; ends the launch when training is done."""

    def __init__(self, config, env_config: EnvConfig, trainer: OnlineTrainer) -> None:
        from drl_nav.msg import NavState

        self.config, self.env_config, self.trainer = config, env_config, trainer
        self.out = trainer.run_dir
        self._lock = threading.Lock()  # one state at a time; Ctrl-C waits for the one being handled
        self._stopped = False  # training done, or interrupted: answer no more states
        self._episode = None
        self._epochs_logged = trainer.epoch
        self.cmd = rospy.Publisher("cmd_vel", Twist, queue_size=1, tcp_nodelay=True)
        wait_for_subscriber(self.cmd)
        self.state_sub = rospy.Subscriber("nav_state", NavState, self._on_state, queue_size=1, tcp_nodelay=True)

    def _on_state(self, msg) -> None:
        with self._lock:
            if self._stopped or is_shutdown_requested():
                return
            self._handle(msg)

    def _handle(self, msg) -> None:
        trainer = self.trainer
        s = np.asarray(msg.state, dtype=np.float32)
        if msg.episode != self._episode or msg.step == 0:
            self._episode = msg.episode
            action = trainer.start(s, msg.distance_to_goal)
        else:
            action = trainer.step(s, msg.distance_to_goal, msg.reward, msg.terminated, msg.truncated, msg.outcome)
        if trainer.epoch > self._epochs_logged:
            self._epochs_logged = trainer.epoch
            self._log_epoch(trainer.rows[-1])
        if trainer.done:
            self._stopped = True
            self._publish(Twist())
            end_launch("agent_node", training_summary(self.config.agent, self.out, trainer.rows))
            return
        if action is None:
            return
        command = action_to_velocity(action, self.env_config)
        twist = Twist()
        twist.linear.x = min(command.v, self.config.max_speed)
        twist.angular.z = command.omega
        self._publish(twist)

    def _publish(self, twist: Twist) -> None:
        with quiet_at_shutdown():  # Ctrl-C closed the topic while this state was handled: nothing to answer
            self.cmd.publish(twist)

    def _log_epoch(self, row) -> None:
        """The in-process trainer's epoch line (success of the last training episodes, the epoch's R_epoch)."""
        epochs, steps = self.trainer.config.epochs, self.trainer.config.steps_per_epoch
        rospy.loginfo("agent_node: %s" % progress_line(int(row["epoch"]), epochs, int(row["env_steps"]),
                                                        epochs * steps, self.trainer.core.recent_success,
                                                        row["R_epoch"]))

    def run(self) -> int:
        """Train until done or shut down; return the exit status: 0, or 130 when interrupted (Ctrl-C)."""
        rospy.loginfo("agent_node: training %s into %s" % (self.config.agent, self.out))
        announce_ready([self.cmd, self.state_sub], "agent_node", "%s training into %s" % (self.config.agent,
                                                                                        self.out))
        rospy.spin()
        return self.stop()

    def stop(self) -> int:
        """Answer no more states (after the one being handled); log where an unfinished training stopped."""
        locked = self._lock.acquire(timeout=STOP_WAIT_S)
        try:
            finished = self._stopped
            self._stopped = True
            if finished:
                return 0
            log_interrupted("agent_node", self.interruption())
            return EXIT_INTERRUPTED
        finally:
            if locked:
                self._lock.release()

    def interruption(self) -> str:
        """Where training stopped and what a resume continues from."""
        trainer = self.trainer
        where = "training stopped in epoch %d/%d at env step %d" % (
            trainer.epoch + 1, trainer.config.epochs, trainer.env_steps)
        if not trainer.rows:
            return "%s, before its first epoch ended: no checkpoint to resume from" % where
        last = trainer.rows[-1]
        return "%s; %s (epoch %d, env step %d) kept: resume with resume:=true out:=%s" % (
            where, os.path.join(self.out, "checkpoints", "last.pt"), int(last["epoch"]), int(last["env_steps"]),
            self.out)


def run_training_node(config, env_config: EnvConfig) -> None:
    """Train from the NavState stream until ``~epochs`` epochs are done, then end the launch; exit with status
    130 when interrupted first.

    Uses the train-mode fields of :class:`drl_nav.ros.agent_node.AgentNodeConfig` (~seed, ~epochs,
    ~epoch_steps, ~eval_episodes, ~select_episodes, ~resume, ~out, ~agent_config).
    """
    node = TrainingNode(config, env_config, build_trainer(config, env_config))
    code = node.run()
    if code:
        sys.exit(code)
