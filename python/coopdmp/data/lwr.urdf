<?xml version="1.0"?>
<!-- The built-in LWR 4+-like arm of coopdmp (coopdmp.scene ArmModel::lwr): seven revolute
     joints about z, y, z, y, z, y, z, standing straight up at the zero posture; each link a
     solid cylinder 6 cm in radius for its inertia; the grip (tool link) at the last link's
     centre of mass, 0.078 m beyond the wrist. Every number is the shortest decimal of the
     built-in value, so this file loads to the built-in model bit for bit (tests/urdf.rs). -->
<robot name="lwr">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.155" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.024052500000000004" ixy="0" ixz="0" iyy="0.024052500000000004" iyz="0" izz="0.00486"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.011430000000000003" ixy="0" ixz="0" iyy="0.011430000000000003" iyz="0" izz="0.00486"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.01100666666666667" ixy="0" ixz="0" iyy="0.01100666666666667" iyz="0" izz="0.00468"/>
    </inertial>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.0975" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.01057875" ixy="0" ixz="0" iyy="0.01057875" iyz="0" izz="0.00468"/>
    </inertial>
  </link>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.0975" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0081375" ixy="0" ixz="0" iyy="0.0081375" iyz="0" izz="0.0036"/>
    </inertial>
  </link>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.0" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.00312" ixy="0" ixz="0" iyy="0.00312" iyz="0" izz="0.00324"/>
    </inertial>
  </link>
  <link name="link7">
    <inertial>
      <origin xyz="0 0 0.078" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.002773333333333333" ixy="0" ixz="0" iyy="0.002773333333333333" iyz="0" izz="0.0028799999999999997"/>
    </inertial>
  </link>
  <link name="tool"/>
  <joint name="A1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="200" velocity="1.9"/>
  </joint>
  <joint name="A2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.31" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="200" velocity="1.9"/>
  </joint>
  <joint name="A3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="200" velocity="1.9"/>
  </joint>
  <joint name="A4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.19999999999999996" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="200" velocity="1.9"/>
  </joint>
  <joint name="A5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.19500000000000006" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="200" velocity="1.9"/>
  </joint>
  <joint name="A6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.19500000000000006" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="200" velocity="1.9"/>
  </joint>
  <joint name="A7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="200" velocity="1.9"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="link7"/>
    <child link="tool"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
  </joint>
</robot>
