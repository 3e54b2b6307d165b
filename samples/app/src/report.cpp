#include "hybridnav/app/report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>

#include "hybridnav/app/results.hpp"
#include "hybridnav/app/run_checks.hpp"
#include "hybridnav/app/sensor_report.hpp"
#include "hybridnav/fusion/evaluation.hpp"
#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::app {
namespace {

struct Summary {
  std::vector<fusion::WindowStats> windows;
  std::vector<double> final_horizontal_m;
};

Summary summarize(const fusion::Scenario& s, const fusion::Trajectory& trajectory,
                  const std::vector<fusion::RunResult>& runs) {
  Summary out;
  const double t0 = runs.front().truth.front().t_s, t1 = runs.front().truth.back().t_s;
  std::vector<fusion::Window> windows = fusion::standardWindows(trajectory, t0, t1);
  if (const auto video = videoWindow(s, runs, t1)) windows.insert(windows.end() - 1, *video);
  for (const auto& w : windows) {
    auto stats = fusion::windowStats(w, runs, referenceBearing_rad(s));
    if (stats.samples > 0) out.windows.push_back(std::move(stats));
  }
  for (const auto& r : runs)
    out.final_horizontal_m.push_back(fusion::navError(r.nav.back(), r.truth.back()).position_n_m.head<2>().norm());
  return out;
}

std::vector<std::string> sensorNames(const fusion::SensorSet& sensors) {
  std::vector<std::string> names;
  for (const auto& [on, name] : {std::pair{sensors.gnss, "gnss"}, std::pair{sensors.baro, "baro"},
                                 std::pair{sensors.wss, "wss"}, std::pair{sensors.video, "video"}})
    if (on) names.push_back(name);
  return names;
}

std::string sensorList(const fusion::SensorSet& sensors) {
  std::string list;
  for (const auto& n : sensorNames(sensors)) list += (list.empty() ? "" : ", ") + n;
  return list.empty() ? "none (free inertial)" : list;
}

std::string sensorJson(const fusion::SensorSet& sensors) {
  std::string list;
  for (const auto& n : sensorNames(sensors)) list += (list.empty() ? "\"" : ",\"") + n + "\"";
  return "[" + list + "]";
}

/// Independent samples among `count` samples of each run: per run, at least
/// one and at most its count, the count over the series' correlation length.
double effectiveSamples(const std::vector<std::size_t>& count_per_run, double correlation_samples) {
  double n = 0.0;
  for (std::size_t c : count_per_run)
    if (c > 0) n += std::clamp(static_cast<double>(c) / correlation_samples, 1.0, static_cast<double>(c));
  return n;
}

/// Mean NEES over every epoch of every run (9 dof: position, velocity,
/// attitude), and its standard error: the NEES of a run is correlated from
/// epoch to epoch, so its epochs count once per correlation time.
struct Nees {
  double mean = std::nan("");
  double standard_error = std::nan("");
  std::size_t samples = 0;
};
Nees meanNees(const std::vector<fusion::RunResult>& runs) {
  Nees n;
  std::vector<std::vector<double>> series;
  double sum = 0.0, sum2 = 0.0;
  for (const auto& r : runs) {
    auto& x = series.emplace_back();
    for (double v : r.nees)
      if (std::isfinite(v)) x.push_back(v), sum += v, sum2 += v * v, ++n.samples;
  }
  if (n.samples == 0) return n;
  const double count = static_cast<double>(n.samples);
  n.mean = sum / count;
  std::vector<std::size_t> counts;
  for (const auto& x : series) counts.push_back(x.size());
  const double variance = std::max(sum2 / count - n.mean * n.mean, 0.0);
  n.standard_error = std::sqrt(variance / effectiveSamples(counts, correlationSamples(series, n.mean)));
  return n;
}

constexpr std::array<const char*, 9> kRatioKeys = {"north", "east", "height", "vn", "ve", "vd", "roll", "pitch", "yaw"};
constexpr std::array<const char*, 9> kRatioNames = {"north",       "east",        "height",     "velocity N",
                                                    "velocity E", "velocity D", "roll", "pitch", "yaw"};

fusion::SigmaOverRms consistencyRatios(const std::vector<fusion::RunResult>& runs) {
  return fusion::sigmaOverRms(fusion::epochStats(runs), runs.size());
}

/// The coasting figures of a configured GNSS outage: the mean filter sigma
/// and the RMS error across runs (NED position, m) at its start and end and
/// `kRecovery_s` after it, and the share of runs whose three position errors
/// are all within 3 sigma there.
constexpr double kRecovery_s = 20.0;
struct OutagePoint {
  double t_s = std::nan("");
  Eigen::Vector3d sigma_m = Eigen::Vector3d::Constant(std::nan(""));
  Eigen::Vector3d rms_m = Eigen::Vector3d::Constant(std::nan(""));
  double within_3sigma = std::nan("");  ///< share of runs, all of N, E, H
};
struct OutageSummary {
  double start_s = 0.0, duration_s = 0.0;
  std::array<OutagePoint, 3> points;  ///< start, end, end + kRecovery_s
  bool recovered() const { return std::isfinite(points[2].within_3sigma) && points[2].within_3sigma >= 0.98; }
};
std::optional<OutageSummary> outageSummary(const fusion::Scenario& s, const std::vector<fusion::RunResult>& runs) {
  if (!s.gnss.outage_start_s || runs.empty() || runs.front().sigma.empty()) return std::nullopt;
  OutageSummary out;
  out.start_s = *s.gnss.outage_start_s;
  out.duration_s = s.gnss.outage_duration_s;
  const std::array<double, 3> times = {out.start_s, out.start_s + out.duration_s,
                                       out.start_s + out.duration_s + kRecovery_s};
  for (std::size_t p = 0; p < times.size(); ++p) {
    // Nearest output epoch (the same in every run).
    const auto& truth = runs.front().truth;
    std::size_t k = 0;
    for (std::size_t i = 0; i < truth.size(); ++i)
      if (std::abs(truth[i].t_s - times[p]) < std::abs(truth[k].t_s - times[p])) k = i;
    if (std::abs(truth[k].t_s - times[p]) > 0.5) continue;  // past the end of the run
    OutagePoint& point = out.points[p];
    point.t_s = truth[k].t_s;
    point.sigma_m.setZero();
    point.rms_m.setZero();
    std::size_t within = 0, count = 0;
    for (const auto& r : runs) {
      if (k >= r.sigma.size() || k >= r.nav.size()) continue;
      const Eigen::Vector3d e = fusion::navError(r.nav[k], r.truth[k]).position_n_m;
      const Eigen::Vector3d sigma = r.sigma[k].position_n_m;
      point.sigma_m += sigma;
      point.rms_m += e.cwiseAbs2();
      within += (e.cwiseAbs().array() <= 3.0 * sigma.array()).all() ? 1 : 0;
      ++count;
    }
    if (count == 0) continue;
    const double n = static_cast<double>(count);
    point.sigma_m /= n;
    point.rms_m = (point.rms_m / n).cwiseSqrt();
    point.within_3sigma = static_cast<double>(within) / n;
  }
  return out;
}

}  // namespace

