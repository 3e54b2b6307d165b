#include "hybridnav/app/report.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "hybridnav/app/results.hpp"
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
  for (const auto& w : fusion::standardWindows(trajectory, t0, t1)) {
    auto stats = fusion::windowStats(w, runs, referenceBearing_rad(s));
    if (stats.samples > 0) out.windows.push_back(std::move(stats));
  }
  for (const auto& r : runs)
    out.final_horizontal_m.push_back(fusion::navError(r.nav.back(), r.truth.back()).position_n_m.head<2>().norm());
  return out;
}

std::string sensorList(const fusion::SensorSet& sensors) {
  std::string list = std::string(sensors.gnss ? "gnss " : "") + (sensors.baro ? "baro" : "");
  return list.empty() ? "none (free inertial)" : list;
}

std::string sensorJson(const fusion::SensorSet& sensors) {
  std::string list;
  if (sensors.gnss) list += "\"gnss\"";
  if (sensors.baro) list += std::string(list.empty() ? "" : ",") + "\"baro\"";
  return "[" + list + "]";
}

/// Mean NEES over every epoch of every run (9 dof: position, velocity, attitude).
struct Nees {
  double mean = std::nan("");
  std::size_t samples = 0;
};
Nees meanNees(const std::vector<fusion::RunResult>& runs) {
  Nees n;
  double sum = 0.0;
  for (const auto& r : runs)
    for (double v : r.nees)
      if (std::isfinite(v)) sum += v, ++n.samples;
  if (n.samples > 0) n.mean = sum / static_cast<double>(n.samples);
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
  std::uint64_t accepted = 0, gated = 0, invalid = 0;
  for (const auto& r : runs) accepted += r.updates.accepted, gated += r.updates.rejected_gate, invalid += r.updates.rejected_invalid + r.updates.rejected_singular;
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
  j << "  \"updates\": {\"accepted\": " << accepted << ", \"rejected_gate\": " << gated << ", \"rejected_invalid\": " << invalid << "},\n";
  j << "  \"wall_s\": " << jsonNumber(wall_s) << "\n}\n";
  return j.str();
}

