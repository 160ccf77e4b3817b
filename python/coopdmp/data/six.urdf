<?xml version="1.0"?>
<!-- A 6-DoF arm for coopdmp's scene, unlike the built-in LWR-like arm in every way the URDF
     reader handles: a fixed mount before the first joint, a shoulder offset sideways, joint
     frames turned by their origins (wrist_1 and wrist_3), axes given in those turned frames,
     asymmetric limits, full inertia tensors with products of inertia, a camera bolted to the
     forearm (its mass is added to the forearm's), and a tool frame turned and offset from the
     last link's centre of mass. Visual and collision geometry are ignored by the scene.
     Lengths in m, masses in kg, inertias in kg m^2, angles in rad. -->
<robot name="six">
  <link name="world"/>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="4.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://six/meshes/base.stl"/></geometry>
    </visual>
  </link>
  <link name="shoulder">
    <inertial>
      <origin xyz="0 0.02 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0105" ixy="0.0004" ixz="0" iyy="0.0102" iyz="0.0003" izz="0.0066"/>
    </inertial>
    <collision>
      <geometry><cylinder radius="0.06" length="0.15"/></geometry>
    </collision>
  </link>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 -0.02 0.21" rpy="0 0 0.2"/>
      <mass value="4.0"/>
      <inertia ixx="0.071" ixy="0.0006" ixz="0.0011" iyy="0.070" iyz="-0.0008" izz="0.0072"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 0.18"/>
      <mass value="2.2"/>
      <inertia ixx="0.031" ixy="0" ixz="-0.0005" iyy="0.0305" iyz="0" izz="0.0032"/>
    </inertial>
  </link>
  <link name="camera">
    <inertial>
      <origin xyz="0.01 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 0.01 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0010" iyz="0.0001" izz="0.0012"/>
    </inertial>
  </link>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="0.8"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0010"/>
    </inertial>
  </link>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.35"/>
      <inertia ixx="0.00030" ixy="0" ixz="0" iyy="0.00030" iyz="0" izz="0.00035"/>
    </inertial>
  </link>
  <link name="tool0"/>
  <joint name="mount" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.02" rpy="0 0 0.3"/>
  </joint>
  <joint name="shoulder_pan" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder"/>
    <origin xyz="0 0 0.16"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="150" velocity="3.1"/>
  </joint>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder"/>
    <child link="upper_arm"/>
    <origin xyz="0 0.13 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="1.4" effort="150" velocity="3.1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 -0.11 0.42"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.8" upper="2.8" effort="150" velocity="3.1"/>
  </joint>
  <joint name="camera_mount" type="fixed">
    <parent link="forearm"/>
    <child link="camera"/>
    <origin xyz="0.05 0 0.2" rpy="0 0.5 0"/>
  </joint>
  <joint name="wrist_1" type="revolute">
    <parent link="forearm"/>
    <child link="wrist_1_link"/>
    <origin xyz="0 0 0.39" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3.0" upper="3.0" effort="28" velocity="3.2"/>
  </joint>
  <joint name="wrist_2" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0.1 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="3.0" effort="28" velocity="3.2"/>
  </joint>
  <joint name="wrist_3" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.09 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="28" velocity="3.2"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.08" rpy="0 0 0.7"/>
  </joint>
</robot>
