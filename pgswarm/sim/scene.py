"""N robots and M bricks in a layout's arena, composed with ``mujoco.MjSpec`` and prefixed attach.

:func:`build_scene` takes the arena of :mod:`pgswarm.sim.arena`, places robots and bricks with
:mod:`pgswarm.sim.placement`, attaches ``robot_spec()`` once per robot under the prefix ``r<i>/``
and ``brick_spec(colour)`` once per brick under ``<colour>_<i>/``, compiles, and returns a
:class:`Scene` with name -> index maps. Model element names are the robot model's names with the
prefix: actuator ``r0/left_wheel``, camera ``r0/camera``, free joint ``r0/base_free``, brick free
joint ``red_0/...`` (the brick model's joint name, whatever it is).

Robots start at rest on the floor in the field, arms in the robot model's ``sleep`` keyframe
(option ``arm_keyframe``), actuator targets equal to those joint positions and wheels stopped.

Spare robots (``spares=K``, for robots that join a running twin): K more robots, named after the
field's (``r<N>`` .. ``r<N+K-1>``) and attached after the bricks, parked at rest in the garage
outside the arena (:func:`pgswarm.sim.placement.garage`: a row of N + K + 1 slots east of the
east wall, the spares in the K nearest the gate), not in the field; the east wall then has
the entry gate (at :func:`entry_y`, (:class:`pgswarm.sim.arena.ArenaOptions` ``gate``, a mocap body that
:meth:`Scene.set_gate` sinks into the floor and raises). With island sleeping the spares start
asleep (sleep policy ``init``); :meth:`Scene.keep_awake` turns a spare that joins into a robot
that never sleeps, as the field's robots are compiled (a sleeping tree would ignore its
actuators). With ``spares=0`` (the default) the scene is exactly the one without the option: no
garage, no gate.

Island sleeping (MuJoCo 4, ``<flag sleep="enable"/>``): on by default. A body that sleeps is one
whose island stayed below ``sleep_tolerance``; any contact or constraint with an awake body wakes
it, so moving robots see the same world. tests/sim/test_scene.py checks that robot trajectories
with and without sleeping agree over a short horizon.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import mujoco
import numpy as np

from pgswarm.errors import ConfigError, PgswarmError, choices
from pgswarm.scenario import BRICK_COLORS, Layout
from pgswarm.sim.arena import ArenaOptions, arena_spec, gate_clear_of_tags
from pgswarm.sim.placement import Garage, Placement, garage, place

__all__ = [
    "ROBOT_ACTUATORS",
    "BrickIndex",
    "RobotIndex",
    "Scene",
    "SceneOptions",
    "build_scene",
    "entry_y",
]

ROBOT_ACTUATORS = (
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


GATE_SINK = 0.01
"""An open entry gate's top lies this far [m] below the floor."""


@dataclass(frozen=True)
class SceneOptions:
    """How a scene is composed.

    sleep: enable island sleeping; arena: arena options; arm_keyframe: robot keyframe whose joint
    positions the robots start in; clearance: gap between placed objects [m]; robot_spec,
    brick_spec: model factories (None: :mod:`pgswarm.models`, the LoCoBot and the Duplo).
    """

    sleep: bool = True
    arena: ArenaOptions = field(default_factory=ArenaOptions)
    arm_keyframe: str = "sleep"
    clearance: float = 0.03
    robot_spec: Callable[[], mujoco.MjSpec] | None = None
    brick_spec: Callable[[str], mujoco.MjSpec] | None = None


@dataclass(frozen=True)
class RobotIndex:
    """Where one robot lives in the model.

    actuators: name (``left_wheel``...) -> actuator id; joints: name -> qpos address (hinge and
    slide joints of the robot); free_qpos: address of the base free joint's 7 qpos (x y z, quat
    w x y z); free_dof: address of its 6 dofs; body: base body id; camera: camera id (-1 if none).
    """

    name: str
    body: int
    free_qpos: int
    free_dof: int
    actuators: dict[str, int]
    joints: dict[str, int]
    camera: int