std::string reportMarkdown(const LoadedScenario& loaded, const fusion::Trajectory& trajectory,
                           const std::vector<fusion::RunResult>& runs, const fusion::SensorSet& sensors,
                           double wall_s, const std::string& command_line) {
  const fusion::Scenario& s = loaded.scenario;
  const Summary summary = summarize(s, trajectory, runs);
  const auto& required = fusion::requiredAccuracy95();
  std::ostringstream md;
  md << "# " << s.name << ": " << runs.size() << (runs.size() == 1 ? " run" : " runs") << "\n\n"
     << "Reproduce: `" << command_line << "`\n\n"
     << "- IMU class " << fusion::imuClassName(s.imu_class) << ", aiding: " << sensorList(sensors)
     << ", simulated errors " << (s.sim_errors ? "on" : "off") << ", seeds " << s.seed << " to "
     << s.seed + runs.size() - 1 << "\n"
     << "- wall time " << jsonNumber(wall_s) << " s\n\n"
     << "95th percentile of the absolute error over the 1 Hz samples of every run (thesis 6.3), against the "
        "required accuracy of thesis Table 4 (pass when at most the requirement).\n\n";
  char cell[96];
  md << "| window | samples | north (m) | east (m) | altitude (m) | horizontal velocity (m/s) | vertical velocity (m/s) "
        "| heading (deg) | cross-track (m) | along-track (m) |\n|---|---|---|---|---|---|---|---|---|---|\n";
  md << "| required | | 130 | 130 | 45 | 0.5 | 0.15 | 0.4 | | |\n";
  for (const auto& stats : summary.windows) {
    md << "| " << stats.window.name << " (" << jsonNumber(stats.window.t_start_s) << "-"
       << jsonNumber(stats.window.t_end_s) << " s) | " << stats.samples;
    for (const auto& k : fusion::kErrorComponents) {
      const double v = stats.p95.at(k);
      const auto req = required.find(k);
      const char* mark = req == required.end() ? "" : (v <= req->second ? " pass" : " **fail**");
      std::snprintf(cell, sizeof cell, " | %.3g%s", v, mark);
      md << cell;
    }
    md << " |\n";
  }
  md << "\nFinal horizontal error: median " << jsonNumber(fusion::percentile(summary.final_horizontal_m, 50.0))
     << " m, 95th percentile " << jsonNumber(fusion::percentile(summary.final_horizontal_m, 95.0)) << " m.\n\n"
     ;
  const Nees nees = meanNees(runs);
  if (nees.samples > 0) {
    md << "Filter consistency: mean NEES of position, velocity and attitude " << jsonNumber(nees.mean)
       << " over " << nees.samples << " epochs (9 expected).\n";
    const fusion::SigmaOverRms ratios = consistencyRatios(runs);
    md << "\nMean filter sigma over the RMS error across runs (issue 3: never below " << jsonNumber(ratios.limit)
       << "). Statistic: sqrt(sum sigma^2 / sum RMS^2) pooled over sliding " << jsonNumber(ratios.window_s)
       << " s windows, the smallest over the run after the first " << jsonNumber(ratios.skip_s)
       << " s (convergence), and the same over the whole run. Sampling noise: with " << runs.size()
       << " runs one window's RMS has about " << runs.size()
       << " degrees of freedom (the errors of a run are correlated over tens of seconds, so pooling over a window "
          "does not add many), and a filter exactly at the limit gives a window below "
       << jsonNumber(std::round(ratios.sampling_floor * 1000.0) / 1000.0)
       << " 5 % of the time; the smallest of many windows of a consistent filter can fall below the limit.\n\n"
       << "| component | whole run | smallest " << jsonNumber(ratios.window_s) << " s window | window start (s) | |\n"
       << "|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < kRatioNames.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      std::snprintf(cell, sizeof cell, "| %s | %.3f | %.3f | %.1f | %s |\n", kRatioNames[i], ratios.whole_run[k],
                    ratios.min_window[k], ratios.min_window_start_s[k],
                    ratios.min_window[k] >= ratios.limit ? "pass" : "**fail**");
      md << cell;
    }
    if (const auto outage = outageSummary(s, runs)) {
      md << "\nGNSS outage (coasting) from " << jsonNumber(outage->start_s) << " s for " << jsonNumber(outage->duration_s)
         << " s: mean filter sigma and RMS error of position across runs, and the share of runs with the north, east "
            "and height errors all within 3 sigma (a consistent filter: 99 %; pass from 98 %).\n\n"
         << "| epoch | t (s) | sigma N / E / H (m) | RMS N / E / H (m) | within 3 sigma |\n|---|---|---|---|---|\n";
      const std::array<std::string, 3> names = {"outage start", "outage end",
                                                jsonNumber(kRecovery_s) + " s after the end"};
      for (std::size_t p = 0; p < 3; ++p) {
        const auto& point = outage->points[p];
        char line[256];
        std::snprintf(line, sizeof line, "| %s | %.1f | %.2f / %.2f / %.2f | %.2f / %.2f / %.2f | %.0f %% |\n",
                      names[p].c_str(), point.t_s, point.sigma_m.x(), point.sigma_m.y(), point.sigma_m.z(),
                      point.rms_m.x(), point.rms_m.y(), point.rms_m.z(), 100.0 * point.within_3sigma);
        md << line;
      }
      const auto& a = outage->points[0];
      const auto& b = outage->points[1];
      md << "\nHorizontal sigma grows from " << jsonNumber(std::round(a.sigma_m.head<2>().norm() * 100.0) / 100.0)
         << " m to " << jsonNumber(std::round(b.sigma_m.head<2>().norm() * 100.0) / 100.0)
         << " m over the outage; recovery " << jsonNumber(kRecovery_s) << " s after it: "
         << (outage->recovered() ? "pass" : "**fail**") << ".\n";
    }
  } else
    md << "No filter in this run (no gnss in --sensors): the requirements are those of a hybrid solution.\n";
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
