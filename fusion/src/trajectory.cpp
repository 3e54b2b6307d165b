#include "hybridnav/fusion/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "hybridnav/fusion/validation.hpp"
#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::fusion {
namespace {

using geometry::kRadToDeg;

// Below this ground speed the coordinated-turn relation is not used (rest).
constexpr double kMinTurnSpeed_mps = 0.5;

// Minimum-jerk blend s(u) = 10u^3 - 15u^4 + 6u^5 on u in [0, 1] and its derivative.
double blend(double u) { return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)); }
double blendRate(double u) { return 30.0 * u * u * (1.0 - u) * (1.0 - u); }

constexpr auto fail = failKey;

std::string segmentKey(std::size_t index, const char* field) {
  return "trajectory.segments." + std::to_string(index) + "." + field;
}

}  // namespace

std::optional<SegmentKind> parseSegmentKind(const std::string& text) {
  static const std::pair<const char*, SegmentKind> kinds[] = {
      {"rest", SegmentKind::Rest},         {"takeoff_roll", SegmentKind::TakeoffRoll},
      {"climb", SegmentKind::Climb},       {"level", SegmentKind::Level},
      {"turn", SegmentKind::Turn},         {"descent", SegmentKind::Descent},
      {"flare", SegmentKind::Flare},       {"touchdown", SegmentKind::Touchdown},
      {"rollout", SegmentKind::Rollout}};
  for (const auto& [name, kind] : kinds)
    if (text == name) return kind;
  return std::nullopt;
}

const char* segmentKindName(SegmentKind kind) {
  switch (kind) {
    case SegmentKind::Rest: return "rest";
    case SegmentKind::TakeoffRoll: return "takeoff_roll";
    case SegmentKind::Climb: return "climb";
    case SegmentKind::Level: return "level";
    case SegmentKind::Turn: return "turn";
    case SegmentKind::Descent: return "descent";
    case SegmentKind::Flare: return "flare";
    case SegmentKind::Touchdown: return "touchdown";
    case SegmentKind::Rollout: return "rollout";
  }
  return "?";
}

