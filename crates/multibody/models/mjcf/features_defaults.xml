<!-- The default classes of features.xml, included from it. -->
<mujoco>
  <default>
    <geom density="1200"/>
    <joint damping="0.05"/>
    <default class="arm">
      <joint damping="0.2" armature="0.01"/>
      <geom density="900"/>
      <default class="stiff">
        <joint stiffness="4" springref="-0.2"/>
      </default>
    </default>
    <default class="visual">
      <geom group="3"/>
    </default>
    <default class="wristmotor">
      <motor gear="0.5" ctrlrange="-1 1"/>
    </default>
  </default>
</mujoco>
