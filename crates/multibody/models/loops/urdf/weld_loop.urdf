<?xml version="1.0"?>
<!--
Two serial arms on the ground welded together at their tips: a closed 7R loop. Arm l has
four revolutes (j1 about z at the origin, j2 about y, j3 about (1, 0, 1), j4 about (0, 1, 1),
axes written unnormalized), links l1 ... l4 of 0.3, 0.4, 0.3 and 0.25 m (0.8 ... 0.4 kg);
arm m has three (k1 about z at (0.8, 0, 0), k2 about (1, 1, 0), k3 about y), links m1 ... m3 of
0.35, 0.3 and about 0.3 m (0.8, 0.6, 0.4 kg), with tilted joint origins. The loops file welds
the tip frame of l4 (x = 0.25 on it) to a frame on m3 (6 rows, full rank): 7 coordinates, 1
degree of freedom left, a self-motion of the loop along which k3 moves monotonically near q = 0
(j1 does not: it turns back at about 0.035 rad). Drawn closed at q = 0. Links are solid
cylinders of radius 1 cm.
-->
<robot name="weld_loop">
  <link name="world"/>
  <link name="l1"><inertial><origin xyz="0 0 0.15"/><mass value="0.8"/><inertia ixx="0.00602" ixy="0" ixz="0" iyy="0.00602" iyz="0" izz="4e-05"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="world"/><child link="l1"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <link name="l2"><inertial><origin xyz="0.2 0 0"/><mass value="0.7"/><inertia ixx="3.5e-05" ixy="0" ixz="0" iyy="0.00935083" iyz="0" izz="0.00935083"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3" rpy="0.2 0 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <link name="l3"><inertial><origin xyz="0.15 0 0"/><mass value="0.5"/><inertia ixx="2.5e-05" ixy="0" ixz="0" iyy="0.0037625" iyz="0" izz="0.0037625"/></inertial></link>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.4 0 0" rpy="0 0.3 0.4"/><axis xyz="1 0 1"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <link name="l4"><inertial><origin xyz="0.125 0 0"/><mass value="0.4"/><inertia ixx="2e-05" ixy="0" ixz="0" iyy="0.00209333" iyz="0" izz="0.00209333"/></inertial></link>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0.3 0 0" rpy="0.3 -0.2 0"/><axis xyz="0 1 1"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <link name="m1"><inertial><origin xyz="0 0 0.175"/><mass value="0.8"/><inertia ixx="0.00818667" ixy="0" ixz="0" iyy="0.00818667" iyz="0" izz="4e-05"/></inertial></link>
  <joint name="k1" type="revolute"><parent link="world"/><child link="m1"/><origin xyz="0.8 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <link name="m2"><inertial><origin xyz="-0.15 0 0"/><mass value="0.6"/><inertia ixx="3e-05" ixy="0" ixz="0" iyy="0.004515" iyz="0" izz="0.004515"/></inertial></link>
  <joint name="k2" type="revolute"><parent link="m1"/><child link="m2"/><origin xyz="0 0 0.35" rpy="0 0 0.3"/><axis xyz="1 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <link name="m3"><inertial><origin xyz="0.154717 0.15381 -0.130135"/><mass value="0.4"/><inertia ixx="0.00542608" ixy="-0.00316926" ixz="0.00268144" iyy="0.00546335" iyz="0.00266572" izz="0.00635863"/></inertial></link>
  <joint name="k3" type="revolute"><parent link="m2"/><child link="m3"/><origin xyz="-0.3 0 0" rpy="0.4 0 -0.5"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
</robot>
