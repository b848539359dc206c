"""Wall-clock real-time factor of a 4-robot Brick Layering twin mission, and where the time goes.

For each perception level asked (default oracle and camera; truth optional) the benchmark builds
the run ``pgswarm run brick_layering --world twin --agents 4 --perception LEVEL --seed S`` (the
physical layout, 16 bricks, physics grasping) with :func:`pgswarm.runner.build`, then ticks
:func:`pgswarm.runner.loop` for a fixed simulated duration (``max_ticks`` = seconds / 50 ms; the
mission is far from done by then, so every run ticks exactly that long). Seeded: the same level,
seed and duration run the same mission, bit for bit.

Each level is run twice (three times with ``--cprofile``), every pass building afresh:

1. plain: nothing patched; its wall time gives the real-time factor
   RTF = simulated s / wall s (CPU RTF, the process's CPU time, also shown) and the ratio
   RTF / goal (goals, issue 12: oracle >= 10x, camera >= 1x; truth has none).
2. profiled: the same run with low-overhead timers (``time.perf_counter`` around method calls,
   monkeypatched in for this pass only, restored after) that attribute every wrapped call's
   *exclusive* time (its own, minus the time of the wrapped calls inside it) to a component:

   - physics: ``pgswarm.sim.twin_world.step_robots`` and ``Scene.step`` (commands, mj_step,
     odometry);
   - rendering: ``Renderer`` (``rgb``, ``depth``, ``segmentation``, and GL context creation,
     though a camera robot makes its context in build, which is not timed; the GL renderer is
     printed: on a machine without a GPU, EGL is Mesa's llvmpipe, software rendering);
   - perception: the pose and brick sources (oracle, truth or camera: ``pose``, ``observe``,
     ``estimate``, grasp sessions), ``CameraPerception.update``, the pipeline's tick, less
     rendering and IK; its ``detector`` (the brick box detector) and ``apriltag``
     (``TagDetector.detect``) shown apart;
   - IK: ``ArmKinematics`` (mink ``solve_top_down``, ``require_top_down``, ``fk``, ``jacobian``);
   - executive: ``Agent.tick`` less the behaviour's tick and the radio;
   - behaviours+skills: the behaviour's tick (state machine, RobotSkills, base motion, arm
     programs) less what is attributed above;
   - radio: ``Radio.deliver``, ``Radio.port``, ``RadioPort.send`` / ``receive``;
   - world: ``TwinWorld.step`` less physics (neighbour broadcast, delivery bookkeeping);
   - other: the rest of the loop (event hooks, progress, goal checks) and the timers' own cost.

   The table gives each component's wall s, its share of the profiled run's wall time, and ms of
   wall per simulated second; the timers' estimated own cost (calls x the cost of one timed
   no-op) is printed under it. Both passes end in the same state (checked: a hash of qpos).
3. with ``--cprofile``: the plain run under cProfile; the top 15 functions by cumulative time.

The machine's load average (os.getloadavg) is printed before and after: wall figures carry it.

    MUJOCO_GL=egl OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_twin_speed.py \
        [--levels oracle camera] [--seconds-oracle 60] [--seconds-camera 20] [--seed 0]
"""

from __future__ import annotations

import argparse
import cProfile
import functools
import hashlib
import io
import os
import pstats
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

GOALS: dict[str, float | None] = {"oracle": 10.0, "camera": 1.0, "truth": None}
"""Wall-clock real-time factor each level must reach (issue 12); None: no goal."""
DEFAULT_SECONDS = {"oracle": 60.0, "camera": 20.0, "truth": 60.0}
"""Simulated seconds per level [s]."""
COMPONENTS = (
    "physics",
    "rendering",
    "perception",
    "IK",
    "executive",
    "behaviours+skills",
    "radio",
    "world",
    "other",
)
"""The table's rows, in order."""
SUB_ROWS = {
    "perception": ("perception/detector", "perception/apriltag"),
}
"""Sub-rows shown under a component (included in its figure)."""
AGENTS = 4


