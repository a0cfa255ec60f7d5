<?xml version="1.0"?>
<!--
An offset slider-crank in the vertical x-z plane, gravity -z: the crank (0.15 m, 0.5 kg)
turns about y at the origin, the connecting rod (0.6 m, 0.8 kg) hangs from its tip, and the
slider (a 0.1 x 0.06 x 0.05 m block of 1.2 kg) runs along x on a prismatic joint whose line is
0.04 m above the crank's axis. The loops file pins the rod's tip to the slider. At q = 0 the
crank is at 50 degrees and the mechanism is drawn closed (to 6 digits).
-->
<robot name="slider_crank">
  <link name="world"/>
  <link name="crank"><inertial><origin xyz="0.075 0 0"/><mass value="0.5"/><inertia ixx="5.625e-05" ixy="0" ixz="0" iyy="0.000965625" iyz="0" izz="0.000965625"/></inertial></link>
  <link name="rod"><inertial><origin xyz="0.3 0 0"/><mass value="0.8"/><inertia ixx="4e-05" ixy="0" ixz="0" iyy="0.02402" iyz="0" izz="0.02402"/></inertial></link>
  <link name="slider"><inertial><origin xyz="0 0 0"/><mass value="1.2"/><inertia ixx="0.00061" ixy="0" ixz="0" iyy="0.00125" iyz="0" izz="0.00136"/></inertial></link>
  <joint name="crank" type="revolute"><parent link="world"/><child link="crank"/><origin xyz="0 0 0" rpy="0 -0.872665 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="rod" type="revolute"><parent link="crank"/><child link="rod"/><origin xyz="0.15 0 0" rpy="0 0.997836 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="slide" type="prismatic"><parent link="world"/><child link="slider"/><origin xyz="0.691724 0 0.04" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
</robot>