void TrajectorySpec::validate() const {
  if (!(imu_rate_hz >= 1.0 && imu_rate_hz <= 2000.0)) fail("imu.rate_hz", imu_rate_hz, "range [1, 2000] Hz");
  if (segments.empty()) throw std::invalid_argument("key 'trajectory.segments': at least one segment is required");
  if (!(initial_speed_mps >= 0.0 && initial_speed_mps <= 350.0))
    fail("trajectory.initial.speed_mps", initial_speed_mps, "range [0, 350] m/s");
  if (!(std::abs(initial_path_rad) <= 20.0 * geometry::kDegToRad))
    fail("trajectory.initial.path_deg", initial_path_rad * kRadToDeg, "range [-20, 20] deg");
  if (anchor == Anchor::Start) {
    if (!(std::abs(start.lat_rad) <= 89.0 * geometry::kDegToRad))
      fail("trajectory.start.lat_deg", start.lat_rad * kRadToDeg, "range [-89, 89] deg");
    if (!(start.h_m > -500.0 && start.h_m < 20000.0))
      fail("trajectory.start.h_m", start.h_m, "range (-500, 20000) m");
  } else {
    if (anchor == Anchor::Runways) {
      if (solve_segments.size() != 3)
        throw std::invalid_argument("key 'trajectory.solve_segments': anchor 'runways' needs three segment indices");
      for (int index : solve_segments) {
        if (index < 0 || index >= static_cast<int>(segments.size()))
          fail("trajectory.solve_segments", index, "segment indices in [0, " + std::to_string(segments.size()) + ")");
        const SegmentSpec& seg = segments[static_cast<std::size_t>(index)];
        if (!seg.duration_s || seg.kind == SegmentKind::Turn)
          fail("trajectory.solve_segments", index, "indices of non-turn segments with a duration_s");
      }
    }
    if (!(runway.width_m > 0.0)) fail("runway.width_m", runway.width_m, "a width > 0 m");
    if (!(touchdown_distance_m >= 0.0 && touchdown_distance_m < 3000.0))
      fail("trajectory.touchdown_distance_m", touchdown_distance_m, "range [0, 3000) m");
    const auto n_touchdown = std::count_if(segments.begin(), segments.end(),
                                           [](const SegmentSpec& s) { return s.kind == SegmentKind::Touchdown; });
    if (n_touchdown != 1)
      throw std::invalid_argument(
          "key 'trajectory.segments': anchor 'touchdown' needs exactly one segment of kind 'touchdown'");
  }
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const SegmentSpec& s = segments[i];
    if (s.duration_s && !(*s.duration_s > 0.0 && *s.duration_s <= 86400.0))
      fail(segmentKey(i, "duration_s"), *s.duration_s, "range (0, 86400] s");
    if (s.kind == SegmentKind::Turn) {
      if (!s.duration_s && !s.heading_change_rad)
        throw std::invalid_argument("key '" + segmentKey(i, "heading_change_deg") +
                                    "': a turn needs heading_change_deg or duration_s");
      if (!s.bank_rad) throw std::invalid_argument("key '" + segmentKey(i, "bank_deg") + "': a turn needs bank_deg");
    } else if (!s.duration_s) {
      throw std::invalid_argument("key '" + segmentKey(i, "duration_s") + "': required for kind '" +
                                  segmentKindName(s.kind) + "'");
    } else if (s.heading_change_rad) {
      throw std::invalid_argument("key '" + segmentKey(i, "heading_change_deg") + "': only turns change heading");
    }
    if (s.bank_rad && !(std::abs(*s.bank_rad) <= 60.0 * geometry::kDegToRad))
      fail(segmentKey(i, "bank_deg"), *s.bank_rad * kRadToDeg, "range [-60, 60] deg");
    if (s.path_rad && !(std::abs(*s.path_rad) <= 20.0 * geometry::kDegToRad))
      fail(segmentKey(i, "path_deg"), *s.path_rad * kRadToDeg, "range [-20, 20] deg");
    if (s.aoa_rad && !(std::abs(*s.aoa_rad) <= 20.0 * geometry::kDegToRad))
      fail(segmentKey(i, "aoa_deg"), *s.aoa_rad * kRadToDeg, "range [-20, 20] deg");
    if (s.speed_mps && !(*s.speed_mps >= 0.0 && *s.speed_mps <= 350.0))
      fail(segmentKey(i, "speed_mps"), *s.speed_mps, "range [0, 350] m/s");
    if (!(s.transition_s > 0.0 && s.transition_s <= 120.0))
      fail(segmentKey(i, "transition_s"), s.transition_s, "range (0, 120] s");
    if (s.speed_transition_s && !(*s.speed_transition_s > 0.0))
      fail(segmentKey(i, "speed_transition_s"), *s.speed_transition_s, "a value > 0 s");
    const bool ground_kind = s.kind == SegmentKind::Rest || s.kind == SegmentKind::TakeoffRoll ||
                             s.kind == SegmentKind::Rollout;
    if (ground_kind && s.bank_rad && *s.bank_rad != 0.0)
      fail(segmentKey(i, "bank_deg"), *s.bank_rad * kRadToDeg, "0 on the ground");
    if (ground_kind && s.path_rad && *s.path_rad != 0.0)
      fail(segmentKey(i, "path_deg"), *s.path_rad * kRadToDeg, "0 on the ground");
  }
}

void ControlChannel::addTransition(double t0_s, double duration_s, double target) {
  transitions_.push_back({t0_s, t0_s + duration_s, value(t0_s), target});
}

double ControlChannel::value(double t_s) const {
  // Transitions are appended in time order; the last one started is in force.
  auto it = std::upper_bound(transitions_.begin(), transitions_.end(), t_s,
                             [](double t, const Transition& tr) { return t < tr.t0; });
  if (it == transitions_.begin()) return initial_;
  const Transition& tr = *(it - 1);
  if (t_s >= tr.t1) return tr.to;
  return tr.from + (tr.to - tr.from) * blend((t_s - tr.t0) / (tr.t1 - tr.t0));
}

double ControlChannel::rate(double t_s) const {
  auto it = std::upper_bound(transitions_.begin(), transitions_.end(), t_s,
                             [](double t, const Transition& tr) { return t < tr.t0; });
  if (it == transitions_.begin()) return 0.0;
  const Transition& tr = *(it - 1);
  if (t_s >= tr.t1) return 0.0;
  const double span = tr.t1 - tr.t0;
  return (tr.to - tr.from) * blendRate((t_s - tr.t0) / span) / span;
}

Trajectory::Trajectory(const TrajectorySpec& spec) : spec_(spec) {
  spec_.validate();
  buildProfile();
  if (spec_.anchor == Anchor::Start) {
    start_ = spec_.start;
    start_heading_ = spec_.start_heading_rad;
  } else if (spec_.anchor == Anchor::Touchdown) {
    solveAnchor();
  } else {
    solveRunways();
  }
}

