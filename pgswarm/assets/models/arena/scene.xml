<mujoco model="arena scene (brick_layering, physical)">
  <!--
    A static preview of the Brick Layering `physical` arena (2.4 x 2.0 m, walls 0.30 m) to open
    in MuJoCo's viewer (python -m mujoco.viewer, mjcf option: this file). The twin never loads this file: it
    builds every arena from its scenario layout with pgswarm.sim.arena.arena_spec, which also
    adds the AprilTags (textures generated in memory, so not in this file).
    tests/sim/test_arena.py checks that these walls and markings match what the builder makes.
    One Duplo brick (models/duplo) rests at the arena centre, inside the field, for scale.
  -->
  <include file="arena.xml"/>
  <include file="../duplo/duplo_2x4.xml"/>

  <worldbody>
    <geom name="wall_north" class="wall" pos="0 1.01 0.15" size="1.22 0.01 0.15"/>
    <geom name="wall_east" class="wall" pos="1.21 0 0.15" size="0.01 1.0 0.15"/>
    <geom name="wall_south" class="wall" pos="0 -1.01 0.15" size="1.22 0.01 0.15"/>
    <geom name="wall_west" class="wall" pos="-1.21 0 0.15" size="0.01 1.0 0.15"/>

    <geom name="field" class="marking" material="field" pos="0 -0.35 0.0002"
      size="1.0 0.5 0.0002"/>
    <geom name="field_tape_0" class="marking" material="field_tape" pos="0 0.14 0.0004"
      size="1.0 0.01 0.0004"/>
    <geom name="field_tape_1" class="marking" material="field_tape" pos="0.99 -0.35 0.0004"
      size="0.01 0.5 0.0004"/>
    <geom name="field_tape_2" class="marking" material="field_tape" pos="0 -0.84 0.0004"
      size="1.0 0.01 0.0004"/>
    <geom name="field_tape_3" class="marking" material="field_tape" pos="-0.99 -0.35 0.0004"
      size="0.01 0.5 0.0004"/>

    <geom name="area_area1" class="marking" material="area" pos="0 0.955 0.0002"
      size="0.197 0.032 0.0002"/>
    <geom name="area_area2" class="marking" material="area" pos="0 0.88 0.0002"
      size="0.197 0.032 0.0002"/>
    <geom name="area_area3" class="marking" material="area" pos="0 0.805 0.0002"
      size="0.197 0.032 0.0002"/>
    <geom name="area_area4" class="marking" material="area" pos="0 0.73 0.0002"
      size="0.197 0.032 0.0002"/>

    <camera name="overview" pos="0 -1.69504 2.93589" xyaxes="1 0 0 0 0.86603 0.5" fovy="45"/>
  </worldbody>
</mujoco>
