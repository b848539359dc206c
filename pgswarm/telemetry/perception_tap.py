"""What the camera pipeline saw and estimated, tick by tick: the record that makes replay exact.

:class:`PipelineTap` stands in for one robot's
:class:`~pgswarm.perception.pipeline.PerceptionPipeline` (every attribute is the pipeline's own)
and, around each :meth:`~pgswarm.perception.pipeline.PerceptionPipeline.tick`, reports:

- the inputs: the odometry pose (exact floats), the gyro reading and the bumper, and when the tick processed a new frame, that
  frame (the recorder writes it losslessly: ``rgb8`` colour, ``32FC1`` depth, the camera matrix in
  ``CameraInfo``) with its stamp and the pan/tilt at capture;
- ``adjust``: the filter's mean and covariance when something outside the pipeline changed them
  since its last tick (the camera perception keeps the pose inside the walls and widens the
  covariance when no tag was seen for a while; those are map rules, not the pipeline's), so a
  replay applies them at the same point;
- the estimate: :func:`tick_dict` of the returned :class:`~pgswarm.perception.pipeline.
  PerceptionTick`, plus the detector's boxes given to the tick.

:func:`tick_dict` is the one encoding both the recording and the replay use, so "equal" means
equal JSON values (floats by ``repr``, i.e. bit for bit).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from pgswarm.perception.detector.boxes import Detection
from pgswarm.perception.pipeline import PerceptionPipeline, PerceptionTick
from pgswarm.robot import CameraFrame, Imu, Odometry

__all__ = ["PipelineTap", "Sink", "detections_list", "imu_list", "pipeline_config", "tick_dict"]

Sink = Callable[[dict[str, Any], CameraFrame | None], None]
"""Receives (the tick record, the new frame the tick processed or None)."""


def _floats(values: Any) -> list[float]:
    return [float(v) for v in np.asarray(values, float).reshape(-1)]


def imu_list(imu: Imu) -> list[float | None]:
    """A gyro reading as [yaw_rate [rad/s], stamp [s], yaw [rad] or None] (exact floats)."""
    return [float(imu.yaw_rate), float(imu.stamp), None if imu.yaw is None else float(imu.yaw)]


def detections_list(boxes: Sequence[Detection] | None) -> list[list[float]] | None:
    """Detector boxes as [x0, y0, x1, y1, score, label] rows (None stays None)."""
    if boxes is None:
        return None
    return [[*(float(v) for v in d.box), float(d.score), float(d.label)] for d in boxes]


def tick_dict(tick: PerceptionTick) -> dict[str, Any]:
    """A :class:`PerceptionTick` as plain data (the estimate of a record)."""
    return {
        "stamp": float(tick.stamp),
        "pose": _floats(tick.pose),
        "std": _floats(tick.std),
        "new_frame": bool(tick.new_frame),
        "tags": [int(t) for t in tick.tags],
        "fix": None if tick.fix is None else _floats(tick.fix),
        "fix_accepted": bool(tick.fix_accepted),
        "bricks": [
            {
                "color": b.color,
                "score": float(b.score),
                "box": [float(v) for v in b.box],
                "position": _floats(b.position),
                "range_m": float(b.range_m),
                "source": b.source,
            }
            for b in tick.bricks
        ],
    }


def pipeline_config(pipeline: PerceptionPipeline) -> dict[str, Any]:
    """What a replay needs to rebuild the pipeline in its state now: the filter's mean, cov and
    pending fixes, the odometry pose and frame stamp of its last tick (a twin's pipeline has
    already ticked once when the world is built, before a recorder can tap it), and the
    pipeline and localisation settings (dataclass fields)."""
    import dataclasses

    f = pipeline.filter
    last_odom = pipeline.last_odometry
    frame_stamp = pipeline.frame_stamp
    return {
        "last_odom": None if last_odom is None else _floats(last_odom),
        "frame_stamp": None if frame_stamp is None else float(frame_stamp),
        "mean": _floats(f.mean),
        "cov": [_floats(row) for row in f.cov],
        "pending": [_floats(p) for p in f.pending],
        "pipeline": {
            k: list(v) if isinstance(v, tuple) else v
            for k, v in dataclasses.asdict(pipeline.config).items()
        },
        "localization": {k: float(v) for k, v in dataclasses.asdict(f.config).items()},
    }


class PipelineTap:
    """A perception pipeline that reports every tick to ``sink`` (see the module doc)."""

    def __init__(self, inner: PerceptionPipeline, sink: Sink):
        self._inner = inner
        self._sink = sink
        self._last: tuple[np.ndarray, np.ndarray] | None = None

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)

    @property
    def inner(self) -> PerceptionPipeline:
        """The pipeline itself."""
        return self._inner

    def tick(
        self,
        odometry: Odometry,
        frame: CameraFrame | None,
        boxes: Sequence[Detection] | None = None,
        imu: Imu | None = None,
        bumper: Sequence[bool] | None = None,
    ) -> PerceptionTick:
        """The pipeline's tick, reported (the gyro reading and the bumper with the inputs)."""
        f = self._inner.filter
        adjust = None
        if self._last is not None and not (
            np.array_equal(f.mean, self._last[0]) and np.array_equal(f.cov, self._last[1])
        ):
            adjust = {"mean": _floats(f.mean), "cov": [_floats(r) for r in f.cov]}
        out = self._inner.tick(odometry, frame, boxes, imu=imu, bumper=bumper)
        self._last = (f.mean.copy(), f.cov.copy())
        new = frame if out.new_frame else None
        record = {
            "stamp": float(odometry.stamp),
            "odom": [float(v) for v in odometry.pose],
            "frame": None if new is None else float(new.stamp),
            "pan": None if new is None else float(new.pan),
            "tilt": None if new is None else float(new.tilt),
            "adjust": adjust,
            "imu": None if imu is None else imu_list(imu),
            "bumper": None if bumper is None else [bool(b) for b in bumper],
            "detections": detections_list(boxes) if new is not None else None,
            "estimate": tick_dict(out),
        }
        self._sink(record, new)
        return out
