"""Telemetry: runs recorded to MCAP with ROS 2 schemas, inspected, replayed, rendered, served live.

Modules (docs/telemetry.md is the user's guide, with the topic list):

- :mod:`~pgswarm.telemetry.schemas`: the shipped ROS 2 ``.msg`` definitions (``msg/``) and the
  JSON schemas of the swarm's channels;
- :mod:`~pgswarm.telemetry.ros`: ROS 2 message values (stamps, poses, images, camera info);
- :mod:`~pgswarm.telemetry.fastcdr`: byte-identical fast CDR encoders for the busiest types;
- :mod:`~pgswarm.telemetry.writer`: the crash-safe MCAP writer (ROS 2 + JSON channels);
- :mod:`~pgswarm.telemetry.reader`: a record scan of any MCAP, whole or torn;
- :mod:`~pgswarm.telemetry.recorder`: the runner hook that records a run;
- :mod:`~pgswarm.telemetry.perception_tap`: what the camera pipeline saw and estimated;
- :mod:`~pgswarm.telemetry.scene3d`: the Foxglove 3D scene;
- :mod:`~pgswarm.telemetry.replay`: recordings and foreign bags through the pipeline again;
- :mod:`~pgswarm.telemetry.inspect`: summaries and plots of recordings;
- :mod:`~pgswarm.telemetry.video`: MP4 video of a run (PyAV);
- :mod:`~pgswarm.telemetry.live`: the live Foxglove WebSocket;
- :mod:`~pgswarm.telemetry.session`: what ``pgswarm run`` attaches to a run.

Nothing heavy is imported here: import the module you need.
"""
