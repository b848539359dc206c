# Oracle perception noise model, fitted from the camera pipeline measured in the twin.
# Regenerate: pgswarm perception fit-noise (see pgswarm/perception/oracle.py).
format: 1
provenance:
  command: pgswarm perception fit-noise --seconds 120 --seed 0 --views 200 --resolution
    320 240 --detector pgswarm/perception/detector/weights/brick_detector.pt
  pgswarm: 0.1.0
  created_utc: '2026-12-12T16:31:39Z'
  twin: brick_layering/physical, 1 robot, camera 5 Hz
  resolution:
  - 320
  - 240
  seconds: 120.0
  seed: 0
  views: 200
  brick_boxes: pgswarm/perception/detector/weights/brick_detector.pt
  brick_range: camera centre to brick centre [m]
  measured:
    localization_rmse_m: 0.0106
    localization_heading_rmse_deg: 1.526
    odometry_only_rmse_m: 0.1859
    odometry_only_final_error_m: 0.1006
    frames: 600
    frames_with_fix: 322
    bricks_in_view: 1192
    brick_false_positives: 25
localization:
  position_std_m: 0.007509
  yaw_std_rad: 0.026639
  correlation_time_s: 5.4452
bricks:
- range_m:
  - 0.4
  - 0.7
  position_std_m: 0.00112
  miss_rate: 0.1232
  samples: 479
- range_m:
  - 0.7
  - 1.0
  position_std_m: 0.001405
  miss_rate: 0.0257
  samples: 467
- range_m:
  - 1.0
  - 1.5
  position_std_m: 0.003538
  miss_rate: 0.0875
  samples: 240
- range_m:
  - 1.5
  - 2.0
  position_std_m: 0.006585
  miss_rate: 0.0
  samples: 6
