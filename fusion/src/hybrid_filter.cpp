#include "hybridnav/fusion/hybrid_filter.hpp"

#include <array>
#include <cmath>

#include "hybridnav/fusion/error_state.hpp"
#include "hybridnav/fusion/simulation.hpp"
#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::fusion {
namespace {

ProcessNoiseConfig processNoise(const Scenario& s, bool baro_loop) {
  ProcessNoiseConfig noise = ProcessNoiseConfig::fromImuSpec(s.imu);
  // The run-to-run bias is a random constant the Gauss-Markov model must
  // also carry: its stationary sigma is the total bias sigma, so P does not
  // shrink below what the bias can be.
  noise.gyro_bias_sigma_radps = std::hypot(s.imu.gyro.bias_repeatability, s.imu.gyro.bias_instability);
  noise.accel_bias_sigma_mps2 = std::hypot(s.imu.accel.bias_repeatability, s.imu.accel.bias_instability);
  noise.scale_misalignment_angle_rad = s.filter_scale_misalignment_angle_rad;
  noise.clock = s.gnss.simulator.clock;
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
  sigma[idx::kCb] = s.gnss.simulator.clock.initial_bias_sigma_s * gnss::kSpeedOfLight_mps;
  sigma[idx::kCd] = s.gnss.simulator.clock.initial_drift_sigma * gnss::kSpeedOfLight_mps;
  sigma = sigma.cwiseMax(1e-12);
  return sigma.cwiseAbs2().asDiagonal();
}

}  // namespace

FilterSetup filterSetup(const Scenario& scenario, const InsState& initial, bool baro_loop) {
  FilterSetup setup;
  setup.config.noise = processNoise(scenario, baro_loop);
  setup.config.iterations = scenario.filter_iterations;
  setup.P0 = initialCovariance(scenario, initial);
  setup.closed_loop = scenario.filter_closed_loop;
  if (baro_loop) setup.baro_loop = scenario.baro_loop;
  return setup;
}

HybridFilter::HybridFilter(const FilterSetup& setup, const InsState& initial)
    : closed_loop_(setup.closed_loop),
      baro_loop_(setup.baro_loop),
      filter_(Eigen::VectorXd::Zero(idx::kFixedSize), setup.P0, setup.config, initial.t_s) {}

ImuIncrement HybridFilter::compensate(const ImuIncrement& measured) const {
  ImuIncrement m = measured;
  m.dtheta_b -= gyro_bias_ * measured.dt_s;
  m.dv_b -= accel_bias_ * measured.dt_s;
  return m;
}

void HybridFilter::accumulate(const InsState& nav, const ImuIncrement& used) {
  if (!(used.dt_s > 0.0)) return;
  accumulated_s_ += used.dt_s;
  accumulated_dv_w_ += nav.q_b2w.toRotationMatrix() * used.dv_b;
  accumulated_dv_b_ += used.dv_b;
  accumulated_dtheta_b_ += used.dtheta_b;
  last_rate_b_ = used.dtheta_b / used.dt_s;
}

void HybridFilter::predictTo(double t_s, const InsState& nav) {
  const double dt = t_s - filter_.time_s();
  if (dt <= Filter::kTimeTolerance_s) return;
  ErrorDynamicsInput input;
  input.nav = closed_loop_ ? nav : removeError(nav, filter_.x());
  // Means over the interval: f_w for F, the body rate for the gyro
  // scale-factor and misalignment noise (the body turns by under a degree in 0.1 s).
  if (accumulated_s_ > 0.0) {
    input.f_b_mps2 = accumulated_dv_b_ / accumulated_s_;
    input.f_w_mps2 = accumulated_dv_w_ / accumulated_s_;
    input.omega_ib_b_radps = accumulated_dtheta_b_ / accumulated_s_;
  }
  input.baro_loop = baro_loop_;
  filter_.predict(dt, input);
  accumulated_s_ = 0.0;
  accumulated_dv_w_.setZero();
  accumulated_dv_b_.setZero();
  accumulated_dtheta_b_.setZero();
}

FilterPrior HybridFilter::prior(const InsState& nav) const {
  FilterPrior p;
  p.t_s = filter_.time_s();
  p.estimate = estimate(nav);
  p.P = &filter_.P();
  p.layout = &filter_.layout();
  p.x = &filter_.x();
  p.omega_ib_b_radps = last_rate_b_;
  return p;
}

std::vector<UpdateResult> HybridFilter::apply(const std::string& sensor, const MeasurementBatch& batch,
                                              const InsState& nav, const std::optional<GateConfig>& gate) {
  std::vector<UpdateResult> results;
  results.reserve(batch.measurements.size());
  if (filter_.late(batch.t_s)) {
    // Out of order: nothing of it is applied, block changes included.
    for (std::size_t i = 0; i < batch.measurements.size(); ++i)
      results.push_back(filter_.update(sensor, batch.t_s, Linearization{}, gate));
    return results;
  }
  for (const auto& name : batch.remove_blocks) filter_.removeBlock(name);
  for (const auto& spec : batch.add_blocks)
    if (!filter_.layout().block(spec.name)) filter_.addBlock(spec);
  for (const Measurement& m : batch.measurements) {
    results.push_back(std::visit(
        [&](const auto& model) { return filter_.update(sensor, batch.t_s, model, nav, gate); }, m.model));
    pending_feedback_ = pending_feedback_ || results.back().accepted();
  }
  return results;
}

void HybridFilter::feedback(Ins& ins) {
  if (!closed_loop_ || !pending_feedback_) return;
  ins.setState(removeError(ins.state(), filter_.x()));
  gyro_bias_ += seg(filter_.x(), idx::kGyroBias);
  accel_bias_ += seg(filter_.x(), idx::kAccelBias);
  filter_.resetErrors(true);
  pending_feedback_ = false;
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
