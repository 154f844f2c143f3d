<?xml version="1.0"?>
<!-- 5-DoF planar arm in the xy plane, revolute joints about z.
     The paper uses 3-, 4-, 5-, 6- and 8-DoF planar arms (sections "Manipulability Learning Example
     with 2 Planar Robots", "Geometry-aware manipulability tracking formulation", "Nullspace of the
     manipulability Jacobian", "Comparisons with manipulability-based optimization") but its text gives no
     link lengths or masses. Lengths of 4 follow the authors' accompanying examples (4-DoF arm, links of
     4); using 4 for the other arms and a mass of 1 kg per link are this toolkit's assumptions. Each link
     is a uniform thin rod along its x axis: CoM at L/2, iyy = izz = m L^2 / 12.
     Same model as manip::planar_chain(std::vector<double>(5, 4.0), std::vector<double>(5, 1.0)). -->
<robot name="planar_5dof">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="2 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="1.3333333333333333" iyz="0" izz="1.3333333333333333"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265358979" upper="3.14159265358979" effort="10" velocity="1"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="2 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="1.3333333333333333" iyz="0" izz="1.3333333333333333"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="4 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265358979" upper="3.14159265358979" effort="10" velocity="1"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="2 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="1.3333333333333333" iyz="0" izz="1.3333333333333333"/>
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="4 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265358979" upper="3.14159265358979" effort="10" velocity="1"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="2 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="1.3333333333333333" iyz="0" izz="1.3333333333333333"/>
    </inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="4 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265358979" upper="3.14159265358979" effort="10" velocity="1"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="2 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="1.3333333333333333" iyz="0" izz="1.3333333333333333"/>
    </inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="4 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265358979" upper="3.14159265358979" effort="10" velocity="1"/>
  </joint>
  <link name="ee"/>
  <joint name="ee_joint" type="fixed">
    <parent link="link5"/>
    <child link="ee"/>
    <origin xyz="4 0 0" rpy="0 0 0"/>
  </joint>
</robot>
