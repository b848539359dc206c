"""pgswarm.facts against the compiled MJCF models and ../shared/reference/locobot_px100.md.

tests/test_models.py checks the wheel, gripper, camera (fov, resolution) and brick-box facts on
the models (test_constants_match_the_models, test_robot_spec_camera_resolution) and the arm
limits against the URDF numbers; this file checks the rest, states each tolerance, and checks every fact the reference writes down against it."""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import pytest

from pgswarm import facts, models

REFERENCE = Path(__file__).resolve().parents[2] / "shared" / "reference" / "locobot_px100.md"
LENGTH_TOL = 1e-9  # [m]: facts are copied from the same sources as the MJCF, not re-derived
ANGLE_TOL = 1e-6  # [rad]: the MJCF writes limits as rounded radians


def robot() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(models.ROBOT_SCENE_XML))


def brick() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(models.BRICK_SCENE_XML))


def test_models_re_exports_the_facts() -> None:
    """pgswarm.models, pgswarm.robot and pgswarm.core.bricks hand out the facts, not copies."""
    from pgswarm import robot as robot_mod
    from pgswarm.core import bricks
    from pgswarm.flat import world

    for name in ("ARM_JOINTS", "ARM_VELOCITY_LIMIT", "BRICK_HALF_SIZE", "BRICK_MASS",
                 "CAMERA_FOVY", "CAMERA_RESOLUTION", "GRIPPER_CLOSED", "GRIPPER_OPEN",
                 "WHEEL_RADIUS", "WHEEL_SEPARATION"):  # fmt: skip
        assert getattr(models, name) is getattr(facts, name), name
    for name in ("ARM_BASE", "ARM_JOINTS", "ARM_LIMITS", "GRIPPER_OPENING", "PAN_TILT_LIMITS"):
        assert getattr(robot_mod, name) is getattr(facts, name), name
    assert bricks.BRICK_SIZE is facts.BRICK_SIZE
    assert world.LOCOBOT_RADIUS is facts.BASE_RADIUS


def test_base_radius_is_the_base_collision_cylinder() -> None:
    m = robot()
    base = m.body("base").id
    cylinders = [
        g
        for g in range(m.ngeom)
        if m.geom_bodyid[g] == base
        and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER
        and m.geom_contype[g] | m.geom_conaffinity[g]
    ]
    assert cylinders, "no colliding cylinder on the base"
    assert max(m.geom_size[g][0] for g in cylinders) == pytest.approx(
        facts.BASE_RADIUS, abs=LENGTH_TOL
    )


def test_arm_joints_and_limits_match_the_model() -> None:
    m = robot()
    for name in facts.ARM_JOINTS:
        lo, hi = facts.ARM_LIMITS[name]
        assert tuple(m.joint(name).range) == pytest.approx((lo, hi), abs=ANGLE_TOL), name
        m.actuator(name)  # a position actuator of the same name
    assert set(facts.ARM_LIMITS) == set(facts.ARM_JOINTS)
    for name, (lo, hi) in facts.PAN_TILT_LIMITS.items():
        assert tuple(m.joint(name).range) == pytest.approx((lo, hi), abs=ANGLE_TOL), name


def test_arm_base_is_the_waist_axis() -> None:
    m = robot()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    waist = m.joint("waist")
    anchor = d.xanchor[waist.id] - d.xpos[m.body("base").id]
    assert (anchor[0], anchor[1]) == pytest.approx(facts.ARM_BASE, abs=1e-6)


def test_gripper_facts_are_consistent() -> None:
    # (the actuator's ctrlrange is checked in test_models.test_constants_match_the_models)
    # two mirrored fingers: the opening is twice the left finger's position
    assert (
        pytest.approx((2 * facts.GRIPPER_CLOSED, 2 * facts.GRIPPER_OPEN), abs=LENGTH_TOL)
        == facts.GRIPPER_OPENING
    )


