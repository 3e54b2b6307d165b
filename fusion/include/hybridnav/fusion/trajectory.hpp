#pragma once
/// \file
/// Trajectory generator: a flight described as segments, integrated on the
/// rotating WGS84 ellipsoid, with the body specific force and inertial angular
/// rate derived analytically from the same kinematics so that a perfect
/// strapdown INS integrates them back to the truth.
///
/// Kinematic model (no wind, no sideslip): the aircraft flies at ground speed
/// v along the flight path angle gamma (positive up) and the true heading psi;
/// roll is the bank angle phi, pitch is gamma + alpha (alpha: angle of attack,
/// or the pitch attitude on the ground), yaw is psi. Turns are coordinated:
/// psi' = g0 tan(phi) / v. Every control (v, phi, gamma, alpha) moves between
/// held values with a minimum-jerk (quintic) blend, so rates and specific
/// force are continuous (C2 controls).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/geometry/runway.hpp"

namespace hybridnav::fusion {

/// What a segment does; the kind sets defaults and the checks on its fields.
enum class SegmentKind { Rest, TakeoffRoll, Climb, Level, Turn, Descent, Flare, Touchdown, Rollout };

/// Parses "rest", "takeoff_roll", "climb", "level", "turn", "descent", "flare",
/// "touchdown", "rollout"; std::nullopt otherwise.
std::optional<SegmentKind> parseSegmentKind(const std::string& text);
const char* segmentKindName(SegmentKind kind);

/// One segment. Unset targets keep the value reached at the end of the
/// previous segment.
struct SegmentSpec {
  SegmentKind kind = SegmentKind::Level;
  std::optional<double> duration_s;          ///< > 0 (a turn may give heading_change instead)
  std::optional<double> heading_change_rad;  ///< turns only: signed, right positive
  std::optional<double> speed_mps;           ///< ground speed at the end of the segment
  std::optional<double> bank_rad;            ///< turns: bank held (sign from heading_change)
  std::optional<double> path_rad;            ///< flight path angle target (up positive)
  std::optional<double> aoa_rad;             ///< pitch minus flight path angle target
  double transition_s = 5.0;                 ///< blend time of bank/path/aoa changes
  std::optional<double> speed_transition_s;  ///< blend time of speed (default: whole segment)
};

/// Where the trajectory is pinned on the earth.
enum class Anchor {
  Start,      ///< start position and heading given
  Touchdown,  ///< end of the touchdown segment at a point of the landing runway
  /// Start lined up on a take-off runway and touchdown on the landing
  /// runway: the durations of three designated segments are solved so that
  /// both ends meet (their velocities must span 3-D space, e.g. two cruise
  /// legs in different directions and a climb or descent).
  Runways,
};

struct TrajectorySpec {
  double imu_rate_hz = 100.0;
  Anchor anchor = Anchor::Touchdown;
  // Anchor::Start
  earth::Geodetic start;          ///< start position (rad, m)
  double start_heading_rad = 0.0;
  // Anchor::Touchdown
  geometry::Runway runway;
  double touchdown_distance_m = 450.0;  ///< along the axis from the landing threshold
  double touchdown_offset_m = 0.0;      ///< right of the centreline
  // Anchor::Runways
  geometry::Runway takeoff_runway;
  double takeoff_distance_m = 0.0;      ///< start point along the take-off runway axis
  std::vector<int> solve_segments;      ///< indices of the three segments whose durations are solved
  // Initial controls
  double initial_speed_mps = 0.0;
  double initial_path_rad = 0.0;
  double initial_aoa_rad = 0.0;
  std::vector<SegmentSpec> segments;

