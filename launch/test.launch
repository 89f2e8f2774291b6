<?xml version="1.0"?>
<!-- Run a trained agent in a world: world node + gazebo_env + agent_node (test mode, no exploration noise).
     Realtime by default, so a person can watch (rviz:=true). The world stays paused and no episode starts
     until the agent has loaded its policy (r1/agent_ready). After `episodes` episodes the agent node ends
     the launch, as Ctrl-C would (a "finished" line, exit status 0); `python -m drl_nav.ros.run_launch
     test.launch ...` exits non-zero when a node fails. gazebo_env prints one line per episode ("gazebo_env: episode 3: goal after 212 steps,
     return ..."), verbose:=false makes the per-episode lines DEBUG; every finished episode is also a
     drl_nav/EpisodeResult on r1/episode_result.
     Relative names throughout: include it inside <group ns="..."> to run several side by side
     (docs/ros_usage.md says what else they must not share: /clock, /tf). -->
<launch>
  <arg name="world" default="test1" doc="test1, test2, test3 (or train), or a path to a world YAML."/>
  <arg name="robot" default="r1" doc="Namespace of the robot's topics (cmd_vel, nav_state, episode_result...): r1 gives /r1/cmd_vel."/>
  <arg name="agent" default="" doc="td3, gru_td3 or gru_attention_td3 (a checkpoint of another agent is refused), or dwa: the DWA baseline (no model); empty: the agent that model's checkpoint holds."/>
  <arg name="model" default="" doc="Checkpoint .pt, a model directory (its checkpoints/best.pt) or a shipped model's name (td3, generalist/gru_td3...); empty: the shipped model of `agent` (gru_attention_td3's if agent is empty too)."/>
  <arg name="dwa" default="{}" doc="agent:=dwa: YAML mapping of DWA settings (drl_nav.baselines.DWAConfig fields), e.g. {safety_margin: 0.15}; {} = the defaults."/>
  <arg name="episodes" default="10" doc="Episodes to run, then the launch ends; 0 = run until Ctrl-C."/>
  <arg name="mode" default="realtime" doc="realtime: the world ticks on a timer (watchable); lockstep: each command advances one control period (fast)."/>
  <arg name="real_time_factor" default="1.0" doc="Sim seconds per wall second in realtime mode; 0 = as fast as the agent answers (lockstep: every control step is acted on)."/>
  <arg name="seed" default="0" doc="Seed of the first episode; later ones continue the world's RNG stream."/>
  <arg name="episode_seeds" default="[]" doc="YAML list of the seeds of the first episodes, e.g. [3, 7, 11] (each as NavEnv.reset(seed=s)); [] = use seed."/>
  <arg name="max_steps" default="0" doc="Episode step limit (agent actions); 0 = the world's scenario.max_steps."/>
  <arg name="noise_std" default="0.0" doc="Laser range noise standard deviation, m."/>
  <arg name="dropout" default="0.0" doc="Probability that a laser beam is dropped (NaN)."/>
  <arg name="rviz" default="false" doc="Open rviz with the drl_nav display config (map, scan, robot, path, goal, v and omega)."/>
  <arg name="verbose" default="true" doc="true: each episode's lines at INFO (world_node's reset, gazebo_env's start and end, agent_node's end); false: at DEBUG."/>
  <arg name="record" default="false" doc="Record the run with rosbag record into bag_dir."/>
  <arg name="v_max" default="" doc="Largest forward speed, m/s, shared by every node (robot_limits); empty = the configs' default."/>
  <arg name="omega_max" default="" doc="Largest turn rate, rad/s, shared by every node (robot_limits); empty = the configs' default."/>
  <arg name="control_period" default="" doc="Sim time between two control steps, s, shared by every node (robot_limits); empty = the default."/>
  <arg name="global_path" default="false" doc="false; true: steer the agent at a waypoint 2 m along a global route over the world's map (laser marks included) instead of straight at the goal, as a global planner does for a local one; scan: the same with no map, the route planned round the walls the laser has seen. The state stays the paper's 24 values; the route is robot/global_plan (docs/global_path.md)."/>
  <arg name="recovery" default="false" doc="true: when the robot has stood nearly still for 4 s, turn it in place towards the goal (with global_path, the waypoint), then hand back to the policy, as move_base's rotate recovery does (learned agents; docs/recovery.md)."/>
  <arg name="bag_dir" default="drl_nav_bags" doc="Folder of the bags of record:=true, created if missing (no shell involved); a relative path is relative to ROS_HOME (~/.ros by default)."/>

  <include file="$(find drl_nav)/launch/env.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="max_episodes" value="$(arg episodes)"/>
    <arg name="episode_seeds" value="$(arg episode_seeds)"/>
    <arg name="max_steps" value="$(arg max_steps)"/>
    <arg name="noise_std" value="$(arg noise_std)"/>
    <arg name="dropout" value="$(arg dropout)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="required" value="true"/>
    <arg name="wait_for_agent" value="true"/>
    <arg name="robot" value="$(arg robot)"/>
    <arg name="verbose" value="$(arg verbose)"/>
    <arg name="v_max" value="$(arg v_max)"/>
    <arg name="omega_max" value="$(arg omega_max)"/>
    <arg name="control_period" value="$(arg control_period)"/>
    <arg name="global_path" value="$(arg global_path)"/>
    <arg name="wait_for_subscribers" value="$(eval '[recorder]' if arg('record') else '[]')"/>
  </include>

  <node pkg="drl_nav" type="agent_node" name="agent_node" output="screen" required="true" clear_params="true">
    <rosparam command="load" file="$(find drl_nav)/config/agent.yaml"/>
    <param name="mode" value="test"/>
    <param name="agent" value="$(arg agent)"/>
    <param name="model" value="$(arg model)"/>
    <param name="episodes" value="$(arg episodes)"/>
    <param name="log_episodes" value="$(arg verbose)"/>
    <param name="recovery" value="$(arg recovery)"/>
    <rosparam param="dwa" subst_value="true">$(arg dwa)</rosparam>
    <remap from="cmd_vel" to="$(arg robot)/cmd_vel"/>
    <remap from="nav_state" to="$(arg robot)/nav_state"/>
    <remap from="episode_result" to="$(arg robot)/episode_result"/>
    <remap from="agent_ready" to="$(arg robot)/agent_ready"/>
    <remap from="attention" to="$(arg robot)/attention"/>
  </node>

  <!-- rosbag record of the run's topics, resolved in this namespace (a namespaced run records its own,
       as /run_a/scan...; at the top level /scan, /r1/cmd_vel...); bag names: <agent>_<date>.bag, the model's name when agent is empty. -->
  <node if="$(arg record)" pkg="drl_nav" type="bag_recorder" name="recorder" output="screen" clear_params="true">
    <param name="bag_dir" value="$(arg bag_dir)"/>
    <param name="prefix" value="$(eval arg('agent') or (arg('model').rstrip('/').split('/')[-1].replace('.pt', '') if arg('model') else 'gru_attention_td3'))"/>
    <rosparam param="topics" subst_value="true">[scan, odom, $(arg robot)/cmd_vel, /tf, /tf_static, $(arg robot)/nav_state, $(arg robot)/episode_result, goal, map, /clock, movers, movers/ground_truth, $(arg robot)/global_plan]</rosparam>
  </node>
</launch>
