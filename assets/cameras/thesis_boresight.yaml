# The thesis' video sensor geometry (4.1.8, 5.5.1.3): the camera frame is the
# aircraft's, at its reference point (no lever arm, no mounting angles), so
# the thesis' observation function, written with the aircraft's position and
# attitude, applies as it stands. Same sensor as cockpit.yaml otherwise:
# 1280 x 1024 px, 45 deg horizontal field of view.
#
# Pixel convention: u to the right, v down, the centre of the top-left pixel is
# (0, 0). Camera frame: z along the optical axis, x right, y down.
name: thesis_boresight
intrinsics:
  width_px: 1280
  height_px: 1024
  fx_px: 1545.1
  fy_px: 1545.1
  cx_px: 639.5
  cy_px: 511.5
  k1: 0
  k2: 0
mount:
  lever_arm_m: [0.0, 0.0, 0.0]
  roll_deg: 0
  pitch_deg: 0
  yaw_deg: 0