@dataclass(frozen=True)
class BrickIndex:
    """Where one brick lives: body id, its free joint's qpos address (7) and dof address (6)."""

    name: str
    color: str
    body: int
    qpos: int
    dof: int


class Scene:
    """A compiled world of robots and bricks.

    Attributes:
        layout: the layout it was built from; seed: the placement seed; spec: the composed spec
        (do not recompile it behind the scene's back); model, data: MuJoCo's; robots: robot name
        -> :class:`RobotIndex` in order r0, r1, ..., the parked spares last; spares: the names of
        the spare robots built parked outside the arena (empty unless asked for); bricks: brick
        name -> :class:`BrickIndex`; placement: the initial poses; dt: physics timestep [s].
    """

    def __init__(
        self,
        layout: Layout,
        seed: int,
        spec: mujoco.MjSpec,
        model: mujoco.MjModel,
        robots: dict[str, RobotIndex],
        bricks: dict[str, BrickIndex],
        placement: Placement,
        initial_qpos: np.ndarray,
        initial_ctrl: np.ndarray,
        spares: tuple[str, ...] = (),
        garage: Garage | None = None,
    ):
        self.layout = layout
        self.garage = garage
        """Garage and entry gate (None: the scene has no spares, hence neither)."""
        self._gate_mocap = -1
        self._gate_z = 0.0
        if garage is not None:
            body = model.body("gate").id
            self._gate_mocap = int(model.body_mocapid[body])
            self._gate_z = float(model.body_pos[body][2])
        self.seed = seed
        self.spec = spec
        self.model = model
        self.data = mujoco.MjData(model)
        self.robots = robots
        self.bricks = bricks
        self.spares = spares
        self.placement = placement
        self._initial_qpos = initial_qpos.copy()
        self._initial_ctrl = initial_ctrl.copy()
        self.reset()

    @property
    def dt(self) -> float:
        """Physics timestep [s]."""
        return float(self.model.opt.timestep)

    @property
    def time(self) -> float:
        """Simulated time since the last reset [s]."""
        return float(self.data.time)

    def reset(self) -> None:
        """Back to the initial state: placement poses, arms in the start keyframe, zero velocity."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = self._initial_qpos
        self.data.ctrl[:] = self._initial_ctrl
        mujoco.mj_forward(self.model, self.data)

    def step(self, n: int = 1) -> None:
        """Advance n physics steps (n * dt seconds) with the current controls."""
        if n > 0:
            mujoco.mj_step(self.model, self.data, nstep=n)

    def keep_awake(self, robot: str) -> None:
        """Make robot ``robot``'s tree one that never sleeps (a parked spare that joins the run:
        asleep, it would ignore its actuators). Moving a sleeping body's free joint wakes it
        (:meth:`set_free_pose` then :func:`mujoco.mj_forward`)."""
        tree = int(self.model.body_treeid[self.robot(robot).body])
        self.model.tree_sleep_policy[tree] = int(mujoco.mjtSleepPolicy.mjSLEEP_NEVER)

    @property
    def gate_depth(self) -> float:
        """How far the entry gate has sunk below its closed height [m] (0: closed; no gate: 0)."""
        if self._gate_mocap < 0:
            return 0.0
        return self._gate_z - float(self.data.mocap_pos[self._gate_mocap][2])

    @property
    def gate_travel(self) -> float:
        """How far the entry gate sinks to open fully [m] (its height plus :data:`GATE_SINK`, its
        top below the floor, so wheels never touch it; no gate: 0)."""
        return 2 * self._gate_z + GATE_SINK if self._gate_mocap >= 0 else 0.0

    def set_gate(self, depth: float) -> None:
        """Put the entry gate ``depth`` [m] below its closed height (0: closed; the wall
        height: fully open, its top flush with the floor). The caller moves it in small steps
        (:data:`pgswarm.sim.arena.GATE_SPEED`): a mocap body goes where it is put.

        Raises:
            PgswarmError: the scene has no gate, or a depth outside 0..2 x the gate's half height.
        """
        if self._gate_mocap < 0:
            raise PgswarmError("this scene has no entry gate (it was built without spares)")
        if not 0.0 <= depth <= self.gate_travel + 1e-9:
            raise PgswarmError(f"gate depth must be in 0..{self.gate_travel:g} m, got {depth}")
        self.data.mocap_pos[self._gate_mocap][2] = self._gate_z - depth

    def park_robot(self, robot: str, x: float, y: float, yaw: float) -> None:
        """Put robot ``robot`` at rest at (x [m], y [m], yaw [rad]) with its arm, gripper and
        camera back in the start pose (joint positions and actuator targets of the start
        keyframe, every velocity zeroed, wheels stopped): what an operator does who carries a
        robot to the garage. Call :func:`mujoco.mj_forward` before reading derived values."""
        index = self.robot(robot)
        for adr in index.joints.values():
            self.data.qpos[adr] = self._initial_qpos[adr]
        for a in index.actuators.values():
            self.data.ctrl[a] = self._initial_ctrl[a]
        tree = int(self.model.body_treeid[index.body])
        dof0, ndof = int(self.model.tree_dofadr[tree]), int(self.model.tree_dofnum[tree])
        self.data.qvel[dof0 : dof0 + ndof] = 0.0
        self.set_free_pose(robot, x, y, yaw)

    def robot(self, name: str) -> RobotIndex:
        """The robot's index entry; raises PgswarmError naming the robots when unknown."""
        if name not in self.robots:
            raise PgswarmError(f"robot '{name}' not in scene; robots: {_span(list(self.robots))}")
        return self.robots[name]

    def brick(self, name: str) -> BrickIndex:
        """The brick's index entry; raises PgswarmError when unknown."""
        if name not in self.bricks:
            raise PgswarmError(f"brick '{name}' not in scene; bricks: {_span(list(self.bricks))}")
        return self.bricks[name]

    def set_control(self, robot: str, actuator: str, value: float) -> None:
        """Set one actuator's control (wheels: [rad/s]; arm, pan, tilt: [rad]; gripper: [m])."""
        index = self.robot(robot)
        if actuator not in index.actuators:
            raise PgswarmError(
                f"robot '{robot}' has no actuator '{actuator}'; actuators: "
                f"{choices(index.actuators)}"
            )
        if not math.isfinite(value):
            raise PgswarmError(f"control {robot}/{actuator} must be finite, got {value}")
        self.data.ctrl[index.actuators[actuator]] = value

    def robot_pose(self, robot: str) -> np.ndarray:
        """(3,) x, y [m] and yaw [rad] of the robot's base in the world."""
        adr = self.robot(robot).free_qpos
        return _planar_pose(self.data.qpos[adr : adr + 7])

    def brick_pose(self, brick: str) -> np.ndarray:
        """(7,) position (3,) [m] and quaternion (w, x, y, z) of the brick in the world."""
        adr = self.brick(brick).qpos
        return self.data.qpos[adr : adr + 7].copy()

    def set_free_pose(
        self, body: str, x: float, y: float, yaw: float, z: float | None = None
    ) -> None:
        """Put robot or brick ``body`` (a name of :attr:`robots` or :attr:`bricks`) at rest:
        position (x, y [m], and z [m] unless None: z is kept), turned by ``yaw`` [rad] about the
        world's z axis, every velocity of its free joint zeroed. Call :func:`mujoco.mj_forward`
        (or step) before reading derived quantities.

        Raises:
            PgswarmError: if ``body`` is neither a robot nor a brick of the scene.
        """
        if body in self.robots:
            adr, dof = self.robots[body].free_qpos, self.robots[body].free_dof
        elif body in self.bricks:
            adr, dof = self.bricks[body].qpos, self.bricks[body].dof
        else:
            raise PgswarmError(
                f"'{body}' is neither a robot nor a brick of the scene; robots: "
                f"{_span(list(self.robots))}; bricks: {_span(list(self.bricks))}"
            )
        qpos = self.data.qpos
        qpos[adr : adr + 2] = (x, y)
        if z is not None:
            qpos[adr + 2] = z
        qpos[adr + 3 : adr + 7] = _yaw_quat(yaw)
        self.data.qvel[dof : dof + 6] = 0.0

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised since the last reset, by name (``mjWARN_...``), non-zero only."""
        out = {}
        for name, w in mujoco.mjtWarning.__members__.items():
            if name == "mjNWARNING":
                continue
            count = int(self.data.warning[int(w)].number)
            if count:
                out[name] = count
        return out

    def state(self) -> np.ndarray:
        """The full physics state (mjSTATE_INTEGRATION) as a flat array, for round trips."""
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        out = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.data, out, spec)
        return out

    def set_state(self, state: np.ndarray) -> None:
        """Restore a state from :meth:`state`."""
        mujoco.mj_setState(self.model, self.data, state, mujoco.mjtState.mjSTATE_INTEGRATION)
        mujoco.mj_forward(self.model, self.data)


def _span(names: list[str]) -> str:
    if len(names) > 6:
        return f"{names[0]}..{names[-1]} ({len(names)})"
    return ", ".join(names) if names else "(none)"


def _planar_pose(qpos7: np.ndarray) -> np.ndarray:
    w, x, y, z = qpos7[3:7]
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.array([qpos7[0], qpos7[1], yaw])


def _yaw_quat(yaw: float) -> list[float]:
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


@dataclass(frozen=True)
class _Template:
    """What the scene needs to know about a model before attaching copies of it."""

    radius: float  # footprint bounding circle about the body origin [m]
    lift: float  # height of the attach frame that puts the lowest collision point on the floor [m]
    joint_qpos: dict[str, np.ndarray]  # keyframe joint values by joint name


def _template(spec: mujoco.MjSpec, body: str, keyframe: str | None, what: str) -> _Template:
    model = spec.compile()
    data = mujoco.MjData(model)
    if keyframe is not None:
        key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, keyframe)
        if key < 0:
            names = [model.key(i).name for i in range(model.nkey)]
            raise ConfigError(f"{what} has no keyframe '{keyframe}'; keyframes: {choices(names)}")
        mujoco.mj_resetDataKeyframe(model, data, key)
    mujoco.mj_forward(model, data)
    root = model.body(body).id
    origin = data.xpos[root].copy()
    radius, bottom = 0.0, math.inf
    for g in range(model.ngeom):
        if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0:
            continue
        offset = data.geom_xpos[g] - origin
        radius_xy, half_z = _extents(model, data, g)
        radius = max(radius, float(np.hypot(offset[0], offset[1])) + radius_xy)
        bottom = min(bottom, float(data.geom_xpos[g][2]) - half_z)
    joints: dict[str, np.ndarray] = {}
    for j in range(model.njnt):
        name = model.joint(j).name
        adr = model.jnt_qposadr[j]
        jtype = int(model.jnt_type[j])
        if jtype in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
            joints[name] = data.qpos[adr : adr + 1].copy()
        elif jtype == int(mujoco.mjtJoint.mjJNT_BALL):
            joints[name] = data.qpos[adr : adr + 4].copy()
    _free_joint(model, root, what)
    if not math.isfinite(bottom):
        raise ConfigError(f"{what}: no collision geoms")
    # The body keeps its own pos inside the attach frame, so lift the frame by -bottom (the lowest
    # point in the model's own world, where its root sits at that pos).
    return _Template(radius=radius, lift=-bottom, joint_qpos=joints)


def _free_joint(model: mujoco.MjModel, body: int, what: str) -> int:
    """Id of the free joint of ``body`` (named or not)."""
    start, count = int(model.body_jntadr[body]), int(model.body_jntnum[body])
    for j in range(start, start + count):
        if int(model.jnt_type[j]) == int(mujoco.mjtJoint.mjJNT_FREE):
            return j
    raise ConfigError(f"{what}: body '{model.body(body).name}' has no free joint")


def _extents(model: mujoco.MjModel, data: mujoco.MjData, g: int) -> tuple[float, float]:
    """Geom g's radius in the floor plane about its centre and its vertical half-extent [m].

    Exact for boxes, spheres, capsules and cylinders in any orientation; other types fall back to
    the bounding sphere.
    """
    size = model.geom_size[g]
    gtype = int(model.geom_type[g])
    mat = data.geom_xmat[g].reshape(3, 3)
    if gtype == int(mujoco.mjtGeom.mjGEOM_BOX):
        signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1)
        vertices = mat @ (signs * size[:, None])
        return float(np.hypot(*vertices[:2]).max()), float(np.abs(vertices[2]).max())
    if gtype == int(mujoco.mjtGeom.mjGEOM_SPHERE):
        return float(size[0]), float(size[0])
    if gtype in (int(mujoco.mjtGeom.mjGEOM_CAPSULE), int(mujoco.mjtGeom.mjGEOM_CYLINDER)):
        axis = mat[:, 2]
        radius, half = float(size[0]), float(size[1])
        tilt_xy = float(np.hypot(axis[0], axis[1]))
        if gtype == int(mujoco.mjtGeom.mjGEOM_CAPSULE):
            return radius + half * tilt_xy, radius + half * abs(axis[2])
        return radius + half * tilt_xy, half * abs(axis[2]) + radius * tilt_xy
    rbound = float(model.geom_rbound[g])
    return rbound, rbound


def _strip_keys(spec: mujoco.MjSpec) -> None:
    for key in list(spec.keys):
        spec.delete(key)


_MATERIAL_FIELDS = (
    "rgba",
    "emission",
    "specular",
    "shininess",
    "reflectance",
    "metallic",
    "roughness",
    "texrepeat",
    "texuniform",
)


def _adopt_materials(spec: mujoco.MjSpec, template: mujoco.MjSpec, group: str) -> None:
    """Copy every material of ``template`` into ``spec`` as ``<group>/<name>`` (once)."""
    for material in template.materials:
        shared = f"{group}/{material.name}"
        if spec.material(shared) is not None:
            continue
        copy = spec.add_material(name=shared)
        for attr in _MATERIAL_FIELDS:
            setattr(copy, attr, getattr(material, attr))
        for role, texture in enumerate(material.textures):
            copy.textures[role] = texture


def _strip_materials(child: mujoco.MjSpec) -> None:
    """Delete a child spec's materials before attach (its geoms then use the shared copies)."""
    for material in list(child.materials):
        child.delete(material)