double referenceBearing_rad(const fusion::Scenario& s) {
  return s.trajectory.anchor == fusion::Anchor::Start ? s.trajectory.start_heading_rad
                                                      : s.trajectory.runway.true_bearing_rad;
}

namespace {

/// The GNSS epochs of all runs without a usable orbit in gnss.ephemeris; nothing for the nominal orbits.
std::optional<GnssCoverageLoss> coverageLoss(const LoadedScenario& loaded, const std::vector<fusion::RunResult>& runs) {
  if (loaded.ephemerides.empty()) return std::nullopt;
  GnssCoverageLoss total;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const GnssCoverageLoss loss = gnssCoverageLoss(loaded, runs[k], loaded.scenario.seed + k);
    total.epochs += loss.epochs;
    total.epochs_without_orbit += loss.epochs_without_orbit;
    if (loss.first_loss_t_s >= 0.0 && (total.first_loss_t_s < 0.0 || loss.first_loss_t_s < total.first_loss_t_s))
      total.first_loss_t_s = loss.first_loss_t_s;
  }
  return total;
}

}  // namespace

std::string summaryJson(const LoadedScenario& loaded, const fusion::Trajectory& trajectory,
                        const std::vector<fusion::RunResult>& runs, const fusion::SensorSet& sensors, double wall_s) {
  const fusion::Scenario& s = loaded.scenario;
  const Summary summary = summarize(s, trajectory, runs);
  std::ostringstream j;
  j << "{\n  \"runs\": " << runs.size() << ",\n  \"scenario\": \"" << jsonEscape(s.name) << "\",\n  \"seed\": " << s.seed
    << ",\n  \"sensors\": " << sensorJson(sensors) << ",\n  \"imu_class\": \""
    << fusion::imuClassName(s.imu_class) << "\",\n  \"gnss_mode\": \"" << fusion::gnss::gnssModeName(s.gnss.simulator.mode)
    << "\",\n  \"gnss_used\": " << (sensors.gnss ? "true" : "false") << ",\n  \"sim_errors\": " << (s.sim_errors ? "true" : "false") << ",\n  \"windows\": {";
  const auto& required = fusion::requiredAccuracy95();
  bool first_window = true;
  for (const auto& stats : summary.windows) {
    const auto& w = stats.window;
    j << (first_window ? "" : ",") << "\n    \"" << w.name << "\": {\"t_start_s\": " << jsonNumber(w.t_start_s)
      << ", \"t_end_s\": " << jsonNumber(w.t_end_s) << ", \"samples\": " << stats.samples;
    first_window = false;
    for (const auto& [block, m] : {std::pair{"p95", &stats.p95}, std::pair{"rms", &stats.rms}, std::pair{"max", &stats.max}}) {
      j << ",\n      \"" << block << "\": {";
      bool first = true;
      for (const auto& k : fusion::kErrorComponents) {
        j << (first ? "" : ", ") << "\"" << k << "\": " << jsonNumber(m->at(k));
        first = false;
      }
      j << "}";
    }
    j << ",\n      \"required\": {";
    bool first = true;
    for (const auto& [k, v] : required) j << (first ? "" : ", ") << "\"" << k << "\": " << jsonNumber(v), first = false;
    j << "},\n      \"meets\": {";
    first = true;
    for (const auto& [k, v] : required)
      j << (first ? "" : ", ") << "\"" << k << "\": " << (stats.p95.at(k) <= v ? "true" : "false"), first = false;
    j << "}}";
  }
  j << "\n  },\n";
  if (runs.size() == 1) {
    // End-of-run error, and the period of the north position error (Schuler check).
    const fusion::RunResult& result = runs.front();
    const fusion::NavError end = fusion::navError(result.nav.back(), result.truth.back());
    j << "  \"final_error\": {\"t_s\": " << jsonNumber(end.t_s) << ", \"north_m\": " << jsonNumber(end.position_n_m.x())
      << ", \"east_m\": " << jsonNumber(end.position_n_m.y()) << ", \"down_m\": " << jsonNumber(end.position_n_m.z())
      << ", \"horizontal_m\": " << jsonNumber(end.position_n_m.head<2>().norm())
      << ", \"velocity_mps\": " << jsonNumber(end.velocity_n_mps.norm())
      << ", \"roll_deg\": " << jsonNumber(end.euler_rad.x() * geometry::kRadToDeg)
      << ", \"pitch_deg\": " << jsonNumber(end.euler_rad.y() * geometry::kRadToDeg)
      << ", \"yaw_deg\": " << jsonNumber(end.euler_rad.z() * geometry::kRadToDeg) << "},\n";
    std::vector<double> t, north;
    for (std::size_t i = 0; i < result.truth.size(); ++i) {
      t.push_back(result.truth[i].t_s);
      north.push_back(fusion::navError(result.nav[i], result.truth[i]).position_n_m.x());
    }
    const auto period = fusion::oscillationPeriod_s(t, north);
    j << "  \"north_error_period_min\": " << (period ? jsonNumber(*period / 60.0) : "null") << ",\n";
  }
  j << "  \"final_horizontal_m\": {\"median\": " << jsonNumber(fusion::percentile(summary.final_horizontal_m, 50.0))
    << ", \"p95\": " << jsonNumber(fusion::percentile(summary.final_horizontal_m, 95.0)) << "},\n";
  const Nees nees = meanNees(runs);
  j << "  \"consistency\": {\"nees_mean\": " << jsonNumber(nees.mean) << ", \"nees_dof\": " << (nees.samples ? "9" : "null")
    << ", \"nees_samples\": " << nees.samples;
  const fusion::SigmaOverRms ratios = consistencyRatios(runs);
  j << ",\n    \"sigma_over_rms_min\": {\"statistic\": \"min over sliding windows of sqrt(sum sigma^2 / sum rms^2)\", "
    << "\"window_s\": " << jsonNumber(ratios.window_s) << ", \"skip_s\": " << jsonNumber(ratios.skip_s)
    << ", \"limit\": " << jsonNumber(ratios.limit) << ", \"sampling_floor\": " << jsonNumber(ratios.sampling_floor);
  for (const auto& [block, v] : {std::pair{"min", &ratios.min_window}, std::pair{"t_start_s", &ratios.min_window_start_s},
                                 std::pair{"whole_run", &ratios.whole_run}}) {
    j << ",\n      \"" << block << "\": {";
    for (std::size_t i = 0; i < kRatioKeys.size(); ++i)
      j << (i ? ", " : "") << "\"" << kRatioKeys[i] << "\": " << jsonNumber((*v)[static_cast<Eigen::Index>(i)]);
    j << "}";
  }
  j << ",\n      \"meets\": " << (nees.samples ? (ratios.passes() ? "true" : "false") : "null") << "}},\n";
  if (const auto outage = outageSummary(s, runs)) {
    j << "  \"outage\": {\"start_s\": " << jsonNumber(outage->start_s) << ", \"duration_s\": "
      << jsonNumber(outage->duration_s) << ", \"recovery_s\": " << jsonNumber(kRecovery_s);
    for (std::size_t p = 0; p < 3; ++p) {
      const auto& point = outage->points[p];
      j << ",\n    \"" << (p == 0 ? "start" : p == 1 ? "end" : "recovery") << "\": {\"t_s\": " << jsonNumber(point.t_s)
        << ", \"sigma_m\": [" << jsonNumber(point.sigma_m.x()) << ", " << jsonNumber(point.sigma_m.y()) << ", "
        << jsonNumber(point.sigma_m.z()) << "], \"rms_m\": [" << jsonNumber(point.rms_m.x()) << ", "
        << jsonNumber(point.rms_m.y()) << ", " << jsonNumber(point.rms_m.z())
        << "], \"within_3sigma\": " << jsonNumber(point.within_3sigma) << "}";
    }
    j << ",\n    \"recovered\": " << (outage->recovered() ? "true" : "false") << "},\n";
  }
  if (const auto loss = coverageLoss(loaded, runs)) {
    j << "  \"gnss_coverage\": {\"epochs\": " << loss->epochs << ", \"epochs_without_orbit\": " << loss->epochs_without_orbit
      << ", \"first_loss_t_s\": " << (loss->first_loss_t_s >= 0.0 ? jsonNumber(loss->first_loss_t_s) : "null") << "},\n";
  }
  j << sensorStatisticsJson(runs) << ",\n";
  j << "  \"wall_s\": " << jsonNumber(wall_s) << "\n}\n";
  return j.str();
}

