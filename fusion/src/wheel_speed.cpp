#include "hybridnav/fusion/wheel_speed.hpp"

#include <cmath>
#include <stdexcept>

#include "hybridnav/fusion/error_state.hpp"
#include "hybridnav/fusion/validation.hpp"
#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::fusion {

void WheelSpeedSpec::validate() const {
  if (!(count >= 1 && count <= 16)) failKey("wss.count", count, "an integer in [1, 16]");
  requireRange("wss.rate_hz", rate_hz, 0.1, 1000.0, "Hz");
  requireRange("wss.radius_m", radius_m, 0.05, 5.0, "m");
  requireRange("wss.radius_bias_sigma_pct", radius_bias_sigma * 100.0, 0.0, 10.0, "%");
  requireRange("wss.scale_factor_sigma_pct", scale_factor_sigma * 100.0, 0.0, 10.0, "%");
  requireRange("wss.radius_growth_ppm_per_mps", radius_variation_per_mps * 1e6, -5000.0, 5000.0, "ppm per m/s");
  requireRange("wss.noise_sigma_mps", noise_sigma_mps, 0.0, 10.0, "m/s");
  requireRange("wss.dead_zone_mps", dead_zone_mps, 0.0, 100.0, "m/s");
  if (!lever_arms_b.empty() && static_cast<int>(lever_arms_b.size()) != count)
    failKey("wss.lever_arms_m", static_cast<double>(lever_arms_b.size()),
            "one lever arm per sensor (wss.count of them), or none");
  for (const auto& l : lever_arms_b)
    if (!(l.allFinite() && l.cwiseAbs().maxCoeff() <= 100.0))
      failKey("wss.lever_arms_m", l.cwiseAbs().maxCoeff(), "components within +-100 m");
}

std::string wheelScaleBlockName(int wheel) { return "wss." + std::to_string(wheel) + ".scale"; }

namespace {

struct WheelTerms {
  Eigen::Matrix3d C_b2w;
  Eigen::Vector3d v_w;
  double v_x = 0.0;
  double scale = 0.0;
  std::optional<Slice> block;
};

WheelTerms wheelTerms(const WheelSpeedModel& m, const InsState& nav, const Eigen::VectorXd& x,
                      const StateLayout& layout) {
  if (x.size() < idx::kFixedSize) throw std::invalid_argument("WheelSpeedModel: error state too short");
  const InsState estimate = removeError(nav, x);
  WheelTerms t;
  t.C_b2w = estimate.q_b2w.toRotationMatrix();
  t.v_w = estimate.v_w;
  t.v_x = longitudinalSpeed(t.C_b2w.transpose() * t.v_w, m.omega_eb_b_radps, m.lever_arm_b);
  if (!m.scale_block.empty()) t.block = layout.block(m.scale_block);
  if (t.block) t.scale = x[t.block->start];
  return t;
}

}  // namespace

Eigen::VectorXd WheelSpeedModel::predict(const InsState& nav, const Eigen::VectorXd& x,
                                         const StateLayout& layout) const {
  const WheelTerms t = wheelTerms(*this, nav, x, layout);
  return Eigen::VectorXd::Constant(1, (1.0 + t.scale) * t.v_x / (1.0 + radius_variation_per_mps * t.v_x));
}

Linearization WheelSpeedModel::linearize(const InsState& nav, const Eigen::VectorXd& x,
                                         const StateLayout& layout) const {
  const WheelTerms t = wheelTerms(*this, nav, x, layout);
  const double k = radius_variation_per_mps;
  const double grow = 1.0 + k * t.v_x;
  Linearization lin;
  lin.residual = Eigen::VectorXd::Constant(1, speed_mps - (1.0 + t.scale) * t.v_x / grow);
  lin.R = Eigen::MatrixXd::Constant(1, 1, sigma_mps * sigma_mps);
  appendColumns(lin.columns, idx::kVel);
  appendColumns(lin.columns, idx::kAtt);
  if (t.block) lin.columns.push_back(t.block->start);
  lin.H = Eigen::MatrixXd::Zero(1, static_cast<Eigen::Index>(lin.columns.size()));
  const double dh_dvx = (1.0 + t.scale) / (grow * grow);
  const Eigen::RowVector3d e_x_w = t.C_b2w.col(0).transpose();  // e_x^T C_b2w^T
  lin.H.block<1, 3>(0, 0) = -dh_dvx * e_x_w;
  lin.H.block<1, 3>(0, 3) = -dh_dvx * e_x_w * geometry::skew(t.v_w) * geometry::leftJacobian(-Eigen::Vector3d(seg(x, idx::kAtt)));
  if (t.block) lin.H(0, 6) = t.v_x / grow;
  return lin;
}

WheelSpeedSimulator::WheelSpeedSimulator(const WheelSpeedSpec& spec, bool errors_on, std::uint64_t seed)
    : spec_(spec), errors_on_(errors_on), noise_(seed, "wss.noise") {
  spec_.validate();
  RandomStream errors(seed, "wss.errors");
  for (int i = 0; i < spec_.count; ++i) {
    // Drawn even with the errors off, so that switching them does not shift the noise.
    const double eps = spec_.radius_bias_sigma * errors.normal();
    const double sf = spec_.scale_factor_sigma * errors.normal();
    radius_error_.push_back(errors_on_ ? eps : 0.0);
    scale_factor_.push_back(errors_on_ ? sf : 0.0);
  }
}

double WheelSpeedSimulator::scaleSigma() const {
  return std::max(std::hypot(spec_.radius_bias_sigma, spec_.scale_factor_sigma), 1e-6);
}

double WheelSpeedSimulator::scaleError(int wheel) const {
  const auto i = static_cast<std::size_t>(wheel);
  return (1.0 + radius_error_.at(i)) * (1.0 + scale_factor_.at(i)) - 1.0;
}

double WheelSpeedSimulator::measure(int wheel, double v_x_mps) {
  // Thesis eq. B.3 with Omega = v / (R + Delta R), Delta R = R k v (B.4-B.6).
  const double omega = v_x_mps / (spec_.radius_m * (1.0 + spec_.radius_variation_per_mps * v_x_mps));
  const double noise = spec_.noise_sigma_mps * noise_.normal();
  return spec_.radius_m * (1.0 + scaleError(wheel)) * omega + (errors_on_ ? noise : 0.0);
}

}  // namespace hybridnav::fusion
