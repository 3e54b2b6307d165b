#include "hybridnav/app/run_checks.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "hybridnav/app/config.hpp"
#include "hybridnav/fusion/gnss.hpp"

namespace hybridnav::app {
namespace {

template <typename Derived>
bool finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

[[noreturn]] void fail(std::uint64_t seed, double t_s, const std::string& what) {
  std::ostringstream out;
  out.precision(10);
  out << "internal failure: the run with seed " << seed << " produced a non-finite " << what << " at t = " << t_s
      << " s; no result was written (an earlier result folder is kept)";
  throw std::runtime_error(out.str());
}

}  // namespace

void requireFiniteRun(const fusion::RunResult& run, std::uint64_t seed) {
  auto sampleFinite = [](const fusion::NavSample& s) {
    return std::isfinite(s.t_s) && std::isfinite(s.position.lat_rad) && std::isfinite(s.position.lon_rad) &&
           std::isfinite(s.position.h_m) && finite(s.v_n) && finite(s.euler_rad);
  };
  for (const auto& s : run.truth)
    if (!sampleFinite(s)) fail(seed, s.t_s, "truth sample");
  for (const auto& s : run.nav)
    if (!sampleFinite(s)) fail(seed, s.t_s, "navigation estimate (position, velocity or attitude)");
  for (std::size_t i = 0; i < run.sigma.size(); ++i) {
    const fusion::NavSigma& g = run.sigma[i];
    if (!finite(g.position_n_m) || !finite(g.velocity_n_mps) || !finite(g.euler_rad))
      fail(seed, i < run.nav.size() ? run.nav[i].t_s : std::nan(""), "filter one-sigma");
  }
  for (std::size_t i = 0; i < run.nees.size(); ++i)
    if (!std::isfinite(run.nees[i])) fail(seed, i < run.nees_t_s.size() ? run.nees_t_s[i] : std::nan(""), "NEES");
}

GnssCoverageLoss gnssCoverageLoss(const LoadedScenario& loaded, const fusion::RunResult& run, std::uint64_t seed) {
  GnssCoverageLoss loss;
  if (loaded.ephemerides.empty() || run.truth.empty()) return loss;
  const fusion::GnssScenario& g = loaded.scenario.gnss;
  const bool galileo = fusion::gnss::usesGalileo(g.simulator.mode);
  const double t0 = run.truth.front().t_s, t1 = run.truth.back().t_s;
  const double period = 1.0 / g.simulator.rate_hz;
  const long count = static_cast<long>(std::floor((t1 - t0) / period + 1e-9)) + 1;
  for (long k = 0; k < count; ++k) {
    const double t = t0 + static_cast<double>(k) * period;
    ++loss.epochs;
    if (fusion::gnss::usableSatellites(loaded.ephemerides, galileo, run.gnss_start.plus(t)) > 0) continue;
    if (k == 0)
      throw ConfigError(g.ephemeris + ": no usable orbit at the first GNSS epoch of the run with seed " +
                        std::to_string(seed) + ", " + describeGpsTime(run.gnss_start.plus(t)) +
                        ": accepted a gnss.start (and gnss.start_spread_s) at which the file's orbits are usable");
    if (loss.first_loss_t_s < 0.0) loss.first_loss_t_s = t;
    ++loss.epochs_without_orbit;
  }
  return loss;
}

}  // namespace hybridnav::app
