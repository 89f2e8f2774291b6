<?xml version="1.0"?>
<!-- The limits every node of one robot shares (drl_nav.ros.shared_limits): the parameter robot_limits of this
     namespace, read by world_node, gazebo_env and agent_node. An empty argument leaves the key out, and the
     nodes keep their configs' common default; clear_params drops what an earlier launch set. Included once by
     world.launch (so by env.launch, test.launch, train.launch) and by robot.launch. -->
<launch>
  <arg name="v_max" default="" doc="Largest forward speed, m/s, for every node; empty = the configs' default (1.0)."/>
  <arg name="omega_max" default="" doc="Largest turn rate, rad/s, for every node; empty = the configs' default (1.0)."/>
  <arg name="control_period" default="" doc="Sim time between two control steps, s, for every node; empty = the configs' default (0.1)."/>

  <group ns="robot_limits" clear_params="true">
    <param if="$(eval arg('v_max') != '')" name="v_max" type="double" value="$(arg v_max)"/>
    <param if="$(eval arg('omega_max') != '')" name="omega_max" type="double" value="$(arg omega_max)"/>
    <param if="$(eval arg('control_period') != '')" name="control_period" type="double" value="$(arg control_period)"/>
  </group>
</launch>
