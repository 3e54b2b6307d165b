#pragma once
/// \file
/// One run: trajectory truth -> sensor simulators -> INS (with the baro loop
/// or free inertial), sampled at the output rate.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "hybridnav/fusion/hybrid_filter.hpp"
#include "hybridnav/fusion/scenario.hpp"

namespace hybridnav::fusion {

/// Which aiding sensors a run uses (later: gnss, wss, video).
struct SensorSet {
  bool baro = false;
  bool gnss = false;  ///< tightly coupled pseudoranges through the error-state EKF
};

/// One output sample: navigation quantities of the truth or of the INS.
struct NavSample {
  double t_s = 0.0;
  earth::Geodetic position;
  Eigen::Vector3d v_n = Eigen::Vector3d::Zero();
  Eigen::Vector3d euler_rad = Eigen::Vector3d::Zero();  ///< roll, pitch, yaw w.r.t. NED
};

/// Navigation error of a sample against the truth: position in NED metres at
/// the true position, velocity NED m/s, attitude roll/pitch/yaw differences (rad).
struct NavError {
  double t_s = 0.0;
  Eigen::Vector3d position_n_m;
  Eigen::Vector3d velocity_n_mps;
  Eigen::Vector3d euler_rad;
};
NavError navError(const NavSample& estimate, const NavSample& truth);

struct RunResult {
  std::vector<NavSample> truth;
  std::vector<NavSample> nav;
  std::vector<double> baro_t_s;  ///< baro samples used (time and altitude)
  std::vector<double> baro_h_m;
  std::vector<ImuIncrement> imu; ///< raw IMU output (only if requested)
  std::vector<gnss::GnssEpoch> gnss;   ///< pseudoranges at gnss.rate_hz (only if requested)
  /// With a filter: the one-sigma of each nav sample, and the 9-dof NEES
  /// (position, velocity, attitude) at each GNSS epoch.
  std::vector<NavSigma> sigma;
  std::vector<double> nees_t_s;
  std::vector<double> nees;
  std::vector<NeesSample> nees_parts;  ///< the same epochs, by block and axis
  UpdateCounts updates;
  double touchdown_t_s = -1.0;
  /// GPS time at t = 0 of this run: gnss.start plus the seed's draw in [0, gnss.start_spread_s].
  gnss::GpsTime gnss_start;
};

struct RunOptions {
  SensorSet sensors;
  bool keep_imu = false;  ///< store every IMU increment (for `simulate`)
  bool simulate_gnss = false;  ///< keep the GNSS epochs (simulated anyway when sensors.gnss)
  /// Called with the fraction done, about once per percent.
  std::function<void(double)> progress;
};

/// Runs the scenario with its seed on a trajectory built from
/// scenario.trajectory (build it once and reuse it across seeds: solving an
/// anchor integrates the whole flight several times). Throws
/// std::invalid_argument on an invalid scenario.
RunResult runScenario(const Scenario& scenario, const Trajectory& trajectory, const RunOptions& options);
/// Same, building the trajectory.
RunResult runScenario(const Scenario& scenario, const RunOptions& options);

/// The orbits of the scenario's GNSS receiver ("nominal" or a RINEX/YUMA file).
std::vector<gnss::KeplerEphemeris> loadEphemerides(const GnssScenario& gnss);

/// One-sigma attitude (roll, pitch, yaw; rad) of the initial INS errors.
Eigen::Vector3d initialAttitudeSigma(const Scenario& scenario, double lat_rad);

/// The initial INS state for a truth state and the scenario's initial errors.
InsState initialInsState(const Scenario& scenario, const TrajectoryState& truth);

}  // namespace hybridnav::fusion
