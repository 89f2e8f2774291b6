<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>drl_nav</name>
  <version>0.1.0</version>
  <description>
    Deep-RL mapless navigation (TD3, GRU-TD3, GRU-Attention TD3) for a differential-drive robot:
    a ROS-free simulator, environment and agents under src/drl_nav, and thin rospy nodes around them.
  </description>
  <maintainer email="drl_nav@example.com">drl_nav maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>

  <!-- Message generation for msg/ and srv/. -->
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>message_runtime</exec_depend>

  <!-- Used only by the nodes in nodes/ (through src/drl_nav/ros). -->
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rviz</exec_depend>
  <!-- Worlds are map_server worlds (YAML + image), but the world node loads them itself, so
       map_server is optional: it is not packaged for Debian, and nothing here runs it. -->

  <!-- Python libraries of the core (simulator, env, agents, evaluation). -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <!-- evaluate's figures. rosbags (its bags) has no rosdep key: requirements.txt installs it. -->
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- rosdep key of PyTorch; in practice torch comes pinned (CPU build) from requirements.txt. -->
  <exec_depend>python3-torch</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
