<?xml version="1.0"?>
<!--
A planar five-bar parallel arm in the vertical x-z plane, gravity -z. Two cranks
(0.35 m, 0.6 kg) turn about y on the ground pivots at (0, 0, 0) and (0.3, 0, 0) (the right
one's axis is written -y); a distal link (0.55 m, 0.5 kg) hangs from each crank's tip, and the
loops file pins the two distal tips together at the end point: 4 coordinates, 2 loop rows, 2
degrees of freedom. Links are solid cylinders of radius 1 cm. At q = 0 the cranks are at 110
and 70 degrees and the end point is above the base, drawn closed (to 6 digits).
-->
<robot name="five_bar">
  <link name="world"/>
  <link name="left_crank"><inertial><origin xyz="0.175 0 0"/><mass value="0.6"/><inertia ixx="3e-05" ixy="0" ixz="0" iyy="0.00614" iyz="0" izz="0.00614"/></inertial></link>
  <link name="left_distal"><inertial><origin xyz="0.275 0 0"/><mass value="0.5"/><inertia ixx="2.5e-05" ixy="0" ixz="0" iyy="0.0126167" iyz="0" izz="0.0126167"/></inertial></link>
  <link name="right_crank"><inertial><origin xyz="0.175 0 0"/><mass value="0.6"/><inertia ixx="3e-05" ixy="0" ixz="0" iyy="0.00614" iyz="0" izz="0.00614"/></inertial></link>
  <link name="right_distal"><inertial><origin xyz="0.275 0 0"/><mass value="0.5"/><inertia ixx="2.5e-05" ixy="0" ixz="0" iyy="0.0126167" iyz="0" izz="0.0126167"/></inertial></link>
  <joint name="left_crank" type="revolute"><parent link="world"/><child link="left_crank"/><origin xyz="0 0 0" rpy="0 -1.919862 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="left_elbow" type="revolute"><parent link="left_crank"/><child link="left_distal"/><origin xyz="0.35 0 0" rpy="0 0.861588 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="right_crank" type="revolute"><parent link="world"/><child link="right_crank"/><origin xyz="0.3 0 0" rpy="0 -1.22173 0"/><axis xyz="0 -1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="right_elbow" type="revolute"><parent link="right_crank"/><child link="right_distal"/><origin xyz="0.35 0 0" rpy="0 -0.861588 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
</robot>
