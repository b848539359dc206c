<!--
  Duplo 2x4 brick: box collision 31.8 x 63.6 x 19.2 mm, 12.3 g, visual studs. Dimensions from
  dm_control's Duplo prop (Apache-2.0, DeepMind); see README.md. This file: Apache-2.0.

  Frame: origin at the centre of the box (the studs add 4.6 mm on top); x across the short side
  (31.8 mm), y along the long side (63.6 mm), z up. A brick resting on the floor has z = 0.0096.
-->
<mujoco model="duplo_2x4">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <default>
    <default class="duplo">
      <default class="brick_collision">
        <geom type="box" group="3" condim="3" friction="1.0 0.005 0.0001" density="0"/>
      </default>
      <default class="stud">
        <geom type="cylinder" size="0.0047 0.0023" contype="0" conaffinity="0" group="2"
          density="0"/>
      </default>
      <default class="brick_visual">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="red" rgba="0.80 0.08 0.08 1" specular="0.3" shininess="0.5"/>
    <material name="yellow" rgba="0.95 0.78 0.05 1" specular="0.3" shininess="0.5"/>
    <material name="green" rgba="0.10 0.60 0.20 1" specular="0.3" shininess="0.5"/>
    <material name="white" rgba="0.92 0.92 0.92 1" specular="0.3" shininess="0.5"/>
  </asset>

  <worldbody>
    <body name="brick" pos="0 0 0.0096" childclass="duplo">
      <freejoint name="brick_free"/>
      <!-- Solid box of 12.3 g (the real brick is hollow: inertia is an estimate). -->
      <inertial pos="0 0 0" mass="0.0123" diaginertia="4.524e-06 1.414e-06 5.183e-06"/>
      <geom name="brick_collision" class="brick_collision" size="0.0159 0.0318 0.0096"
        material="red"/>
      <geom name="brick_visual" class="brick_visual" size="0.0159 0.0318 0.0096" material="red"/>
      <!-- Studs: 2 x 4, pitch 16 mm, radius 4.7 mm, height 4.6 mm (visual only). -->
      <geom name="stud_0" class="stud" pos="-0.008 -0.024 0.0119" material="red"/>
      <geom name="stud_1" class="stud" pos="-0.008 -0.008 0.0119" material="red"/>
      <geom name="stud_2" class="stud" pos="-0.008 0.008 0.0119" material="red"/>
      <geom name="stud_3" class="stud" pos="-0.008 0.024 0.0119" material="red"/>
      <geom name="stud_4" class="stud" pos="0.008 -0.024 0.0119" material="red"/>
      <geom name="stud_5" class="stud" pos="0.008 -0.008 0.0119" material="red"/>
      <geom name="stud_6" class="stud" pos="0.008 0.008 0.0119" material="red"/>
      <geom name="stud_7" class="stud" pos="0.008 0.024 0.0119" material="red"/>
    </body>
  </worldbody>
</mujoco>
