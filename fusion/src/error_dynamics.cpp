#include "hybridnav/fusion/error_dynamics.hpp"

#include <cmath>
#include <limits>

#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/fusion/validation.hpp"
#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::fusion {

using geometry::skew;

ProcessNoiseConfig ProcessNoiseConfig::fromImuSpec(const ImuErrorSpec& imu) {
  ProcessNoiseConfig c;
  c.gyro_noise_density = imu.gyro.random_walk;
  c.accel_noise_density = imu.accel.random_walk;
  c.gyro_bias_sigma_radps = imu.gyro.bias_instability;
  c.gyro_bias_tau_s = imu.gyro.correlation_time_s;
  c.accel_bias_sigma_mps2 = imu.accel.bias_instability;
  c.accel_bias_tau_s = imu.accel.correlation_time_s;
  c.gyro_scale_factor = imu.gyro.scale_factor;
  c.gyro_misalignment_rad = imu.gyro.misalignment_rad;
  return c;
}

namespace {

void requireTau(const std::string& key, double tau_s) {
  if (!(tau_s > 0.0)) failKey(key, tau_s, "a correlation time > 0 s (inf: random constant)");
}

// -1/tau and the driving noise density 2 sigma^2 / tau of a first-order
// Gauss-Markov process of stationary sigma (thesis eq. 3.31); a random
// constant for tau = inf.
double gmRate(double tau_s) {
  return std::isinf(tau_s) ? 0.0 : -1.0 / tau_s;
}
double gmDensity(double sigma, double tau_s) {
  return std::isinf(tau_s) ? 0.0 : 2.0 * sigma * sigma / tau_s;
}

struct FrameTerms {
  Eigen::Matrix3d C_b2w;
  Eigen::Vector3d f_w;
  Eigen::Vector3d omega_ie_w;
  Eigen::Vector3d omega_ew_w;
  Eigen::Matrix3d A_v;                                          // d omega_ew / d v_w
  Eigen::Vector3d a_h;                                          // d omega_ew / d h
  double gamma_h = 0.0;                                         // d gamma / d h, 1/s^2
  Eigen::RowVector2d gamma_theta = Eigen::RowVector2d::Zero();  // d gamma / d dtheta, m/s^2/rad
};

FrameTerms frameTerms(const ErrorDynamicsInput& in) {
  const InsState& s = in.nav;
  FrameTerms t;
  t.C_b2w = s.q_b2w.toRotationMatrix();
  t.f_w = in.f_w_mps2 ? *in.f_w_mps2 : Eigen::Vector3d(t.C_b2w * in.f_b_mps2);
  t.omega_ie_w = earth::kEarthRate_radps * s.C_w2e.row(2).transpose();
  t.omega_ew_w = earth::transportRate_w(s.C_w2e, s.h_m, s.v_w);
  // The transport rate is linear in v_w: its columns at unit velocities are
  // the exact partial (thesis C.62).
  for (int j = 0; j < 3; ++j) t.A_v.col(j) = earth::transportRate_w(s.C_w2e, s.h_m, Eigen::Vector3d::Unit(j));
  // omega = -(d x v)/(N+h) - k c (c . (d x v)), k = a e^2 / (W^3 (M+h)(N+h))
  // (earth::transportRate_w): d/dh of 1/(N+h) is -1/(N+h)^2, of k is
  // -k (1/(M+h) + 1/(N+h)) (thesis C.65).
  const Eigen::Vector3d spin_w = s.C_w2e.row(2).transpose();
  const double sin_lat = -spin_w.z();
  const double w2 = 1.0 - earth::kEccentricity2 * sin_lat * sin_lat;
  const double w = std::sqrt(w2);
  const double rn = earth::kSemiMajorAxis_m / w + s.h_m;
  const double rm = earth::kSemiMajorAxis_m * (1.0 - earth::kEccentricity2) / (w2 * w) + s.h_m;
  const double k = earth::kSemiMajorAxis_m * earth::kEccentricity2 / (w2 * w * rm * rn);
  const Eigen::Vector3d c(-spin_w.y(), spin_w.x(), 0.0);
  const Eigen::Vector3d d_cross_v = Eigen::Vector3d::UnitZ().cross(s.v_w);
  t.a_h = d_cross_v / (rn * rn) + k * (1.0 / rm + 1.0 / rn) * c * c.dot(d_cross_v);
  t.a_h.z() = 0.0;
  // Height derivative of earth::normalGravity (same series, NIMA TR8350.2 eq. 4-3).
  const double s2 = sin_lat * sin_lat;
  const double kg =
      (earth::kSemiMinorAxis_m * earth::kGammaPole_mps2) / (earth::kSemiMajorAxis_m * earth::kGammaEquator_mps2) - 1.0;
  const double gamma0 = earth::kGammaEquator_mps2 * (1.0 + kg * s2) / std::sqrt(1.0 - earth::kEccentricity2 * s2);
  const double a = earth::kSemiMajorAxis_m;
  const double m =
      earth::kEarthRate_radps * earth::kEarthRate_radps * a * a * earth::kSemiMinorAxis_m / earth::kGM_m3ps2;
  t.gamma_h =
      gamma0 * (-2.0 / a * (1.0 + earth::kFlattening + m - 2.0 * earth::kFlattening * s2) + 6.0 * s.h_m / (a * a));
  // Latitude gradient of gravity (Somigliana; the height factor, within 3e-3
  // of one below 10 km, is left out). sin(lat) = -C_w2e(2,2), and
  // C_w2e,nav = C_w2e,t exp([dtheta x]) gives d sin(lat) = C(2,1) dtheta_x - C(2,0) dtheta_y.
  const double e2 = earth::kEccentricity2;
  const double root = std::sqrt(1.0 - e2 * s2);
  const double dgamma0_ds2 =
      earth::kGammaEquator_mps2 * (kg / root + (1.0 + kg * s2) * 0.5 * e2 / (root * root * root));
  const double dgamma_dsin = dgamma0_ds2 * 2.0 * sin_lat;
  t.gamma_theta = dgamma_dsin * Eigen::RowVector2d(s.C_w2e(2, 1), -s.C_w2e(2, 0));
  return t;
}

}  // namespace

