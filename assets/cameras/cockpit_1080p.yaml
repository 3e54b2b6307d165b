# The cockpit camera of cockpit.yaml (its mount, its 45 deg horizontal field of
# view, its pixel and frame conventions, documented there) at full HD, as a
# landing video's camera records: used for the detector's speed at 1920 x 1080
# (bench_vision, tests/data/lfbo_frames_1080p).
name: cockpit_1080p
intrinsics:
  width_px: 1920
  height_px: 1080
  fx_px: 2317.6     # 960 / tan(22.5 deg): 45.0 deg horizontal, 26.2 deg vertical
  fy_px: 2317.6
  cx_px: 959.5
  cy_px: 539.5
  k1: 0             # radial distortion (normalised coordinates), OpenCV's k1, k2
  k2: 0
mount:
  lever_arm_m: [18.0, 0.0, -3.5]   # body frame, from the trajectory reference point (on the runway at touchdown)
  roll_deg: 0
  pitch_deg: -5
  yaw_deg: 0
