<!--
  LoCoBot PX100 (Kobuki base, PincherX-100 arm, pan/tilt RealSense D435), mesh-free MJCF.
  Derived from the Interbotix ROS 2 descriptions (BSD-3-Clause, Trossen Robotics); see README.md
  for every number's source and every deviation from the URDF. This file: Apache-2.0.

  Frame: x forward, y left, z up; the origin of body `base` is base_footprint (the floor contact
  centre). Units: m, kg, s, rad.
-->
<mujoco model="locobot_px100">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <default>
    <default class="locobot_px100">
      <!-- URDF: friction 0.1, damping 0.1 on every movable joint. Armature: estimate. -->
      <joint damping="0.1" frictionloss="0.1" armature="0.004"/>
      <position kp="10" dampratio="1" forcerange="-1 1"/>
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <!-- Robot body (base, bumper, wheels, casters, tower): collides with the world (bit 0)
            and with other robots' bodies (bit 1). -->
      <default class="body_collision">
        <geom type="box" contype="2" conaffinity="3" group="3" density="0"/>
        <default class="wheel">
          <geom type="ellipsoid" size="0.035 0.0103 0.035" condim="3"
            friction="1.0 0.005 0.0001"/>
        </default>
        <!-- Casters: frictionless balls, so that the drive wheels alone set the twist. -->
        <default class="caster">
          <geom type="sphere" size="0.017" condim="1"/>
        </default>
      </default>
      <!-- Arm and fingers: collide with the world and bricks (bit 0) only. -->
      <default class="arm_collision">
        <geom type="box" contype="4" conaffinity="1" group="3" density="0"/>
        <default class="pad">
          <geom condim="4" friction="1.0 0.02 0.0001" solref="0.01 1" priority="1"/>
        </default>
      </default>
      <default class="wheel_joint">
        <joint type="hinge" axis="0 1 0" damping="0.01" frictionloss="0" armature="0.002"/>
      </default>
      <default class="finger_joint">
        <joint type="slide" axis="0 1 0" armature="0.05"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="kobuki" rgba="0.15 0.15 0.16 1"/>
    <material name="bumper" rgba="0.25 0.25 0.27 1"/>
    <material name="tyre" rgba="0.05 0.05 0.05 1"/>
    <material name="plate" rgba="0.75 0.75 0.78 1"/>
    <material name="servo" rgba="0.1 0.1 0.1 1"/>
    <material name="bracket" rgba="0.2 0.2 0.22 1"/>
    <material name="finger" rgba="0.35 0.35 0.38 1"/>
    <material name="d435" rgba="0.55 0.56 0.6 1"/>
    <material name="lens" rgba="0.02 0.02 0.04 1"/>
  </asset>

  <worldbody>
    <body name="base" childclass="locobot_px100">
      <freejoint name="base_free"/>
      <!-- Kobuki: 2.4 kg, collision cylinder r 0.178, length 0.10938, centre 0.0102 + 0.05949. -->
      <inertial pos="0 0 0.06969" mass="2.4" diaginertia="0.0214 0.0214 0.03802"/>
      <geom name="base_collision" class="body_collision" type="cylinder" size="0.178 0.05469"
        pos="0 0 0.06969"/>
      <!-- Bumper skirt 6..18 mm: catches a 19.2 mm brick below its top (URDF cylinder ends at 15 mm). -->
      <geom name="bumper_collision" class="body_collision" type="cylinder" size="0.178 0.006"
        pos="0 0 0.012"/>
      <geom name="front_caster" class="caster" pos="0.115 0 0.0175"/>
      <geom name="back_caster" class="caster" pos="-0.135 0 0.0175"/>
      <geom class="visual" type="cylinder" size="0.178 0.052" pos="0 0 0.072" material="kobuki"/>
      <geom class="visual" type="cylinder" size="0.179 0.009" pos="0 0 0.015" material="bumper"/>
      <geom class="visual" type="sphere" size="0.017" pos="0.115 0 0.0175" material="tyre"/>
      <geom class="visual" type="sphere" size="0.017" pos="-0.135 0 0.0175" material="tyre"/>
      <site name="imu" pos="0 0 0.06969"/>

      <body name="left_wheel_link" pos="0 0.115 0.035">
        <inertial pos="0 0 0" mass="0.1" diaginertia="3.416e-05 6.125e-05 3.416e-05"/>
        <joint name="left_wheel" class="wheel_joint"/>
        <geom name="left_wheel_collision" class="wheel"/>
        <geom class="visual" type="cylinder" size="0.035 0.0103" zaxis="0 1 0" material="tyre"/>
        <geom class="visual" size="0.02 0.0105 0.004" material="plate"/>
      </body>
      <body name="right_wheel_link" pos="0 -0.115 0.035">
        <inertial pos="0 0 0" mass="0.1" diaginertia="3.416e-05 6.125e-05 3.416e-05"/>
        <joint name="right_wheel" class="wheel_joint"/>
        <geom name="right_wheel_collision" class="wheel"/>
        <geom class="visual" type="cylinder" size="0.035 0.0103" zaxis="0 1 0" material="tyre"/>
        <geom class="visual" size="0.02 0.0105 0.004" material="plate"/>
      </body>

      <!-- base_link (z 0.0102) -> plate (z 0.08825). Lumped mass: see README's mass budget. -->
      <body name="plate" pos="0 0 0.09845">
        <inertial pos="-0.03 0 0.02" mass="1.875991" diaginertia="0.01033 0.01033 0.01954"/>
        <geom class="visual" type="cylinder" size="0.16 0.0025" material="plate"/>
      </body>

      <!-- plate -> arm_base_link (0.111126, 0, 0.0095) -->
      <body name="arm_base_link" pos="0.111126 0 0.10795">
        <inertial pos="0 0 0.02" mass="0.379673" diaginertia="0.0002531 0.0002531 0.000405"/>
        <geom name="arm_base_collision" class="arm_collision" size="0.03 0.03 0.02" pos="0 0 0.02"/>
        <geom class="visual" size="0.04 0.04 0.004" pos="0 0 0.004" material="bracket"/>
        <geom class="visual" size="0.017 0.0143 0.0172" pos="0 0 0.025" material="servo"/>

        <body name="shoulder_link" pos="0 0 0.04293">
          <inertial pos="0 0 0.015" mass="0.072587" diaginertia="2.48e-05 1.512e-05 2.057e-05"/>
          <joint name="waist" axis="0 0 1" range="-3.14158265 3.14158265"/>
          <geom name="shoulder_collision" class="arm_collision" size="0.015 0.025 0.02"
            pos="0 0 0.02"/>
          <geom class="visual" size="0.0143 0.017 0.0172" pos="0 0 0.03" material="servo"/>
          <geom class="visual" size="0.02 0.025 0.003" pos="0 0 0.003" material="bracket"/>

          <body name="upper_arm_link" pos="0 0 0.04225">
            <inertial pos="0.0175 0 0.05" mass="0.082923" diaginertia="9.492e-05 8.386e-05 2.349e-05"/>
            <joint name="shoulder" axis="0 1 0" range="-1.93731547 1.86750230"/>
            <geom name="upper_arm_collision" class="arm_collision" type="capsule" size="0.013"
              fromto="0 0 0 0.035 0 0.1"/>
            <geom class="visual" type="capsule" size="0.012" fromto="0 0 0 0.035 0 0.1"
              material="bracket"/>
            <geom class="visual" size="0.0143 0.017 0.0172" pos="0.035 0 0.1" material="servo"/>

            <body name="forearm_link" pos="0.035 0 0.1">
              <inertial pos="0.05 0 0" mass="0.073058" diaginertia="1.096e-05 6.636e-05 6.636e-05"/>
              <joint name="elbow" axis="0 1 0" range="-2.11184839 1.60570291"/>
              <geom name="forearm_collision" class="arm_collision" type="capsule" size="0.012"
                fromto="0.01 0 0 0.1 0 0"/>
              <geom class="visual" type="capsule" size="0.011" fromto="0 0 0 0.1 0 0"
                material="bracket"/>
              <geom class="visual" size="0.017 0.0143 0.0172" pos="0.1 0 0" material="servo"/>

              <body name="gripper_link" pos="0.1 0 0">
                <inertial pos="0.035 0 0" mass="0.069929" diaginertia="1.457e-05 1.981e-05 2.389e-05"/>
                <joint name="wrist_angle" axis="0 1 0" range="-1.74532925 2.14675498"/>
                <geom name="gripper_collision" class="arm_collision" size="0.025 0.02 0.015"
                  pos="0.035 0 0"/>
                <geom class="visual" size="0.025 0.017 0.0143" pos="0.035 0 0" material="servo"/>
                <site name="ee_arm" pos="0.063 0 0" size="0.004" rgba="1 0 0 1" group="4"/>
                <body name="gripper_prop_link" pos="0.0685 0 0">
                  <inertial pos="0 0 0" mass="0.00434" diaginertia="2.926e-07 4.521e-08 3.197e-07"/>
                  <geom class="visual" size="0.003 0.014 0.0025" material="bracket"/>
                </body>
                <body name="gripper_bar_link" pos="0.063 0 0">
                  <inertial pos="0.012 0 0" mass="0.034199" diaginertia="1.51e-05 2.28e-06 1.51e-05"/>
                  <geom name="gripper_bar_collision" class="arm_collision" size="0.01 0.04 0.01"
                    pos="0.012 0 0"/>
                  <geom class="visual" size="0.01 0.04 0.01" pos="0.012 0 0" material="bracket"/>
                  <!-- fingers_link: ee_bar +0.023; ee_gripper (finger tips) +0.027575. -->
                  <site name="ee_gripper" pos="0.050575 0 0" size="0.004" rgba="0 1 0 1" group="4"/>
                  <body name="left_finger_link" pos="0.023 0 0">
                    <inertial pos="0.018 0.0025 0" mass="0.016246"
                      diaginertia="5.754e-07 2.296e-06 1.788e-06"/>
                    <joint name="left_finger" class="finger_joint" range="0.015 0.037"/>
                    <geom name="left_pad" class="pad" size="0.018 0.0025 0.01" pos="0.018 0.0025 0"/>
                    <geom class="visual" size="0.018 0.0025 0.01" pos="0.018 0.0025 0"
                      material="finger"/>
                  </body>
                  <body name="right_finger_link" pos="0.023 0 0">
                    <inertial pos="0.018 -0.0025 0" mass="0.016246"
                      diaginertia="5.754e-07 2.296e-06 1.788e-06"/>
                    <joint name="right_finger" class="finger_joint" range="-0.037 -0.015"/>
                    <geom name="right_pad" class="pad" size="0.018 0.0025 0.01"
                      pos="0.018 -0.0025 0"/>
                    <geom class="visual" size="0.018 0.0025 0.01" pos="0.018 -0.0025 0"
                      material="finger"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- base_link -> tower (-0.023997, 0, 0.08823), 2.282808 kg. -->
      <body name="tower" pos="-0.023997 0 0.09843">
        <inertial pos="0 0 0.19" mass="2.282808" diaginertia="0.03508 0.03508 0.01522"/>
        <geom name="tower_collision" class="body_collision" size="0.03 0.08 0.19" pos="0 0 0.19"/>
        <geom class="visual" size="0.01 0.01 0.19" pos="0 0.07 0.19" material="bracket"/>
        <geom class="visual" size="0.01 0.01 0.19" pos="0 -0.07 0.19" material="bracket"/>
        <geom class="visual" size="0.03 0.08 0.004" pos="0 0 0.38" material="plate"/>
        <geom class="visual" size="0.025 0.06 0.08" pos="-0.01 0 0.12" material="kobuki"/>

        <!-- tower -> pan (0.047228, 0, 0.38425), axis z, +-pi/2 -->
        <body name="pan_link" pos="0.047228 0 0.38425">
          <inertial pos="0 0 0.01" mass="0.07" diaginertia="1.867e-05 1.867e-05 1.867e-05"/>
          <joint name="pan" axis="0 0 1" range="-1.57079633 1.57079633"/>
          <geom class="visual" size="0.0143 0.017 0.0172" pos="0 0 0.005" material="servo"/>

          <!-- pan -> tilt (0.025034, 0, 0.019), axis y, -pi/2..75 deg (positive looks down) -->
          <body name="tilt_link" pos="0.025034 0 0.019">
            <inertial pos="0.02 0 0" mass="0.07" diaginertia="1.867e-05 1.867e-05 1.867e-05"/>
            <joint name="tilt" axis="0 1 0" range="-1.57079633 1.30899694"/>
            <geom class="visual" size="0.0172 0.017 0.0143" pos="0.01 0 0" material="servo"/>

            <!-- tilt -> camera_locobot_link (0.05318, 0.0175, 0): RealSense D435 -->
            <body name="camera_link" pos="0.05318 0.0175 0">
              <inertial pos="-0.0125 -0.0175 0" mass="0.072" diaginertia="5.235e-05 7.5e-06 5.235e-05"/>
              <geom name="camera_collision" class="body_collision" size="0.0125 0.045 0.0125"
                pos="-0.0125 -0.0175 0"/>
              <geom class="visual" size="0.0125 0.045 0.0125" pos="-0.0125 -0.0175 0"
                material="d435"/>
              <geom class="visual" type="cylinder" size="0.006 0.001" pos="0.0005 0 0"
                zaxis="1 0 0" material="lens"/>
              <site name="camera_site" size="0.004" rgba="0 0 1 1" group="4"/>
              <!-- D435 colour: vertical FOV 42 deg; MuJoCo cameras look along their -z. -->
              <camera name="camera" xyaxes="0 -1 0 0 0 1" fovy="42" resolution="640 480"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <!-- Fingers mirrored (URDF mimic, multiplier -1): right = -left. -->
    <joint name="finger_coupling" joint1="right_finger" joint2="left_finger" polycoef="0 -1 0 0 0"
      solref="0.005 1"/>
  </equality>

  <actuator>
    <!-- Wheels: velocity [rad/s]; 20 rad/s = 0.7 m/s (joystick limit). Torque limit: estimate. -->
    <velocity name="left_wheel" joint="left_wheel" class="locobot_px100" kv="5"
      ctrlrange="-20 20" forcerange="-1.5 1.5"/>
    <velocity name="right_wheel" joint="right_wheel" class="locobot_px100" kv="5"
      ctrlrange="-20 20" forcerange="-1.5 1.5"/>
    <!-- Arm: position [rad], ctrlrange = joint range, forcerange = URDF effort. -->
    <position name="waist" joint="waist" class="locobot_px100" kp="20" forcerange="-1 1"
      ctrlrange="-3.14158265 3.14158265"/>
    <position name="shoulder" joint="shoulder" class="locobot_px100" kp="80" forcerange="-2 2"
      ctrlrange="-1.93731547 1.86750230"/>
    <position name="elbow" joint="elbow" class="locobot_px100" kp="60" forcerange="-2 2"
      ctrlrange="-2.11184839 1.60570291"/>
    <position name="wrist_angle" joint="wrist_angle" class="locobot_px100" kp="30"
      forcerange="-1 1" ctrlrange="-1.74532925 2.14675498"/>
    <!-- Gripper: position of left_finger [m], 0.015 closed (30 mm) .. 0.037 open (74 mm). -->
    <position name="gripper" joint="left_finger" class="locobot_px100" kp="1000" forcerange="-5 5"
      ctrlrange="0.015 0.037"/>
    <position name="pan" joint="pan" class="locobot_px100" kp="10" forcerange="-1 1"
      ctrlrange="-1.57079633 1.57079633"/>
    <position name="tilt" joint="tilt" class="locobot_px100" kp="10" forcerange="-1 1"
      ctrlrange="-1.57079633 1.30899694"/>
  </actuator>

  <sensor>
    <jointpos name="left_wheel_pos" joint="left_wheel"/>
    <jointpos name="right_wheel_pos" joint="right_wheel"/>
    <jointpos name="waist_pos" joint="waist"/>
    <jointpos name="shoulder_pos" joint="shoulder"/>
    <jointpos name="elbow_pos" joint="elbow"/>
    <jointpos name="wrist_angle_pos" joint="wrist_angle"/>
    <jointpos name="left_finger_pos" joint="left_finger"/>
    <jointpos name="right_finger_pos" joint="right_finger"/>
    <jointpos name="pan_pos" joint="pan"/>
    <jointpos name="tilt_pos" joint="tilt"/>
    <jointvel name="left_wheel_vel" joint="left_wheel"/>
    <jointvel name="right_wheel_vel" joint="right_wheel"/>
    <jointvel name="waist_vel" joint="waist"/>
    <jointvel name="shoulder_vel" joint="shoulder"/>
    <jointvel name="elbow_vel" joint="elbow"/>
    <jointvel name="wrist_angle_vel" joint="wrist_angle"/>
    <jointvel name="left_finger_vel" joint="left_finger"/>
    <jointvel name="right_finger_vel" joint="right_finger"/>
    <jointvel name="pan_vel" joint="pan"/>
    <jointvel name="tilt_vel" joint="tilt"/>
    <!-- Wheel encoders: accumulated wheel angle [rad] (Kobuki ticks = angle / 2pi * ticks/rev). -->
    <jointpos name="left_wheel_encoder" joint="left_wheel"/>
    <jointpos name="right_wheel_encoder" joint="right_wheel"/>
    <gyro name="gyro" site="imu"/>
  </sensor>

  <!-- qpos: base_free (7), left_wheel, right_wheel, waist, shoulder, elbow, wrist_angle,
      left_finger, right_finger, pan, tilt. ctrl: left_wheel, right_wheel, waist, shoulder,
      elbow, wrist_angle, gripper, pan, tilt. Fingers at the SRDF "home" opening (+-0.0195). -->
  <keyframe>
    <key name="home"
      qpos="0 0 0 1 0 0 0  0 0  0 0 0 0  0.0195 -0.0195  0 0"
      ctrl="0 0  0 0 0 0  0.0195  0 0"/>
    <key name="sleep"
      qpos="0 0 0 1 0 0 0  0 0  0 -1.1 1.55 0.5  0.0195 -0.0195  0 0"
      ctrl="0 0  0 -1.1 1.55 0.5  0.0195  0 0"/>
  </keyframe>
</mujoco>