void ProcessNoiseConfig::validate() const {
  requireNonNegative("filter.gyro_noise_density", gyro_noise_density);
  requireNonNegative("filter.accel_noise_density", accel_noise_density);
  requireNonNegative("filter.gyro_bias_sigma", gyro_bias_sigma_radps);
  requireNonNegative("filter.accel_bias_sigma", accel_bias_sigma_mps2);
  requireNonNegative("filter.baro_noise_sigma_m", baro_noise_sigma_m);
  requireNonNegative("filter.position_angle_noise_density", position_angle_noise_density);
  requireNonNegative("imu.gyro.scale_factor", gyro_scale_factor);
  requireNonNegative("imu.gyro.misalignment", gyro_misalignment_rad);
  if (!(scale_misalignment_angle_rad >= 0.0 && std::isfinite(scale_misalignment_angle_rad)))
    failKey("filter.scale_misalignment_angle_deg", scale_misalignment_angle_rad, "a finite angle >= 0 (0: off)");
  requireTau("filter.gyro_bias_tau_s", gyro_bias_tau_s);
  requireTau("filter.accel_bias_tau_s", accel_bias_tau_s);
  if (!(baro_period_s > 0.0 && std::isfinite(baro_period_s))) failKey("filter.baro_period_s", baro_period_s, "> 0 s");
  clock.validate();
}

