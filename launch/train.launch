<?xml version="1.0"?>
<!-- Train an agent online over ROS: world node (lockstep, so training runs as fast as the CPU allows and
     is reproducible) + gazebo_env + agent_node in train mode (exploration, replay buffer, TD3 updates,
     evaluation each epoch). The run directory `out` receives its config, logs and checkpoints; the launch
     ends when training does. The log reads as python -m drl_nav train's: one line per epoch (verbose:=true
     adds the per-episode lines), and after Ctrl-C "agent_node: interrupted: training stopped in epoch k/N
     at env step n; OUT/checkpoints/last.pt (epoch k-1, ...) kept: resume with resume:=true ...", after
     which python -m drl_nav.ros.run_launch exits 130. Relative names throughout: include it inside
     <group ns="..."> to train several seeds side by side (docs/ros_usage.md: /clock and /tf must be
     remapped per group). -->
<launch>
  <arg name="agent" default="gru_attention_td3" doc="td3, gru_td3 or gru_attention_td3."/>
  <arg name="robot" default="r1" doc="Namespace of the robot's topics (cmd_vel, nav_state, episode_result...): r1 gives /r1/cmd_vel."/>
  <arg name="seed" default="0" doc="Seed of the agent (weights, exploration, replay) and of the world's first episode."/>
  <arg name="epochs" default="" doc="Training epochs; empty = agent_node's default (~epochs)."/>
  <arg name="out" default="drl_nav_runs/$(arg agent)_seed$(arg seed)" doc="Run directory (config, logs, checkpoints/best.pt); a relative path is relative to ROS_HOME (~/.ros by default)."/>
  <arg name="epoch_steps" default="" doc="Env steps per epoch; empty = agent_node's default (~epoch_steps)."/>
  <arg name="eval_episodes" default="" doc="Noise-free episodes after each epoch (R_epoch); empty = agent_node's default."/>
  <arg name="select_episodes" default="" doc="Noise-free episodes after R_epoch's that choose best.pt; empty = agent_node's default (50)."/>
  <arg name="resume" default="false" doc="Continue the run in out from its checkpoints/last.pt (replay and RNG states included)."/>
  <arg name="world" default="train" doc="The training world (train) or a path to a world YAML."/>
  <arg name="rviz" default="false" doc="Open rviz with the drl_nav display config (slows training down)."/>
  <arg name="verbose" default="false" doc="false: one line per epoch, as python -m drl_nav train (world_node's and gazebo_env's per-episode lines are DEBUG); true: those lines too, at INFO (three per episode)."/>
  <arg name="v_max" default="" doc="Largest forward speed, m/s, shared by every node (robot_limits); empty = the configs' default."/>
  <arg name="omega_max" default="" doc="Largest turn rate, rad/s, shared by every node (robot_limits); empty = the configs' default."/>
  <arg name="control_period" default="" doc="Sim time between two control steps, s, shared by every node (robot_limits); empty = the default."/>

  <include file="$(find drl_nav)/launch/env.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="mode" value="lockstep"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="required" value="true"/>
    <arg name="wait_for_agent" value="true"/>
    <arg name="robot" value="$(arg robot)"/>
    <arg name="verbose" value="$(arg verbose)"/>
    <arg name="v_max" value="$(arg v_max)"/>
    <arg name="omega_max" value="$(arg omega_max)"/>
    <arg name="control_period" value="$(arg control_period)"/>
  </include>

  <node pkg="drl_nav" type="agent_node" name="agent_node" output="screen" required="true" clear_params="true">
    <rosparam command="load" file="$(find drl_nav)/config/agent.yaml"/>
    <param name="mode" value="train"/>
    <param name="agent" value="$(arg agent)"/>
    <param name="seed" value="$(arg seed)"/>
    <param if="$(eval arg('epochs') != '')" name="epochs" value="$(arg epochs)"/>
    <param if="$(eval arg('epoch_steps') != '')" name="epoch_steps" value="$(arg epoch_steps)"/>
    <param if="$(eval arg('eval_episodes') != '')" name="eval_episodes" value="$(arg eval_episodes)"/>
    <param if="$(eval arg('select_episodes') != '')" name="select_episodes" value="$(arg select_episodes)"/>
    <param name="resume" value="$(arg resume)"/>
    <param name="out" value="$(arg out)"/>
    <remap from="cmd_vel" to="$(arg robot)/cmd_vel"/>
    <remap from="nav_state" to="$(arg robot)/nav_state"/>
    <remap from="episode_result" to="$(arg robot)/episode_result"/>
    <remap from="agent_ready" to="$(arg robot)/agent_ready"/>
    <remap from="attention" to="$(arg robot)/attention"/>
  </node>
</launch>
