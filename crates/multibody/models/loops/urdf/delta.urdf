<?xml version="1.0"?>
<!--
A delta robot with a Cartesian stand-in for its parallelograms. Three upper arms (0.3 m,
0.4 kg) turn on shoulders at radius 0.2 m around the base, at 90, 210 and 330 degrees, about
axes tangent to that circle, pitched 0.5 rad below the horizontal at q = 0; each forearm
(0.8 m, 0.3 kg) hangs from its upper arm's tip by a universal joint, two revolutes (elbow_k_a
parallel to the shoulder's axis, elbow_k_b across it) with a light link between (10 g,
1e-6 kg m^2). The platform (0.3 kg, a disc of radius 0.05 m) moves on three prismatic joints x,
y, z from the base (carriages of 50 g), which keep its orientation as the parallelograms of a
real delta would. The loops file joins each forearm's tip to its attachment point on the
platform (radius 0.05 m, at the arm's angle) by a `point` loop: 12 coordinates, 9 rows, 3
degrees of freedom (the platform's position). Drawn closed at q = 0 with the platform
0.828812 m below the base (to 6 digits).
-->
<robot name="delta">
  <link name="world"/>
  <link name="upper_arm_1"><inertial><origin xyz="0.15 0 0"/><mass value="0.4"/><inertia ixx="4.5e-05" ixy="0" ixz="0" iyy="0.0030225" iyz="0" izz="0.0030225"/></inertial></link>
  <link name="elbow_1"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial></link>
  <link name="forearm_1"><inertial><origin xyz="0.4 0 0"/><mass value="0.3"/><inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="0.0160048" iyz="0" izz="0.0160048"/></inertial></link>
  <joint name="shoulder_1" type="revolute"><parent link="world"/><child link="upper_arm_1"/><origin xyz="0 0.2 0" rpy="0 0.5 1.570796"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="elbow_1_a" type="revolute"><parent link="upper_arm_1"/><child link="elbow_1"/><origin xyz="0.3 0 0" rpy="0 1.613664 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="elbow_1_b" type="revolute"><parent link="elbow_1"/><child link="forearm_1"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <link name="upper_arm_2"><inertial><origin xyz="0.15 0 0"/><mass value="0.4"/><inertia ixx="4.5e-05" ixy="0" ixz="0" iyy="0.0030225" iyz="0" izz="0.0030225"/></inertial></link>
  <link name="elbow_2"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial></link>
  <link name="forearm_2"><inertial><origin xyz="0.4 0 0"/><mass value="0.3"/><inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="0.0160048" iyz="0" izz="0.0160048"/></inertial></link>
  <joint name="shoulder_2" type="revolute"><parent link="world"/><child link="upper_arm_2"/><origin xyz="-0.173205 -0.1 0" rpy="0 0.5 3.665191"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="elbow_2_a" type="revolute"><parent link="upper_arm_2"/><child link="elbow_2"/><origin xyz="0.3 0 0" rpy="0 1.613664 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="elbow_2_b" type="revolute"><parent link="elbow_2"/><child link="forearm_2"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <link name="upper_arm_3"><inertial><origin xyz="0.15 0 0"/><mass value="0.4"/><inertia ixx="4.5e-05" ixy="0" ixz="0" iyy="0.0030225" iyz="0" izz="0.0030225"/></inertial></link>
  <link name="elbow_3"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial></link>
  <link name="forearm_3"><inertial><origin xyz="0.4 0 0"/><mass value="0.3"/><inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="0.0160048" iyz="0" izz="0.0160048"/></inertial></link>
  <joint name="shoulder_3" type="revolute"><parent link="world"/><child link="upper_arm_3"/><origin xyz="0.173205 -0.1 0" rpy="0 0.5 5.759587"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="elbow_3_a" type="revolute"><parent link="upper_arm_3"/><child link="elbow_3"/><origin xyz="0.3 0 0" rpy="0 1.613664 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="elbow_3_b" type="revolute"><parent link="elbow_3"/><child link="forearm_3"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <link name="carriage_x"><inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="3.33333e-06" ixy="0" ixz="0" iyy="3.33333e-06" iyz="0" izz="3.33333e-06"/></inertial></link>
  <link name="carriage_y"><inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="3.33333e-06" ixy="0" ixz="0" iyy="3.33333e-06" iyz="0" izz="3.33333e-06"/></inertial></link>
  <link name="platform"><inertial><origin xyz="0 0 -0.01"/><mass value="0.3"/><inertia ixx="0.00019" ixy="0" ixz="0" iyy="0.00019" iyz="0" izz="0.000375"/></inertial></link>
  <joint name="platform_x" type="prismatic"><parent link="world"/><child link="carriage_x"/><origin xyz="0 0 -0.828812" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
  <joint name="platform_y" type="prismatic"><parent link="carriage_x"/><child link="carriage_y"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
  <joint name="platform_z" type="prismatic"><parent link="carriage_y"/><child link="platform"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
</robot>
