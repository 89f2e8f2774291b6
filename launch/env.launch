<?xml version="1.0"?>
<!-- The RL environment over ROS: the world node and gazebo_env (scan/odom/contact -> NavState).
     Relative names throughout: include it under a namespace (<group ns>, ROS_NAMESPACE) to run
     several side by side. An agent subscribes ROBOT/nav_state and answers on ROBOT/cmd_vel (robot:=r1). -->
<launch>
  <arg name="world" default="train" doc="A shipped world (train, test1, test2, test3) or a path to a world YAML."/>
  <arg name="robot" default="r1" doc="Namespace of the robot's topics (cmd_vel, nav_state, episode_result...): r1 gives /r1/cmd_vel."/>
  <arg name="mode" default="lockstep" doc="lockstep: each command (robot/cmd_vel) advances one control period; realtime: the world ticks on a timer."/>
  <arg name="real_time_factor" default="1.0" doc="Sim seconds per wall second in realtime mode; 0 = as fast as the agent answers (lockstep)."/>
  <arg name="seed" default="0" doc="Seed of the first episode; later ones continue the world's RNG stream (as NavEnv(seed=seed) reset again and again)."/>
  <arg name="episode_seeds" default="[]" doc="YAML list of seeds of the first episodes, e.g. [3, 7, 11] (each as NavEnv.reset(seed=s)); [] = use seed."/>
  <arg name="max_episodes" default="0" doc="Stop resetting after this many finished episodes; 0 = never."/>
  <arg name="noise_std" default="0.0" doc="Laser range noise standard deviation, m."/>
  <arg name="dropout" default="0.0" doc="Probability that a laser beam is dropped (NaN)."/>
  <arg name="max_steps" default="0" doc="Episode step limit (agent actions); 0 = the world's scenario.max_steps."/>
  <arg name="rviz" default="false" doc="Open rviz with the drl_nav display config."/>
  <arg name="required" default="false" doc="End the whole launch when the world node or gazebo_env exits."/>
  <arg name="wait_for_agent" default="false" doc="Start the world paused and hold the first episode until the agent announces robot/agent_ready (agent_node does)."/>
  <arg name="verbose" default="true" doc="Log each episode (world_node's reset, gazebo_env's start and end) at INFO; false: at DEBUG."/>
  <arg name="wait_for_subscribers" default="[]" doc="With wait_for_agent: YAML list of nodes (e.g. [recorder]) that must be connected to every publisher of their topics before episode 1."/>

  <arg name="v_max" default="" doc="Largest forward speed, m/s, shared by every node (robot_limits); empty = the configs' default."/>
  <arg name="omega_max" default="" doc="Largest turn rate, rad/s, shared by every node (robot_limits); empty = the configs' default."/>
  <arg name="control_period" default="" doc="Sim time between two control steps, s, shared by every node (robot_limits); empty = the default."/>
  <arg name="global_path" default="false" doc="false; true: steer the agent at a waypoint 2 m along a global route over /map (laser marks included) instead of straight at the goal; scan: the same with no map, the route planned round the walls the laser has seen. The route is robot/global_plan (docs/global_path.md)."/>

  <param name="/use_sim_time" value="true"/>

  <include file="$(find drl_nav)/launch/world.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="noise_std" value="$(arg noise_std)"/>
    <arg name="dropout" value="$(arg dropout)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="required" value="$(arg required)"/>
    <arg name="paused" value="$(arg wait_for_agent)"/>
    <arg name="verbose" value="$(arg verbose)"/>
    <arg name="robot" value="$(arg robot)"/>
    <arg name="v_max" value="$(arg v_max)"/>
    <arg name="omega_max" value="$(arg omega_max)"/>
    <arg name="control_period" value="$(arg control_period)"/>
  </include>

  <node pkg="drl_nav" type="gazebo_env" name="gazebo_env" output="screen" required="$(arg required)" clear_params="true">
    <rosparam command="load" file="$(find drl_nav)/config/env.yaml"/>
    <param name="world" value="$(arg world)"/>
    <!-- The world's own first episode is drawn before gazebo_env listens; its first reset draws it again. -->
    <param name="first_seed" value="$(arg seed)"/>
    <rosparam param="episode_seeds" subst_value="true">$(arg episode_seeds)</rosparam>
    <param name="max_episodes" value="$(arg max_episodes)"/>
    <param name="wait_for_agent" value="$(arg wait_for_agent)"/>
    <param name="log_episodes" value="$(arg verbose)"/>
    <param name="global_path" value="$(eval bool(arg('global_path')))"/>
    <param name="global_path_config/use_map" value="$(eval arg('global_path') != 'scan')"/>
    <rosparam param="wait_for_subscribers" subst_value="true">$(arg wait_for_subscribers)</rosparam>
    <param if="$(eval int(arg('max_steps')) > 0)" name="env/max_steps" value="$(arg max_steps)"/>
    <remap from="nav_state" to="$(arg robot)/nav_state"/>
    <remap from="episode_result" to="$(arg robot)/episode_result"/>
    <remap from="goal_marker" to="$(arg robot)/goal_marker"/>
    <remap from="path" to="$(arg robot)/path"/>
    <remap from="global_plan" to="$(arg robot)/global_plan"/>
    <remap from="global_marks" to="$(arg robot)/global_marks"/>
    <remap from="status_marker" to="$(arg robot)/status_marker"/>
    <remap from="agent_ready" to="$(arg robot)/agent_ready"/>
  </node>
</launch>