namespace {

/// The 1 Hz samples of each run inside a window (the selection of
/// fusion::windowStats), as that run's navigation errors.
std::vector<std::vector<fusion::NavError>> windowErrors(const fusion::Window& w,
                                                        const std::vector<fusion::RunResult>& runs) {
  std::vector<std::vector<fusion::NavError>> out;
  for (const auto& r : runs) {
    auto& errors = out.emplace_back();
    for (std::size_t i = 0; i < r.truth.size() && i < r.nav.size(); ++i) {
      const double t = r.truth[i].t_s;
      if (t < w.t_start_s - 1e-9 || t > w.t_end_s + 1e-9 || std::abs(t - std::round(t)) > 1e-6) continue;
      errors.push_back(fusion::navError(r.nav[i], r.truth[i]));
    }
  }
  return out;
}

/// The signed errors whose magnitude is each component of
/// fusion::errorComponents (the horizontal velocity, a norm, has two).
std::vector<double> signedParts(const fusion::NavError& e, const std::string& key, double bearing_rad) {
  const double c = std::cos(bearing_rad), s = std::sin(bearing_rad);
  if (key == "north_m") return {e.position_n_m.x()};
  if (key == "east_m") return {e.position_n_m.y()};
  if (key == "alt_m") return {e.position_n_m.z()};
  if (key == "hvel_mps") return {e.velocity_n_mps.x(), e.velocity_n_mps.y()};
  if (key == "vvel_mps") return {e.velocity_n_mps.z()};
  if (key == "heading_deg") return {e.euler_rad.z()};
  if (key == "cross_track_m") return {-s * e.position_n_m.x() + c * e.position_n_m.y()};
  return {c * e.position_n_m.x() + s * e.position_n_m.y()};  // along_track_m
}

/// Effective sample counts of one window's statistics: per error component,
/// and the magnitudes themselves per component, sorted.
struct WindowSamples {
  std::map<std::string, double> effective;
  std::map<std::string, std::vector<double>> sorted;
};
WindowSamples windowSamples(const fusion::Window& w, const std::vector<fusion::RunResult>& runs, double bearing_rad) {
  WindowSamples out;
  const auto errors = windowErrors(w, runs);
  std::vector<std::size_t> counts;
  for (const auto& run : errors) counts.push_back(run.size());
  for (const auto& key : fusion::kErrorComponents) {
    std::vector<std::vector<double>> series;  // one per run and signed part
    auto& sorted = out.sorted[key];
    for (const auto& run : errors) {
      std::vector<std::vector<double>> parts;
      for (const auto& e : run) {
        const auto p = signedParts(e, key, bearing_rad);
        parts.resize(p.size());
        for (std::size_t j = 0; j < p.size(); ++j) parts[j].push_back(p[j] * (key == "heading_deg" ? geometry::kRadToDeg : 1.0));
        sorted.push_back(fusion::errorComponents(e, bearing_rad).at(key));
      }
      for (auto& part : parts) series.push_back(std::move(part));
    }
    std::sort(sorted.begin(), sorted.end());
    // About zero, not the mean: a run's bias does not average out within the run.
    out.effective[key] = effectiveSamples(counts, correlationSamples(series, 0.0));
  }
  return out;
}

/// RMS over a window's 1 Hz samples of the filter's one-sigma, per component
/// of the accuracy table (the horizontal velocity's from its north and east sigmas).
std::map<std::string, double> windowSigma(const fusion::Window& w, const fusion::RunResult& r) {
  std::map<std::string, double> sum2;
  std::size_t n = 0;
  for (std::size_t i = 0; i < r.truth.size() && i < r.sigma.size(); ++i) {
    const double t = r.truth[i].t_s;
    if (t < w.t_start_s - 1e-9 || t > w.t_end_s + 1e-9 || std::abs(t - std::round(t)) > 1e-6) continue;
    const auto& s = r.sigma[i];
    sum2["north_m"] += s.position_n_m.x() * s.position_n_m.x();
    sum2["east_m"] += s.position_n_m.y() * s.position_n_m.y();
    sum2["alt_m"] += s.position_n_m.z() * s.position_n_m.z();
    sum2["hvel_mps"] += s.velocity_n_mps.head<2>().squaredNorm();
    sum2["vvel_mps"] += s.velocity_n_mps.z() * s.velocity_n_mps.z();
    sum2["heading_deg"] += std::pow(s.euler_rad.z() * geometry::kRadToDeg, 2);
    ++n;
  }
  for (auto& [k, v] : sum2) v = std::sqrt(v / static_cast<double>(n));
  return sum2;
}

constexpr std::array<const char*, 6> kTable4Names = {"north", "east", "altitude", "horizontal velocity",
                                                     "vertical velocity", "heading"};
constexpr std::array<const char*, 6> kTable4Keys = {"north_m", "east_m", "alt_m", "hvel_mps", "vvel_mps", "heading_deg"};

std::string unitOf(const std::string& key) {
  return key.ends_with("_mps") ? "m/s" : key.ends_with("_deg") ? "deg" : "m";
}

std::string seconds(double t_s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.0f", t_s);
  return text;
}

/// `value` rounded to a multiple of 10^place, without an exponent.
std::string formatAtPlace(double value, int place) {
  if (!std::isfinite(value)) return "n/a";
  char text[64];
  if (place >= 0) {
    const double unit = std::pow(10.0, place);
    std::snprintf(text, sizeof text, "%.0f", std::round(value / unit) * unit);
  } else {
    std::snprintf(text, sizeof text, "%.*f", -place, value);
  }
  return text;
}

/// The coasting table: the mean filter sigma and the RMS error across runs
/// at the outage's start and end and after it, and the share of runs within
/// 3 sigma (one run: its error, and whether it is within 3 sigma).
std::string outageTable(const OutageSummary& outage, std::size_t runs) {
  const bool campaign = runs > 1;
  std::ostringstream md;
  md << "\nGNSS outage (coasting) from " << seconds(outage.start_s) << " s for " << seconds(outage.duration_s)
     << (campaign ? " s: mean filter sigma and RMS error of position across runs, and the share of runs with the "
                    "north, east and height errors all within 3 sigma (a consistent filter: 99 %; pass from 98 %).\n\n"
                  : " s: the filter's sigma and this run's position error.\n\n")
     << "| epoch | t (s) | sigma N / E / H (m) | " << (campaign ? "RMS" : "error") << " N / E / H (m) | within 3 sigma |\n"
     << "|---|---|---|---|---|\n";
  const std::array<std::string, 3> names = {"outage start", "outage end", jsonNumber(kRecovery_s) + " s after the end"};
  // RMS over N runs: relative standard error 1 / sqrt(2 N); one run's error is what it is.
  const double relative_error = 1.0 / std::sqrt(2.0 * static_cast<double>(runs));
  for (std::size_t p = 0; p < 3; ++p) {
    const auto& point = outage.points[p];
    md << "| " << names[p] << " | " << seconds(point.t_s) << " | ";
    for (int i = 0; i < 3; ++i) md << (i ? " / " : "") << formatSignificant(point.sigma_m[i], 2);
    md << " | ";
    for (int i = 0; i < 3; ++i)
      md << (i ? " / " : "")
         << (campaign ? formatMeasured(point.rms_m[i], point.rms_m[i] * relative_error)
                      : formatSignificant(point.rms_m[i], 2));
    md << " | " << (campaign ? formatAtPlace(100.0 * point.within_3sigma, 0) + " %" : point.within_3sigma >= 1.0 ? "yes" : "no")
       << " |\n";
  }
  return md.str();
}

}  // namespace

