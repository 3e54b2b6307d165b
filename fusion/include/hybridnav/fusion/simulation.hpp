#pragma once
/// \file
/// One run: trajectory truth -> sensor simulators and measurement sources ->
/// INS (with the baro loop or free inertial) and the hybridization filter,
/// sampled at the output rate.
///
/// The run loop. The generator streams the truth and the IMU increments; the
/// INS and the filter follow on a fusion horizon delayed by the largest
/// latency of the sources (zero without latency). In each IMU step the
/// epochs of all sources that fall in it are processed in time order: the
/// INS state at the epoch is interpolated between the step's two samples,
/// the filter predicted to the epoch, the source given the prior and asked
/// for its batch, the batch applied; at the step's end the filter is
/// predicted to the INS time (every 0.1 s, or after an update) and, closed
/// loop, fed back. Output samples are the fused state propagated to the
/// current time with the buffered IMU increments.
#include <Eigen/Core>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hybridnav/fusion/hybrid_filter.hpp"
#include "hybridnav/fusion/measurement.hpp"
#include "hybridnav/fusion/scenario.hpp"

namespace hybridnav::fusion {

/// Which simulated aiding sensors a run uses.
struct SensorSet {
  bool baro = false;
  bool gnss = false;   ///< tightly coupled pseudoranges through the error-state EKF
  bool wss = false;    ///< wheel speed sensors (on the ground)
  bool video = false;  ///< video angles of the landmarks from the geometry (video.* keys)
  bool anyFilter() const { return gnss || wss || video; }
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
  /// (position, velocity, attitude) at every whole second of the fusion
  /// horizon, after that instant's updates.
  std::vector<NavSigma> sigma;
  std::vector<double> nees_t_s;
  std::vector<double> nees;
  std::vector<NeesSample> nees_parts;  ///< the same epochs, by block and axis
  /// Update outcomes and NIS per sensor (source name).
  UpdateStatistics statistics;
  /// Per source: its files (when RunOptions::source_files) and metrics.
  std::map<std::string, SourceOutputs> source_outputs;
  gnss::GpsTime gnss_start;  ///< GPS time of scenario time 0 of this run (after the drawn spread)
  double fusion_delay_s = 0.0;  ///< how far the fusion horizon lagged (the largest source latency)
  double touchdown_t_s = -1.0;
  double filter_wall_s = 0.0;  ///< wall time of the run loop (s)
};

/// What a measurement source built outside fusion/ is given for a run.
struct RunContext {
  const Scenario& scenario;  ///< with this run's seed
  const Trajectory& trajectory;
  const TruthHistory& truth;  ///< the truth within the run loop's window
  gnss::GpsTime gnss_start;
  double t0_s = 0.0;     ///< start of the run (seconds since scenario start)
  double t_end_s = 0.0;  ///< end of the run
  bool source_files = false;  ///< whether the source should keep its log files
};
using SourceFactory = std::function<std::unique_ptr<MeasurementSource>(const RunContext&)>;

struct RunOptions {
  SensorSet sensors;
  /// Sources built per run by the caller (e.g. pipeline/'s image-based video).
  std::vector<SourceFactory> extra_sources;
  bool keep_imu = false;  ///< store every IMU increment (for `simulate`)
  /// `simulate`: every simulated sensor runs and keeps its raw output, no filter.
  bool simulate_sensors = false;
  bool keep_gnss_epochs = false;  ///< keep the GNSS epochs in RunResult::gnss (always with simulate_sensors)
  bool source_files = true;  ///< sources keep their log files (video.csv, wss.csv)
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