void Trajectory::buildProfile() {
  speed_ = ControlChannel(spec_.initial_speed_mps);
  bank_ = ControlChannel(0.0);
  path_ = ControlChannel(spec_.initial_path_rad);
  aoa_ = ControlChannel(spec_.initial_aoa_rad);
  timing_.clear();
  ground_from_s_ = 1e300;
  ground_until_s_ = -1e300;
  double t = 0.0;
  for (std::size_t i = 0; i < spec_.segments.size(); ++i) {
    const SegmentSpec& s = spec_.segments[i];
    const double transition = s.transition_s;
    double duration = s.duration_s.value_or(0.0);
    if (s.kind == SegmentKind::Turn && s.heading_change_rad && !s.duration_s) {
      // Solve the duration so that the integral of g0 tan(bank)/v matches the
      // requested heading change (bisection; the speed profile may vary).
      const double bank = std::copysign(std::abs(*s.bank_rad), *s.heading_change_rad);
      auto heading_change = [&](double trial) {
        ControlChannel speed = speed_, bank_channel = bank_;
        if (s.speed_mps) speed.addTransition(t, s.speed_transition_s.value_or(trial), *s.speed_mps);
        bank_channel.addTransition(t, transition, bank);
        bank_channel.addTransition(t + trial - transition, transition, 0.0);
        const int n = std::max(200, static_cast<int>(trial / 0.05));
        const double h = trial / n;
        double sum = 0.0;
        for (int k = 0; k <= n; ++k) {
          const double tk = t + k * h;
          const double v = std::max(speed.value(tk), kMinTurnSpeed_mps);
          const double w = (k == 0 || k == n) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
          sum += w * earth::kStandardGravity_mps2 * std::tan(bank_channel.value(tk)) / v;
        }
        return sum * h / 3.0;
      };
      double lo = 2.0 * transition, hi = 2.0 * transition + 1.0;
      const double target = std::abs(*s.heading_change_rad);
      if (std::abs(heading_change(lo)) > target) {
        std::ostringstream out;
        out << "key '" << segmentKey(i, "heading_change_deg") << "' = " << *s.heading_change_rad * kRadToDeg
            << ": too small for bank_deg and transition_s (at least "
            << std::abs(heading_change(lo)) * kRadToDeg << " deg)";
        throw std::invalid_argument(out.str());
      }
      while (std::abs(heading_change(hi)) < target) {
        hi *= 2.0;
        if (hi > 86400.0) throw std::invalid_argument("key '" + segmentKey(i, "heading_change_deg") + "': turn never completes");
      }
      for (int iter = 0; iter < 80; ++iter) {
        const double mid = 0.5 * (lo + hi);
        (std::abs(heading_change(mid)) < target ? lo : hi) = mid;
      }
      duration = 0.5 * (lo + hi);
    }
    if (s.kind == SegmentKind::Turn) {
      const double bank = s.heading_change_rad ? std::copysign(std::abs(*s.bank_rad), *s.heading_change_rad)
                                               : *s.bank_rad;
      if (duration < 2.0 * transition)
        fail(segmentKey(i, "duration_s"), duration, "at least twice transition_s for a turn");
      bank_.addTransition(t, transition, bank);
      bank_.addTransition(t + duration - transition, transition, 0.0);
    } else if (s.bank_rad) {
      bank_.addTransition(t, std::min(transition, duration), *s.bank_rad);
    }
    if (s.speed_mps) speed_.addTransition(t, std::min(s.speed_transition_s.value_or(duration), duration), *s.speed_mps);
    if (s.path_rad) path_.addTransition(t, std::min(transition, duration), *s.path_rad);
    if (s.aoa_rad) aoa_.addTransition(t, std::min(transition, duration), *s.aoa_rad);
    if (s.kind == SegmentKind::Touchdown) ground_from_s_ = t + duration;
    if (s.kind == SegmentKind::TakeoffRoll) ground_until_s_ = t + duration;
    timing_.push_back({s.kind, t, t + duration});
    t += duration;
  }
  duration_s_ = t;
}

std::optional<double> Trajectory::touchdownTime_s() const {
  for (const auto& seg : timing_)
    if (seg.kind == SegmentKind::Touchdown) return seg.t_end_s;
  return std::nullopt;
}

int Trajectory::segmentAt(double t_s) const {
  auto it = std::upper_bound(timing_.begin(), timing_.end(), t_s,
                             [](double t, const SegmentTiming& s) { return t < s.t_end_s; });
  if (it == timing_.end()) return static_cast<int>(timing_.size()) - 1;
  return static_cast<int>(it - timing_.begin());
}