Eigen::MatrixXd errorDynamicsMatrix(const ErrorDynamicsInput& input, const ProcessNoiseConfig& noise) {
  const Eigen::Index n = idx::kFixedSize;
  const FrameTerms t = frameTerms(input);
  const Eigen::Vector3d& v = input.nav.v_w;
  const Eigen::Matrix3d v_x = skew(v);
  const Eigen::Vector3d omega_iw = t.omega_ie_w + t.omega_ew_w;
  const Eigen::Vector3d e_z = Eigen::Vector3d::UnitZ();
  // Frame-rate errors per unit dtheta (3x2): delta omega_ie and the rotation of
  // the aligned truth frame (error_state.hpp).
  const Eigen::Matrix<double, 3, 2> d_omega_ie_d_theta = skew(t.omega_ie_w).leftCols<2>();
  const Eigen::Matrix<double, 3, 2> d_omega_ew_d_theta = skew(t.omega_ew_w).leftCols<2>();

  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(n, n);
  // Position angles (thesis eq. 5.17, C.25 and the h term of C.65).
  sub(F, idx::kPosAngle, idx::kVel) = t.A_v.topRows<2>();
  sub(F, idx::kPosAngle, idx::kHeight) = t.a_h.head<2>();
  // Height (thesis eq. 5.18: dh' = -dv_z).
  F(idx::kH, idx::kVz) = -1.0;
  // Velocity (thesis eqs. 5.20, 5.21, C.53, C.56).
  sub(F, idx::kVel, idx::kPosAngle) = v_x * (2.0 * d_omega_ie_d_theta + d_omega_ew_d_theta);
  F.block(idx::kVz, idx::kPosAngle.start, 1, idx::kPosAngle.size) += t.gamma_theta;
  sub(F, idx::kVel, idx::kHeight) = v_x * t.a_h + t.gamma_h * e_z;
  sub(F, idx::kVel, idx::kVel) = v_x * t.A_v - skew(2.0 * t.omega_ie_w + t.omega_ew_w);
  sub(F, idx::kVel, idx::kAtt) = -skew(t.f_w);
  sub(F, idx::kVel, idx::kAccelBias) = t.C_b2w;
  // Attitude (thesis eqs. 5.24, 5.25, C.94-C.97).
  sub(F, idx::kAtt, idx::kPosAngle) = -(d_omega_ie_d_theta + d_omega_ew_d_theta);
  sub(F, idx::kAtt, idx::kHeight) = -t.a_h;
  sub(F, idx::kAtt, idx::kVel) = -t.A_v;
  sub(F, idx::kAtt, idx::kAtt) = -skew(omega_iw);
  sub(F, idx::kAtt, idx::kGyroBias) = t.C_b2w;
  // Baro-inertial loop (thesis eqs. 5.18, 5.19, 5.22, 5.23).
  if (input.baro_loop) {
    F(idx::kH, idx::kH) = -input.baro_loop->k1();
    F(idx::kAB, idx::kH) = input.baro_loop->k3();
    F(idx::kVz, idx::kH) += input.baro_loop->k2();
    F(idx::kVz, idx::kAB) = 1.0;
  }
  // Sensor biases (thesis eq. 5.28), clock (eq. 5.29).
  sub(F, idx::kGyroBias, idx::kGyroBias).diagonal().setConstant(gmRate(noise.gyro_bias_tau_s));
  sub(F, idx::kAccelBias, idx::kAccelBias).diagonal().setConstant(gmRate(noise.accel_bias_tau_s));
  F(idx::kCb, idx::kCd) = 1.0;
  return F;
}

