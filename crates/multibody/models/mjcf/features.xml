<!-- Every MJCF feature the importer reads, in one model checked against MuJoCo
     (crates/multibody/tests/multibody/mjcf_mujoco.rs): angles in radians with an Euler sequence,
     each way of giving an orientation, default classes with childclass and inheritance, an
     included file, a <frame>, a body with a ball, a body with three joints (hinge, slide,
     hinge) at different points with ref, stiffness about springref, damping and armature, a
     free body, mass from every geom primitive with density, mass and fromto, <inertial> with
     diaginertia and fullinertia, and motor, position, velocity and general actuators. -->
<mujoco model="features">
  <compiler angle="radian" eulerseq="zyx" autolimits="true"/>
  <option gravity="0.3 -0.2 -9.81"/>
  <include file="features_defaults.xml"/>
  <worldbody>
    <geom type="plane" size="5 5 0.1"/>
    <body name="base" pos="0.1 0.2 1.5" euler="0.3 -0.2 0.1">
      <geom type="box" size="0.2 0.1 0.05"/>
      <body name="arm" pos="0 0 -0.1" childclass="arm">
        <joint name="shoulder" type="ball" pos="0.01 0 0.02" damping="0.3" armature="0.05"/>
        <geom type="capsule" fromto="0 0 0 0.05 0.1 -0.5" size="0.04"/>
        <frame pos="0 0.05 -0.5" axisangle="1 1 0 0.4">
          <geom type="ellipsoid" size="0.05 0.08 0.03" pos="0.02 0 0"/>
          <body name="forearm" pos="0 0 -0.05" xyaxes="0 1 0 -1 0 0.2">
            <joint name="elbow" axis="0 1 0.3" pos="0 0 0.05" ref="0.4" stiffness="2" springref="0.1"/>
            <joint name="extend" type="slide" axis="0 0 -1" ref="-0.05" stiffness="5" damping="1"/>
            <joint name="twist" axis="0 0 1" pos="0.02 0.01 0" ref="0.2" armature="0.02"/>
            <geom type="cylinder" size="0.03 0.2" pos="0 0 -0.2"/>
            <geom type="sphere" size="0.06" pos="0 0 -0.42" mass="0.7"/>
            <body name="hand" pos="0 0 -0.48" zaxis="0.2 0.3 -1">
              <joint name="wrist" axis="1 0 0" class="stiff"/>
              <inertial pos="0.01 0.02 -0.03" mass="0.4" fullinertia="0.004 0.005 0.003 0.0005 -0.0002 0.0003"/>
              <geom type="box" size="0.05 0.02 0.05" class="visual"/>
            </body>
          </body>
        </frame>
      </body>
      <body name="tail" pos="0.2 0 0" quat="0.9 0.1 -0.3 0.2">
        <joint name="tail" axis="0 1 0"/>
        <inertial pos="0.1 0 0" mass="0.3" diaginertia="0.001 0.002 0.0025" euler="0.1 0.2 0.3"/>
      </body>
    </body>
    <body name="puck" pos="1 -1 0.3" euler="0.5 0.1 -0.2">
      <freejoint name="puck"/>
      <geom type="cylinder" size="0.1 0.02" density="800"/>
      <geom type="box" size="0.02 0.02 0.05" pos="0.05 0 0.07"/>
      <body name="flag" pos="0 0 0.1">
        <joint name="flap" axis="1 0 0" damping="0.01"/>
        <geom type="box" size="0.001 0.05 0.03" pos="0 0.05 0" mass="0.02"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="elbow" gear="2"/>
    <position name="extend" joint="extend" kp="30" kv="2"/>
    <velocity joint="twist" kv="0.5" gear="1.5"/>
    <general joint="tail" gainprm="3" biastype="affine" biasprm="0.1 -2 -0.3"/>
    <motor class="wristmotor" joint="wrist"/>
  </actuator>
</mujoco>
