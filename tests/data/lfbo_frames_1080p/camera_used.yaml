# Camera used (from assets/cameras/cockpit_1080p.yaml); pixel-centre convention: the top-left pixel's centre is (0, 0).
name: cockpit_1080p
intrinsics:
  width_px: 1920
  height_px: 1080
  fx_px: 2317.600000
  fy_px: 2317.600000
  cx_px: 959.500000
  cy_px: 539.500000
  k1: 0
  k2: 0
  horizontal_fov_deg: 45.0008
  vertical_fov_deg: 26.2318
mount:
  lever_arm_m: [18.0000, 0.0000, -3.5000]
  roll_deg: 0.000000
  pitch_deg: -5.000000
  yaw_deg: 0.000000
