"""Tests of the LoCoBot PX100 and Duplo 2x4 models against the facts in
shared/reference/locobot_px100.md: names, kinematics, masses, limits, and physics (driving,
holding, grasping, pushing) on the compiled MJCF."""

from __future__ import annotations

import math
import os

# MuJoCo picks its OpenGL backend at import: headless EGL unless the caller chose one.
os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np
import pytest

from pgswarm import models
from pgswarm.facts import (  # the facts themselves; tests/test_facts.py checks the rest of them
    ARM_JOINTS,
    BRICK_HALF_SIZE,
    BRICK_MASS,
    CAMERA_FOVY,
    GRIPPER_CLOSED,
    GRIPPER_OPEN,
    WHEEL_RADIUS,
    WHEEL_SEPARATION,
)
from pgswarm.models import (
    BRICK_COLORS,
    BRICK_SCENE_XML,
    ROBOT_SCENE_XML,
    ModelError,
    brick_spec,
    robot_spec,
    wheel_speeds,
)

DEG = math.pi / 180.0

JOINTS = (
    "left_wheel",
    "right_wheel",
    "waist",
    "shoulder",
    "elbow",
    "wrist_angle",
    "left_finger",
    "right_finger",
    "pan",
    "tilt",
)
ACTUATORS = (
    "left_wheel",
    "right_wheel",
    "waist",
    "shoulder",
    "elbow",
    "wrist_angle",
    "gripper",
    "pan",
    "tilt",
)

# Reference facts (shared/reference/locobot_px100.md).
ARM_LIMITS_DEG = {
    "shoulder": (-111.0, 107.0),
    "elbow": (-121.0, 92.0),
    "wrist_angle": (-100.0, 123.0),
}
URDF_EFFORT = {"waist": 1.0, "shoulder": 2.0, "elbow": 2.0, "wrist_angle": 1.0}
BODY_MASSES = {
    "base": 2.4,
    "tower": 2.282808,
    "arm_base_link": 0.379673,
    "shoulder_link": 0.072587,
    "upper_arm_link": 0.082923,
    "forearm_link": 0.073058,
    "gripper_link": 0.069929,
    "gripper_prop_link": 0.00434,
    "gripper_bar_link": 0.034199,
    "left_finger_link": 0.016246,
    "right_finger_link": 0.016246,
}
PUBLISHED_TOTAL_MASS = 7.72
WAIST_Z_MOBILE = 0.04293
WAIST_Z_STANDALONE = 0.05085
HOME_EE_STANDALONE = (0.248575, 0.1931)  # x, z from the arm base, all joints 0
SHOULDER_Z = 0.04225
UPPER_ARM = (0.035, 0.1)  # elbow origin in the upper-arm frame (x, z)
FOREARM_X = 0.1
EE_GRIPPER_X = 0.063 + 0.023 + 0.027575  # wrist -> ee_arm -> ee_bar -> finger tips
ARM_MOUNT = (0.111126, 0.0, 0.0102 + 0.08825 + 0.0095)  # arm_base_link in base_footprint


def robot_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(ROBOT_SCENE_XML))