Trajectory::Kinematic Trajectory::startKinematic() const {
  return {start_.lat_rad, start_.lon_rad, start_.h_m, start_heading_};
}

Trajectory::Kinematic Trajectory::derivative(double t_s, const Kinematic& y) const {
  const double v = speed_.value(t_s);
  const double gamma = path_.value(t_s);
  const double lat = y[0], h = y[2], yaw = y[3];
  const double vh = v * std::cos(gamma);
  Kinematic dy;
  dy[0] = vh * std::cos(yaw) / (earth::meridianRadius(lat) + h);
  dy[1] = vh * std::sin(yaw) / ((earth::transverseRadius(lat) + h) * std::cos(lat));
  dy[2] = v * std::sin(gamma);
  dy[3] = v > kMinTurnSpeed_mps ? earth::kStandardGravity_mps2 * std::tan(bank_.value(t_s)) / v : 0.0;
  return dy;
}

TrajectoryState Trajectory::evaluate(double t_s, const Kinematic& y) const {
  TrajectoryState s;
  s.t_s = t_s;
  s.position = {y[0], y[1], y[2]};
  const double v = speed_.value(t_s), v_rate = speed_.rate(t_s);
  const double gamma = path_.value(t_s), gamma_rate = path_.rate(t_s);
  const double roll = bank_.value(t_s), roll_rate = bank_.rate(t_s);
  const double pitch = gamma + aoa_.value(t_s), pitch_rate = gamma_rate + aoa_.rate(t_s);
  const double yaw = y[3];
  const double yaw_rate = derivative(t_s, y)[3];
  const double cg = std::cos(gamma), sg = std::sin(gamma), cy = std::cos(yaw), sy = std::sin(yaw);
  const Eigen::Vector3d u(cg * cy, cg * sy, -sg);
  s.v_n = v * u;
  const Eigen::Vector3d du(-sg * gamma_rate * cy - cg * sy * yaw_rate, -sg * gamma_rate * sy + cg * cy * yaw_rate,
                           -cg * gamma_rate);
  const Eigen::Vector3d a_n = v_rate * u + v * du;
  s.euler_rad = {roll, pitch, geometry::wrapPi(yaw)};
  s.C_b2n = geometry::eulerToDcmBodyToLevel(roll, pitch, yaw);
  const Eigen::Matrix3d C_n2b = s.C_b2n.transpose();
  // Euler kinematics: body rate of the body w.r.t. the NED frame.
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
  const Eigen::Vector3d omega_nb_b(roll_rate - yaw_rate * sp, pitch_rate * cr + yaw_rate * sr * cp,
                                   -pitch_rate * sr + yaw_rate * cr * cp);
  const Eigen::Vector3d omega_ie_n = earth::earthRate_n(y[0]);
  const Eigen::Vector3d omega_en_n = earth::transportRate_n(y[0], y[2], s.v_n);
  s.omega_ib_b = omega_nb_b + C_n2b * (omega_ie_n + omega_en_n);
  // Velocity equation in NED: dv/dt = f + g - (2 omega_ie + omega_en) x v.
  s.f_ib_b = C_n2b * (a_n + (2.0 * omega_ie_n + omega_en_n).cross(s.v_n) - earth::gravity_n(y[0], y[2]));
  s.on_ground = t_s >= ground_from_s_ || t_s <= ground_until_s_ ||
                (timing_.front().kind == SegmentKind::Rest && v == 0.0 && spec_.anchor == Anchor::Start);
  s.segment = segmentAt(t_s);
  return s;
}

Trajectory::Kinematic Trajectory::integrate(double t_end_s, double step_s) const {
  Kinematic y = startKinematic();
  const long n = std::max(1L, static_cast<long>(std::ceil(t_end_s / step_s - 1e-9)));
  const double h = t_end_s / static_cast<double>(n);
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * h;
    const Kinematic k1 = derivative(t, y);
    const Kinematic k2 = derivative(t + 0.5 * h, y + 0.5 * h * k1);
    const Kinematic k3 = derivative(t + 0.5 * h, y + 0.5 * h * k2);
    const Kinematic k4 = derivative(t + h, y + h * k3);
    y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return y;
}