def _redirect_materials(spec: mujoco.MjSpec, groups: Mapping[str, str]) -> None:
    """Point attached geoms at the shared materials: ``r3/kobuki`` -> ``robot/kobuki``.

    groups: attach prefix without the slash -> group name. One material per attached copy would
    break rendering: MuJoCo's renderer allows 999 materials with a skybox, and deleting
    materials from a large spec is slow, so children are stripped before attach instead.
    """
    for geom in spec.geoms:
        prefix, sep, base = geom.material.partition("/")
        if sep and prefix in groups:
            geom.material = f"{groups[prefix]}/{base}"


def entry_y(layout: Layout) -> float:
    """Where the entry gate sits along the east wall (y [m]): midway between the field's north
    edge and the nearest target area's south edge, where no brick lies at the start and robots
    pass least (the field's middle when no area lies north of the field)."""
    top = float(layout.field.high[1])
    above = [float(a.low[1]) for a in layout.areas.values() if float(a.low[1]) > top]
    if not above:
        return float(layout.field.center[1])
    return (top + min(above)) / 2


def _default_factories() -> tuple[Callable[[], mujoco.MjSpec], Callable[[str], mujoco.MjSpec]]:
    from pgswarm import models

    return models.robot_spec, models.brick_spec


def build_scene(
    layout: Layout,
    robots: int | None = None,
    bricks: Mapping[str, int] | None = None,
    seed: int = 0,
    options: SceneOptions | None = None,
    spares: int = 0,
) -> Scene:
    """Compose and compile the scene of ``layout``.

    robots: robot count (None: the layout's ``robots``); bricks: colour -> count (None: the
    layout's ``bricks``); seed: placement seed (robot and brick positions and yaws); spares:
    spare robots parked outside the arena (see the module doc; 0: none, the scene unchanged).

    Raises:
        ConfigError: bad counts or colours, a layout the twin cannot build, a crowded field.
    """
    options = options or SceneOptions()
    n_robots = layout.robots if robots is None else robots
    if isinstance(n_robots, bool) or not isinstance(n_robots, int) or n_robots < 0:
        raise ConfigError(f"robots must be a non-negative integer, got {n_robots!r}")
    brick_counts = dict(layout.bricks if bricks is None else bricks)
    for color, count in brick_counts.items():
        if color not in BRICK_COLORS:
            raise ConfigError(f"unknown brick colour '{color}'; colours: {choices(BRICK_COLORS)}")
        if isinstance(count, bool) or not isinstance(count, int) or count < 0:
            raise ConfigError(f"bricks.{color} must be a non-negative integer, got {count!r}")
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ConfigError(f"seed must be an integer, got {seed!r}")
    if isinstance(spares, bool) or not isinstance(spares, int) or spares < 0:
        raise ConfigError(f"spares must be a non-negative integer, got {spares!r}")
    robot_factory, brick_factory = options.robot_spec, options.brick_spec
    if robot_factory is None or brick_factory is None:
        default_robot, default_brick = _default_factories()
        robot_factory = robot_factory or default_robot
        brick_factory = brick_factory or default_brick

    spec = arena_spec(layout, options.arena)
    flag = int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    if options.sleep:
        spec.option.enableflags |= flag
    else:
        spec.option.enableflags &= ~flag

    robot_t = _template(robot_factory(), "base", options.arm_keyframe, "the robot model")
    any_color = next((c for c, n in brick_counts.items() if n > 0), BRICK_COLORS[0])
    brick_t = _template(brick_factory(any_color), "brick", None, "the brick model")
    try:
        placement = place(
            layout.field,
            n_robots,
            brick_counts,
            seed,
            robot_t.radius,
            brick_t.radius,
            options.clearance,
        )
    except ConfigError as exc:
        raise ConfigError(exc.detail, None, f"layouts.{layout.name}.field") from exc
    yard: Garage | None = None
    if spares:
        yard = garage(
            layout.arena,
            options.arena.wall_thickness,
            n_robots + spares + 1,
            robot_t.radius,
            gate_y=entry_y(layout),
        )
        blocked = gate_clear_of_tags(layout, yard.gate)
        if blocked is not None:
            raise ConfigError(
                f"the entry gate for joining robots (y {yard.gate[0]:g} m, {yard.gate[1]:.3f} m "
                f"wide in the east wall) would cut {blocked}",
                None,
                f"layouts.{layout.name}.tags",
            )
        placement = dataclasses.replace(placement, spares=yard.slots[:spares].copy())
        spec = arena_spec(layout, dataclasses.replace(options.arena, gate=yard.gate))
        if options.sleep:
            spec.option.enableflags |= flag
        else:
            spec.option.enableflags &= ~flag

    _adopt_materials(spec, robot_factory(), "robot")
    _adopt_materials(spec, brick_factory(any_color), "brick")
    for i, (x, y, yaw) in enumerate(placement.robots):
        child = robot_factory()
        _strip_keys(child)
        _strip_materials(child)
        frame = spec.worldbody.add_frame(pos=[x, y, robot_t.lift], quat=_yaw_quat(yaw))
        frame.attach_body(child.body("base"), f"r{i}/", "")
    for name, (x, y, yaw) in placement.bricks.items():
        child = brick_factory(placement.colours[name])
        _strip_keys(child)
        _strip_materials(child)
        frame = spec.worldbody.add_frame(pos=[x, y, brick_t.lift], quat=_yaw_quat(yaw))
        frame.attach_body(child.body("brick"), f"{name}/", "")
    for k, (x, y, yaw) in enumerate(placement.spares):
        child = robot_factory()
        _strip_keys(child)
        _strip_materials(child)
        frame = spec.worldbody.add_frame(pos=[x, y, robot_t.lift], quat=_yaw_quat(yaw))
        frame.attach_body(child.body("base"), f"r{n_robots + k}/", "")
        if options.sleep:
            spec.body(f"r{n_robots + k}/base").sleep = mujoco.mjtSleepPolicy.mjSLEEP_INIT

    n_total = n_robots + spares
    groups = {f"r{i}": "robot" for i in range(n_total)}
    groups.update({name: "brick" for name in placement.bricks})
    _redirect_materials(spec, groups)
    model = spec.compile()
    qpos = model.qpos0.copy()
    robot_index: dict[str, RobotIndex] = {}
    for i in range(n_total):
        prefix = f"r{i}/"
        body = model.body(prefix + "base").id
        free = _free_joint(model, body, f"robot r{i}")
        joints = {}
        for jname, value in robot_t.joint_qpos.items():
            j = model.joint(prefix + jname)
            adr = int(model.jnt_qposadr[j.id])
            qpos[adr : adr + len(value)] = value
            joints[jname] = adr
        actuators = {}
        for a in range(model.nu):
            aname = model.actuator(a).name
            if aname.startswith(prefix):
                actuators[aname[len(prefix) :]] = a
        robot_index[f"r{i}"] = RobotIndex(
            name=f"r{i}",
            body=body,
            free_qpos=int(model.jnt_qposadr[free]),
            free_dof=int(model.jnt_dofadr[free]),
            actuators=actuators,
            joints=joints,
            camera=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, prefix + "camera"),
        )
    brick_index: dict[str, BrickIndex] = {}
    for name in placement.bricks:
        body = model.body(f"{name}/brick").id
        joint = _free_joint(model, body, f"brick {name}")
        brick_index[name] = BrickIndex(
            name=name,
            color=placement.colours[name],
            body=body,
            qpos=int(model.jnt_qposadr[joint]),
            dof=int(model.jnt_dofadr[joint]),
        )

    ctrl = np.zeros(model.nu)
    for index in robot_index.values():
        for a in index.actuators.values():
            trn = model.actuator_trnid[a, 0]
            if (
                int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT)
                and int(model.actuator_biastype[a]) != int(mujoco.mjtBias.mjBIAS_NONE)
                and model.actuator_gainprm[a, 0] == -model.actuator_biasprm[a, 1]
            ):
                # Position servo: hold the start pose (within its control range).
                target = qpos[model.jnt_qposadr[trn]]
                if model.actuator_ctrllimited[a]:
                    target = np.clip(target, *model.actuator_ctrlrange[a])
                ctrl[a] = target
    spare_names = tuple(f"r{i}" for i in range(n_robots, n_total))
    return Scene(
        layout,
        seed,
        spec,
        model,
        robot_index,
        brick_index,
        placement,
        qpos,
        ctrl,
        spare_names,
        yard,
    )
