# Camera used (from /work/main/assets/cameras/cockpit.yaml); pixel-centre convention: the top-left pixel's centre is (0, 0).
name: cockpit
intrinsics:
  width_px: 1280
  height_px: 1024
  fx_px: 1545.100000
  fy_px: 1545.100000
  cx_px: 639.500000
  cy_px: 511.500000
  k1: 0
  k2: 0
  horizontal_fov_deg: 44.9999
  vertical_fov_deg: 36.6673
mount:
  lever_arm_m: [18.0000, 0.0000, -3.5000]
  roll_deg: 0.000000
  pitch_deg: -5.000000
  yaw_deg: 0.000000