Eigen::MatrixXd continuousProcessNoise(const ErrorDynamicsInput& input, const ProcessNoiseConfig& noise) {
  const Eigen::Index n = idx::kFixedSize;
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n, n);
  // Thesis 5.4.2. White sensor noise enters through C_b2w, which leaves an
  // isotropic density isotropic: C q I C^T = q I.
  sub(Q, idx::kPosAngle, idx::kPosAngle).diagonal().setConstant(std::pow(noise.position_angle_noise_density, 2));
  sub(Q, idx::kVel, idx::kVel).diagonal().setConstant(std::pow(noise.accel_noise_density, 2));
  sub(Q, idx::kAtt, idx::kAtt).diagonal().setConstant(std::pow(noise.gyro_noise_density, 2));
  // Gyro scale factor and misalignment (file comment of error_dynamics.hpp):
  // an anisotropic body density, rotated into w.
  const Eigen::Vector3d omega2 = input.omega_ib_b_radps.cwiseAbs2();
  const double rate = std::sqrt(omega2.sum());
  if (noise.scale_misalignment_angle_rad > 0.0 && rate > 0.0) {
    const double s2 = noise.gyro_scale_factor * noise.gyro_scale_factor;
    const double m2 = noise.gyro_misalignment_rad * noise.gyro_misalignment_rad;
    const Eigen::Vector3d q_b =
        noise.scale_misalignment_angle_rad / rate * (s2 * omega2 + m2 * (Eigen::Vector3d::Constant(omega2.sum()) - omega2));
    const Eigen::Matrix3d C_b2w = input.nav.q_b2w.toRotationMatrix();
    sub(Q, idx::kAtt, idx::kAtt) += C_b2w * q_b.asDiagonal() * C_b2w.transpose();
  }
  sub(Q, idx::kGyroBias, idx::kGyroBias)
      .diagonal()
      .setConstant(gmDensity(noise.gyro_bias_sigma_radps, noise.gyro_bias_tau_s));
  sub(Q, idx::kAccelBias, idx::kAccelBias)
      .diagonal()
      .setConstant(gmDensity(noise.accel_bias_sigma_mps2, noise.accel_bias_tau_s));
  // Clock (gnss::receiverClockProcessNoise's densities, thesis eq. 5.29), in m and m/s.
  const double c2 = gnss::kSpeedOfLight_mps * gnss::kSpeedOfLight_mps;
  Q(idx::kCb, idx::kCb) = 0.5 * noise.clock.h0_s * c2;
  Q(idx::kCd, idx::kCd) = 2.0 * M_PI * M_PI * noise.clock.h_minus2_per_s * c2;
  // Baro altimeter noise drives the loop through its three gains: the loop
  // error is dh - e_baro, so G_baro = (K1, -K3, -K2) on (dh, da_B, dv_z).
  if (input.baro_loop) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    g[idx::kH] = input.baro_loop->k1();
    g[idx::kAB] = -input.baro_loop->k3();
    g[idx::kVz] = -input.baro_loop->k2();
    Q += g * g.transpose() * (noise.baro_noise_sigma_m * noise.baro_noise_sigma_m * noise.baro_period_s);
  }
  return Q;
}

DiscreteModel discretise(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Qc, double dt_s) {
  if (!(dt_s >= 0.0 && std::isfinite(dt_s))) throw std::invalid_argument("discretise: dt must be finite and >= 0");
  const Eigen::Index n = F.rows();
  // Scaling by the fastest decay on the diagonal (a short correlation time):
  // the other couplings of this F are chains (position <- velocity <-
  // attitude <- bias) whose eigenvalues are the Schuler, earth and baro-loop
  // rates, slow against 1/dt, which the series captures exactly to its order.
  const double norm = F.diagonal().cwiseAbs().maxCoeff() * dt_s;
  int doublings = 0;
  while (norm / std::ldexp(1.0, doublings) > 0.25 && doublings < 60) ++doublings;
  const double h = std::ldexp(dt_s, -doublings);
  // Squaring multiplies the series' relative error by 2^doublings: when it
  // scales, the series goes to order 12 (error 2e-18 at |F h| = 1/4).
  const int order = doublings > 0 ? 12 : kDiscretisationOrder;
  // Phi = sum_k (F h)^k / k!, and the Van Loan integral
  // Q_d = int_0^h e^{F s} Q_c e^{F^T s} ds = sum_k M_k h^(k+1) / (k+1)!
  // with M_0 = Q_c, M_(k+1) = F M_k + M_k F^T (the k-th derivative of the
  // integrand at s = 0). Order 4 reaches the chains of four couplings
  // (position <- velocity <- attitude <- gyro bias) within one step.
  DiscreteModel d;
  d.Phi = Eigen::MatrixXd::Identity(n, n);
  d.Qd = Qc * h;
  Eigen::MatrixXd power = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd m = Qc;
  double factor = h;  // h^(k+1) / (k+1)!
  for (int k = 1; k <= order; ++k) {
    power = (power * F * (h / k)).eval();
    d.Phi += power;
    const Eigen::MatrixXd fm = F * m;
    m = fm + fm.transpose();
    factor *= h / (k + 1);
    d.Qd += m * factor;
  }
  // Squaring: over [0, 2h] the noise of the first half is carried by Phi(h).
  for (int k = 0; k < doublings; ++k) {
    d.Qd = (d.Phi * d.Qd * d.Phi.transpose() + d.Qd).eval();
    d.Phi = (d.Phi * d.Phi).eval();
  }
  d.Qd = 0.5 * (d.Qd + d.Qd.transpose()).eval();
  return d;
}

}  // namespace hybridnav::fusion