TrajectoryState Trajectory::stateAt(double t_s, double step_s) const {
  if (!(t_s >= 0.0 && t_s <= duration_s_ + 1e-9)) throw std::invalid_argument("trajectory: time outside the trajectory");
  if (t_s == 0.0) return evaluate(0.0, startKinematic());
  return evaluate(t_s, integrate(t_s, step_s));
}

earth::Geodetic Trajectory::touchdownTarget() const {
  const geometry::Runway& rw = spec_.runway;
  const earth::Geodetic threshold{rw.threshold_lat_rad, rw.threshold_lon_rad, rw.threshold_h_m};
  const double bearing = rw.true_bearing_rad;
  const Eigen::Vector3d along(std::cos(bearing), std::sin(bearing), 0.0);
  const Eigen::Vector3d right(-std::sin(bearing), std::cos(bearing), 0.0);
  earth::Geodetic target = earth::addNedOffset(threshold, spec_.touchdown_distance_m * along +
                                                               spec_.touchdown_offset_m * right);
  target.h_m = rw.threshold_h_m;  // level runway at threshold height
  return target;
}

void Trajectory::solveRunways() {
  // Start: lined up on the take-off runway. Unknowns: three segment
  // durations; residual: the touchdown point's NED offset from its target.
  // Newton with a finite-difference Jacobian at the first iteration, then
  // Broyden updates (each evaluation is a full integration of the flight).
  const geometry::Runway& to = spec_.takeoff_runway;
  const earth::Geodetic to_threshold{to.threshold_lat_rad, to.threshold_lon_rad, to.threshold_h_m};
  start_ = earth::addNedOffset(
      to_threshold, spec_.takeoff_distance_m *
                        Eigen::Vector3d(std::cos(to.true_bearing_rad), std::sin(to.true_bearing_rad), 0.0));
  start_.h_m = to.threshold_h_m;
  start_heading_ = to.true_bearing_rad;
  const earth::Geodetic target = touchdownTarget();
  constexpr double kStep = 0.05;  // RK4 step of the solver (error far below 1 mm over hours)
  auto duration = [&](int c) -> double& {
    return *spec_.segments[static_cast<std::size_t>(spec_.solve_segments[static_cast<std::size_t>(c)])].duration_s;
  };
  auto residual = [&]() {
    buildProfile();
    const Kinematic end = integrate(*touchdownTime_s(), kStep);
    return std::pair{earth::nedOffset({end[0], end[1], end[2]}, target), end[3]};
  };
  auto [error, end_heading] = residual();
  Eigen::Matrix3d jacobian;  // d(error)/d(durations)
  for (int c = 0; c < 3; ++c) {
    duration(c) += 1.0;
    jacobian.col(c) = residual().first - error;
    duration(c) -= 1.0;
  }
  for (int iter = 0; iter < 30; ++iter) {
    if (error.norm() < 1e-4) {
      buildProfile();
      const double heading_error = geometry::wrapPi(spec_.runway.true_bearing_rad - end_heading);
      if (std::abs(heading_error) > 1e-6)
        throw std::invalid_argument(
            "key 'trajectory.segments': the turns do not bring the heading onto the landing runway (off by " +
            std::to_string(heading_error * kRadToDeg) + " deg)");
      return;
    }
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(jacobian);
    if (lu.rank() < 3)
      throw std::invalid_argument(
          "key 'trajectory.solve_segments': the three segments' velocities do not span 3-D space");
    const Eigen::Vector3d step = -lu.solve(error);
    for (int c = 0; c < 3; ++c) {
      duration(c) += step[c];
      if (!(duration(c) > 1.0))
        throw std::invalid_argument("key 'trajectory.segments." +
                                    std::to_string(spec_.solve_segments[static_cast<std::size_t>(c)]) +
                                    ".duration_s': would have to become negative to join the runways");
    }
    const auto [next_error, next_heading] = residual();
    jacobian += (next_error - error - jacobian * step) * step.transpose() / step.squaredNorm();
    error = next_error;
    end_heading = next_heading;
  }
  throw std::invalid_argument(
      "key 'trajectory.solve_segments': joining the take-off and landing runways by changing these segments' "
      "durations did not converge (accepted: segments whose durations can join them; check the segments)");
}

