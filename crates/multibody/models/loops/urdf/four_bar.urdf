<?xml version="1.0"?>
<!--
A planar four-bar linkage (Grashof crank-rocker) in the vertical x-z plane, gravity -z.
The crank (0.3 m, 1 kg), the coupler (1.0 m, 2 kg) and the rocker (0.8 m, 1.5 kg) form one
serial chain from the ground pivot at the origin; the loops file pins the rocker's tip to the
second ground pivot at (1, 0, 0). All joints turn about y (the rocker's axis is written -y).
The links are solid cylinders of radius 1 cm along their x axes. At q = 0 the crank is at 60
degrees and the chain is drawn closed (to 6 digits).
-->
<robot name="four_bar">
  <link name="world"/>
  <link name="crank"><inertial><origin xyz="0.15 0 0"/><mass value="1"/><inertia ixx="5e-05" ixy="0" ixz="0" iyy="0.007525" iyz="0" izz="0.007525"/></inertial></link>
  <link name="coupler"><inertial><origin xyz="0.5 0 0"/><mass value="2"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.166717" iyz="0" izz="0.166717"/></inertial></link>
  <link name="rocker"><inertial><origin xyz="0.4 0 0"/><mass value="1.5"/><inertia ixx="7.5e-05" ixy="0" ixz="0" iyy="0.0800375" iyz="0" izz="0.0800375"/></inertial></link>
  <joint name="crank" type="revolute"><parent link="world"/><child link="crank"/><origin xyz="0 0 0" rpy="0 -1.047198 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="coupler" type="revolute"><parent link="crank"/><child link="coupler"/><origin xyz="0.3 0 0" rpy="0 0.476585 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="rocker" type="revolute"><parent link="coupler"/><child link="rocker"/><origin xyz="1 0 0" rpy="0 2.130872 0"/><axis xyz="0 -1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
</robot>
