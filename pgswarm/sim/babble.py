"""Random ("babbling") controls for every robot of a scene, for smoke tests and benchmarks.

Wheel targets are uniform in a speed band; arm, gripper and pan/tilt targets uniform inside each
actuator's control range. Draws come only from the Generator passed in, in actuator-id order.
"""

from __future__ import annotations

import numpy as np

from pgswarm.sim.scene import Scene

__all__ = ["ARM_ACTUATORS", "WHEEL_ACTUATORS", "babble"]

WHEEL_ACTUATORS = ("left_wheel", "right_wheel")
ARM_ACTUATORS = ("waist", "shoulder", "elbow", "wrist_angle", "gripper", "pan", "tilt")


def babble(
    scene: Scene,
    rng: np.random.Generator,
    wheel_speed: float = 10.0,
    arms: bool = True,
) -> None:
    """Set new random controls on every robot of ``scene``.

    wheel_speed: wheel targets are uniform in [-wheel_speed, wheel_speed] [rad/s], clipped to the
    actuator's range; arms: also draw arm, gripper and pan/tilt targets (else leave them).
    """
    model = scene.model
    wheels = sorted(
        a for r in scene.robots.values() for n, a in r.actuators.items() if n in WHEEL_ACTUATORS
    )
    if wheels:
        ids = np.array(wheels)
        values = rng.uniform(-wheel_speed, wheel_speed, len(ids))
        low, high = model.actuator_ctrlrange[ids].T
        limited = model.actuator_ctrllimited[ids].astype(bool)
        scene.data.ctrl[ids] = np.where(limited, np.clip(values, low, high), values)
    if arms:
        joints = sorted(
            a for r in scene.robots.values() for n, a in r.actuators.items() if n in ARM_ACTUATORS
        )
        if joints:
            ids = np.array(joints)
            low, high = model.actuator_ctrlrange[ids].T
            scene.data.ctrl[ids] = rng.uniform(low, high)
