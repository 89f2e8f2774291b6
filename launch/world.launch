<?xml version="1.0"?>
<!-- The world node alone: the Stage-like simulator in place of Gazebo. -->
<launch>
  <arg name="world" default="train" doc="A shipped world (train, test1, test2, test3) or a path to a world YAML."/>
  <arg name="robot" default="r1" doc="Namespace of the robot's topics (cmd_vel, nav_state, episode_result...): r1 gives /r1/cmd_vel."/>
  <arg name="mode" default="realtime" doc="realtime: tick on a timer; lockstep: each command (robot/cmd_vel) advances one control period."/>
  <arg name="real_time_factor" default="1.0" doc="Sim seconds per wall second in realtime mode; 0 = as fast as the agent answers (lockstep)."/>
  <arg name="paused" default="false" doc="Start with the clock stopped until unpause_physics is called (as a paused Gazebo); lockstep: a command waits for it."/>
  <arg name="seed" default="0" doc="Seed of the first episode."/>
  <arg name="noise_std" default="0.0" doc="Laser range noise standard deviation, m."/>
  <arg name="dropout" default="0.0" doc="Probability that a laser beam is dropped (NaN)."/>
  <arg name="rviz" default="false" doc="Open rviz with the drl_nav display config."/>
  <arg name="required" default="false" doc="End the whole launch when the world node exits."/>
  <arg name="verbose" default="true" doc="Log each reset (one line per episode) at INFO; false: at DEBUG."/>
  <arg name="v_max" default="" doc="Largest forward speed, m/s, shared by every node (robot_limits); empty = the configs' default."/>
  <arg name="omega_max" default="" doc="Largest turn rate, rad/s, shared by every node (robot_limits); empty = the configs' default."/>
  <arg name="control_period" default="" doc="Sim time between two control steps, s, shared by every node (robot_limits); empty = the default."/>

  <param name="/use_sim_time" value="true"/>
  <include file="$(find drl_nav)/launch/robot_limits.launch">
    <arg name="v_max" value="$(arg v_max)"/>
    <arg name="omega_max" value="$(arg omega_max)"/>
    <arg name="control_period" value="$(arg control_period)"/>
  </include>

  <!-- clear_params: parameters of an earlier launch on the same master never leak into this one. -->
  <node pkg="drl_nav" type="world_node" name="world_node" output="screen" required="$(arg required)" clear_params="true">
    <rosparam command="load" file="$(find drl_nav)/config/world.yaml"/>
    <param name="world" value="$(arg world)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="paused" value="$(arg paused)"/>
    <param name="log_episodes" value="$(arg verbose)"/>
    <param name="sim/laser/noise_std" value="$(arg noise_std)"/>
    <param name="sim/laser/dropout" value="$(arg dropout)"/>
    <remap from="cmd_vel" to="$(arg robot)/cmd_vel"/>
  </node>

  <!-- The P3-DX-like model for rviz's RobotModel display; all its links are frames the world node broadcasts. -->
  <param name="robot_description" textfile="$(find drl_nav)/urdf/p3dx.urdf"/>

  <!-- rviz itself, its top-down view framed on this world (nodes/rviz_view writes a copy of the config). -->
  <node if="$(arg rviz)" pkg="drl_nav" type="rviz_view" name="rviz"
        args="--world $(arg world) --config $(find drl_nav)/rviz/drl_nav.rviz">
    <!-- The display config names the default robot's topics (r1/...); these follow robot:=. -->
    <remap from="r1/path" to="$(arg robot)/path"/>
    <remap from="r1/goal_marker" to="$(arg robot)/goal_marker"/>
    <remap from="r1/status_marker" to="$(arg robot)/status_marker"/>
  </node>
</launch>
