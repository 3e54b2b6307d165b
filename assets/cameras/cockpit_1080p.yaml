# The cockpit camera of cockpit.yaml at full HD, as a landing video's camera
# records (used for the detector's speed at 1920 x 1080, bench_vision): the
# same mount and 45 deg horizontal field of view; originally (cockpit.yaml):
# a forward-looking camera in the nose of an airliner (A320-size), as the thesis'
# video sensor (chapter 4) would be mounted: 1280 x 1024 px, 45 deg horizontal
# field of view, looking forward and 5 deg down so that the runway sits near
# the image centre on a 3 deg glide slope (pitch about +2.5 deg) and the
# horizon is in view on the ground.
#
# Pixel convention: u to the right, v down, the centre of the top-left pixel is
# (0, 0), so a centred principal point is ((width - 1) / 2, (height - 1) / 2).
# Camera frame: z along the optical axis, x right, y down. Mount angles are
# the z-y-x (yaw, pitch, roll) angles of the sensor axes (x along the optical
# axis, y right, z down) from the body axes (x forward, y right, z down).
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