std::string formatMeasured(double value, double standard_error) {
  if (!(std::isfinite(standard_error) && standard_error > 0.0)) return formatSignificant(value, 3);
  // The Particle Data Group's rule: two significant digits of the uncertainty
  // when its leading digits are 100 to 354, else one; the value to the same place.
  const int exponent = static_cast<int>(std::floor(std::log10(standard_error)));
  const double leading = standard_error / std::pow(10.0, exponent - 2);
  return formatAtPlace(value, exponent - (leading < 355.0 ? 1 : 0));
}

std::string formatSignificant(double value, int digits) {
  if (!std::isfinite(value) || value == 0.0) return formatAtPlace(value, 0);
  return formatAtPlace(value, static_cast<int>(std::floor(std::log10(std::abs(value)))) - digits + 1);
}

double percentileStandardError(const std::vector<double>& sorted, double p, double effective_samples) {
  const std::size_t n = sorted.size();
  if (n < 2 || !(effective_samples > 0.0)) return std::nan("");
  // The rank of the p-th percentile among n_eff independent samples is
  // binomial, sigma sqrt(n_eff q (1 - q)); in ranks of the n stored samples
  // that is n / n_eff times as many. Half the spread of the order statistics
  // one such sigma either side estimates the standard error without assuming
  // a distribution.
  const double q = p / 100.0;
  const double half_ranks = std::sqrt(q * (1.0 - q) / effective_samples) * static_cast<double>(n);
  const double rank = q * static_cast<double>(n - 1);
  auto at = [&](double r) {
    r = std::clamp(r, 0.0, static_cast<double>(n - 1));
    const auto lo = static_cast<std::size_t>(std::floor(r));
    const std::size_t hi = std::min(lo + 1, n - 1);
    return sorted[lo] + (r - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
  };
  return 0.5 * (at(rank + half_ranks) - at(rank - half_ranks));
}

double correlationSamples(const std::vector<std::vector<double>>& series, double mean) {
  // Integrated autocorrelation time, 1 + 2 sum rho_k, pooled over the series,
  // summed until rho first falls below 0.05 (Sokal's windowing, simplified).
  double c0 = 0.0;
  std::size_t longest = 0;
  for (const auto& x : series) {
    for (double v : x) c0 += (v - mean) * (v - mean);
    longest = std::max(longest, x.size());
  }
  if (!(c0 > 0.0)) return 1.0;
  double tau = 1.0;
  for (std::size_t k = 1; k < longest; ++k) {
    double ck = 0.0;
    for (const auto& x : series)
      for (std::size_t i = 0; i + k < x.size(); ++i) ck += (x[i] - mean) * (x[i + k] - mean);
    const double rho = ck / c0;
    if (rho < 0.05) break;
    tau += 2.0 * rho;
  }
  return std::min(tau, static_cast<double>(std::max<std::size_t>(longest, 1)));
}

std::string reportMarkdown(const LoadedScenario& loaded, const fusion::Trajectory& trajectory,
                           const std::vector<fusion::RunResult>& runs, const fusion::SensorSet& sensors,
                           double wall_s, const std::string& command_line) {
  const fusion::Scenario& s = loaded.scenario;
  const Summary summary = summarize(s, trajectory, runs);
  const auto& required = fusion::requiredAccuracy95();
  const bool campaign = runs.size() > 1;
  const double bearing = referenceBearing_rad(s);
  std::vector<WindowSamples> samples;
  for (const auto& stats : summary.windows) samples.push_back(windowSamples(stats.window, runs, bearing));
  // The larger of the distribution-free error and the Gaussian one (for the
  // 95th percentile of |e|, e normal: 0.95 / sqrt(n_eff) of it): the order
  // statistics of a run whose error is mostly a bias spread little, yet its
  // percentile says little of the next run's.
  auto p95Error = [&](std::size_t w, const std::string& key) {
    const double n = samples[w].effective.at(key);
    return std::max(percentileStandardError(samples[w].sorted.at(key), 95.0, n),
                    0.95 / std::sqrt(n) * summary.windows[w].p95.at(key));
  };
  const Nees nees = meanNees(runs);
  const std::optional<fusion::SigmaOverRms> ratios =
      campaign && nees.samples > 0 ? std::optional(consistencyRatios(runs)) : std::nullopt;
  const auto outage = outageSummary(s, runs);

  std::ostringstream md;
  md << "# " << s.name << ": " << runs.size() << (campaign ? " runs" : " run") << "\n\n"
     << "Reproduce: `" << command_line << "`\n\n"
     << "| requirement | measured | verdict |\n|---|---|---|\n";
  // Accuracy: the worst window against thesis Table 4 (95 %, every phase).
  for (std::size_t c = 0; c < kTable4Keys.size(); ++c) {
    const std::string key = kTable4Keys[c];
    std::size_t worst = 0;
    for (std::size_t w = 1; w < summary.windows.size(); ++w)
      if (summary.windows[w].p95.at(key) > summary.windows[worst].p95.at(key)) worst = w;
    if (summary.windows.empty()) break;
    const double v = summary.windows[worst].p95.at(key), se = p95Error(worst, key);
    md << "| 95 % " << kTable4Names[c] << " error <= " << jsonNumber(required.at(key), 3) << " " << unitOf(key)
       << " in every window (thesis Table 4) | " << formatMeasured(v, se) << " +- " << formatMeasured(se, se) << " "
       << unitOf(key) << " (" << summary.windows[worst].window.name << ") | "
       << (v <= required.at(key) ? "pass" : "**fail**") << " |\n";
  }
  if (campaign && nees.samples > 0) {
    const double half = 1.96 * std::sqrt(18.0 / static_cast<double>(runs.size()));
    md << "| mean NEES of position, velocity, attitude in [" << formatSignificant(9.0 - half, 3) << ", "
       << formatSignificant(9.0 + half, 3) << "] (95 % band of a mean of " << runs.size()
       << " chi-square(9) draws) | " << formatMeasured(nees.mean, nees.standard_error) << " | "
       << (std::abs(nees.mean - 9.0) <= half ? "pass" : "**fail**") << " |\n";
  }
  // A ratio of RMS values over N runs: relative standard error 1 / sqrt(2 N).
  const double ratio_error = 1.0 / std::sqrt(2.0 * static_cast<double>(runs.size()));
  if (ratios) {
    Eigen::Index worst = 0;
    for (Eigen::Index i = 1; i < ratios->min_window.size(); ++i)
      if (ratios->min_window[i] < ratios->min_window[worst]) worst = i;
    md << "| mean filter sigma / RMS error >= " << jsonNumber(ratios->limit) << " in every "
       << jsonNumber(ratios->window_s) << " s window | " << formatMeasured(ratios->min_window[worst], ratio_error)
       << " ("
       << kRatioNames[static_cast<std::size_t>(worst)] << ", from " << seconds(ratios->min_window_start_s[worst])
       << " s) | " << (ratios->passes() ? "pass" : "**fail**") << " |\n";
  }
  if (campaign && outage)
    md << "| runs within 3 sigma " << jsonNumber(kRecovery_s) << " s after the GNSS outage >= 98 % | "
       << formatAtPlace(100.0 * outage->points[2].within_3sigma, 0) << " % | "
       << (outage->recovered() ? "pass" : "**fail**") << " |\n";
  md << "\n- IMU class " << fusion::imuClassName(s.imu_class) << ", aiding: " << sensorList(sensors)
     << ", simulated errors " << (s.sim_errors ? "on" : "off") << ", "
     << (campaign ? "seeds " + std::to_string(s.seed) + " to " + std::to_string(s.seed + runs.size() - 1)
                  : "seed " + std::to_string(s.seed))
     << "\n- wall time " << formatSignificant(wall_s, 2) << " s\n";
  if (!runs.empty())
    md << "- GNSS time at t = 0 (gnss.start + the seed's draw): " << describeGpsTime(runs.front().gnss_start, false)
       << (campaign ? " for the first run" : "") << " (to the digit: hybridnav.json, config_used.yaml)" << "\n";
  if (const auto loss = coverageLoss(loaded, runs)) {
    md << "- GNSS orbit coverage (" << s.gnss.ephemeris << "): ";
    if (loss->epochs_without_orbit == 0)
      md << "a usable orbit at every one of the " << loss->epochs << " GNSS epochs\n";
    else
      md << "no usable orbit at " << loss->epochs_without_orbit << " of " << loss->epochs << " GNSS epochs, from t = "
         << jsonNumber(loss->first_loss_t_s) << " s (the file's orbits end during the run; those epochs had no "
         << "GNSS measurement)\n";
  }
  md << "\n"
     << "95th percentile of the absolute error over the 1 Hz samples of "
     << (campaign ? "every run" : "the run") << " (thesis 6.3), against the required accuracy of thesis Table 4 "
     << "(pass when at most the requirement). Each figure is given to the digit its standard error supports "
        "(the spread of the order statistics around it, with the samples counted as independent once per "
        "correlation time of the error"
     << (campaign ? "" : "; a single run's figures say little of the next run's") << ").\n\n";
  md << "| window | samples | north (m) | east (m) | altitude (m) | horizontal velocity (m/s) | vertical velocity (m/s) "
        "| heading (deg) | cross-track (m) | along-track (m) |\n|---|---|---|---|---|---|---|---|---|---|\n";
  md << "| required |";
  for (const auto& k : fusion::kErrorComponents)
    md << " | " << (required.count(k) ? jsonNumber(required.at(k), 3) : "");
  md << " |\n";
  for (std::size_t w = 0; w < summary.windows.size(); ++w) {
    const auto& stats = summary.windows[w];
    md << "| " << stats.window.name << " (" << seconds(stats.window.t_start_s) << "-" << seconds(stats.window.t_end_s)
       << " s) | " << stats.samples;
    for (const auto& k : fusion::kErrorComponents) {
      const double v = stats.p95.at(k);
      const auto req = required.find(k);
      md << " | " << formatMeasured(v, p95Error(w, k))
         << (req == required.end() ? "" : (v <= req->second ? " pass" : " **fail**"));
    }
    md << " |\n";
  }
  if (!campaign) {
    const fusion::RunResult& r = runs.front();
    const fusion::NavError end = fusion::navError(r.nav.back(), r.truth.back());
    const double end_h = end.position_n_m.head<2>().norm();
    md << "\nEnd of the run (t = " << seconds(end.t_s) << " s): horizontal error " << formatSignificant(end_h, 2)
       << " m, altitude error " << formatSignificant(-end.position_n_m.z(), 2) << " m.\n";
    if (nees.samples > 0) {
      md << "\nThe filter's one-sigma against this run's error: RMS error / RMS filter sigma over each window "
            "(a consistent filter's sigma is about the RMS error on average over many runs: `montecarlo` measures "
            "that).\n\n| window | north (m) | east (m) | altitude (m) | horizontal velocity (m/s) | vertical velocity "
            "(m/s) | heading (deg) |\n|---|---|---|---|---|---|---|\n";
      for (std::size_t w = 0; w < summary.windows.size(); ++w) {
        const auto& stats = summary.windows[w];
        const auto sigma = windowSigma(stats.window, r);
        md << "| " << stats.window.name;
        for (const char* k : kTable4Keys) {
          const double rms = stats.rms.at(k), se = rms / std::sqrt(2.0 * samples[w].effective.at(k));
          md << " | " << formatMeasured(rms, se) << " / " << formatSignificant(sigma.at(k), 2);
        }
        md << " |\n";
      }
      md << sensorStatisticsMarkdown(runs) << videoMarkdown(runs);
    } else
      md << "\nNo filter in this run (no gnss, wss or video in --sensors): the requirements are those of a hybrid "
            "solution.\n";
    if (outage) md << outageTable(*outage, runs.size());
    return md.str();
  }
  // A campaign: the final error and the consistency across runs.
  std::vector<double> finals = summary.final_horizontal_m;
  std::sort(finals.begin(), finals.end());
  const double n_runs = static_cast<double>(runs.size());
  md << "\nFinal horizontal error: median "
     << formatMeasured(fusion::percentile(finals, 50.0), percentileStandardError(finals, 50.0, n_runs))
     << " m, 95th percentile "
     << formatMeasured(fusion::percentile(finals, 95.0), percentileStandardError(finals, 95.0, n_runs)) << " m.\n\n";
  if (nees.samples > 0) {
    md << "Filter consistency: mean NEES of position, velocity and attitude "
       << formatMeasured(nees.mean, nees.standard_error)
       << " over " << nees.samples << " epochs of " << runs.size() << " runs (9 expected).\n";
    md << "\nMean filter sigma over the RMS error across runs (never below " << jsonNumber(ratios->limit)
       << "). Statistic: sqrt(sum sigma^2 / sum RMS^2) pooled over sliding " << jsonNumber(ratios->window_s)
       << " s windows, the smallest over the run after the first " << jsonNumber(ratios->skip_s)
       << " s (convergence), and the same over the whole run. Sampling noise: with " << runs.size()
       << " runs one window's RMS has about " << runs.size()
       << " degrees of freedom (the errors of a run are correlated over tens of seconds, so pooling over a window "
          "does not add many), and a filter exactly at the limit gives a window below "
       << formatMeasured(ratios->sampling_floor, 0.01)
       << " 5 % of the time; the smallest of many windows of a consistent filter can fall below the limit.\n\n"
       << "| component | whole run | smallest " << jsonNumber(ratios->window_s) << " s window | window start (s) | |\n"
       << "|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < kRatioNames.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      md << "| " << kRatioNames[i] << " | " << formatMeasured(ratios->whole_run[k], ratio_error) << " | "
         << formatMeasured(ratios->min_window[k], ratio_error) << " | " << seconds(ratios->min_window_start_s[k]) << " | "
         << (ratios->min_window[k] >= ratios->limit ? "pass" : "**fail**") << " |\n";
    }
    if (outage) {
      md << outageTable(*outage, runs.size());
      const auto& a = outage->points[0];
      const auto& b = outage->points[1];
      md << "\nHorizontal sigma grows from " << formatSignificant(a.sigma_m.head<2>().norm(), 3) << " m to "
         << formatSignificant(b.sigma_m.head<2>().norm(), 3) << " m over the outage; recovery "
         << jsonNumber(kRecovery_s) << " s after it: " << (outage->recovered() ? "pass" : "**fail**") << ".\n";
    }
  } else
    md << "No filter in these runs (no gnss, wss or video in --sensors): the requirements are those of a hybrid "
          "solution.\n";
  md << sensorStatisticsMarkdown(runs) << videoMarkdown(runs);
  return md.str();
}