  /// Throws std::invalid_argument naming the field and its accepted range.
  void validate() const;
};

/// The truth at one instant.
struct TrajectoryState {
  double t_s = 0.0;              ///< seconds since scenario start
  earth::Geodetic position;      ///< rad, rad, m (ellipsoidal)
  Eigen::Vector3d v_n = Eigen::Vector3d::Zero();      ///< earth-relative velocity, NED, m/s
  Eigen::Vector3d euler_rad = Eigen::Vector3d::Zero();  ///< roll, pitch, yaw w.r.t. NED
  Eigen::Matrix3d C_b2n = Eigen::Matrix3d::Identity();
  Eigen::Vector3d omega_ib_b = Eigen::Vector3d::Zero();  ///< inertial angular rate, rad/s
  Eigen::Vector3d f_ib_b = Eigen::Vector3d::Zero();      ///< specific force, m/s^2
  bool on_ground = false;
  int segment = 0;               ///< index of the segment being flown
};

/// Integrated IMU output over (t_s - dt_s, t_s]: the body-frame integrals of
/// the inertial angular rate and of the specific force.
struct ImuIncrement {
  double t_s = 0.0;
  double dt_s = 0.0;
  Eigen::Vector3d dtheta_b = Eigen::Vector3d::Zero();  ///< rad
  Eigen::Vector3d dv_b = Eigen::Vector3d::Zero();      ///< m/s
};

/// The truth at t_s between two successive samples a and b (a.t_s <= t_s <=
/// b.t_s): cubic Hermite position from the end velocities, linear velocity,
/// rates and specific force, spherical-linear attitude; the discrete fields
/// (on_ground, segment) of the nearer sample. Exactly a or b at their times.
TrajectoryState interpolateTruth(const TrajectoryState& a, const TrajectoryState& b, double t_s);

/// A time-parametrised control with minimum-jerk blends between held values.
class ControlChannel {
 public:
  explicit ControlChannel(double initial = 0.0) : initial_(initial) {}
  /// Blend from the value at t0 to `target` over [t0, t0 + duration].
  void addTransition(double t0_s, double duration_s, double target);
  double value(double t_s) const;
  double rate(double t_s) const;
  double finalValue() const { return transitions_.empty() ? initial_ : transitions_.back().to; }

 private:
  struct Transition {
    double t0, t1, from, to;
  };
  double initial_;
  std::vector<Transition> transitions_;
};

/// Segment boundaries and events of a generated trajectory.
struct SegmentTiming {
  SegmentKind kind;
  double t_start_s;
  double t_end_s;
};

class Trajectory {
 public:
  /// Builds the control profile and solves for the start state (for
  /// Anchor::Touchdown by shooting). Throws on an invalid spec or if the
  /// shooting does not converge.
  explicit Trajectory(const TrajectorySpec& spec);

  double duration_s() const { return duration_s_; }
  double imuPeriod_s() const { return 1.0 / spec_.imu_rate_hz; }
  const std::vector<SegmentTiming>& segments() const { return timing_; }
  /// Time of the end of the touchdown segment (main gear on the runway), if any.
  std::optional<double> touchdownTime_s() const;
  const TrajectorySpec& spec() const { return spec_; }
  /// The solved start: position and heading.
  const earth::Geodetic& startPosition() const { return start_; }
  double startHeading_rad() const { return start_heading_; }

  /// Kinematic state vector integrated by the generator: lat, lon, h, yaw.
  using Kinematic = Eigen::Vector4d;
  Kinematic startKinematic() const;
  Kinematic derivative(double t_s, const Kinematic& y) const;
  /// Full truth (attitude, rates, specific force) from the integrated state.
  TrajectoryState evaluate(double t_s, const Kinematic& y) const;
  int segmentAt(double t_s) const;
  /// Truth at any time, integrating from the start with steps of at most
  /// `step_s` (for events off the IMU grid; the generator streams the rest).
  TrajectoryState stateAt(double t_s, double step_s = 0.01) const;

 private:
  Kinematic integrate(double t_end_s, double step_s) const;
  void buildProfile();
  void solveAnchor();
  void solveRunways();
  earth::Geodetic touchdownTarget() const;

  TrajectorySpec spec_;
  ControlChannel speed_, bank_, path_, aoa_;
  std::vector<SegmentTiming> timing_;
  double duration_s_ = 0.0;
  double ground_from_s_ = 1e300;  ///< on the ground from this time on (after touchdown)
  double ground_until_s_ = -1e300;  ///< on the ground until this time (take-off)
  earth::Geodetic start_;
  double start_heading_ = 0.0;
};

/// Streams the truth and IMU increments at the IMU rate, integrating the
/// kinematics with RK4 at a quarter of the IMU period and the increments with
/// Boole's rule on the same points (error of order dt^7).
class TrajectoryGenerator {
 public:
  explicit TrajectoryGenerator(const Trajectory& trajectory);
  /// Truth at the current time (t = 0 before the first step()).
  const TrajectoryState& state() const { return state_; }
  /// Advances one IMU period; returns false at the end of the trajectory.
  bool step();
  /// Increment over the last step.
  const ImuIncrement& increment() const { return increment_; }
  bool finished() const;

 private:
  const Trajectory& trajectory_;
  Trajectory::Kinematic y_;
  long step_index_ = 0;
  long step_count_ = 0;
  TrajectoryState state_;
  ImuIncrement increment_;
};

}  // namespace hybridnav::fusion
