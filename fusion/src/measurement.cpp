#include "hybridnav/fusion/measurement.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace hybridnav::fusion {

std::string csvNumber(double v, int decimals) {
  if (!std::isfinite(v)) return "nan";
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

double EpochClock::next_s() const {
  const double t = t0_ + static_cast<double>(k_) * period_;
  return t <= end_ + 1e-9 ? t : std::numeric_limits<double>::infinity();
}

Eigen::VectorXd predictMeasurement(const MeasurementModel& model, const InsState& nav, const Eigen::VectorXd& x,
                                   const StateLayout& layout) {
  return std::visit([&](const auto& m) { return m.predict(nav, x, layout); }, model);
}

Linearization linearizeMeasurement(const MeasurementModel& model, const InsState& nav, const Eigen::VectorXd& x,
                                   const StateLayout& layout) {
  return std::visit([&](const auto& m) { return m.linearize(nav, x, layout); }, model);
}

}  // namespace hybridnav::fusion
