<?xml version="1.0"?>
<!--
The leg with a four-bar (polycentric) knee of models/loops/knee_leg.toml, hanging from a fixed
hip, at that file's [simulate.parameters]: the same lengths (thigh Lt = shin Ls = 0.45 m, foot
Lf = 0.2 m, front link lf = 0.06 m, back link lb = 0.065 m, knee pivots e = ±0.03 m, shin
attachment w = 0.05 m), masses (4, 0.2, 0.2, 2.5 and 0.8 kg) and inertias.

The TOML model moves in the vertical x-y plane with gravity -g y and its joints about z; here
the leg moves in the vertical x-z plane with gravity -g z (UrdfOptions' (0, 0, -9.81)) and its
joints about +y. A vector (x, y, z) of the TOML model is (-x, z, y) here (a proper rotation:
the TOML's forward +x is -x here, its down -y is -z, its axis +z is +y), so every joint turns
the same way about the same physical axis: the coordinates, velocities and torques are the
TOML's, and the inertias (diagonal, about the centres of mass) are the TOML's with yy and zz
swapped.

Joints and links (the TOML's bodies 1 ... 5): hip (thigh, body 1); front (front_link, body 2)
and back (back_link, body 3) from the thigh's lower end at (-/+e, 0, -Lt); shin (shin_link,
body 4) from the front link's tip; ankle (foot, body 5) from the shin's lower end. The loops
file pins the back link's tip to the shin's back attachment (the TOML's loop `knee`).

Drawn closed at q = 0 (to 17 digits): the back and shin joints carry the pose's angles in
their origins' pitch, so that the TOML's coordinates are back = 0.15720952470244884 + q_back and
shin = 0.084067403481341297 + q_shin (hip, front and ankle are the same). At q = 0 the thigh
and the front link hang straight down, the shin is turned 0.084 rad, the foot with it.
-->
<robot name="knee_leg">
  <link name="world"/>
  <link name="thigh"><inertial><origin xyz="0 0 -0.225"/><mass value="4"/><inertia ixx="0.0675" ixy="0" ixz="0" iyy="0.0675" iyz="0" izz="0"/></inertial></link>
  <link name="front_link"><inertial><origin xyz="0 0 -0.03"/><mass value="0.2"/><inertia ixx="6e-05" ixy="0" ixz="0" iyy="6e-05" iyz="0" izz="0"/></inertial></link>
  <link name="back_link"><inertial><origin xyz="0 0 -0.0325"/><mass value="0.2"/><inertia ixx="7.0416666666666667e-05" ixy="0" ixz="0" iyy="7.0416666666666667e-05" iyz="0" izz="0"/></inertial></link>
  <link name="shin_link"><inertial><origin xyz="0 0 -0.225"/><mass value="2.5"/><inertia ixx="0.0421875" ixy="0" ixz="0" iyy="0.0421875" iyz="0" izz="0"/></inertial></link>
  <link name="foot"><inertial><origin xyz="-0.05 0 0"/><mass value="0.8"/><inertia ixx="0" ixy="0" ixz="0" iyy="0.0026666666666666667" iyz="0" izz="0.0026666666666666667"/></inertial></link>
  <joint name="hip" type="revolute"><parent link="world"/><child link="thigh"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="front" type="revolute"><parent link="thigh"/><child link="front_link"/><origin xyz="-0.03 0 -0.45" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="back" type="revolute"><parent link="thigh"/><child link="back_link"/><origin xyz="0.03 0 -0.45" rpy="0 0.15720952470244884 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="shin" type="revolute"><parent link="front_link"/><child link="shin_link"/><origin xyz="0 0 -0.06" rpy="0 0.084067403481341297 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
  <joint name="ankle" type="revolute"><parent link="shin_link"/><child link="foot"/><origin xyz="0 0 -0.45" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>
</robot>
