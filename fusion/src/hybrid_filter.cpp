#include "hybridnav/fusion/hybrid_filter.hpp"

#include <array>
#include <cmath>

#include "hybridnav/fusion/error_state.hpp"
#include "hybridnav/fusion/pseudorange_model.hpp"
#include "hybridnav/fusion/simulation.hpp"
#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::fusion {
namespace {

constexpr double kSpeedOfLight_mps = 299792458.0;

ProcessNoiseConfig processNoise(const Scenario& s, bool baro_loop) {
  ProcessNoiseConfig noise = ProcessNoiseConfig::fromImuSpec(s.imu);
  // The run-to-run bias is a random constant the Gauss-Markov model must
  // also carry: its stationary sigma is the total bias sigma, so P does not
  // shrink below what the bias can be.
  noise.gyro_bias_sigma_radps = std::hypot(s.imu.gyro.bias_repeatability, s.imu.gyro.bias_instability);
  noise.accel_bias_sigma_mps2 = std::hypot(s.imu.accel.bias_repeatability, s.imu.accel.bias_instability);
  noise.scale_misalignment_angle_rad = s.filter_scale_misalignment_angle_rad;
  noise.clock = s.gnss.simulator.clock;
  // Satellite biases: ephemeris/clock, ionosphere and troposphere (thesis
  // 3.2.2: 3600, 1800 and 1800 s) as one Gauss-Markov process of 1800 s;
  // the stationary sigma is set per satellite (update()), this is the default.
  noise.pseudorange_bias_sigma_m = 1.0;
  noise.pseudorange_bias_tau_s = s.gnss.simulator.errors.tropo_tau_s;
  if (baro_loop) {
    noise.baro_noise_sigma_m = s.baro.noise_sigma_m;
    noise.baro_period_s = 1.0 / s.baro.rate_hz;
  }
  return noise;
}

Eigen::MatrixXd initialCovariance(const Scenario& s, const InsState& nav) {
  const earth::Geodetic p = nav.position();
  const double radius = std::sqrt(earth::meridianRadius(p.lat_rad) * earth::transverseRadius(p.lat_rad)) + p.h_m;
  const InitialErrorSpec& init = s.init;
  Eigen::VectorXd sigma(idx::kFixedSize);
  const double horizontal = std::max(init.position_sigma_m.x(), init.position_sigma_m.y());
  seg(sigma, idx::kPosAngle).setConstant(std::max(horizontal, 0.1) / radius);
  sigma[idx::kH] = std::max(init.position_sigma_m.z(), 0.1);
  sigma[idx::kAB] = 1e-4;
  seg(sigma, idx::kVel) = init.velocity_sigma_mps.cwiseMax(0.01);
  seg(sigma, idx::kAtt) = initialAttitudeSigma(s, p.lat_rad).cwiseMax(1e-5);
  seg(sigma, idx::kGyroBias).setConstant(std::hypot(s.imu.gyro.bias_repeatability, s.imu.gyro.bias_instability));
  // The accelerometer scale factor and misalignment (thesis eq. 3.3, Table 5)
  // are not states. Under the ~1 g specific force of flight (f_b ~ -g e_z,
  // bank up to 25 deg on lfbo_approach) they act as random constant biases:
  // scale factor times g on the z axis, misalignment times g on x and y
  // (class A: 113 ug on z instead of 80 ug). P0 carries them; the
  // Gauss-Markov model keeps the bias sigma as its stationary value (over a
  // 400 s approach with tau = 3600 s, P_z relaxes by some 6 %).
  const double accel_bias = std::hypot(s.imu.accel.bias_repeatability, s.imu.accel.bias_instability);
  const double g = earth::kStandardGravity_mps2;
  seg(sigma, idx::kAccelBias) << std::hypot(accel_bias, s.imu.accel.misalignment_rad * g),
      std::hypot(accel_bias, s.imu.accel.misalignment_rad * g), std::hypot(accel_bias, s.imu.accel.scale_factor * g);
  sigma[idx::kCb] = s.gnss.simulator.clock.initial_bias_sigma_s * kSpeedOfLight_mps;
  sigma[idx::kCd] = s.gnss.simulator.clock.initial_drift_sigma * kSpeedOfLight_mps;
  sigma = sigma.cwiseMax(1e-12);
  return sigma.cwiseAbs2().asDiagonal();
}

/// Variance factor (1 + a) / (1 - a) of the white sequence with the zero-frequency
/// power of a sampled first-order Gauss-Markov process of lag-one correlation a.
double correlatedNoiseFactor(double a) { return (1.0 + a) / (1.0 - a); }

FilterConfig filterConfig(const Scenario& s, bool baro_loop) {
  FilterConfig c;
  c.noise = processNoise(s, baro_loop);
  return c;
}

}  // namespace

