"""The agent node's train mode: the same learner as ``python -m drl_nav train``, fed by NavState."""
from __future__ import annotations

import os

import numpy as np
import rospy
from geometry_msgs.msg import Twist

from ..agents.config import AgentConfig, TrainerConfig
from ..agents.online import OnlineTrainer
from ..config import build_config, config_to_dict
from ..env.action import action_to_velocity
from ..env.config import EnvConfig
from .agent_node import wait_for_subscriber
from .launch_end import end_launch
from .readiness import announce_ready


def run_training_node(config, env_config: EnvConfig) -> None:
    """Train from the NavState stream until ``~epochs`` epochs are done, then shut the node down.

    Uses the train-mode fields of :class:`drl_nav.ros.agent_node.AgentNodeConfig` (~seed, ~epochs,
    ~epoch_steps, ~eval_episodes, ~select_episodes, ~resume, ~out, ~agent_config).
    """
    from drl_nav.msg import NavState

    trainer_values = {"seed": config.seed, "epochs": config.epochs, "steps_per_epoch": config.epoch_steps,
                      "eval_episodes": config.eval_episodes, "select_episodes": config.select_episodes,
                      "progress": False}
    agent_values = dict(config.agent_config, agent=config.agent)
    out = os.path.abspath(os.path.expanduser(config.out))
    trainer = OnlineTrainer(build_config(AgentConfig, agent_values, source="~agent_config"),
                            build_config(TrainerConfig, trainer_values, source="~trainer"), out,
                            extra_config={"trained_over": "ros", "env": config_to_dict(env_config)},
                            sector_range_scale=env_config.sector_range_scale, omega_max=env_config.omega_max,
                            resume=config.resume)
    cmd = rospy.Publisher("cmd_vel", Twist, queue_size=1, tcp_nodelay=True)
    wait_for_subscriber(cmd)
    state = {"episode": None, "epochs_logged": trainer.epoch}

    def on_state(msg) -> None:
        s = np.asarray(msg.state, dtype=np.float32)
        if msg.episode != state["episode"] or msg.step == 0:
            state["episode"] = msg.episode
            action = trainer.start(s, msg.distance_to_goal)
        else:
            action = trainer.step(s, msg.distance_to_goal, msg.reward, msg.terminated, msg.truncated, msg.outcome)
        if trainer.epoch > state["epochs_logged"]:
            state["epochs_logged"] = trainer.epoch
            row = trainer.rows[-1]
            rospy.loginfo("agent_node: epoch %d/%d  env steps %d  R_epoch %.1f  success %.0f %%" % (
                row["epoch"], trainer.config.epochs, row["env_steps"], row["R_epoch"], 100 * row["success_rate"]))
        if trainer.done:
            cmd.publish(Twist())
            end_launch("agent_node", "training done: %s" % out)
            return
        if action is None:
            return
        command = action_to_velocity(action, env_config)
        twist = Twist()
        twist.linear.x = min(command.v, config.max_speed)
        twist.angular.z = command.omega
        cmd.publish(twist)

    state_sub = rospy.Subscriber("nav_state", NavState, on_state, queue_size=1, tcp_nodelay=True)
    rospy.loginfo("agent_node: training %s into %s" % (config.agent, out))
    announce_ready([cmd, state_sub], "agent_node", "%s training into %s" % (config.agent, out))
    rospy.spin()
