<!-- One Duplo 2x4 brick dropped onto a floor. Apache-2.0. -->
<mujoco model="duplo_2x4 scene">
  <include file="duplo_2x4.xml"/>

  <option>
    <flag sleep="enable"/>
  </option>

  <statistic center="0 0 0.02" extent="0.15"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="120" elevation="-25"/>
  </visual>

  <asset>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4"
      rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5"
      reflectance="0.2"/>
  </asset>

  <worldbody>
    <light pos="0 0 1" dir="0 0 -1" directional="true"/>
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane"/>
  </worldbody>

  <keyframe>
    <!-- Dropped from 5 cm, tilted 0.3 rad about x. -->
    <key name="drop" qpos="0 0 0.06 0.98877 0.14944 0 0"/>
  </keyframe>
</mujoco>
