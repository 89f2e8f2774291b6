<?xml version="1.0"?>
<!-- gazebo_env + a trained agent on a real differential-drive robot with a 2D laser (a Pioneer 3-DX under
     RosAria or p2os, or any base): no world node, no contact sensor, no resets. Each goal from rviz's
     "2D Nav Goal" (move_base_simple/goal, map frame) starts an episode toward it; a laser range under
     laser_collision_range ends it as a collision, and the robot stops until the next goal.
     The robot's driver and laser node run beside this launch (on the robot, with ROS_MASTER_URI / ROS_IP
     set as in docs/ros_usage.md). Odometry is taken as the map-frame pose: start each run where the
     odometry frame should be, or feed a localised odometry. -->
<launch>
  <arg name="agent" default="" doc="td3, gru_td3 or gru_attention_td3 (a checkpoint of another agent is refused); empty: the agent that model's checkpoint holds."/>
  <arg name="robot" default="r1" doc="Namespace of the robot's topics (cmd_vel, nav_state, episode_result...): r1 gives /r1/cmd_vel."/>
  <arg name="model" default="" doc="Checkpoint .pt, a model directory (its checkpoints/best.pt) or a shipped model's name (td3, generalist/gru_td3...); empty: the shipped model of `agent` (gru_attention_td3's if agent is empty too)."/>
  <arg name="scan" default="/scan" doc="The robot's sensor_msgs/LaserScan topic (a 180 degree front scan, as the simulator's)."/>
  <arg name="odom" default="/odom" doc="The robot's nav_msgs/Odometry topic (e.g. /RosAria/pose for RosAria)."/>
  <arg name="cmd_vel" default="/cmd_vel" doc="The robot's geometry_msgs/Twist command topic (e.g. /RosAria/cmd_vel)."/>
  <arg name="max_speed" default="0.3" doc="Safety cap on the commanded linear speed, m/s (the policy asks for up to 1 m/s)."/>
  <arg name="laser_collision_range" default="0.3" doc="A laser range below this ends the episode as a collision, m (from the laser, so include the body)."/>
  <arg name="sector_fov_deg" default="180.0" doc="Front field of view binned into the state's 20 sectors, degrees (the paper's 180; a wider laser is cut to it)."/>
  <arg name="sync_tolerance" default="0.05" doc="s; scan and odometry stamps this close are paired into one observation."/>
  <arg name="map_frame" default="odom" doc="Frame of goals, path and markers: the odometry's frame, unless a localisation provides map."/>
  <arg name="use_sim_time" default="false" doc="true only when the 'robot' is a simulator publishing /clock."/>
  <arg name="urdf" default="true" doc="Load the P3-DX-like model (urdf/p3dx.urdf) as robot_description; false when the robot's own launch loads one."/>
  <arg name="v_max" default="" doc="Largest forward speed, m/s, shared by every node (robot_limits); empty = the configs' default."/>
  <arg name="omega_max" default="" doc="Largest turn rate, rad/s, shared by every node (robot_limits); empty = the configs' default."/>
  <arg name="control_period" default="" doc="Sim time between two control steps, s, shared by every node (robot_limits); empty = the default."/>
  <arg name="global_path" default="false" doc="false; true: steer the agent at a waypoint 2 m along a global route over the map topic (map_server or SLAM, laser marks included) instead of straight at the goal, which needs odometry poses in that map's frame (map_frame), e.g. a localisation's pose as odom; scan: the same with no map, the route planned round the walls the laser has seen (odometry's frame is enough). The route is robot/global_plan (docs/global_path.md)."/>
  <arg name="recovery" default="false" doc="true: when the robot has stood nearly still for 40 states (4 s at the 0.1 s control period), turn it in place towards the goal (with global_path, the waypoint), then hand back to the policy, as move_base's rotate recovery does (learned agents; docs/recovery.md)."/>
  <arg name="map" default="/map" doc="With global_path: the nav_msgs/OccupancyGrid topic the route is planned on."/>
  <arg name="rviz" default="false" doc="Open rviz here (set its Fixed Frame to map_frame); usually it runs on the operator's machine."/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <include file="$(find drl_nav)/launch/robot_limits.launch">
    <arg name="v_max" value="$(arg v_max)"/>
    <arg name="omega_max" value="$(arg omega_max)"/>
    <arg name="control_period" value="$(arg control_period)"/>
  </include>
  <param if="$(arg urdf)" name="robot_description" textfile="$(find drl_nav)/urdf/p3dx.urdf"/>

  <node pkg="drl_nav" type="gazebo_env" name="gazebo_env" output="screen" required="true" clear_params="true">
    <rosparam command="load" file="$(find drl_nav)/config/env.yaml"/>
    <param name="auto_reset" value="false"/>
    <param name="use_contact" value="false"/>
    <param name="sync_tolerance" value="$(arg sync_tolerance)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="env/laser_collision_range" value="$(arg laser_collision_range)"/>
    <param name="env/sector_fov_deg" value="$(arg sector_fov_deg)"/>
    <param name="global_path" value="$(eval bool(arg('global_path')))"/>
    <param name="global_path_config/use_map" value="$(eval arg('global_path') != 'scan')"/>
    <remap from="scan" to="$(arg scan)"/>
    <remap from="map" to="$(arg map)"/>
    <remap from="odom" to="$(arg odom)"/>
    <remap from="nav_state" to="$(arg robot)/nav_state"/>
    <remap from="episode_result" to="$(arg robot)/episode_result"/>
    <remap from="goal_marker" to="$(arg robot)/goal_marker"/>
    <remap from="path" to="$(arg robot)/path"/>
    <remap from="global_plan" to="$(arg robot)/global_plan"/>
    <remap from="global_marks" to="$(arg robot)/global_marks"/>
    <remap from="status_marker" to="$(arg robot)/status_marker"/>
  </node>

  <node pkg="drl_nav" type="agent_node" name="agent_node" output="screen" required="true" clear_params="true">
    <rosparam command="load" file="$(find drl_nav)/config/agent.yaml"/>
    <param name="mode" value="test"/>
    <param name="agent" value="$(arg agent)"/>
    <param name="model" value="$(arg model)"/>
    <param name="max_speed" value="$(arg max_speed)"/>
    <param name="stop_at_episode_end" value="true"/>
    <param name="recovery" value="$(arg recovery)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
    <remap from="nav_state" to="$(arg robot)/nav_state"/>
    <remap from="episode_result" to="$(arg robot)/episode_result"/>
    <remap from="agent_ready" to="$(arg robot)/agent_ready"/>
    <remap from="attention" to="$(arg robot)/attention"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find drl_nav)/rviz/drl_nav.rviz -f $(arg map_frame)">
    <!-- The display config names the default robot's topics (r1/...); these follow robot:=. -->
    <remap from="r1/path" to="$(arg robot)/path"/>
    <remap from="r1/goal_marker" to="$(arg robot)/goal_marker"/>
    <remap from="r1/status_marker" to="$(arg robot)/status_marker"/>
    <remap from="scan" to="$(arg scan)"/>
    <remap from="odom" to="$(arg odom)"/>
  </node>
</launch>
