<!-- Two spatial serial arms on one base welded together at their tips by an <equality><weld>:
     a closed 7R loop, checked against Pinocchio's constraintDynamics by
     crates/multibody/tests/multibody/mjcf_loops.rs. Arm l has four hinges (j1 about z at the
     origin, j2 about y, j3 about (1, 0, 1), j4 about (0, 1, 1), axes written unnormalized),
     links l1 ... l4 of 0.3, 0.4, 0.3 and 0.25 m (0.8 ... 0.4 kg); arm m has three (k1 about z
     at (0.8, 0, 0), k2 about (1, 1, 0) drawn at ref = -0.1 rad, k3 about y), links m1 ... m3 of
     0.35, 0.3 and about 0.3 m (0.8, 0.6, 0.4 kg; m3's inertia has products), with tilted body
     frames (intrinsic z-y-x Euler angles). The weld's anchor is l4's tip (x = 0.25 on l4,
     body2), welded to the frame of m3 (body1) that coincides with l4's tip frame in this
     drawing: 6 independent rows, 7 coordinates, 1 degree of freedom. Every hinge has a motor
     (gears 1 ... 2). The links are solid cylinders of radius 1 cm. -->
<mujoco model="weld_arms">
  <compiler angle="radian" eulerseq="zyx" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <default>
    <geom type="capsule" size="0.01" contype="0" conaffinity="0"/>
  </default>
  <worldbody>
    <body name="base">
      <body name="l1">
        <joint name="j1" type="hinge" axis="0 0 1"/>
        <inertial pos="0 0 0.15" mass="0.8" diaginertia="0.00602 0.00602 4e-05"/>
        <geom fromto="0 0 0 0 0 0.3"/>
        <body name="l2" pos="0 0 0.3" euler="0 0 0.2">
          <joint name="j2" type="hinge" axis="0 1 0"/>
          <inertial pos="0.2 0 0" mass="0.7" diaginertia="3.5e-05 0.00935083 0.00935083"/>
          <geom fromto="0 0 0 0.4 0 0"/>
          <body name="l3" pos="0.4 0 0" euler="0.4 0.3 0">
            <joint name="j3" type="hinge" axis="1 0 1"/>
            <inertial pos="0.15 0 0" mass="0.5" diaginertia="2.5e-05 0.0037625 0.0037625"/>
            <geom fromto="0 0 0 0.3 0 0"/>
            <body name="l4" pos="0.3 0 0" euler="0 -0.2 0.3">
              <joint name="j4" type="hinge" axis="0 1 1"/>
              <inertial pos="0.125 0 0" mass="0.4" diaginertia="2e-05 0.00209333 0.00209333"/>
              <geom fromto="0 0 0 0.25 0 0"/>
            </body>
          </body>
        </body>
      </body>
      <body name="m1" pos="0.8 0 0">
        <joint name="k1" type="hinge" axis="0 0 1"/>
        <inertial pos="0 0 0.175" mass="0.8" diaginertia="0.00818667 0.00818667 4e-05"/>
        <geom fromto="0 0 0 0 0 0.35"/>
        <body name="m2" pos="0 0 0.35" euler="0.3 0 0">
          <joint name="k2" type="hinge" axis="1 1 0" ref="-0.1"/>
          <inertial pos="-0.15 0 0" mass="0.6" diaginertia="3e-05 0.004515 0.004515"/>
          <geom fromto="0 0 0 -0.3 0 0"/>
          <body name="m3" pos="-0.3 0 0" euler="-0.5 0 0.4">
            <joint name="k3" type="hinge" axis="0 1 0"/>
            <inertial pos="0.154717 0.15381 -0.130135" mass="0.4"
                      fullinertia="0.00542608 0.00546335 0.00635863 -0.00316926 0.00268144 0.00266572"/>
            <geom fromto="0 0 0 0.309434 0.307621 -0.26027"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <weld name="tips" body1="m3" body2="l4" anchor="0.25 0 0"/>
  </equality>
  <actuator>
    <motor name="j1" joint="j1" gear="2"/>
    <motor name="j2" joint="j2" gear="1.5"/>
    <motor name="j3" joint="j3"/>
    <motor name="j4" joint="j4" gear="1.2"/>
    <motor name="k1" joint="k1" gear="1.8"/>
    <motor name="k2" joint="k2"/>
    <motor name="k3" joint="k3" gear="1.4"/>
  </actuator>
</mujoco>