def scene_with_brick(pos: tuple[float, float], yaw: float = 0.0) -> mujoco.MjModel:
    """The one-robot scene with a red brick resting on the floor at (x, y) [m], yaw [rad]."""
    spec = mujoco.MjSpec.from_file(str(ROBOT_SCENE_XML))
    frame = spec.worldbody.add_frame(
        pos=[pos[0], pos[1], 0.0], quat=[math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    )
    frame.attach_body(brick_spec("red").body("brick"), prefix="red_0/")
    return spec.compile()


def reset(m: mujoco.MjModel, d: mujoco.MjData, key: str) -> None:
    mujoco.mj_resetDataKeyframe(m, d, m.key(key).id)
    mujoco.mj_forward(m, d)


def step(m: mujoco.MjModel, d: mujoco.MjData, seconds: float) -> None:
    mujoco.mj_step(m, d, nstep=round(seconds / m.opt.timestep))


def warnings(d: mujoco.MjData) -> dict[str, int]:
    return {
        mujoco.mjtWarning(i).name: int(d.warning[i].number)
        for i in range(len(d.warning))
        if d.warning[i].number
    }


def qadr(m: mujoco.MjModel, joint: str) -> int:
    return int(m.joint(joint).qposadr[0])


def in_arm_base_frame(m: mujoco.MjModel, d: mujoco.MjData, point: np.ndarray) -> np.ndarray:
    body = m.body("arm_base_link").id
    return d.xmat[body].reshape(3, 3).T @ (point - d.xpos[body])


# ---------------------------------------------------------------- names, specs, constants


def test_contract_names_exist() -> None:
    m = robot_model()
    for name in JOINTS:
        m.joint(name)
        m.sensor(f"{name}_pos")
        m.sensor(f"{name}_vel")
    for name in ACTUATORS:
        m.actuator(name)
    for name in ("ee_arm", "ee_gripper", "camera_site", "imu"):
        m.site(name)
    for name in ("left_wheel_encoder", "right_wheel_encoder", "gyro"):
        m.sensor(name)
    m.camera("camera")
    assert m.joint("base_free").type == mujoco.mjtJoint.mjJNT_FREE
    assert m.body(m.joint("base_free").bodyid[0]).name == "base"
    assert {m.key(i).name for i in range(m.nkey)} == {"home", "sleep"}
    # Mesh-free, and visual geoms never collide.
    assert m.nmesh == 0
    visual = m.geom_group == 2
    assert visual.any()
    assert not (m.geom_contype[visual] | m.geom_conaffinity[visual]).any()


def test_specs_attach_with_prefixes() -> None:
    spec = mujoco.MjSpec()
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    for i in range(2):
        frame = spec.worldbody.add_frame(pos=[0.6 * i, 0.0, 0.0])
        frame.attach_body(robot_spec().body("base"), prefix=f"r{i}/")
    for i, color in enumerate(BRICK_COLORS):
        frame = spec.worldbody.add_frame(pos=[0.3, 0.1 * i, 0.0])
        frame.attach_body(brick_spec(color).body("brick"), prefix=f"{color}_{i}/")
    m = spec.compile()
    assert m.body("r1/base").id > 0
    assert m.actuator("r0/gripper").id >= 0
    for i, color in enumerate(BRICK_COLORS):
        for geom in ("brick_collision", "stud_0"):
            matid = m.geom(f"{color}_{i}/{geom}").matid[0]
            assert m.mat(matid).name == f"{color}_{i}/{color}"


def test_brick_spec_rejects_unknown_colour() -> None:
    with pytest.raises(ModelError) as err:
        brick_spec("blue")
    text = str(err.value)
    assert "'blue'" in text and "'green', 'red', 'white', 'yellow'" in text
    assert "duplo_2x4.xml" in text


def test_robot_spec_camera_resolution() -> None:
    m = robot_spec(camera_resolution=(320, 240)).compile()
    assert tuple(m.cam_resolution[m.camera("camera").id]) == (320, 240)
    m = robot_spec().compile()
    assert tuple(m.cam_resolution[m.camera("camera").id]) == models.CAMERA_RESOLUTION
    with pytest.raises(ModelError, match="camera_resolution"):
        robot_spec(camera_resolution=(0, 240))


def test_constants_match_the_models() -> None:
    m = robot_model()
    wheel = m.geom("left_wheel_collision")
    assert wheel.size[0] == pytest.approx(WHEEL_RADIUS)
    left = m.body("left_wheel_link").pos
    right = m.body("right_wheel_link").pos
    assert left[1] - right[1] == pytest.approx(WHEEL_SEPARATION)
    assert left[2] == pytest.approx(WHEEL_RADIUS)  # wheel centre one radius above the floor
    assert tuple(m.actuator("gripper").ctrlrange) == pytest.approx((GRIPPER_CLOSED, GRIPPER_OPEN))
    assert tuple(m.joint("left_finger").range) == pytest.approx((GRIPPER_CLOSED, GRIPPER_OPEN))
    assert m.cam_fovy[m.camera("camera").id] == pytest.approx(CAMERA_FOVY)
    b = mujoco.MjModel.from_xml_path(str(BRICK_SCENE_XML))
    assert tuple(b.geom("brick_collision").size) == pytest.approx(BRICK_HALF_SIZE)
    assert b.body("brick").mass[0] == pytest.approx(BRICK_MASS)
    assert 2 * np.array(BRICK_HALF_SIZE) == pytest.approx([0.0318, 0.0636, 0.0192])
    assert b.body("brick").pos[2] == pytest.approx(BRICK_HALF_SIZE[2])  # rests on z = 0


def test_wheel_speeds_inverse_kinematics() -> None:
    left, right = wheel_speeds(0.2, 0.0)
    assert left == pytest.approx(0.2 / 0.035) and right == pytest.approx(0.2 / 0.035)
    left, right = wheel_speeds(0.0, 1.0)
    assert right == pytest.approx(-left) and right == pytest.approx(0.115 / 0.035)
    left, right = wheel_speeds(0.1, -0.5)
    v = WHEEL_RADIUS * (left + right) / 2
    w = WHEEL_RADIUS * (right - left) / WHEEL_SEPARATION
    assert (v, w) == pytest.approx((0.1, -0.5))


# ---------------------------------------------------------------- kinematics, limits, masses


def test_home_forward_kinematics_within_1mm() -> None:
    m = robot_model()
    d = mujoco.MjData(m)
    reset(m, d, "home")
    ee = in_arm_base_frame(m, d, d.site("ee_gripper").xpos)
    x_ref = HOME_EE_STANDALONE[0]
    z_ref = HOME_EE_STANDALONE[1] - (WAIST_Z_STANDALONE - WAIST_Z_MOBILE)
    error_mm = 1000 * float(np.linalg.norm(ee - [x_ref, 0.0, z_ref]))
    assert error_mm < 1.0, f"ee_gripper at home {ee} vs ({x_ref}, 0, {z_ref}): {error_mm:.3f} mm"
    ee_arm = in_arm_base_frame(m, d, d.site("ee_arm").xpos)
    assert ee_arm[0] == pytest.approx(x_ref - 0.023 - 0.027575, abs=1e-6)


def planar_fk(q: np.ndarray) -> np.ndarray:
    """ee_gripper in the arm base frame from the reference's joint origins (independent of MJCF).

    q: (4,) waist, shoulder, elbow, wrist_angle [rad]. Pitch joints rotate about +y, so a
    positive angle turns +z towards +x.
    """
    waist, shoulder, elbow, wrist = q

    def rot(a: float, v: tuple[float, float]) -> np.ndarray:  # rotate (x, z) about +y
        return np.array(
            [v[0] * math.cos(a) + v[1] * math.sin(a), -v[0] * math.sin(a) + v[1] * math.cos(a)]
        )

    p = np.array([0.0, WAIST_Z_MOBILE + SHOULDER_Z])
    p = p + rot(shoulder, UPPER_ARM)
    p = p + rot(shoulder + elbow, (FOREARM_X, 0.0))
    p = p + rot(shoulder + elbow + wrist, (EE_GRIPPER_X, 0.0))
    return np.array([p[0] * math.cos(waist), p[0] * math.sin(waist), p[1]])


def test_forward_kinematics_matches_reference_chain() -> None:
    m = robot_model()
    d = mujoco.MjData(m)
    rng = np.random.default_rng(4)
    adr = [qadr(m, j) for j in ARM_JOINTS]
    for _ in range(20):
        reset(m, d, "home")
        q = np.array([rng.uniform(*m.joint(j).range) for j in ARM_JOINTS])
        d.qpos[adr] = q
        mujoco.mj_kinematics(m, d)
        ee = in_arm_base_frame(m, d, d.site("ee_gripper").xpos)
        np.testing.assert_allclose(ee, planar_fk(q), atol=1e-9)


def test_site_jacobian_matches_finite_differences() -> None:
    m = robot_model()
    d = mujoco.MjData(m)
    rng = np.random.default_rng(7)
    site = m.site("ee_gripper").id
    joints = [*ARM_JOINTS, "pan", "tilt"]
    for _ in range(5):
        reset(m, d, "home")
        for j in joints:
            d.qpos[qadr(m, j)] = rng.uniform(*(0.8 * m.joint(j).range))
        mujoco.mj_forward(m, d)
        jacp = np.zeros((3, m.nv))
        jacr = np.zeros((3, m.nv))
        mujoco.mj_jacSite(m, d, jacp, jacr, site)
        eps = 1e-6
        for j in ARM_JOINTS:
            dof = int(m.joint(j).dofadr[0])
            q0 = d.qpos.copy()
            d.qpos[qadr(m, j)] += eps
            mujoco.mj_kinematics(m, d)
            plus = d.site_xpos[site].copy()
            d.qpos[:] = q0
            d.qpos[qadr(m, j)] -= eps
            mujoco.mj_kinematics(m, d)
            minus = d.site_xpos[site].copy()
            d.qpos[:] = q0
            mujoco.mj_kinematics(m, d)
            np.testing.assert_allclose(jacp[:, dof], (plus - minus) / (2 * eps), atol=1e-7)


def test_mount_points_match_reference() -> None:
    m = robot_model()
    d = mujoco.MjData(m)
    reset(m, d, "home")
    base = d.body("base").xpos
    np.testing.assert_allclose(d.body("arm_base_link").xpos - base, ARM_MOUNT, atol=1e-6)
    tower = np.array([-0.023997, 0.0, 0.0102 + 0.08823])
    pan = tower + np.array([0.047228, 0.0, 0.38425])
    tilt = pan + np.array([0.025034, 0.0, 0.019])
    camera = tilt + np.array([0.05318, 0.0175, 0.0])
    np.testing.assert_allclose(d.body("tower").xpos - base, tower, atol=1e-6)
    np.testing.assert_allclose(d.body("pan_link").xpos - base, pan, atol=1e-6)
    np.testing.assert_allclose(d.body("tilt_link").xpos - base, tilt, atol=1e-6)
    np.testing.assert_allclose(d.site("camera_site").xpos - base, camera, atol=1e-6)
    assert 0.49 < camera[2] < 0.51  # "camera ~0.50 m above floor"


def test_joint_limits_gains_and_dynamics_match_urdf() -> None:
    m = robot_model()
    assert tuple(m.joint("waist").range) == pytest.approx((-(math.pi - 1e-5), math.pi - 1e-5))
    for j, (lo, hi) in ARM_LIMITS_DEG.items():
        assert tuple(m.joint(j).range) == pytest.approx((lo * DEG, hi * DEG), abs=1e-7)
    assert tuple(m.joint("pan").range) == pytest.approx((-math.pi / 2, math.pi / 2))
    assert tuple(m.joint("tilt").range) == pytest.approx((-math.pi / 2, 75 * DEG))
    assert tuple(m.joint("right_finger").range) == pytest.approx((-GRIPPER_OPEN, -GRIPPER_CLOSED))
    for j in (*ARM_JOINTS, "pan", "tilt"):
        act = m.actuator(j)
        assert act.trnid[0] == m.joint(j).id
        assert tuple(act.ctrlrange) == pytest.approx(tuple(m.joint(j).range))
        assert act.gainprm[0] > 0  # position servo
    for j, effort in URDF_EFFORT.items():
        assert tuple(m.actuator(j).forcerange) == pytest.approx((-effort, effort))
    for j in (*ARM_JOINTS, "left_finger", "right_finger", "pan", "tilt"):
        assert m.joint(j).damping[0] == pytest.approx(0.1)
        assert m.joint(j).frictionloss[0] == pytest.approx(0.1)


def test_masses_match_reference() -> None:
    m = robot_model()
    for body, mass in BODY_MASSES.items():
        assert m.body(body).mass[0] == pytest.approx(mass, abs=1e-6), body
    total = m.body("base").subtreemass[0]
    assert total == pytest.approx(PUBLISHED_TOTAL_MASS, abs=0.01)
    # Inertias are physical (triangle inequality) for every body.
    for i in range(1, m.nbody):
        a, b, c = m.body_inertia[i]
        assert a + b >= c - 1e-12 and b + c >= a - 1e-12 and a + c >= b - 1e-12


# ---------------------------------------------------------------- physics


@pytest.mark.parametrize("scene", ["robot", "brick"])
def test_scene_steps_1s_under_noisy_controls(scene: str) -> None:
    rng = np.random.default_rng(11)
    if scene == "robot":
        m = robot_model()
        d = mujoco.MjData(m)
        reset(m, d, "home")
        lo, hi = m.actuator_ctrlrange.T
        for i in range(round(1.0 / m.opt.timestep)):
            if i % 25 == 0:
                d.ctrl[:] = rng.uniform(lo, hi)
            mujoco.mj_step(m, d)
    else:
        m = mujoco.MjModel.from_xml_path(str(BRICK_SCENE_XML))
        d = mujoco.MjData(m)
        reset(m, d, "drop")
        body = m.body("brick").id
        for i in range(round(1.0 / m.opt.timestep)):
            if i % 25 == 0:
                d.xfrc_applied[body, :3] = rng.normal(0.0, 0.1, 3)
                d.xfrc_applied[body, 3:] = rng.normal(0.0, 1e-3, 3)
            mujoco.mj_step(m, d)
    assert warnings(d) == {}
    assert np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()


def test_stepping_is_deterministic() -> None:
    def run() -> np.ndarray:
        m = robot_model()
        d = mujoco.MjData(m)
        reset(m, d, "sleep")
        rng = np.random.default_rng(3)
        lo, hi = m.actuator_ctrlrange.T
        for _ in range(10):
            d.ctrl[:] = rng.uniform(lo, hi)
            step(m, d, 0.05)
        return d.qpos.copy()

    assert np.array_equal(run(), run())


@pytest.mark.parametrize(("linear", "angular"), [(0.2, 0.0), (0.0, 1.0), (0.26, 0.5)])
def test_base_twist_tracked_within_5_percent(linear: float, angular: float) -> None:
    m = robot_model()
    d = mujoco.MjData(m)
    reset(m, d, "sleep")
    d.ctrl[[m.actuator("left_wheel").id, m.actuator("right_wheel").id]] = wheel_speeds(
        linear, angular
    )
    step(m, d, 1.5)  # reach steady state
    base = m.body("base").id
    v, w = [], []
    for _ in range(250):
        mujoco.mj_step(m, d)
        rot = d.xmat[base].reshape(3, 3)
        v.append((rot.T @ d.qvel[0:3])[0])
        w.append(d.sensor("gyro").data[2])
    if linear:
        assert abs(np.mean(v) - linear) / linear < 0.05, f"v {np.mean(v):.4f} vs {linear}"
    else:
        assert abs(np.mean(v)) < 0.005
    if angular:
        assert abs(np.mean(w) - angular) / abs(angular) < 0.05, f"w {np.mean(w):.4f} vs {angular}"
    else:
        assert abs(np.mean(w)) < 0.01


def test_wheel_encoders_count_wheel_rotation() -> None:
    m = robot_model()
    d = mujoco.MjData(m)
    reset(m, d, "sleep")
    d.ctrl[[0, 1]] = wheel_speeds(0.2, 0.0)
    step(m, d, 1.0)
    mujoco.mj_forward(m, d)  # sensors are evaluated before the integration step
    left = d.sensor("left_wheel_encoder").data[0]
    travelled = d.body("base").xpos[0]
    assert left == pytest.approx(d.qpos[qadr(m, "left_wheel")])
    assert travelled == pytest.approx(left * WHEEL_RADIUS, rel=0.05)


@pytest.mark.parametrize("key", ["home", "sleep"])
def test_arm_holds_pose_against_gravity(key: str) -> None:
    m = robot_model()
    d = mujoco.MjData(m)
    reset(m, d, key)
    target = d.qpos[[qadr(m, j) for j in ARM_JOINTS]].copy()
    step(m, d, 2.0)
    error = np.abs(d.qpos[[qadr(m, j) for j in ARM_JOINTS]] - target)
    assert error.max() < 1.0 * DEG, f"{key}: error {np.degrees(error)} deg"


def test_keyframes_match_reference_poses() -> None:
    m = robot_model()
    d = mujoco.MjData(m)
    reset(m, d, "home")
    assert np.all(d.qpos[[qadr(m, j) for j in ARM_JOINTS]] == 0.0)
    reset(m, d, "sleep")
    np.testing.assert_allclose(d.qpos[[qadr(m, j) for j in ARM_JOINTS]], [0, -1.1, 1.55, 0.5])
    np.testing.assert_allclose(d.ctrl[[m.actuator(j).id for j in ARM_JOINTS]], [0, -1.1, 1.55, 0.5])


def pad_opening(m: mujoco.MjModel, d: mujoco.MjData) -> float:
    """Distance between the inner faces of the finger pads [m]."""
    site = m.site("ee_gripper").id
    rot = d.site_xmat[site].reshape(3, 3)
    left = rot.T @ d.geom("left_pad").xpos
    right = rot.T @ d.geom("right_pad").xpos
    return float(left[1] - right[1] - 2 * m.geom("left_pad").size[1])


def test_gripper_opens_74mm_closes_30mm_with_coupled_fingers() -> None:
    m = robot_model()
    d = mujoco.MjData(m)
    reset(m, d, "sleep")
    grip = m.actuator("gripper").id
    for target, opening in ((GRIPPER_OPEN, 0.074), (GRIPPER_CLOSED, 0.030)):
        d.ctrl[grip] = target
        step(m, d, 1.0)
        assert pad_opening(m, d) == pytest.approx(opening, abs=1.5e-3)
        assert d.qpos[qadr(m, "right_finger")] == pytest.approx(
            -d.qpos[qadr(m, "left_finger")], abs=2e-4
        )


def top_down_ik(
    m: mujoco.MjModel, d: mujoco.MjData, target: np.ndarray, iterations: int = 50
) -> np.ndarray:
    """Arm angles (4,) [rad] that put ee_gripper at target (3,) [m] with the gripper pointing
    down, by damped least squares on mj_jacSite: 3 position rows and the 2 rotation rows about
    the world's horizontal axes (yaw about the vertical is free for a 4-DOF arm)."""
    scratch = mujoco.MjData(m)
    scratch.qpos[:] = d.qpos
    adr = [qadr(m, j) for j in ARM_JOINTS]
    dofs = [int(m.joint(j).dofadr[0]) for j in ARM_JOINTS]
    scratch.qpos[adr] = [0.0, 0.5, 0.5, 0.5]
    site = m.site("ee_gripper").id
    jacp = np.zeros((3, m.nv))
    jacr = np.zeros((3, m.nv))
    down = np.array([0.0, 0.0, -1.0])
    for _ in range(iterations):
        mujoco.mj_kinematics(m, scratch)
        mujoco.mj_comPos(m, scratch)
        axis = scratch.site_xmat[site].reshape(3, 3)[:, 0]
        error = np.concatenate([target - scratch.site_xpos[site], np.cross(axis, down)[:2]])
        if np.linalg.norm(error) < 1e-9:
            break
        mujoco.mj_jacSite(m, scratch, jacp, jacr, site)
        jac = np.vstack([jacp, jacr[:2]])[:, dofs]
        scratch.qpos[adr] += jac.T @ np.linalg.solve(jac @ jac.T + 1e-6 * np.eye(5), error)
    assert np.linalg.norm(error) < 1e-6, "top-down IK did not converge"
    return scratch.qpos[adr].copy()


# Bricks in front of the bumper (r 0.178). Yaw pi/2 + waist puts the 31.8 mm side across the
# fingers (1.8 mm squeeze); yaw 0 the 63.6 mm side.
GRASPS = {
    "short_side_ahead": (0.22, 0.0, math.pi / 2),
    "long_side_ahead": (0.22, 0.0, 0.0),
    "short_side_left": (0.20, 0.1, math.pi / 2 + math.atan2(0.1, 0.20 - ARM_MOUNT[0])),
}


@pytest.mark.parametrize("case", sorted(GRASPS))
def test_brick_lifted_and_held_by_friction(case: str) -> None:
    brick_x, brick_y, yaw = GRASPS[case]
    m = scene_with_brick((brick_x, brick_y), yaw=yaw)
    assert all(m.eq_type[i] == mujoco.mjtEq.mjEQ_JOINT for i in range(m.neq))  # no welds
    d = mujoco.MjData(m)
    reset(m, d, "home")
    arm = [qadr(m, j) for j in ARM_JOINTS]
    arm_act = [m.actuator(j).id for j in ARM_JOINTS]
    grip = m.actuator("gripper").id
    # Pads (36 mm long, ee_gripper 27.6 mm from their root) end 4 mm above the floor.
    q_grasp = top_down_ik(m, d, np.array([brick_x, brick_y, 0.0124]))
    q_lift = top_down_ik(m, d, np.array([brick_x, brick_y, 0.10]))
    d.qpos[arm] = q_grasp
    d.ctrl[arm_act] = q_grasp
    d.qpos[qadr(m, "left_finger")] = GRIPPER_OPEN
    d.qpos[qadr(m, "right_finger")] = -GRIPPER_OPEN
    d.ctrl[grip] = GRIPPER_OPEN
    mujoco.mj_forward(m, d)
    brick = m.body("red_0/brick").id
    site = m.site("ee_gripper").id
    step(m, d, 0.3)
    z_rest = d.xpos[brick][2]
    d.ctrl[grip] = GRIPPER_CLOSED
    step(m, d, 0.5)
    for s in np.linspace(0.0, 1.0, 50):
        d.ctrl[arm_act] = q_grasp + s * (q_lift - q_grasp)
        step(m, d, 0.02)

    def brick_in_gripper() -> np.ndarray:
        return d.site_xmat[site].reshape(3, 3).T @ (d.xpos[brick] - d.site_xpos[site])

    held = brick_in_gripper()
    step(m, d, 2.0)
    slip = float(np.linalg.norm(brick_in_gripper() - held))
    assert d.xpos[brick][2] - z_rest > 0.07, f"brick at z {d.xpos[brick][2]:.4f}"
    assert slip < 0.003, f"brick slipped {1000 * slip:.2f} mm in the 2 s hold"
    assert warnings(d) == {}


@pytest.mark.parametrize(("y", "yaw"), [(0.0, 0.0), (0.1, 0.5), (-0.13, 1.0)])
def test_bumper_pushes_a_brick_instead_of_climbing_it(y: float, yaw: float) -> None:
    m = scene_with_brick((0.3, y), yaw=yaw)
    d = mujoco.MjData(m)
    reset(m, d, "sleep")
    d.ctrl[[m.actuator("left_wheel").id, m.actuator("right_wheel").id]] = wheel_speeds(0.3, 0.0)
    base = m.body("base").id
    brick = m.body("red_0/brick").id
    start = d.xpos[brick].copy()
    highest, tilt = 0.0, 0.0
    for _ in range(150):
        step(m, d, 0.02)
        highest = max(highest, d.xpos[base][2])
        tilt = max(tilt, math.degrees(math.acos(min(1.0, d.xmat[base][8]))))
    assert highest < 0.002 and tilt < 1.0, f"base rose {1000 * highest:.1f} mm, tilt {tilt:.1f}"
    assert np.linalg.norm(d.xpos[brick][:2] - start[:2]) > 0.05  # the brick was moved
    assert d.xpos[brick][2] < 0.02  # and stayed on the floor


def test_camera_sees_a_brick_where_the_pinhole_model_says() -> None:
    width, height, tilt = 320, 240, 0.7
    spec = mujoco.MjSpec.from_file(str(ROBOT_SCENE_XML))
    probe = spec.compile()
    pd = mujoco.MjData(probe)
    reset(probe, pd, "sleep")
    pd.qpos[qadr(probe, "tilt")] = tilt
    mujoco.mj_forward(probe, pd)  # mj_kinematics does not place cameras
    cam = probe.camera("camera").id
    origin, rot = pd.cam_xpos[cam].copy(), pd.cam_xmat[cam].reshape(3, 3).copy()
    # A brick on the floor, 60 px right of and 50 px below the image centre.
    f = 0.5 * height / math.tan(0.5 * CAMERA_FOVY * DEG)
    ray = rot @ np.array([60.0 / f, -50.0 / f, -1.0])  # MuJoCo camera: x right, y up, -z view
    top = BRICK_HALF_SIZE[2] * 2
    point = origin + ray * (top - origin[2]) / ray[2]
    frame = spec.worldbody.add_frame(pos=[point[0], point[1], 0.0])
    frame.attach_body(brick_spec("green").body("brick"), prefix="g/")
    m = spec.compile()
    d = mujoco.MjData(m)
    reset(m, d, "sleep")
    d.qpos[qadr(m, "tilt")] = tilt
    mujoco.mj_forward(m, d)
    try:
        renderer = mujoco.Renderer(m, height, width)
    except Exception as exc:  # no OpenGL context on this machine
        pytest.skip(f"cannot render with MUJOCO_GL={os.environ['MUJOCO_GL']}: {exc}")
    try:
        renderer.enable_segmentation_rendering()
        renderer.update_scene(d, camera="camera")
        seg = renderer.render()
        renderer.disable_segmentation_rendering()
        renderer.enable_depth_rendering()
        renderer.update_scene(d, camera="camera")
        depth = renderer.render()
    finally:
        renderer.close()
    mask = (seg[..., 0] == m.geom("g/brick_visual").id) & (seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM)
    assert mask.sum() > 50, "brick not visible"
    rows, cols = np.nonzero(mask)
    # Pinhole projection of the box's 8 corners: its bounding box is the blob's, to ~1 px.
    half = np.array(BRICK_HALF_SIZE)
    corners = [
        np.array([point[0], point[1], half[2]]) + half * [sx, sy, sz]
        for sx in (-1, 1)
        for sy in (-1, 1)
        for sz in (-1, 1)
    ]
    cam_xyz = np.array([rot.T @ (c - origin) for c in corners])
    u = width / 2 + f * cam_xyz[:, 0] / -cam_xyz[:, 2]
    v = height / 2 - f * cam_xyz[:, 1] / -cam_xyz[:, 2]
    np.testing.assert_allclose(
        [cols.min(), cols.max() + 1, rows.min(), rows.max() + 1],
        [u.min(), u.max(), v.min(), v.max()],
        atol=1.5,
    )
    # Depth is from the same view: at the brick top's pixel it is the distance along the axis.
    expected = float(-(rot.T @ (point - origin))[2])
    assert depth[int(height / 2 + 50), int(width / 2 + 60)] == pytest.approx(expected, abs=0.005)


def test_two_robots_collide_instead_of_passing_through() -> None:
    spec = mujoco.MjSpec.from_file(str(ROBOT_SCENE_XML))
    body = spec.body("base")
    spec.delete(body)  # keep the scene (floor, options), replace the robot by two copies
    for i, (x, yaw) in enumerate(((0.0, 0.0), (0.6, math.pi))):
        frame = spec.worldbody.add_frame(
            pos=[x, 0.0, 0.0], quat=[math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]
        )
        child = robot_spec()
        for key in list(child.keys):
            child.delete(key)
        frame.attach_body(child.body("base"), prefix=f"r{i}/")
    m = spec.compile()
    d = mujoco.MjData(m)
    for i in range(2):
        for j, q in zip(ARM_JOINTS, (0.0, -1.1, 1.55, 0.5), strict=True):
            d.qpos[qadr(m, f"r{i}/{j}")] = q
            d.ctrl[m.actuator(f"r{i}/{j}").id] = q
        for side in ("left_wheel", "right_wheel"):
            d.ctrl[m.actuator(f"r{i}/{side}").id] = 0.2 / WHEEL_RADIUS
    step(m, d, 2.0)  # each drives 0.4 m towards the other: they meet after ~0.6 s
    gap = float(np.linalg.norm(d.body("r1/base").xpos[:2] - d.body("r0/base").xpos[:2]))
    assert gap > 2 * 0.178 - 0.01, f"bases {gap:.3f} m apart: robots interpenetrate"
    assert warnings(d) == {}


def test_fingers_stop_at_the_floor() -> None:
    m = robot_model()
    d = mujoco.MjData(m)
    reset(m, d, "home")
    # A top-down pose that would put the pad tips 3 cm below the floor.
    target = top_down_ik(m, d, np.array([0.22, 0.0, 0.0084 - 0.03]))
    d.ctrl[[m.actuator(j).id for j in ARM_JOINTS]] = target
    step(m, d, 1.5)
    pad = m.geom("left_pad")
    rot = d.geom("left_pad").xmat.reshape(3, 3)
    lowest = d.geom("left_pad").xpos[2] - float(np.abs(rot[2]) @ pad.size)
    assert lowest > -0.003, f"pad {1000 * lowest:.1f} mm into the floor"
    assert warnings(d) == {}
