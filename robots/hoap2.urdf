<?xml version="1.0"?>
<!-- Fujitsu HOAP-2, 25 DOF, written from shared/hoap2.md (public figures: Webots model numbers, spec sheet).
     Frame: x forward, y left, z up; metres, radians, kilograms. Root: the waist, 0.29 m above the floor.
     Geometry is primitive (boxes, cylinders, spheres), the same for visual and collision. -->
<robot name="hoap2">
  <material name="grey"><color rgba="0.75 0.75 0.78 1"/></material>
  <link name="waist">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.498"/>
      <inertia ixx="0.0005312" ixy="0" ixz="0" iyy="0.0005312" iyz="0" izz="0.0005312"/>
    </inertial>
    <visual>
      <origin xyz="-0.03 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.07 0.11 0.04"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="-0.03 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.07 0.11 0.04"/></geometry>
    </collision>
  </link>
  <joint name="body_joint_1" type="revolute">
    <parent link="waist"/>
    <child link="torso"/>
    <origin xyz="0 0 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.5708" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="torso">
    <inertial>
      <origin xyz="-0.03 0.0003 0.0672" rpy="0 0 0"/>
      <mass value="2.376"/>
      <inertia ixx="0.0086" ixy="0" ixz="0" iyy="0.0113" iyz="0" izz="0.0098"/>
    </inertial>
    <visual>
      <origin xyz="-0.021 0 0.056" rpy="0 0 0"/>
      <geometry><box size="0.1 0.134 0.135"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="-0.021 0 0.056" rpy="0 0 0"/>
      <geometry><box size="0.1 0.134 0.135"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.099 0 0.09" rpy="0 0 0"/>
      <geometry><box size="0.063 0.134 0.133"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="-0.099 0 0.09" rpy="0 0 0"/>
      <geometry><box size="0.063 0.134 0.133"/></geometry>
    </collision>
  </link>
  <joint name="head_joint_1" type="revolute">
    <parent link="torso"/>
    <child link="head_pan_link"/>
    <origin xyz="-0.034 0 0.09" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0472" upper="1.0472" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="head_pan_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.021"/>
      <inertia ixx="1.4e-06" ixy="0" ixz="0" iyy="1.4e-06" iyz="0" izz="1.4e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.06"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.06"/></geometry>
    </collision>
  </link>
  <joint name="head_joint_2" type="revolute">
    <parent link="head_pan_link"/>
    <child link="head_link"/>
    <origin xyz="0.008 0 0.081" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2618" upper="1.0472" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="head_link">
    <inertial>
      <origin xyz="0.0005 -0.0002 0.0039" rpy="0 0 0"/>
      <mass value="0.067"/>
      <inertia ixx="4.7e-05" ixy="0" ixz="0" iyy="4.7e-05" iyz="0" izz="3.9e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.007" rpy="0 0 0"/>
      <geometry><sphere radius="0.038"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.007" rpy="0 0 0"/>
      <geometry><sphere radius="0.038"/></geometry>
    </collision>
  </link>
  <joint name="mouth_joint" type="fixed">
    <parent link="head_link"/>
    <child link="mouth"/>
    <origin xyz="0.03 0 -0.025" rpy="0 0 0"/>
  </joint>
  <link name="mouth">
  </link>
  <!-- mouth_marker: the tracked marker at the lips, 0.07 m in front of the tilt axis, where the hand can bring the sugar. -->
  <joint name="mouth_marker_joint" type="fixed">
    <parent link="head_link"/>
    <child link="mouth_marker"/>
    <origin xyz="0.07 0 -0.025" rpy="0 0 0"/>
  </joint>
  <link name="mouth_marker">
  </link>
  <joint name="camera_joint" type="fixed">
    <parent link="head_link"/>
    <child link="camera"/>
    <origin xyz="0.026 0 -0.005" rpy="0 0 0"/>
  </joint>
  <link name="camera">
  </link>
  <joint name="rarm_joint_1" type="revolute">
    <parent link="torso"/>
    <child link="rarm_link1"/>
    <origin xyz="-0.034 -0.0995 0.09" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5882" upper="2.6354" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="rarm_link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.199"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.022"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.022"/></geometry>
    </collision>
  </link>
  <joint name="rarm_joint_2" type="revolute">
    <parent link="rarm_link1"/>
    <child link="rarm_link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6755" upper="0.0175" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="rarm_link2">
    <inertial>
      <origin xyz="0.0099 0 -0.0023" rpy="0 0 0"/>
      <mass value="0.201"/>
      <inertia ixx="0.000258" ixy="0" ixz="0" iyy="0.000278" iyz="0" izz="8.6e-05"/>
    </inertial>
  </link>
  <joint name="rarm_joint_3" type="revolute">
    <parent link="rarm_link2"/>
    <child link="rarm_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5882" upper="1.5882" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="rarm_upper_arm">
    <inertial>
      <origin xyz="0.0686 0.003 0" rpy="0 0 0"/>
      <mass value="0.221"/>
      <inertia ixx="5.7e-05" ixy="0" ixz="0" iyy="0.000107" iyz="0" izz="0.000118"/>
    </inertial>
    <visual>
      <origin xyz="0.055 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.016" length="0.066"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.055 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.016" length="0.066"/></geometry>
    </collision>
  </link>
  <joint name="rarm_joint_4" type="revolute">
    <parent link="rarm_upper_arm"/>
    <child link="rarm_forearm"/>
    <origin xyz="0.101 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0071" upper="0.01745" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="rarm_forearm">
    <inertial>
      <origin xyz="0.0462 0.0051 -0.0053" rpy="0 0 0"/>
      <mass value="0.168"/>
      <inertia ixx="4.3e-05" ixy="0" ixz="0" iyy="0.000105" iyz="0" izz="0.000119"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.014" length="0.07"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.014" length="0.07"/></geometry>
    </collision>
  </link>
  <joint name="rarm_joint_5" type="revolute">
    <parent link="rarm_forearm"/>
    <child link="rarm_hand"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="rarm_hand">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.047"/>
      <inertia ixx="3.13333e-06" ixy="0" ixz="0" iyy="3.13333e-06" iyz="0" izz="3.13333e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.012 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.022"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.012 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.022"/></geometry>
    </collision>
  </link>
  <joint name="rarm_hand_point_joint" type="fixed">
    <parent link="rarm_hand"/>
    <child link="rarm_hand_point"/>
    <origin xyz="0.03 0 0" rpy="0 0 0"/>
  </joint>
  <link name="rarm_hand_point">
  </link>
  <joint name="larm_joint_1" type="revolute">
    <parent link="torso"/>
    <child link="larm_link1"/>
    <origin xyz="-0.034 0.0995 0.09" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5882" upper="2.6354" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="larm_link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.199"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.022"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.022"/></geometry>
    </collision>
  </link>
  <joint name="larm_joint_2" type="revolute">
    <parent link="larm_link1"/>
    <child link="larm_link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="1.6755" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="larm_link2">
    <inertial>
      <origin xyz="0.0099 0 -0.0023" rpy="0 0 0"/>
      <mass value="0.201"/>
      <inertia ixx="0.000258" ixy="0" ixz="0" iyy="0.000278" iyz="0" izz="8.6e-05"/>
    </inertial>
  </link>
  <joint name="larm_joint_3" type="revolute">
    <parent link="larm_link2"/>
    <child link="larm_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5882" upper="1.5882" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="larm_upper_arm">
    <inertial>
      <origin xyz="0.0686 -0.003 0" rpy="0 0 0"/>
      <mass value="0.221"/>
      <inertia ixx="5.7e-05" ixy="0" ixz="0" iyy="0.000107" iyz="0" izz="0.000118"/>
    </inertial>
    <visual>
      <origin xyz="0.055 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.016" length="0.066"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.055 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.016" length="0.066"/></geometry>
    </collision>
  </link>
  <joint name="larm_joint_4" type="revolute">
    <parent link="larm_upper_arm"/>
    <child link="larm_forearm"/>
    <origin xyz="0.101 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0071" upper="0.01745" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="larm_forearm">
    <inertial>
      <origin xyz="0.0462 -0.0051 -0.0053" rpy="0 0 0"/>
      <mass value="0.168"/>
      <inertia ixx="4.3e-05" ixy="0" ixz="0" iyy="0.000105" iyz="0" izz="0.000119"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.014" length="0.07"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.014" length="0.07"/></geometry>
    </collision>
  </link>
  <joint name="larm_joint_5" type="revolute">
    <parent link="larm_forearm"/>
    <child link="larm_hand"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="larm_hand">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.047"/>
      <inertia ixx="3.13333e-06" ixy="0" ixz="0" iyy="3.13333e-06" iyz="0" izz="3.13333e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.012 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.022"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.012 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.022"/></geometry>
    </collision>
  </link>
  <joint name="larm_hand_point_joint" type="fixed">
    <parent link="larm_hand"/>
    <child link="larm_hand_point"/>
    <origin xyz="0.03 0 0" rpy="0 0 0"/>
  </joint>
  <link name="larm_hand_point">
  </link>
  <joint name="rleg_joint_1" type="revolute">
    <parent link="waist"/>
    <child link="rleg_link1"/>
    <origin xyz="-0.034 -0.039 -0.055" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="0.5236" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="rleg_link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.039"/>
      <inertia ixx="2.6e-06" ixy="0" ixz="0" iyy="2.6e-06" iyz="0" izz="2.6e-06"/>
    </inertial>
  </link>
  <joint name="rleg_joint_2" type="revolute">
    <parent link="rleg_link1"/>
    <child link="rleg_link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5236" upper="0.5236" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="rleg_link2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.439"/>
      <inertia ixx="0.000117067" ixy="0" ixz="0" iyy="0.000117067" iyz="0" izz="0.000117067"/>
    </inertial>
  </link>
  <joint name="rleg_joint_3" type="revolute">
    <parent link="rleg_link2"/>
    <child link="rleg_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.0472" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="rleg_thigh">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="0.173"/>
      <inertia ixx="7.20833e-05" ixy="0" ixz="0" iyy="7.20833e-05" iyz="0" izz="7.20833e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.08"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="rleg_joint_4" type="revolute">
    <parent link="rleg_thigh"/>
    <child link="rleg_shank"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.618" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="rleg_shank">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="0.286"/>
      <inertia ixx="0.000119167" ixy="0" ixz="0" iyy="0.000119167" iyz="0" izz="0.000119167"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.08"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="rleg_joint_5" type="revolute">
    <parent link="rleg_shank"/>
    <child link="rleg_ankle"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3963" upper="1.0472" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="rleg_ankle">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.171"/>
      <inertia ixx="2.565e-05" ixy="0" ixz="0" iyy="2.565e-05" iyz="0" izz="2.565e-05"/>
    </inertial>
  </link>
  <joint name="rleg_joint_6" type="revolute">
    <parent link="rleg_ankle"/>
    <child link="rleg_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5236" upper="0.5236" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="rleg_foot">
    <inertial>
      <origin xyz="0.01 0 -0.03" rpy="0 0 0"/>
      <mass value="0.137"/>
      <inertia ixx="3.65333e-05" ixy="0" ixz="0" iyy="3.65333e-05" iyz="0" izz="3.65333e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.01 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.1 0.06 0.01"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.01 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.1 0.06 0.01"/></geometry>
    </collision>
  </link>
  <joint name="lleg_joint_1" type="revolute">
    <parent link="waist"/>
    <child link="lleg_link1"/>
    <origin xyz="-0.034 0.039 -0.055" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="0.5236" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="lleg_link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.039"/>
      <inertia ixx="2.6e-06" ixy="0" ixz="0" iyy="2.6e-06" iyz="0" izz="2.6e-06"/>
    </inertial>
  </link>
  <joint name="lleg_joint_2" type="revolute">
    <parent link="lleg_link1"/>
    <child link="lleg_link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5236" upper="0.5236" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="lleg_link2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.439"/>
      <inertia ixx="0.000117067" ixy="0" ixz="0" iyy="0.000117067" iyz="0" izz="0.000117067"/>
    </inertial>
  </link>
  <joint name="lleg_joint_3" type="revolute">
    <parent link="lleg_link2"/>
    <child link="lleg_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.0472" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="lleg_thigh">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="0.173"/>
      <inertia ixx="7.20833e-05" ixy="0" ixz="0" iyy="7.20833e-05" iyz="0" izz="7.20833e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.08"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="lleg_joint_4" type="revolute">
    <parent link="lleg_thigh"/>
    <child link="lleg_shank"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.618" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="lleg_shank">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="0.286"/>
      <inertia ixx="0.000119167" ixy="0" ixz="0" iyy="0.000119167" iyz="0" izz="0.000119167"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.08"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="lleg_joint_5" type="revolute">
    <parent link="lleg_shank"/>
    <child link="lleg_ankle"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3963" upper="1.0472" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="lleg_ankle">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.171"/>
      <inertia ixx="2.565e-05" ixy="0" ixz="0" iyy="2.565e-05" iyz="0" izz="2.565e-05"/>
    </inertial>
  </link>
  <joint name="lleg_joint_6" type="revolute">
    <parent link="lleg_ankle"/>
    <child link="lleg_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5236" upper="0.5236" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="lleg_foot">
    <inertial>
      <origin xyz="0.01 0 -0.03" rpy="0 0 0"/>
      <mass value="0.137"/>
      <inertia ixx="3.65333e-05" ixy="0" ixz="0" iyy="3.65333e-05" iyz="0" izz="3.65333e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.01 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.1 0.06 0.01"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.01 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.1 0.06 0.01"/></geometry>
    </collision>
  </link>
</robot>