HybridFilter::HybridFilter(const Scenario& scenario, const InsState& initial, bool baro_loop,
                           std::vector<gnss::KeplerEphemeris> ephemerides)
    : scenario_(scenario),
      closed_loop_(scenario.filter_closed_loop),
      baro_loop_(baro_loop ? std::optional<BaroLoopConfig>(scenario.baro_loop) : std::nullopt),
      filter_(Eigen::VectorXd::Zero(idx::kFixedSize), initialCovariance(scenario, initial),
              filterConfig(scenario, baro_loop)),
      error_model_(scenario.gnss.simulator.mode, scenario.gnss.simulator.errors),
      mp_a_(std::exp(-1.0 / (scenario.gnss.simulator.rate_hz * scenario.gnss.simulator.errors.multipath_tau_s))),
      noise_a_(std::exp(-1.0 / (scenario.gnss.simulator.rate_hz * scenario.gnss.simulator.errors.noise_tau_s))) {
  for (auto& e : ephemerides) ephemerides_[e.id].push_back(std::move(e));
}

ImuIncrement HybridFilter::compensate(const ImuIncrement& measured) const {
  ImuIncrement m = measured;
  m.dtheta_b -= gyro_bias_ * measured.dt_s;
  m.dv_b -= accel_bias_ * measured.dt_s;
  return m;
}

void HybridFilter::propagate(const InsState& nav, const ImuIncrement& used) {
  accumulated_s_ += used.dt_s;
  accumulated_dv_w_ += nav.q_b2w.toRotationMatrix() * used.dv_b;
  accumulated_dv_b_ += used.dv_b;
  accumulated_dtheta_b_ += used.dtheta_b;
  if (accumulated_s_ + 1e-9 < predict_period_s_) return;
  ErrorDynamicsInput input;
  input.nav = closed_loop_ ? nav : removeError(nav, filter_.x());
  // Means over the interval: f_w for F, the body rate for the gyro
  // scale-factor and misalignment noise (the body turns by under a degree in 0.1 s).
  input.f_b_mps2 = accumulated_dv_b_ / accumulated_s_;
  input.f_w_mps2 = accumulated_dv_w_ / accumulated_s_;
  input.omega_ib_b_radps = accumulated_dtheta_b_ / accumulated_s_;
  input.baro_loop = baro_loop_;
  filter_.predict(accumulated_s_, input);
  accumulated_s_ = 0.0;
  accumulated_dv_w_.setZero();
  accumulated_dv_b_.setZero();
  accumulated_dtheta_b_.setZero();
}

void HybridFilter::update(Ins& ins, const gnss::GnssEpoch& epoch) {
  const earth::Geodetic p = estimate(ins.state()).position();
  // Satellites set or lost: drop their states; new ones: add them.
  std::vector<gnss::SatelliteId> lost;
  for (const auto& id : filter_.layout().satellites()) {
    bool seen = false;
    for (const auto& m : epoch.measurements) seen = seen || m.id == id;
    if (!seen) lost.push_back(id);
  }
  for (const auto& id : lost) filter_.removeSatellite(id);
  for (const auto& m : epoch.measurements) {
    const gnss::ErrorSigmas sig = error_model_.sigmas(m.id.system, m.geometry.elevation_rad, p.lat_rad);
    if (!filter_.layout().satelliteIndex(m.id)) {
      const double correlated =
          std::sqrt(sig.sigma.sat_eph_m * sig.sigma.sat_eph_m + sig.sigma.iono_m * sig.sigma.iono_m +
                    sig.sigma.tropo_m * sig.sigma.tropo_m);
      // The satellite's own stationary sigma: a constant 1 m for all would
      // let P of a low satellite (1.6 m iono-free at 5 deg, and 6-13 m of
      // single-frequency ionosphere) decay below what its bias is.
      const double sigma = std::max(correlated, 0.05);
      filter_.addSatellite(m.id, sigma, 0.0, sigma);
    }
    const auto found = ephemerides_.find(m.id);
    if (found == ephemerides_.end()) continue;
    const auto ephemeris = gnss::selectEphemeris(found->second, m.id, epoch.time);
    if (!ephemeris) continue;
    PseudorangeModel model;
    model.ephemeris = *ephemeris;
    model.receive_time = epoch.time;
    model.pseudorange_m = m.pseudorange_m;
    // Multipath and thermal noise are first-order Gauss-Markov with tau = 1 s
    // (thesis 3.2.2.5-6), sampled at the epoch period T: successive errors
    // correlate by a = e^{-T/tau} (0.37 at 1 Hz), which a white R ignores.
    // The filter's bandwidth is far below 1/T, so the noise is replaced by
    // the white sequence of the same low-frequency power: the sum of n
    // samples has variance n sigma^2 sum_k a^|k| = n sigma^2 (1 + a) / (1 - a),
    // x2.16 at 1 Hz. (Treated as white with sigma^2, the mean 9-dof NEES was
    // 12.0 over 50 runs of lfbo_approach, every axis 1.3-1.6 times its 1 dof;
    // this brings it to 9.1, tests/app/long_consistency.cpp.)
    const double multipath2 = sig.sigma.multipath_m * sig.sigma.multipath_m * correlatedNoiseFactor(mp_a_);
    const double noise2 = sig.sigma.noise_m * sig.sigma.noise_m * correlatedNoiseFactor(noise_a_);
    model.sigma_m = std::max(std::sqrt(multipath2 + noise2), 0.1);
    filter_.update(model, ins.state());
  }
  if (closed_loop_) {
    ins.setState(removeError(ins.state(), filter_.x()));
    gyro_bias_ += seg(filter_.x(), idx::kGyroBias);
    accel_bias_ += seg(filter_.x(), idx::kAccelBias);
    filter_.resetErrors(true);
  }
}

