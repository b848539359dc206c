<mujoco model="arena">
  <!--
    The arena's fixed part: physics options, lighting, materials and the default classes of
    every arena element. pgswarm/sim/arena.py loads this file and adds what a Layout decides
    (walls, AprilTags, field and target-area markings, the overview camera). README.md says why.
  -->
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10">
    <flag sleep="enable"/>
  </option>

  <visual>
    <global offwidth="1280" offheight="960" azimuth="90" elevation="-50"/>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.3 0.3 0.3" specular="0 0 0"/>
    <quality shadowsize="0"/>
    <map znear="0.01" zfar="50"/>
  </visual>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.78 0.78 0.80" rgb2="0.42 0.42 0.45"
      width="64" height="384"/>
    <texture name="floor" type="2d" builtin="checker" width="256" height="256"
      rgb1="0.46 0.44 0.40" rgb2="0.50 0.48 0.44" mark="edge" markrgb="0.56 0.54 0.50"/>
    <material name="floor" texture="floor" texrepeat="2 2" texuniform="true" reflectance="0"/>
    <material name="wall" rgba="0.90 0.90 0.86 1" specular="0.1"/>
    <material name="field" rgba="0.60 0.58 0.54 1" specular="0"/>
    <material name="field_tape" rgba="0.15 0.35 0.75 1" specular="0"/>
    <material name="area" rgba="0.30 0.32 0.36 1" specular="0"/>
    <material name="area_tape" rgba="0.10 0.10 0.10 1" specular="0"/>
    <material name="tag_backing" rgba="1 1 1 1" specular="0"/>
  </asset>

  <default>
    <default class="arena">
      <geom contype="1" conaffinity="1" condim="3" friction="0.8 0.005 0.0001" group="0"/>
      <default class="floor">
        <geom type="plane" material="floor"/>
      </default>
      <default class="wall">
        <geom type="box" material="wall"/>
      </default>
      <!-- Floor markings and tag faces: visual only, no collision. -->
      <default class="marking">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="tag">
        <geom type="plane" contype="0" conaffinity="0" group="2"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light name="key" directional="true" pos="0 -2 6" dir="0.15 0.3 -1" castshadow="false"
      diffuse="0.45 0.45 0.45" specular="0.05 0.05 0.05"/>
    <light name="fill" directional="true" pos="0 2 6" dir="-0.15 -0.3 -1" castshadow="false"
      diffuse="0.2 0.2 0.2" specular="0 0 0"/>
    <geom name="floor" class="floor" size="0 0 0.05"/>
  </worldbody>
</mujoco>