def test_brick_facts_match_the_model() -> None:
    """(box size, mass and resting height: test_models.test_constants_match_the_models)"""
    b = brick()
    assert tuple(s / 2 for s in facts.BRICK_SIZE) == facts.BRICK_HALF_SIZE  # exact halves
    assert facts.BRICK_HALF_SIZE[2] == facts.BRICK_REST_Z
    assert b.body("brick").pos[2] == pytest.approx(facts.BRICK_REST_Z, abs=LENGTH_TOL)
    diagonal = math.hypot(facts.BRICK_HALF_SIZE[0], facts.BRICK_HALF_SIZE[1])
    assert diagonal <= facts.BRICK_HALF_DIAGONAL < diagonal + 1e-4  # rounded up to 0.1 mm


# ---------------------------------------------------------------- the reference file


@pytest.fixture(scope="module")
def reference() -> str:
    if not REFERENCE.is_file():
        pytest.skip(f"reference file {REFERENCE} not in this checkout")
    return REFERENCE.read_text(encoding="utf-8")


def _line(text: str, key: str) -> str:
    lines = [ln for ln in text.splitlines() if ln.startswith(f"| {key}")]
    assert len(lines) == 1, f"reference has {len(lines)} rows '{key}'"
    return lines[0]


def _number(line: str, pattern: str) -> float:
    match = re.search(pattern, line)
    assert match, f"{pattern!r} not in {line!r}"
    return float(match.group(1))


def test_facts_match_the_reference(reference: str) -> None:
    base = _line(reference, "base |")
    assert _number(base, r"collision cylinder r ([0-9.]+)") == facts.BASE_RADIUS
    wheels = _line(reference, "wheels")
    assert _number(wheels, r"radius ([0-9.]+)") == facts.WHEEL_RADIUS
    assert _number(wheels, r"separation ([0-9.]+)") == facts.WHEEL_SEPARATION
    mount = _line(reference, "arm mount")
    assert _number(mount, r"arm_base_link \(([0-9.]+),") == facts.ARM_BASE[0]
    limits = _line(reference, "position limits")
    for joint, (lo, hi) in (("shoulder", (-111, 107)), ("elbow", (-121, 92)),
                            ("wrist_angle", (-100, 123))):  # fmt: skip
        assert f"{joint} {lo}..{hi} deg" in limits
        assert facts.ARM_LIMITS[joint] == (math.radians(lo), math.radians(hi))
    assert "waist +-(pi - 1e-5)" in limits
    assert facts.ARM_LIMITS["waist"] == (-(math.pi - 1e-5), math.pi - 1e-5)
    assert "pi rad/s every arm joint" in _line(reference, "velocity limits")
    assert math.pi == facts.ARM_VELOCITY_LIMIT
    gripper = _line(reference, "gripper | two prismatic")
    assert f"left {facts.GRIPPER_CLOSED}..{facts.GRIPPER_OPEN} m" in gripper
    lo_mm, hi_mm = (round(v * 1000) for v in facts.GRIPPER_OPENING)
    assert f"opening {lo_mm}..{hi_mm} mm" in gripper
    pan_tilt = _line(reference, "pan / tilt")
    assert "z axis, +-pi/2" in pan_tilt and "-pi/2..75 deg" in pan_tilt
    assert {
        "pan": (-math.pi / 2, math.pi / 2),
        "tilt": (-math.pi / 2, math.radians(75)),
    } == facts.PAN_TILT_LIMITS
    assert f"V{facts.CAMERA_FOVY:.0f} deg" in _line(reference, "colour |")
    width, height = facts.CAMERA_RESOLUTION
    assert f"{width}x{height}" in _line(reference, "ROS sim camera")
    body = _line(reference, "2x4 body")
    assert "(half-sizes {}, {}, {})".format(*facts.BRICK_HALF_SIZE) in body
    mm = [round(v * 1000, 1) for v in facts.BRICK_SIZE]
    assert "{} x {} x {} mm".format(*mm) in body
    assert _number(_line(reference, "mass 2x4"), r"~([0-9.]+) g") / 1000 == pytest.approx(
        facts.BRICK_MASS, abs=1e-9
    )