InsState HybridFilter::estimate(const InsState& nav) const { return removeError(nav, filter_.x()); }

NavSigma HybridFilter::sigma(const InsState& nav) const {
  const Eigen::MatrixXd& P = filter_.P();
  NavSigma out;
  const double wander = nav.wanderAngle_rad();
  const Eigen::Matrix2d R_w2n = geometry::rotationZ(wander).topLeftCorner<2, 2>();
  // Position: metres are linear in the angles.
  Eigen::Matrix2d J;
  J.col(0) = positionAnglesToMetres_w(nav, Eigen::Vector2d::UnitX());
  J.col(1) = positionAnglesToMetres_w(nav, Eigen::Vector2d::UnitY());
  const Eigen::Matrix2d cov_ne = R_w2n * J * sub(P, idx::kPosAngle, idx::kPosAngle) * J.transpose() * R_w2n.transpose();
  out.position_n_m << std::sqrt(cov_ne(0, 0)), std::sqrt(cov_ne(1, 1)), std::sqrt(P(idx::kH, idx::kH));
  const Eigen::Matrix3d R3 = geometry::rotationZ(wander);
  const Eigen::Matrix3d cov_v = R3 * sub(P, idx::kVel, idx::kVel) * R3.transpose();
  out.velocity_n_mps = cov_v.diagonal().cwiseSqrt();
  // Attitude: roll and pitch errors are the tilt along and across the heading.
  const Eigen::Matrix3d cov_phi_n = R3 * sub(P, idx::kAtt, idx::kAtt) * R3.transpose();
  const double yaw = nav.euler_n().z();
  Eigen::Matrix3d E;
  E << std::cos(yaw), std::sin(yaw), 0.0, -std::sin(yaw), std::cos(yaw), 0.0, 0.0, 0.0, 1.0;
  out.euler_rad = (E * cov_phi_n * E.transpose()).diagonal().cwiseSqrt();
  return out;
}

double HybridFilter::nees(const InsState& nav, const InsState& truth) const { return neesSample(nav, truth).total; }

NeesSample HybridFilter::neesSample(const InsState& nav, const InsState& truth) const {
  const Eigen::VectorXd e_all = errorBetween(estimate(nav), truth);
  // Position angles, height, velocity, attitude: skip the baro compensator.
  constexpr int kDof = 9;
  const std::array<Eigen::Index, kDof> pick = {idx::kPosAngle.start, idx::kPosAngle.start + 1, idx::kH,
                                               idx::kVel.start,      idx::kVel.start + 1,      idx::kVel.start + 2,
                                               idx::kAtt.start,      idx::kAtt.start + 1,      idx::kAtt.start + 2};
  Eigen::Matrix<double, kDof, 1> e;
  Eigen::Matrix<double, kDof, kDof> P;
  for (int i = 0; i < kDof; ++i) {
    e[i] = e_all[pick[static_cast<std::size_t>(i)]];
    for (int j = 0; j < kDof; ++j)
      P(i, j) = filter_.P()(pick[static_cast<std::size_t>(i)], pick[static_cast<std::size_t>(j)]);
  }
  NeesSample out;
  out.total = e.dot(P.ldlt().solve(e));
  for (int b = 0; b < 3; ++b) {
    const Eigen::Vector3d eb = e.segment<3>(3 * b);
    out.block[b] = eb.dot(P.block<3, 3>(3 * b, 3 * b).ldlt().solve(eb));
  }
  out.axis = e.cwiseAbs2().cwiseQuotient(P.diagonal());
  return out;
}

}  // namespace hybridnav::fusion