void Trajectory::solveAnchor() {
  // Target: the touchdown point on the landing runway, at runway height, on
  // the runway's true bearing. The map from start state to touchdown state is
  // nearly a rigid motion, so a fixed-point iteration on heading and position
  // converges in a few steps.
  const double bearing = spec_.runway.true_bearing_rad;
  const earth::Geodetic target = touchdownTarget();
  const double t_touchdown = *touchdownTime_s();
  // Initial guess: fly the trajectory from the target and offset by the result.
  start_ = target;
  start_heading_ = bearing;
  const double step = std::min(0.05, imuPeriod_s());
  for (int iter = 0; iter < 30; ++iter) {
    const Kinematic end = integrate(t_touchdown, step);
    const double heading_error = geometry::wrapPi(bearing - end[3]);
    const Eigen::Vector3d position_error = earth::nedOffset({end[0], end[1], end[2]}, target);
    start_heading_ = geometry::wrapPi(start_heading_ + heading_error);
    start_ = earth::addNedOffset(start_, position_error);
    if (position_error.norm() < 1e-5 && std::abs(heading_error) < 1e-11) return;
  }
  throw std::invalid_argument(
      "key 'trajectory.anchor' = touchdown: the start that makes the segments end on the runway could not be "
      "found (accepted: segments that can be flown to the touchdown point; check the segments' durations, "
      "turns and speeds)");
}

TrajectoryGenerator::TrajectoryGenerator(const Trajectory& trajectory)
    : trajectory_(trajectory), y_(trajectory.startKinematic()) {
  step_count_ = static_cast<long>(std::floor(trajectory.duration_s() / trajectory.imuPeriod_s() + 1e-9));
  state_ = trajectory_.evaluate(0.0, y_);
}

bool TrajectoryGenerator::finished() const { return step_index_ >= step_count_; }

bool TrajectoryGenerator::step() {
  if (finished()) return false;
  const double dt = trajectory_.imuPeriod_s();
  const double h = 0.25 * dt;
  const double t0 = static_cast<double>(step_index_) * dt;
  // Boole's rule on the four RK4 sub-steps: weights 7, 32, 12, 32, 7 (/90 * dt).
  static constexpr double kWeights[5] = {7.0, 32.0, 12.0, 32.0, 7.0};
  Eigen::Vector3d dtheta = kWeights[0] * state_.omega_ib_b;
  Eigen::Vector3d dv = kWeights[0] * state_.f_ib_b;
  for (int sub = 1; sub <= 4; ++sub) {
    const double t = t0 + (sub - 1) * h;
    const Trajectory::Kinematic k1 = trajectory_.derivative(t, y_);
    const Trajectory::Kinematic k2 = trajectory_.derivative(t + 0.5 * h, y_ + 0.5 * h * k1);
    const Trajectory::Kinematic k3 = trajectory_.derivative(t + 0.5 * h, y_ + 0.5 * h * k2);
    const Trajectory::Kinematic k4 = trajectory_.derivative(t + h, y_ + h * k3);
    y_ += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    const TrajectoryState s = trajectory_.evaluate(t + h, y_);
    dtheta += kWeights[sub] * s.omega_ib_b;
    dv += kWeights[sub] * s.f_ib_b;
    if (sub == 4) state_ = s;
  }
  ++step_index_;
  state_.t_s = static_cast<double>(step_index_) * dt;
  increment_ = {state_.t_s, dt, dtheta * (dt / 90.0), dv * (dt / 90.0)};
  return true;
}

TrajectoryState interpolateTruth(const TrajectoryState& a, const TrajectoryState& b, double t_s) {
  if (std::abs(t_s - a.t_s) <= 1e-9) return a;
  if (std::abs(t_s - b.t_s) <= 1e-9) return b;
  const double h = b.t_s - a.t_s;
  const double f = (t_s - a.t_s) / h;
  TrajectoryState s = f < 0.5 ? a : b;
  s.t_s = t_s;
  const double h10 = f * (1.0 - f) * (1.0 - f), h01 = f * f * (3.0 - 2.0 * f), h11 = f * f * (f - 1.0);
  const Eigen::Vector3d d = earth::nedOffset(a.position, b.position);
  s.position = earth::addNedOffset(a.position, h01 * d + h * (h10 * a.v_n + h11 * b.v_n));
  s.v_n = (1.0 - f) * a.v_n + f * b.v_n;
  s.omega_ib_b = (1.0 - f) * a.omega_ib_b + f * b.omega_ib_b;
  s.f_ib_b = (1.0 - f) * a.f_ib_b + f * b.f_ib_b;
  s.C_b2n = Eigen::Quaterniond(a.C_b2n).slerp(f, Eigen::Quaterniond(b.C_b2n)).toRotationMatrix();
  s.euler_rad = geometry::dcmBodyToLevelToEuler(s.C_b2n);
  return s;
}

}  // namespace hybridnav::fusion
