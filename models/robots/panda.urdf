<?xml version="1.0"?>
<!-- Franka Emika Panda arm without a hand, for decant. Written from Franka's published
     modified DH parameters (d1 = 0.333, d3 = 0.316, a4 = 0.0825, a5 = -0.0825, d5 = 0.384,
     a7 = 0.088, flange 0.107 m) and joint position, velocity and torque limits. panda_link8 is the
     tool flange: z points out of it (without the hand's -45 deg turn). Collision geometry is
     primitive only; a <collision> named "capsule" with a <cylinder> is a capsule (straight
     segment = cylinder length, hemispherical caps beyond each end). Masses from published
     identification, inertias solid-cylinder estimates. -->
<robot name="panda">
  <!-- base -->
  <link name="panda_link0">
    <!-- no inertial: the root link is fixed to the world (KDL refuses a root inertia) -->
    <collision name="base">
      <origin xyz="-0.03 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.14"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <!-- shoulder column below joint 2 -->
  <link name="panda_link1">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="4.97"/>
      <inertia ixx="0.02833" ixy="0" ixz="0" iyy="0.02833" iyz="0" izz="0.008946"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.16"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <!-- upper arm, along -y towards joint 3 (0.316 m) -->
  <link name="panda_link2">
    <inertial>
      <origin xyz="0 -0.11 0" rpy="1.57079632679 0 0"/>
      <mass value="0.646"/>
      <inertia ixx="0.002735" ixy="0" ixz="0" iyy="0.002735" iyz="0" izz="0.001163"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0 -0.11 0" rpy="1.57079632679 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <!-- upper arm, below the elbow offset -->
  <link name="panda_link3">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="3.228"/>
      <inertia ixx="0.01367" ixy="0" ixz="0" iyy="0.01367" iyz="0" izz="0.00581"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <!-- elbow housing around joint 4 -->
  <link name="panda_link4">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.587"/>
      <inertia ixx="0.007533" ixy="0" ixz="0" iyy="0.007533" iyz="0" izz="0.006457"/>
    </inertial>
    <collision name="elbow">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <!-- forearm along joint 5's axis below the wrist -->
  <link name="panda_link5">
    <inertial>
      <origin xyz="0 0 -0.23" rpy="0 0 0"/>
      <mass value="1.226"/>
      <inertia ixx="0.00513" ixy="0" ixz="0" iyy="0.00513" iyz="0" izz="0.001533"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0 0 -0.23" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.14"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <!-- wrist housing around joint 6 -->
  <link name="panda_link6">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="1.666"/>
      <inertia ixx="0.00243" ixy="0" ixz="0" iyy="0.00243" iyz="0" izz="0.002083"/>
    </inertial>
    <collision name="wrist">
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <!-- flange housing; panda_link8 is its face -->
  <link name="panda_link7">
    <inertial>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <mass value="0.735"/>
      <inertia ixx="0.0005252" ixy="0" ixz="0" iyy="0.0005252" iyz="0" izz="0.0007442"/>
    </inertial>
    <collision name="flange">
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.05"/></geometry>
    </collision>
  </link>
  <!-- the flange face -->
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <link name="panda_link8"/>
</robot>
