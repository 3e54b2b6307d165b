# LFBO approach (the default scenario): the last turns onto the ILS of runway
# 14R at Toulouse-Blagnac, the 3 degree glide slope at an airliner's approach
# speed, flare, touchdown 450 m past the threshold (in the touchdown zone) and
# a 40 s decelerating roll-out. About 120 s of turns and terminal flight,
# 230 s aligned on final and 40 s on the runway (the thesis' windows, 6.4).
#
# Units are in the key names; angles in degrees, speeds are ground speeds
# (no wind). Every key can be overridden with --set KEY=VALUE.
name: lfbo_approach
aerodrome: ../runways/lfbo.yaml

sim:
  errors: on          # master switch of every simulated error (sensors and initial state)
  seed: 1

imu:
  class: A            # thesis Table 5: A, B+, B-, C+, C-
  errors: on
  rate_hz: 100
  in_run_model: gauss_markov   # or flicker
  # Per-error overrides of the class values (units in the names), e.g.
  # gyro: {bias_repeatability_degph: 0.01, bias_instability_degph: 0.005,
  #        correlation_time_s: 1800, scale_factor_ppm: 12, misalignment_urad: 12,
  #        arw_deg_per_rth: 0.003}
  # accel: {bias_repeatability_ug: 80, bias_instability_ug: 0, correlation_time_s: 3600,
  #         scale_factor_ppm: 80, misalignment_urad: 20, vrw_ug_per_rthz: 10}

baro:
  errors: on
  rate_hz: 1
  noise_sigma_m: 5                 # thesis Table 7
  reference_pressure_error_hpa: 0  # QNH error, turned into an altitude bias (ISA)
  loop_time_constant_s: 60         # third-order loop: triple pole at -1/60 s

init:                 # initial INS errors (NED m, m/s; deg)
  errors: on
  position_sigma_m: [3, 3, 3]
  velocity_sigma_mps: [0.05, 0.05, 0.05]
  attitude_from_alignment: on      # tilt = accel bias / g, heading = gyro bias / (earth rate cos lat)
  attitude_sigma_deg: [0.005, 0.005, 0.05]   # used when attitude_from_alignment is off
  position_offset_m: [0, 0, 0]     # deterministic offsets, applied even with sim.errors off
  velocity_offset_mps: [0, 0, 0]
  attitude_offset_deg: [0, 0, 0]
  wander_angle_deg: 0

run:
  start_s: 0          # the INS starts from the truth (plus initial errors) at this time
  duration_s: -1      # -1: to the end of the trajectory

output:
  rate_hz: 10

trajectory:
  anchor: touchdown   # the start is solved so that touchdown lands on the runway
  runway: 14R
  touchdown_distance_m: 450
  initial: {speed_mps: 92, path_deg: 0, aoa_deg: 3}
  segments:
    # Terminal area at 2500 ft above the runway, heading about 053 (base leg).
    - {kind: level, duration_s: 62, speed_mps: 82}
    - {kind: turn, heading_change_deg: 60, bank_deg: 25, transition_s: 4}
    - {kind: level, duration_s: 20, speed_mps: 76, aoa_deg: 4.5}    # intercept leg
    - {kind: turn, heading_change_deg: 30, bank_deg: 20, transition_s: 4}
    # Aligned on the localizer: decelerate to the approach speed, capture the glide slope.
    - {kind: level, duration_s: 16, speed_mps: 71, aoa_deg: 5.5}
    - {kind: descent, duration_s: 207, path_deg: -3, transition_s: 6, speed_mps: 69.5}
    - {kind: flare, duration_s: 6, path_deg: -0.6, aoa_deg: 6.5, transition_s: 6, speed_mps: 68}
    - {kind: touchdown, duration_s: 1, path_deg: 0, transition_s: 1}
    # Main gear on the runway: derotation, braking and reversers.
    - {kind: rollout, duration_s: 40, aoa_deg: 0, transition_s: 5, speed_mps: 16}

# Wheel speed sensors (thesis 3.5.2, 6.2.1.3, appendix B): longitudinal ground
# speed of each main-gear wheel, on the runway above the dead zone.
wss:
  errors: on
  count: 16
  rate_hz: 10
  radius_m: 0.585                  # nominal rolling radius
  radius_bias_sigma_pct: 0.3       # per wheel and run (tyre pressure, wear)
  scale_factor_sigma_pct: 0.1      # per wheel and run
  radius_growth_ppm_per_mps: 20    # Delta R / R = k v (B.1.3)
  noise_sigma_mps: 0.05
  dead_zone_mps: 7                 # no output below (B.2)

# The camera's angles of the landing runway's threshold corners (thesis
# 4.1.8): simulated from the geometry (--video geometry) or measured by the
# detector in rendered frames (--video images).
video:
  camera: ../cameras/cockpit.yaml
  rate_hz: 10
  noise_px: 3              # --video geometry only (thesis 4.1.8.4); images carry the detector's covariance
  landmarks: corners       # far (the thesis' far-end corners), corners, all
  model: pinhole           # or thesis (5.5.1.3)
  max_range_m: 10000
  latency_s: 0
  timestamp: capture       # or arrival (treated as current)

# The rendered frames (--video images, `render`).
render:
  msaa: 4                  # samples per pixel: a camera integrates over its pixels
  # visibility: clear (the default), cat1, cat2, cat3 or a runway visual range in m; left
  # unset so that render.domain_randomization can draw a haze
