"""A small runner for an experiment's runs: seeds, jobs, one run to one row, a process pool.

Each run's seed comes from the base seed with numpy's SeedSequence (run i of every treatment
gets the same seed, so treatments are compared on the same seeds), and a sweep with more runs
extends one with fewer. :func:`sweep` runs the jobs not yet in the store, serially or in a
local process pool, and appends each row to the store as its run ends. A run the runner
refuses (a ConfigError, e.g. churn in a world that cannot add robots) is a row with outcome
'refused' and the message; any other failure of one run is a row 'error', and the sweep goes
on. Ctrl-C stops the sweep: the interrupted runs write no row, finished ones are kept. With
the 'ray' engine the runs are Ray tasks (a cluster, or a local Ray instance; ray is imported
only then); the rows are the same. With a :class:`~pgswarm.experiments.recording.SweepRecording`
each run records itself to MCAP in the process that runs it, and its row's ``recording`` is
the file kept (empty when the run's file was deleted: see that module).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pgswarm.experiments.recording import SweepRecording, run_recorded
from pgswarm.experiments.specs import ExperimentSpec, Treatment
from pgswarm.experiments.store import RunStore, format_periods

__all__ = ["ENGINES", "Job", "check_spec", "jobs_for", "run_job", "run_seeds", "sweep"]


def run_seeds(base: int, runs: int) -> list[int]:
    """The seeds of runs 0..runs-1 under ``base``: ``SeedSequence([base, i])``'s first word
    (deterministic; the first K of K+1 runs are those of K runs)."""
    return [int(np.random.SeedSequence([base, i]).generate_state(1)[0]) for i in range(runs)]


@dataclass(frozen=True)
class Job:
    """One run of a sweep: its experiment, treatment, index under the base seed and seed;
    record: where and whether to record it (None: not recorded)."""

    spec: ExperimentSpec
    treatment: Treatment
    run: int
    seed: int
    record: SweepRecording | None = None

    @property
    def key(self) -> tuple[str, int]:
        """(treatment label, seed): what the store keys rows by."""
        return (self.treatment.label, self.seed)


def jobs_for(
    spec: ExperimentSpec,
    seeds: Sequence[int],
    done: Iterable[tuple[str, int]] = (),
    record: SweepRecording | None = None,
) -> list[Job]:
    """Every (treatment, seed) job of the sweep not in ``done``, seed by seed (so that an
    interrupted sweep has every treatment's first runs); record: each job's recording."""
    skip = set(done)
    return [
        Job(spec, t, i, s, record)
        for i, s in enumerate(seeds)
        for t in spec.treatments
        if (t.label, s) not in skip
    ]


def check_spec(spec: ExperimentSpec) -> None:
    """Refuse, before any run, what every run would refuse: an unknown scenario or layout, a
    bad area size or event, more agents than fit, a tick limit below an event's tick. Each
    treatment is built once in the flat world (cheap, whatever the sweep's world); what only
    the sweep's world refuses (e.g. churn in a twin that cannot add robots) is left to each
    run's 'refused' row.

    Raises:
        ConfigError: naming the key and the valid values.
    """
    from pgswarm.runner import build

    for t in spec.treatments:
        opts = _options(spec, t, seed=0)
        layout = opts.layout
        if layout is None and spec.world == "twin":
            from pgswarm.scenario import load_scenario

            layout = load_scenario(spec.scenario).default_layout  # the twin's default
        build(dataclasses.replace(opts, world="flat", layout=layout))


def _options(spec: ExperimentSpec, treatment: Treatment, seed: int) -> Any:
    """The :class:`pgswarm.runner.RunOptions` of one run."""
    from pgswarm.runner import RunOptions

    return RunOptions(
        scenario=spec.scenario,
        world=spec.world,  # type: ignore[arg-type]
        layout=spec.layout,
        agents=treatment.agents,
        seed=seed,
        bricks_per_area=spec.bricks_per_area,
        events=treatment.events,
        max_ticks=spec.max_ticks,
        period=spec.period,
    )


def _base_row(job: Job) -> dict[str, Any]:
    from pgswarm.experiments.store import code_version

    spec = job.spec
    return {
        "experiment": spec.name,
        "world": spec.world,
        "treatment": job.treatment.label,
        "agents": job.treatment.agents,
        "events": ",".join(job.treatment.events),
        "run": job.run,
        "seed": job.seed,
        "layout": spec.layout or "",
        "bricks_per_area": spec.bricks_per_area,
        "max_ticks": spec.max_ticks,
        "pgswarm_version": code_version(),
    }


def run_job(job: Job, progress: Callable[[Any], None] | None = None) -> dict[str, Any]:
    """Run one job to its end; its runs.csv row. A refused run is outcome 'refused' and any
    other failure 'error' (with the message); Ctrl-C gives outcome 'interrupted'. A recorded
    job's row has ``recording``: the file's path when it is kept, else ''."""
    from pgswarm.errors import ConfigError
    from pgswarm.runner import run

    spec = job.spec
    row = _base_row(job)
    start = time.perf_counter()
    opts = _options(spec, job.treatment, job.seed)
    path = None if job.record is None else job.record.path_for(job.treatment.label, job.seed)
    try:
        if job.record is None or path is None:
            result = run(opts, progress)
        else:
            meta = {"experiment": spec.name, "treatment": job.treatment.label, "run": job.run}
            result = run_recorded(opts, path, job.record.options, meta, progress)
    except ConfigError as exc:
        return {
            **row,
            "outcome": "refused",
            "completed": False,
            "message": _one_line(exc),
            "wall_s": time.perf_counter() - start,
        }
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # one run's failure must not end the sweep; its row says why
        return {
            **row,
            "outcome": "error",
            "completed": False,
            "message": f"{type(exc).__name__}: {_one_line(exc)}",
            "wall_s": time.perf_counter() - start,
            "recording": _kept(job, path, "error"),
        }
    sim_s = result.ticks * result.dt
    row.update(
        outcome=result.outcome,
        completed=result.outcome == "completed",
        world_goal=result.world_goal,
        agents_done=result.agents_done,
        ticks=result.ticks,
        sim_s=sim_s,
        wall_s=time.perf_counter() - start,
        bricks=result.deliveries_total,
        bricks_per_min=result.deliveries_total / (sim_s / 60) if sim_s > 0 else None,
        agents_final=result.agents_final,
        replans=result.replans,
        periods=format_periods(result.periods) if spec.period is not None else "",
        layout=result.layout,
        fidelity=result.fidelity,
        recording=_kept(job, path, result.outcome),
    )
    return row


def _kept(job: Job, path: Path | None, outcome: str) -> str:
    """The recording's path if the job keeps it after ``outcome`` ('' otherwise: the file of
    a run it does not keep is deleted now; an interrupted run's is left for the rerun)."""
    if job.record is None or path is None or not path.exists():
        return ""
    if outcome == "interrupted" or job.record.keeps(outcome):
        return str(path)
    path.unlink()
    return ""


def _pool_job(job: Job) -> dict[str, Any]:
    """run_job in a worker process; Ctrl-C there is the parent's to handle."""
    return run_job(job)


def _init_worker() -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent stops the pool


ENGINES: tuple[str, ...] = ("local", "ray")
"""Where a sweep's runs run: 'local' (this process, or a local process pool) or 'ray' (tasks
of a Ray cluster, or of a local Ray instance)."""


def sweep(
    jobs: Sequence[Job],
    store: RunStore,
    workers: int = 1,
    on_row: Callable[[dict[str, Any]], None] | None = None,
    progress: Callable[[Any], None] | None = None,
    engine: str = "local",
    address: str | None = None,
) -> int:
    """Run ``jobs``, appending each finished run's row to ``store`` as it ends.

    workers: processes (local engine; 1: in this process, where ``progress`` gets the
    runner's :class:`pgswarm.runner.ProgressInfo` every 100 ticks), or the CPUs of the local
    Ray instance (ray engine without ``address``). engine: one of :data:`ENGINES`. address:
    the Ray cluster to submit to ('auto', 'HOST:PORT' or 'ray://HOST:PORT', passed to
    ``ray.init``); None starts a local Ray instance with ``workers`` CPUs. on_row: called after
    each row is stored. Returns the rows written. Ctrl-C (KeyboardInterrupt) is re-raised after
    the finished rows are stored; an interrupted run writes none. A run's row is the same
    whichever engine ran it (but its wall time).

    Raises:
        ConfigError: unknown engine, or an address with the local engine.
    """
    from pgswarm.errors import ConfigError, choices

    if engine not in ENGINES:
        raise ConfigError(f"unknown engine '{engine}'; engines: {choices(ENGINES)}", key="--engine")
    if address is not None and engine != "ray":
        raise ConfigError("--address needs --engine ray", key="--address")
    written = 0

    def keep(row: dict[str, Any]) -> None:
        nonlocal written
        if row["outcome"] == "interrupted":
            raise KeyboardInterrupt
        store.append(row)
        written += 1
        if on_row is not None:
            on_row(row)

    if engine == "ray":
        if jobs:
            _ray_sweep(jobs, keep, workers, address)
        return written
    if workers <= 1 or len(jobs) <= 1:
        for job in jobs:
            keep(run_job(job, progress))
        return written
    import concurrent.futures as cf

    pool = cf.ProcessPoolExecutor(max_workers=workers, initializer=_init_worker)
    try:
        futures = [pool.submit(_pool_job, job) for job in jobs]
        for fut in cf.as_completed(futures):
            keep(fut.result())
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in list(getattr(pool, "_processes", {}).values()):
            proc.terminate()  # the pool's own workers, started above
        raise
    pool.shutdown()
    return written


def _ray_sweep(
    jobs: Sequence[Job],
    keep: Callable[[dict[str, Any]], None],
    workers: int,
    address: str | None,
) -> None:
    """Run ``jobs`` as Ray tasks (one CPU each), at most a few per CPU in flight, handing each
    row to ``keep`` as its task ends. Joins the cluster at ``address``, or starts a local
    instance with ``workers`` CPUs (shut down again at the end); an instance already
    initialised in this process is used as it is."""
    import ray

    started = False
    if not ray.is_initialized():
        if address is None:
            ray.init(num_cpus=max(1, workers), include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
        started = True
    try:
        task = ray.remote(num_cpus=1, max_retries=0)(_pool_job)
        cpus = int(ray.cluster_resources().get("CPU", 1))
        window = max(4, 2 * cpus)  # enough to keep every CPU busy, few to cancel on Ctrl-C
        queue = list(reversed(jobs))
        running: list[Any] = []
        try:
            while queue or running:
                while queue and len(running) < window:
                    running.append(task.remote(queue.pop()))
                done, running = ray.wait(running, num_returns=1)
                for ref in done:
                    keep(ray.get(ref))
        except BaseException:
            for ref in running:
                ray.cancel(ref, force=True)
            raise
    finally:
        if started:
            ray.shutdown()


def _one_line(exc: BaseException) -> str:
    return "; ".join(p.strip() for p in str(exc).splitlines() if p.strip())
