#include "hybridnav/fusion/corner_error_model.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "hybridnav/fusion/validation.hpp"

namespace hybridnav::fusion {

namespace {

const char* const kPhaseNames[2] = {"air", "ground"};
const char* const kLineNames[2] = {"near", "far"};
const char* const kAxisNames[2] = {"along", "across"};

}  // namespace

std::size_t CornerErrorModel::bin(double range_m) const {
  std::size_t i = 0;
  while (i < range_edges_m.size() && range_m >= range_edges_m[i]) ++i;
  return i;
}

std::array<Eigen::Vector2d, 2> edgeFrame(const Eigen::Vector2d& edge_px) {
  Eigen::Vector2d a = edge_px.normalized();
  if (a.x() < 0.0 || (a.x() == 0.0 && a.y() < 0.0)) a = -a;
  return {a, Eigen::Vector2d(-a.y(), a.x())};
}

Eigen::Matrix2d CornerErrorModel::reported(bool on_ground, int line, double range_m,
                                           const Eigen::Vector2d& along) const {
  const auto& axes = phases[on_ground ? 1 : 0][static_cast<std::size_t>(line)];
  const std::size_t b = bin(range_m);
  const auto [along_axis, across_axis] = edgeFrame(along);
  const double sa = axes[0].reported_px[b], sc = axes[1].reported_px[b];
  return sa * sa * along_axis * along_axis.transpose() + sc * sc * across_axis * across_axis.transpose();
}

void CornerErrorModel::validate() const {
  for (std::size_t i = 0; i < range_edges_m.size(); ++i) {
    const std::string key = "range_edges_m." + std::to_string(i);
    requireRange(key, range_edges_m[i], 0.0, 1e7, "m");
    if (i > 0 && !(range_edges_m[i] > range_edges_m[i - 1])) failKey(key, range_edges_m[i], "ascending edges");
  }
  for (int p = 0; p < 2; ++p)
    for (int l = 0; l < 2; ++l)
      for (int a = 0; a < 2; ++a) {
      const CornerErrorAxis& axis =
          phases[static_cast<std::size_t>(p)][static_cast<std::size_t>(l)][static_cast<std::size_t>(a)];
      const std::string prefix = std::string(kPhaseNames[p]) + "." + kLineNames[l] + "." + kAxisNames[a] + ".";
      struct Field {
        const char* name;
        const std::vector<double>* values;
        double lo, hi;
        const char* unit;
      };
      for (const Field& f : {Field{"sigma_px", &axis.sigma_px, 0.0, 100.0, "px"},
                             Field{"reported_px", &axis.reported_px, 1e-3, 100.0, "px"},
                             Field{"pair_correlation", &axis.pair_correlation, -1.0, 1.0, ""}}) {
        if (f.values->size() != bins())
          failKey(prefix + f.name, static_cast<double>(f.values->size()),
                  std::to_string(bins()) + " values (one per range bin: one more than range_edges_m)");
        for (std::size_t i = 0; i < f.values->size(); ++i)
          requireRange(prefix + f.name + "." + std::to_string(i), (*f.values)[i], f.lo, f.hi, f.unit);
      }
      if (!axis.mean_px.empty() && axis.mean_px.size() != bins())
        failKey(prefix + "mean_px", static_cast<double>(axis.mean_px.size()),
                std::to_string(bins()) + " values (one per range bin), or none");
      for (std::size_t i = 0; i < axis.mean_px.size(); ++i)
        requireRange(prefix + "mean_px." + std::to_string(i), axis.mean_px[i], -100.0, 100.0, "px");
      double total = 0.0;
      for (std::size_t j = 0; j < axis.components.size(); ++j) {
        const std::string key = prefix + "components." + std::to_string(j);
        requireRange(key + ".fraction", axis.components[j].fraction, 0.0, 1.0, "");
        requireRange(key + ".tau_s", axis.components[j].tau_s, 1e-3, 1e6, "s");
        total += axis.components[j].fraction;
      }
      if (total > 1.0 + 1e-9) failKey(prefix + "components (sum of fractions)", total, "at most 1");
    }
}

std::optional<std::array<int, 2>> cornerLineSide(const std::string& name) {
  if (name == "near_left") return std::array<int, 2>{0, 0};
  if (name == "near_right") return std::array<int, 2>{0, 1};
  if (name == "far_left") return std::array<int, 2>{1, 0};
  if (name == "far_right") return std::array<int, 2>{1, 1};
  return std::nullopt;
}

CornerErrorProcess::CornerErrorProcess(CornerErrorModel model, std::uint64_t seed)
    : model_(std::move(model)), rng_(seed, "video.corner_errors") {
  model_.validate();
  for (std::size_t p = 0; p < 2; ++p)
    for (std::size_t l = 0; l < 2; ++l)
      for (std::size_t a = 0; a < 2; ++a)
        for (auto& states : state_[p][l][a]) states.assign(model_.phases[p][l][a].components.size(), 0.0);
}

void CornerErrorProcess::advance(double t_s) {
  const bool first = !t_s_;
  const double dt = first ? 0.0 : t_s - *t_s_;
  if (!first && !(dt >= 0.0)) throw std::invalid_argument("CornerErrorProcess: time went back");
  t_s_ = t_s;
  for (std::size_t p = 0; p < 2; ++p)
    for (std::size_t l = 0; l < 2; ++l)
      for (std::size_t a = 0; a < 2; ++a) {
      const auto& components = model_.phases[p][l][a].components;
      for (std::size_t m = 0; m < 2; ++m) {
        double z = 0.0, correlated = 0.0;
        for (std::size_t j = 0; j < components.size(); ++j) {
          double& x = state_[p][l][a][m][j];
          // Unit variance: stationary at the start, an exact first-order step after.
          const double phi = first ? 0.0 : std::exp(-dt / components[j].tau_s);
          x = phi * x + std::sqrt(1.0 - phi * phi) * rng_.normal();
          z += std::sqrt(components[j].fraction) * x;
          correlated += components[j].fraction;
        }
        z += std::sqrt(std::max(1.0 - correlated, 0.0)) * rng_.normal();
        z_[p][l][a][m] = z;
      }
    }
}

Eigen::Vector2d CornerErrorProcess::error(bool on_ground, int line, int side, double range_m,
                                          const Eigen::Vector2d& along) const {
  if (!t_s_) throw std::logic_error("CornerErrorProcess::error before advance");
  const std::size_t p = on_ground ? 1 : 0;
  const auto l = static_cast<std::size_t>(line);
  const std::size_t b = model_.bin(range_m);
  Eigen::Vector2d e;
  for (std::size_t a = 0; a < 2; ++a) {
    const CornerErrorAxis& axis = model_.phases[p][l][a];
    const double rho = axis.pair_correlation[b];
    const double sign = side == 0 ? 1.0 : -1.0;
    e[static_cast<Eigen::Index>(a)] = axis.sigma_px[b] * (std::sqrt(0.5 * (1.0 + rho)) * z_[p][l][a][0] +
                                                          sign * std::sqrt(0.5 * (1.0 - rho)) * z_[p][l][a][1]);
  }
  const auto [along_axis, across_axis] = edgeFrame(along);
  Eigen::Vector2d out = e[0] * along_axis + e[1] * across_axis;
  const auto& axes = model_.phases[p][l];
  if (!axes[0].mean_px.empty() || !axes[1].mean_px.empty()) {
    // The physical directions: `along` points to the near end from a far
    // corner. With u right and v down, the edge towards the far end turned by
    // +90 degrees points into the runway from its left edge and out of it
    // from its right edge.
    const Eigen::Vector2d to_far = (line == 0 ? 1.0 : -1.0) * along.normalized();
    const Eigen::Vector2d outward = (side == 0 ? -1.0 : 1.0) * Eigen::Vector2d(-to_far.y(), to_far.x());
    if (!axes[0].mean_px.empty()) out += axes[0].mean_px[b] * to_far;
    if (!axes[1].mean_px.empty()) out += axes[1].mean_px[b] * outward;
  }
  return out;
}

}  // namespace hybridnav::fusion
