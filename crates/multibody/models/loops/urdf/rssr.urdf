<?xml version="1.0"?>
<!--
A spatial RSSR four-bar. The crank (0.2 m, 0.4 kg) turns about the vertical z axis at the
origin; the coupler (0.7 m along its z axis, 0.6 kg) hangs from the crank's tip by a ball joint
written as three revolutes about x, y and z with two light links between them (10 g, 1e-6
kg m^2); the rocker (0.35 m, 0.5 kg) turns at (0.32957 -0.312659 0.789197) about the skew axis (1, 0.5, 0.3)
(written unnormalized), its arm along (-0.370201 0.893311 -0.254848). The loops file joins the coupler's tip to the
rocker's tip by a `point` loop (a second ball joint): 5 coordinates, 3 independent rows, 2
degrees of freedom (the crank and the coupler's idle spin about its own axis, q_ball_z). At
q = 0 the coupler stands vertical on the crank's tip, drawn closed (to 6 digits). Links are
solid cylinders of radius 1 cm; the rocker's inertia is about its skew arm (products of
inertia).
-->
<robot name="rssr">
  <link name="world"/>
  <link name="crank"><inertial><origin xyz="0.1 0 0"/><mass value="0.4"/><inertia ixx="2e-05" ixy="0" ixz="0" iyy="0.00134333" iyz="0" izz="0.00134333"/></inertial></link>
  <link name="ball_link_x"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial></link>
  <link name="ball_link_y"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial></link>
  <link name="coupler"><inertial><origin xyz="0 0 0.35"/><mass value="0.6"/><inertia ixx="0.024515" ixy="0" ixz="0" iyy="0.024515" iyz="0" izz="3e-05"/></inertial></link>
  <link name="rocker"><inertial><origin xyz="-0.064785 0.156329 -0.044598"/><mass value="0.5"/><inertia ixx="0.00441886" ixy="0.00168384" ixz="-0.000480374" iyy="0.0010535" iyz="0.00115916" izz="0.00478597"/></inertial></link>
  <joint name="crank" type="revolute"><parent link="world"/><child link="crank"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="ball_x" type="revolute"><parent link="crank"/><child link="ball_link_x"/><origin xyz="0.2 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="ball_y" type="revolute"><parent link="ball_link_x"/><child link="ball_link_y"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="ball_z" type="revolute"><parent link="ball_link_y"/><child link="coupler"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="rocker" type="revolute"><parent link="world"/><child link="rocker"/><origin xyz="0.32957 -0.312659 0.789197" rpy="0 0 0"/><axis xyz="1 0.5 0.3"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
</robot>