@dataclass
class Timers:
    """Exclusive wall time per category: each timed call adds its own time less the time of the
    timed calls inside it (a stack of child-time sums)."""

    exclusive: dict[str, float] = field(default_factory=dict)
    calls: dict[str, int] = field(default_factory=dict)
    _stack: list[float] = field(default_factory=list)

    def wrap(self, category: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        """``fn`` timed into ``category``."""
        stack, exclusive, calls, clock = self._stack, self.exclusive, self.calls, time.perf_counter
        exclusive.setdefault(category, 0.0)
        calls.setdefault(category, 0)

        @functools.wraps(fn)
        def timed(*args: Any, **kwargs: Any) -> Any:
            stack.append(0.0)
            start = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                spent = clock() - start
                exclusive[category] += spent - stack.pop()
                calls[category] += 1
                if stack:
                    stack[-1] += spent

        return timed

    @property
    def total_calls(self) -> int:
        """Timed calls so far, all categories."""
        return sum(self.calls.values())


class Patches:
    """Attributes replaced by timed wrappers; :meth:`restore` puts every original back."""

    def __init__(self, timers: Timers):
        self.timers = timers
        self._saved: list[tuple[Any, str, Any]] = []
        self._done: set[tuple[int, str]] = set()

    def time(self, owner: Any, name: str, category: str) -> None:
        """Time ``owner.name`` (a class's own function or a module's) into ``category``; once per
        attribute."""
        key = (id(owner), name)
        if key in self._done:
            return
        original = owner.__dict__[name] if isinstance(owner, type) else getattr(owner, name)
        self._done.add(key)
        self._saved.append((owner, name, original))
        setattr(owner, name, self.timers.wrap(category, original))

    def time_methods(self, cls: type, names: tuple[str, ...], category: str) -> None:
        """Time those of ``names`` that ``cls`` itself defines."""
        for name in names:
            if name in cls.__dict__:
                self.time(cls, name, category)

    def set(self, owner: Any, name: str, value: Any) -> None:
        """Replace ``owner.name`` by ``value`` (restored later)."""
        self._saved.append((owner, name, getattr(owner, name)))
        setattr(owner, name, value)

    def restore(self) -> None:
        """Undo every patch, last first."""
        while self._saved:
            owner, name, original = self._saved.pop()
            setattr(owner, name, original)
        self._done.clear()


SOURCE_METHODS = ("pose", "observe", "estimate", "begin_grasp", "end_grasp", "update")


def instrument(run: Any, patches: Patches) -> None:
    """Install the timers on the built twin ``run`` (see the module doc for the categories)."""
    import pgswarm.sim.twin_world as twin_world
    from pgswarm.comms.radio import Radio, RadioPort
    from pgswarm.executive import Agent
    from pgswarm.grasp.kinematics import ArmKinematics
    from pgswarm.perception.apriltag import TagDetector
    from pgswarm.perception.camera_sources import CameraPerception
    from pgswarm.perception.pipeline import PerceptionPipeline
    from pgswarm.sim.render import Renderer
    from pgswarm.sim.scene import Scene

    world = run.world
    patches.time(twin_world, "step_robots", "physics")
    patches.time_methods(Scene, ("step",), "physics")
    patches.time_methods(Renderer, ("__init__", "rgb", "depth", "segmentation"), "rendering")
    patches.time_methods(ArmKinematics, ("solve_top_down", "require_top_down", "fk", "jacobian"),
                         "IK")  # fmt: skip
    patches.time_methods(TagDetector, ("detect",), "perception/apriltag")
    patches.time_methods(PerceptionPipeline, ("tick",), "perception")
    patches.time_methods(CameraPerception, ("update", "_session_update", *SOURCE_METHODS),
                         "perception")  # fmt: skip
    detector = getattr(world, "_detector", None)
    if detector is not None:
        patches.time_methods(type(detector), ("detect",), "perception/detector")
    for skills in world.skills.values():
        for source in (skills.poses, skills.bricks):
            patches.time_methods(type(source), SOURCE_METHODS, "perception")
    patches.time_methods(Agent, ("tick",), "executive")
    patches.time_methods(type(world), ("step",), "world")
    patches.time_methods(Radio, ("deliver", "port"), "radio")
    patches.time_methods(RadioPort, ("send", "receive"), "radio")
    # The behaviour's tick: patched on each behaviour class as the agents first make one.
    for agent in run.swarm.agents.values():
        patches.set(agent, "make_behavior", _timing_factory(agent.make_behavior, patches))


def _timing_factory(factory: Callable[..., Any], patches: Patches) -> Callable[..., Any]:
    def make(name: str, params: Any) -> Any:
        behaviour = factory(name, params)
        for cls in type(behaviour).__mro__[:-1]:
            patches.time_methods(cls, ("tick",), "behaviours")
        inner = getattr(behaviour, "_inner", None)  # the runner's counting wrapper
        if inner is not None:
            patches.time_methods(type(inner), ("tick",), "behaviours")
        return behaviour

    return make


def timer_cost(repeats: int = 200_000) -> float:
    """Wall cost of one timed call beyond the call itself [s] (a timed no-op less a bare one)."""
    timers = Timers()

    def noop() -> None:
        return None

    timed = timers.wrap("x", noop)
    best_timed = best_bare = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        for _ in range(repeats):
            timed()
        best_timed = min(best_timed, time.perf_counter() - start)
        start = time.perf_counter()
        for _ in range(repeats):
            noop()
        best_bare = min(best_bare, time.perf_counter() - start)
    return max(0.0, (best_timed - best_bare) / repeats)


@dataclass
class Pass:
    """One timed pass of a level."""

    build_s: float
    wall_s: float
    cpu_s: float
    ticks: int
    simulated_s: float
    outcome: str
    deliveries: int
    state: str
    timers: Timers | None = None
    profile: str = ""

    @property
    def rtf(self) -> float:
        """Simulated s per wall s."""
        return self.simulated_s / self.wall_s

    @property
    def rtf_cpu(self) -> float:
        """Simulated s per CPU s of this process."""
        return self.simulated_s / self.cpu_s


@contextmanager
def _patched(run: Any, timers: Timers | None) -> Iterator[None]:
    patches = Patches(timers) if timers is not None else None
    try:
        if patches is not None:
            instrument(run, patches)
        yield
    finally:
        if patches is not None:
            patches.restore()


def one_pass(
    level: str, seconds: float, seed: int, timed: bool = False, profiled: bool = False
) -> Pass:
    """Build the 4-robot twin run of ``level`` and tick it for ``seconds`` simulated [s]; with
    ``timed`` under the component timers, with ``profiled`` under cProfile."""
    from pgswarm.runner import RunOptions, build, loop

    start = time.perf_counter()
    opts = RunOptions(
        "brick_layering",
        world="twin",
        layout="physical",
        agents=AGENTS,
        seed=seed,
        perception=level,  # type: ignore[arg-type]
        max_ticks=max(1, round(seconds / 0.05)),
    )
    run = build(opts)
    build_s = time.perf_counter() - start
    timers = Timers() if timed else None
    profiler = cProfile.Profile() if profiled else None
    with _patched(run, timers):
        wall0, cpu0 = time.perf_counter(), time.process_time()
        if profiler is not None:
            profiler.enable()
        outcome, ticks = loop(run)
        if profiler is not None:
            profiler.disable()
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    text = ""
    if profiler is not None:
        out = io.StringIO()
        pstats.Stats(profiler, stream=out).sort_stats("cumulative").print_stats(15)
        text = out.getvalue()
    world: Any = run.world  # a TwinWorld: its scene and robots
    state = hashlib.sha256(world.scene.data.qpos.tobytes()).hexdigest()[:12]
    for robot in world.robots.values():
        robot.close()
    return Pass(
        build_s=build_s,
        wall_s=wall,
        cpu_s=cpu,
        ticks=ticks,
        simulated_s=ticks * world.dt,
        outcome=outcome,
        deliveries=len(run.swarm.sink),
        state=state,
        timers=timers,
        profile=text,
    )


def table(profiled: Pass) -> list[tuple[str, float, float, float, int]]:
    """(component, wall s, share of the pass's wall [%], ms wall per simulated s, calls) per
    row: :data:`COMPONENTS`, each followed by its :data:`SUB_ROWS` (indented, included in its
    figure), and a total row."""
    assert profiled.timers is not None
    ex, calls = profiled.timers.exclusive, profiled.timers.calls
    wall, sim = profiled.wall_s, profiled.simulated_s

    def value(component: str) -> tuple[float, int]:
        keys: tuple[str, ...] = (
            ("behaviours",) if component == "behaviours+skills" else (component,)
        )
        keys += SUB_ROWS.get(component, ())
        return sum(ex.get(k, 0.0) for k in keys), sum(calls.get(k, 0) for k in keys)

    measured = {c: value(c) for c in COMPONENTS if c != "other"}
    other = wall - sum(s for s, _ in measured.values())
    measured["other"] = (other, 0)
    rows = []
    for c in COMPONENTS:
        s, n = measured[c]
        rows.append((c, s, 100 * s / wall, 1000 * s / sim, n))
        for part in SUB_ROWS.get(c, ()):
            s, n = ex.get(part, 0.0), calls.get(part, 0)
            rows.append((f"  {part.split('/')[1]}", s, 100 * s / wall, 1000 * s / sim, n))
    rows.append(("total", wall, 100.0, 1000 * wall / sim, profiled.timers.total_calls))
    return rows


def gl_renderer() -> str:
    """The GL vendor and renderer MuJoCo's offscreen contexts get (e.g. 'Mesa/X.org llvmpipe
    (LLVM 15.0.6, 256 bits)'), or why it is unknown."""
    try:
        import mujoco
        from OpenGL import GL

        model = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
        renderer = mujoco.Renderer(model, 16, 16)
        try:
            renderer._gl_context.make_current()
            vendor, name = GL.glGetString(GL.GL_VENDOR), GL.glGetString(GL.GL_RENDERER)
        finally:
            renderer.close()
        return f"{vendor.decode()} {name.decode()}"
    except Exception as exc:  # a report line, never a failure
        return f"unknown ({type(exc).__name__}: {exc})"


def load() -> str:
    """The load average now, e.g. 'load 1.52 2.10 2.05 (1/5/15 min) on 2 cores'."""
    one, five, fifteen = os.getloadavg()
    return f"load {one:.2f} {five:.2f} {fifteen:.2f} (1/5/15 min) on {os.cpu_count()} cores"


def bench_level(
    level: str,
    seconds: float,
    seed: int,
    cprofile: bool = False,
    emit: Callable[[str], None] = print,
) -> dict[str, Any]:
    """Run one level's passes and print its figures; returns them (rtf, ratio, rows, ...)."""
    goal = GOALS[level]
    plain = one_pass(level, seconds, seed)
    timed = one_pass(level, seconds, seed, timed=True)
    emit(
        f"\nperception {level}: {AGENTS} robots, 16 bricks, seed {seed}, {plain.ticks} ticks = "
        f"{plain.simulated_s:g} s simulated (outcome {plain.outcome}, {plain.deliveries} "
        f"brick{'s' if plain.deliveries != 1 else ''} delivered); build {plain.build_s:.1f} s wall; after: {load()}"
    )
    ratio = plain.rtf / goal if goal else float("nan")
    verdict = (
        ""
        if goal is None
        else f"goal >= {goal:g}x  ratio {ratio:.2f}  " + ("ok" if ratio >= 1 else "MISS")
    )
    emit(
        f"  plain:    wall {plain.wall_s:7.2f} s  cpu {plain.cpu_s:7.2f} s  RTF {plain.rtf:6.2f}x "
        f"(cpu {plain.rtf_cpu:6.2f}x)  {verdict}"
    )
    cost = timer_cost()
    assert timed.timers is not None
    overhead = cost * timed.timers.total_calls
    same = "same final state" if timed.state == plain.state else "DIFFERENT final state"
    emit(
        f"  profiled: wall {timed.wall_s:7.2f} s  cpu {timed.cpu_s:7.2f} s  RTF {timed.rtf:6.2f}x; "
        f"{timed.timers.total_calls} timed calls, timer cost ~{overhead:.2f} s "
        f"({1e9 * cost:.0f} ns a call, in 'other' and its callers); {same}"
    )
    rows = table(timed)
    emit(f"  {'component':<20} {'wall s':>8} {'share':>7} {'ms/sim s':>9} {'calls':>8}")
    for name, s, share, per, n in rows:
        emit(f"  {name:<20} {s:8.2f} {share:6.1f}% {per:9.1f} {n:8d}")
    profile = ""
    if cprofile:
        profile = one_pass(level, seconds, seed, profiled=True).profile
        emit(f"  cProfile, top 15 by cumulative time ({level}):")
        lines = profile.strip().splitlines()
        start = next((i for i, line in enumerate(lines) if "ncalls" in line), 0)
        for line in lines[start:]:
            emit("    " + line)
    return {
        "level": level,
        "rtf": plain.rtf,
        "rtf_cpu": plain.rtf_cpu,
        "goal": goal,
        "ratio": ratio,
        "rows": rows,
        "plain": plain,
        "timed": timed,
        "cprofile": profile,
    }


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; returns 0 (nothing is asserted: it prints ratios)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", nargs="+", choices=list(GOALS), default=["oracle", "camera"])
    for level, seconds in DEFAULT_SECONDS.items():
        parser.add_argument(f"--seconds-{level}", type=float, default=seconds,
                            help=f"simulated s of the {level} run (default {seconds:g})")  # fmt: skip
    parser.add_argument("--seconds", type=float, default=None, help="simulated s for every level")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cprofile", action="store_true", help="also a cProfile top 15 per level")
    args = parser.parse_args(argv)
    gl = os.environ.get("MUJOCO_GL", "(unset)")
    omp = os.environ.get("OMP_NUM_THREADS", "(unset)")
    print(f"brick_layering twin speed; MUJOCO_GL={gl} OMP_NUM_THREADS={omp}; {load()}")
    if any(level == "camera" for level in args.levels):
        print(f"GL renderer: {gl_renderer()}")
    results = []
    for level in args.levels:
        seconds = args.seconds if args.seconds is not None else getattr(args, f"seconds_{level}")
        results.append(bench_level(level, seconds, args.seed, args.cprofile))
    print(f"\n{'level':<8} {'sim s':>6} {'wall s':>7} {'RTF':>7} {'goal':>6} {'ratio':>6}")
    for r in results:
        goal = "-" if r["goal"] is None else f"{r['goal']:g}x"
        ratio = "-" if r["goal"] is None else f"{r['ratio']:.2f}"
        print(
            f"{r['level']:<8} {r['plain'].simulated_s:6.1f} {r['plain'].wall_s:7.2f} "
            f"{r['rtf']:6.2f}x {goal:>6} {ratio:>6}"
        )
    print(load())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
