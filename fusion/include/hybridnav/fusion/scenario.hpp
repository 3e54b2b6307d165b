#pragma once
/// \file
/// A scenario: the trajectory, the sensor error models and the run settings,
/// as plain structs with defaults (loaded from YAML by the program).
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "hybridnav/fusion/gnss.hpp"
#include "hybridnav/fusion/imu.hpp"
#include "hybridnav/fusion/ins.hpp"
#include "hybridnav/fusion/trajectory.hpp"
#include "hybridnav/fusion/video_source.hpp"
#include "hybridnav/fusion/wheel_speed.hpp"

namespace hybridnav::fusion {

/// Initial INS errors: random (1 sigma, drawn when simulated errors are on)
/// plus deterministic offsets (always applied). NED metres, m/s and
/// roll/pitch/yaw radians.
struct InitialErrorSpec {
  Eigen::Vector3d position_sigma_m{3.0, 3.0, 3.0};
  Eigen::Vector3d velocity_sigma_mps{0.05, 0.05, 0.05};
  /// When true, the attitude sigma is that of a self-alignment with the
  /// drawn IMU: tilt = accelerometer bias / g, heading = gyro bias /
  /// (earth rate * cos lat), capped at `heading_sigma_cap_rad` (a magnetic
  /// heading reference for the AHRS classes).
  bool attitude_from_alignment = true;
  Eigen::Vector3d attitude_sigma_rad{1e-4, 1e-4, 1e-3};
  double heading_sigma_cap_rad = 2.0 * M_PI / 180.0;
  Eigen::Vector3d position_offset_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_offset_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d attitude_offset_rad = Eigen::Vector3d::Zero();
};

/// GNSS receiver of a scenario: the simulator settings, where the orbits
/// come from and the GPS time of the scenario start.
struct GnssScenario {
  gnss::GnssSimulatorConfig simulator;   ///< errors_on is set from gnss.errors and sim.errors
  std::string ephemeris = "nominal";  ///< "nominal" (24-slot GPS, Walker Galileo) or a RINEX 3 / YUMA file
  long yuma_week = 0;              ///< full GPS week of a YUMA almanac's reference
  gnss::GpsTime start;             ///< GPS time at t = 0 of the scenario (before the spread)
  /// Each run starts at start + U(0, spread) drawn from its seed (stream
  /// "gnss.epoch"), so that every seed sees another satellite geometry.
  double start_spread_s = 0.0;
  bool errors = true;
  /// GNSS outage (coasting): from `outage_start_s` (seconds since scenario
  /// start; std::nullopt: none) every epoch for `outage_duration_s` is empty,
  /// as when all satellites are masked. The simulator still steps its error
  /// processes, so the draws after the outage are those without it.
  std::optional<double> outage_start_s;
  double outage_duration_s = 0.0;
  /// Whether the epoch at t_s (seconds since scenario start) falls in the outage.
  bool inOutage(double t_s) const {
    return outage_start_s && t_s >= *outage_start_s - 1e-9 && t_s < *outage_start_s + outage_duration_s - 1e-9;
  }
};

struct Scenario {
  std::string name;
  std::string source_file;
  TrajectorySpec trajectory;
  ImuClass imu_class = ImuClass::A;
  ImuErrorSpec imu;              ///< filled from imu_class, then overridable
  bool imu_errors = true;
  BaroSpec baro;
  bool baro_errors = true;
  BaroLoopConfig baro_loop;
  GnssScenario gnss;
  WheelSpeedSpec wss;  ///< errors also need sim.errors
  VideoSpec video;     ///< errors also need sim.errors; runway and camera set by the loader
  /// Closed loop: the filter's INS errors and sensor biases are fed back
  /// into the INS and the IMU compensation at every GNSS epoch. Open loop
  /// (the thesis, 5.1.2): the INS runs free and only the output is corrected.
  bool filter_closed_loop = true;
  /// Linearisations per measurement update (FilterConfig::iterations): 1 the
  /// EKF; 3 by default, for the close-in video corners.
  int filter_iterations = 3;
  /// Angle Theta_m of the process noise of the unmodelled gyro scale factor
  /// and misalignment (error_dynamics.hpp), rad; 0: left out.
  double filter_scale_misalignment_angle_rad = 1.0;
  InitialErrorSpec init;
  bool init_errors = true;
  /// Master switch: off disables every simulated error (sensors and initial state).
  bool sim_errors = true;
  double run_start_s = 0.0;      ///< INS initialised from the truth at this time
  double run_duration_s = -1.0;  ///< negative: to the end of the trajectory
  double output_rate_hz = 10.0;  ///< rate of truth.csv / nav.csv
  double wander_angle_rad = 0.0; ///< initial wander angle of the INS
  std::uint64_t seed = 1;

  bool imuErrorsOn() const { return sim_errors && imu_errors; }
  bool baroErrorsOn() const { return sim_errors && baro_errors; }
  bool initErrorsOn() const { return sim_errors && init_errors; }
  bool gnssErrorsOn() const { return sim_errors && gnss.errors; }
  bool wssErrorsOn() const { return sim_errors && wss.errors; }
  bool videoErrorsOn() const { return sim_errors && video.errors; }
  void validate() const;
};

}  // namespace hybridnav::fusion
