#include "hybridnav/fusion/measurement.hpp"

namespace hybridnav::fusion {

Eigen::VectorXd predictMeasurement(const MeasurementModel& model, const InsState& nav, const Eigen::VectorXd& x,
                                   const StateLayout& layout) {
  return std::visit([&](const auto& m) { return m.predict(nav, x, layout); }, model);
}

Linearization linearizeMeasurement(const MeasurementModel& model, const InsState& nav, const Eigen::VectorXd& x,
                                   const StateLayout& layout) {
  return std::visit([&](const auto& m) { return m.linearize(nav, x, layout); }, model);
}

}  // namespace hybridnav::fusion
