#include "hybridnav/fusion/pseudorange_model.hpp"

#include <stdexcept>

#include "hybridnav/fusion/earth.hpp"

namespace hybridnav::fusion {

namespace {

void requireFixedSize(const Eigen::VectorXd& x) {
  if (x.size() < idx::kFixedSize) throw std::invalid_argument("PseudorangeModel: error state too short");
}

std::optional<Eigen::Index> biasIndex(const StateLayout& layout, const gnss::SatelliteId& id) {
  const auto block = layout.block(satelliteBlockName(id));
  return block ? std::optional<Eigen::Index>(block->start) : std::nullopt;
}

}  // namespace

std::string satelliteBlockName(const gnss::SatelliteId& id) { return "sat." + id.str(); }

Eigen::VectorXd PseudorangeModel::predict(const InsState& nav, const Eigen::VectorXd& x,
                                          const StateLayout& layout) const {
  requireFixedSize(x);
  const InsState estimate = removeError(nav, x);
  const Eigen::Vector3d r_rx_e = earth::geodeticToEcef(estimate.position());
  const gnss::SatelliteGeometry g = gnss::receiveGeometry(ephemeris, receive_time, r_rx_e);
  const auto bias = biasIndex(layout, ephemeris.id);
  return Eigen::VectorXd::Constant(1, g.range_m + x[idx::kCb] + (bias ? x[*bias] : 0.0));
}

Linearization PseudorangeModel::linearize(const InsState& nav, const Eigen::VectorXd& x,
                                          const StateLayout& layout) const {
  requireFixedSize(x);
  const InsState estimate = removeError(nav, x);
  const Eigen::Vector3d r_rx_e = earth::geodeticToEcef(estimate.position());
  const gnss::SatelliteGeometry g = gnss::receiveGeometry(ephemeris, receive_time, r_rx_e);
  const std::optional<Eigen::Index> bias_index = biasIndex(layout, ephemeris.id);

  Linearization lin;
  lin.residual.resize(1);
  lin.residual[0] = pseudorange_m - (g.range_m + x[idx::kCb] + (bias_index ? x[*bias_index] : 0.0));
  lin.columns = {idx::kPosAngle.start, idx::kPosAngle.start + 1, idx::kH, idx::kCb};
  if (bias_index) lin.columns.push_back(*bias_index);
  lin.H = Eigen::MatrixXd::Zero(1, static_cast<Eigen::Index>(lin.columns.size()));
  const Eigen::Vector3d u_w = estimate.C_w2e.transpose() * g.los_e;
  const Eigen::RowVector2d H_theta =
      Eigen::RowVector2d(u_w.y(), -u_w.x()) * curvature_w(estimate.C_w2e, estimate.h_m).inverse();
  lin.H(0, 0) = H_theta[0];
  lin.H(0, 1) = H_theta[1];
  lin.H(0, 2) = -u_w.z();
  lin.H(0, 3) = 1.0;
  if (bias_index) lin.H(0, 4) = 1.0;
  lin.R = Eigen::MatrixXd::Constant(1, 1, sigma_m * sigma_m);
  return lin;
}

}  // namespace hybridnav::fusion
