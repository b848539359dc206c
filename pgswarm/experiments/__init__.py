"""The paper's experiments over many runs (section 4): scalability, robustness, adaptability.

- :mod:`~pgswarm.experiments.specs`: each experiment's treatments, measure and the paper's
  numbers, as data;
- :mod:`~pgswarm.experiments.sweep`: seeds from a base seed, one run to one row, a local
  process pool;
- :mod:`~pgswarm.experiments.store`: ``runs.csv``, a row per finished run, resumable, and
  ``runs.parquet`` from it;
- :mod:`~pgswarm.experiments.recording`: a sweep's MCAP recordings, one per run, kept for the
  failed runs (or all);
- :mod:`~pgswarm.experiments.summary`: per-group statistics beside the paper's numbers;
- :mod:`~pgswarm.experiments.stats`: Welch t-tests between the groups, Bonferroni-corrected;
- :mod:`~pgswarm.experiments.figure`: the figure in the style of the paper's (PIL);
- :mod:`~pgswarm.experiments.report`: a folder's report (summary with CIs, tests, matplotlib
  figures, parquet, the ratios against the paper), as ``pgswarm report`` writes it.

``pgswarm experiment NAME`` (pgswarm/commands/experiment.py) puts them together; the sweep
runs locally or on Ray (``engine``). Importing this
package imports none of them (nor the runner): names load on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pgswarm._lazy import lazy_exports

_EXPORTS = {
    "ENGINES": "pgswarm.experiments.sweep",
    "NAMES": "pgswarm.experiments.specs",
    "ExperimentSpec": "pgswarm.experiments.specs",
    "Group": "pgswarm.experiments.summary",
    "Job": "pgswarm.experiments.sweep",
    "RunStore": "pgswarm.experiments.store",
    "SweepRecording": "pgswarm.experiments.recording",
    "Test": "pgswarm.experiments.stats",
    "Treatment": "pgswarm.experiments.specs",
    "compare": "pgswarm.experiments.stats",
    "draw_figure": "pgswarm.experiments.figure",
    "format_table": "pgswarm.experiments.summary",
    "jobs_for": "pgswarm.experiments.sweep",
    "run_job": "pgswarm.experiments.sweep",
    "run_seeds": "pgswarm.experiments.sweep",
    "spec": "pgswarm.experiments.specs",
    "summarise": "pgswarm.experiments.summary",
    "sweep": "pgswarm.experiments.sweep",
    "write_summary": "pgswarm.experiments.summary",
    "write_tests": "pgswarm.experiments.stats",
    "code_version": "pgswarm.experiments.store",
    "ratios": "pgswarm.experiments.report",
    "spec_from_folder": "pgswarm.experiments.report",
    "write_parquet": "pgswarm.experiments.store",
    "write_report": "pgswarm.experiments.report",
}

if TYPE_CHECKING:
    from pgswarm.experiments.figure import draw_figure
    from pgswarm.experiments.recording import SweepRecording
    from pgswarm.experiments.report import ratios, spec_from_folder, write_report
    from pgswarm.experiments.specs import NAMES, ExperimentSpec, Treatment, spec
    from pgswarm.experiments.stats import Test, compare, write_tests
    from pgswarm.experiments.store import RunStore, code_version, write_parquet
    from pgswarm.experiments.summary import Group, format_table, summarise, write_summary
    from pgswarm.experiments.sweep import ENGINES, Job, jobs_for, run_job, run_seeds, sweep

__all__ = [
    "ENGINES",
    "NAMES",
    "ExperimentSpec",
    "Group",
    "Job",
    "RunStore",
    "SweepRecording",
    "Test",
    "Treatment",
    "code_version",
    "compare",
    "draw_figure",
    "format_table",
    "jobs_for",
    "ratios",
    "run_job",
    "run_seeds",
    "spec",
    "spec_from_folder",
    "summarise",
    "sweep",
    "write_parquet",
    "write_report",
    "write_summary",
    "write_tests",
]

if not TYPE_CHECKING:
    __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
