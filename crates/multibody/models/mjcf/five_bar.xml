<!-- A planar five-bar parallel arm in the vertical x-z plane, gravity -z, closed by an
     <equality><connect>; checked against Pinocchio's constraintDynamics by
     crates/multibody/tests/multibody/mjcf_loops.rs. Two cranks (0.35 m, 0.6 kg) turn on the
     ground pivots at (0, 0, 0) about y and at (0.3, 0, 0) about -y, drawn at 110 and 70
     degrees, each driven by a motor (gears 2 and 1.5); a distal link (0.55 m, 0.5 kg) hangs
     from each crank's tip (the left elbow has an armature of 0.01 kg m^2). The connect pins the
     left distal link's tip to the right one's: 4 coordinates, 2 independent rows (the row
     across the plane vanishes), 2 degrees of freedom. The links are solid cylinders of radius
     1 cm along their x axes. -->
<mujoco model="five_bar">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <default>
    <geom type="capsule" size="0.01" contype="0" conaffinity="0"/>
  </default>
  <worldbody>
    <body name="base">
      <body name="left_crank" euler="0 -1.919862 0">
        <joint name="left_crank" type="hinge" axis="0 1 0"/>
        <inertial pos="0.175 0 0" mass="0.6" diaginertia="3e-05 0.00614 0.00614"/>
        <geom fromto="0 0 0 0.35 0 0"/>
        <body name="left_distal" pos="0.35 0 0" euler="0 0.861588 0">
          <joint name="left_elbow" type="hinge" axis="0 1 0" armature="0.01"/>
          <inertial pos="0.275 0 0" mass="0.5" diaginertia="2.5e-05 0.0126167 0.0126167"/>
          <geom fromto="0 0 0 0.55 0 0"/>
        </body>
      </body>
      <body name="right_crank" pos="0.3 0 0" euler="0 -1.22173 0">
        <joint name="right_crank" type="hinge" axis="0 -1 0"/>
        <inertial pos="0.175 0 0" mass="0.6" diaginertia="3e-05 0.00614 0.00614"/>
        <geom fromto="0 0 0 0.35 0 0"/>
        <body name="right_distal" pos="0.35 0 0" euler="0 -0.861588 0">
          <joint name="right_elbow" type="hinge" axis="0 1 0"/>
          <inertial pos="0.275 0 0" mass="0.5" diaginertia="2.5e-05 0.0126167 0.0126167"/>
          <geom fromto="0 0 0 0.55 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="end" body1="left_distal" body2="right_distal" anchor="0.55 0 0"/>
  </equality>
  <actuator>
    <motor name="left" joint="left_crank" gear="2"/>
    <motor name="right" joint="right_crank" gear="1.5"/>
  </actuator>
</mujoco>