void writeEpochStatsCsv(const std::string& path, const std::vector<fusion::EpochStats>& stats) {
  CsvWriter csv(path,
                "t_s,mean_north_m,mean_east_m,mean_down_m,mean_vn_mps,mean_ve_mps,mean_vd_mps,mean_roll_deg,"
                "mean_pitch_deg,mean_yaw_deg,rms_north_m,rms_east_m,rms_down_m,rms_vn_mps,rms_ve_mps,rms_vd_mps,"
                "rms_roll_deg,rms_pitch_deg,rms_yaw_deg,sigma_n_m,sigma_e_m,sigma_h_m,sigma_vn_mps,sigma_ve_mps,"
                "sigma_vd_mps,sigma_roll_deg,sigma_pitch_deg,sigma_yaw_deg");
  for (const auto& e : stats) {
    std::vector<double> row{e.t_s};
    for (const auto* v : {&e.mean, &e.rms})
      for (int i = 0; i < 9; ++i) row.push_back((*v)[i] * (i >= 6 ? geometry::kRadToDeg : 1.0));
    for (int i = 0; i < 9; ++i) row.push_back(e.sigma[i] * (i >= 6 ? geometry::kRadToDeg : 1.0));  // mean filter sigma
    csv.row(row, 8);
  }
  csv.close();
}

}  // namespace hybridnav::app
