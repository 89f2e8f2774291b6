<?xml version="1.0"?>
<!-- A Pioneer 3-DX-like differential-drive base, for rviz only (no inertia, no collision geometry).
     Sizes from the P3-DX datasheet: body 0.455 x 0.381 m, wheels 0.195 m across, 0.33 m apart; laser on top,
     at the centre of the base as in the simulator (drl_nav.sim.LaserConfig). The simulator's footprint is
     a 0.25 m circle, drawn as the thin translucent disc.
     Every visual is fixed to base_link or laser, the two frames the world node (or the robot's driver)
     broadcasts, so rviz's RobotModel display needs no robot_state_publisher. -->
<robot name="p3dx">
  <material name="pioneer_red"><color rgba="0.75 0.08 0.06 1.0"/></material>
  <material name="deck_black"><color rgba="0.12 0.12 0.12 1.0"/></material>
  <material name="tyre_grey"><color rgba="0.25 0.25 0.25 1.0"/></material>
  <material name="laser_blue"><color rgba="0.15 0.25 0.6 1.0"/></material>
  <material name="footprint"><color rgba="1.0 1.0 1.0 0.25"/></material>

  <link name="base_link">
    <!-- The simulator's circular footprint, radius 0.25 m, just above the floor. -->
    <visual>
      <origin xyz="0 0 0.005"/>
      <geometry><cylinder radius="0.25" length="0.01"/></geometry>
      <material name="footprint"/>
    </visual>
    <!-- Body: red sides; the black top deck. -->
    <visual>
      <origin xyz="-0.02 0 0.16"/>
      <geometry><box size="0.42 0.31 0.17"/></geometry>
      <material name="pioneer_red"/>
    </visual>
    <visual>
      <origin xyz="-0.02 0 0.25"/>
      <geometry><box size="0.455 0.381 0.01"/></geometry>
      <material name="deck_black"/>
    </visual>
    <!-- Drive wheels (0.195 m across, 0.33 m apart) and the rear caster. -->
    <visual>
      <origin xyz="0 0.165 0.0975" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.0975" length="0.05"/></geometry>
      <material name="tyre_grey"/>
    </visual>
    <visual>
      <origin xyz="0 -0.165 0.0975" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.0975" length="0.05"/></geometry>
      <material name="tyre_grey"/>
    </visual>
    <visual>
      <origin xyz="-0.2 0 0.0375" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.03"/></geometry>
      <material name="tyre_grey"/>
    </visual>
  </link>

  <link name="laser">
    <visual>
      <origin xyz="0 0 0.30"/>
      <geometry><cylinder radius="0.05" length="0.09"/></geometry>
      <material name="laser_blue"/>
    </visual>
  </link>

  <!-- The world node broadcasts base_link -> laser itself (a static transform at the base's centre). -->
  <joint name="laser_mount" type="fixed">
    <parent link="base_link"/>
    <child link="laser"/>
    <origin xyz="0 0 0"/>
  </joint>
</robot>
