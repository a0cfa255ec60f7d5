<!-- A planar four-bar linkage (crank-rocker) in the vertical x-z plane, gravity -z, closed by
     an <equality><connect>; checked against Pinocchio's constraintDynamics by
     crates/multibody/tests/multibody/mjcf_loops.rs. The crank (0.3 m, 1 kg) turns about y at
     the origin, drawn at 60 degrees; the coupler (1.0 m, 2 kg) hangs from its tip, its joint
     drawn at ref = 0.2 rad; the rocker (0.8 m, 1.5 kg) turns about -y at (1, 0, 0). The
     connect pins the coupler's tip to the rocker's point that meets it in this drawing (the
     rocker's tip, to about 1e-4 m): 3 coordinates, 2 independent rows (the row across the
     plane vanishes), 1 degree of freedom. A motor drives the crank (gear 3) and one the rocker.
     The links are solid cylinders of radius 1 cm along their x axes. -->
<mujoco model="four_bar">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <default>
    <geom type="capsule" size="0.01" contype="0" conaffinity="0"/>
  </default>
  <worldbody>
    <body name="base">
      <body name="crank" euler="0 -1.047198 0">
        <joint name="crank" type="hinge" axis="0 1 0"/>
        <inertial pos="0.15 0 0" mass="1" diaginertia="5e-05 0.007525 0.007525"/>
        <geom fromto="0 0 0 0.3 0 0"/>
        <body name="coupler" pos="0.3 0 0" euler="0 0.476585 0">
          <joint name="coupler" type="hinge" axis="0 1 0" ref="0.2"/>
          <inertial pos="0.5 0 0" mass="2" diaginertia="0.0001 0.166717 0.166717"/>
          <geom fromto="0 0 0 1 0 0"/>
        </body>
      </body>
      <body name="rocker" pos="1 0 0" euler="0 -1.581 0">
        <joint name="rocker" type="hinge" axis="0 -1 0"/>
        <inertial pos="0.4 0 0" mass="1.5" diaginertia="7.5e-05 0.0800375 0.0800375"/>
        <geom fromto="0 0 0 0.8 0 0"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="pivot" body1="coupler" body2="rocker" anchor="1 0 0"/>
  </equality>
  <actuator>
    <motor name="crank" joint="crank" gear="3"/>
    <motor name="rocker" joint="rocker"/>
  </actuator>
</mujoco>
