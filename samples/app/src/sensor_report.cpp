#include "hybridnav/app/sensor_report.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "hybridnav/app/results.hpp"
#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/video_source.hpp"

namespace hybridnav::app {

fusion::UpdateStatistics pooledStatistics(const std::vector<fusion::RunResult>& runs) {
  fusion::UpdateStatistics pooled;
  for (const auto& r : runs)
    for (const auto& [sensor, stats] : r.statistics) pooled[sensor].merge(stats);
  return pooled;
}

std::map<std::string, std::map<std::string, double>> pooledSourceMetrics(const std::vector<fusion::RunResult>& runs) {
  std::map<std::string, std::map<std::string, double>> out;
  std::map<std::string, std::map<std::string, std::size_t>> counts;
  for (const auto& r : runs)
    for (const auto& [source, outputs] : r.source_outputs)
      for (const auto& [name, value] : outputs.metrics) {
        double& v = out[source][name];
        std::size_t& n = counts[source][name];
        const bool time = name.size() > 4 && name.compare(name.size() - 4, 4, "_t_s") == 0;
        const bool draw = name.rfind("survey_", 0) == 0 || name.rfind("boresight_", 0) == 0;
        if (time) {
          if (value >= 0.0 && (n == 0 || value < v || v < 0.0)) v = value;
          if (n == 0 && value < 0.0) v = value;
        } else if (draw) {
          v += value * value;
        } else {
          v += value;
        }
        ++n;
      }
  for (auto& [source, metrics] : out)
    for (auto& [name, v] : metrics)
      if (name.rfind("survey_", 0) == 0 || name.rfind("boresight_", 0) == 0)
        v = std::sqrt(v / static_cast<double>(counts[source][name]));
  return out;
}

std::string sensorStatisticsJson(const std::vector<fusion::RunResult>& runs) {
  const fusion::UpdateStatistics pooled = pooledStatistics(runs);
  std::ostringstream j;
  j << "  \"sensor_updates\": {";
  bool first = true;
  std::uint64_t accepted = 0, gated = 0, invalid = 0, late = 0;
  for (const auto& [sensor, s] : pooled) {
    j << (first ? "" : ",") << "\n    \"" << jsonEscape(sensor) << "\": {\"accepted\": " << s.accepted
      << ", \"rejected_gate\": " << s.rejected_gate << ", \"rejected_invalid\": " << s.rejected_invalid + s.rejected_singular
      << ", \"rejected_late\": " << s.rejected_late << ", \"nis_mean_per_dof\": " << jsonNumber(s.meanNisPerDof())
      << ", \"nis_above_95_share\": "
      << jsonNumber(s.accepted ? static_cast<double>(s.nis_above_95) / static_cast<double>(s.accepted) : std::nan(""))
      << "}";
    first = false;
    accepted += s.accepted;
    gated += s.rejected_gate;
    invalid += s.rejected_invalid + s.rejected_singular;
    late += s.rejected_late;
  }
  j << (first ? "" : "\n  ") << "},\n  \"sources\": {";
  first = true;
  for (const auto& [source, metrics] : pooledSourceMetrics(runs)) {
    j << (first ? "" : ",") << "\n    \"" << jsonEscape(source) << "\": {";
    bool first_metric = true;
    for (const auto& [name, v] : metrics) {
      j << (first_metric ? "" : ", ") << "\"" << jsonEscape(name) << "\": " << jsonNumber(v);
      first_metric = false;
    }
    j << "}";
    first = false;
  }
  double loop_s = 0.0;
  for (const auto& r : runs) loop_s += r.filter_wall_s;
  const auto metrics = pooledSourceMetrics(runs);
  auto total_s = [&](const char* name) {
    const auto v = metrics.find("video");
    if (v == metrics.end() || !v->second.count(name)) return std::nan("");
    return v->second.at(name) / 1000.0;
  };
  j << (first ? "" : "\n  ") << "},\n  \"timing\": {\"run_loop_s_per_run\": "
    << jsonNumber(runs.empty() ? std::nan("") : loop_s / static_cast<double>(runs.size()))
    << ", \"render_s\": " << jsonNumber(total_s("render_ms_total"))
    << ", \"detect_s\": " << jsonNumber(total_s("detect_ms_total"))
    << ", \"waiting_for_frames_s\": " << jsonNumber(total_s("wait_ms_total")) << "}";
  j << ",\n  \"updates\": {\"accepted\": " << accepted << ", \"rejected_gate\": " << gated
    << ", \"rejected_invalid\": " << invalid << ", \"rejected_late\": " << late << "}";
  return j.str();
}

std::string sensorStatisticsMarkdown(const std::vector<fusion::RunResult>& runs) {
  const fusion::UpdateStatistics pooled = pooledStatistics(runs);
  if (pooled.empty()) return "";
  std::ostringstream md;
  md << "\n## Updates by sensor\n\n"
     << "Outcome of every measurement update over " << (runs.size() == 1 ? "the run" : "all runs")
     << " (gate: chi-square at the sensor's probability), and the normalised innovation squared (NIS) of the "
        "accepted ones: a consistent filter gives a mean NIS per degree of freedom near 1 and about 5 % of the "
        "updates above the 95 % chi-square quantile of their dof.\n\n"
     << "| sensor | updates | accepted | gated | invalid | late | mean NIS / dof | NIS above 95 % quantile |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& [sensor, s] : pooled) {
    char line[256];
    const double share = s.accepted ? 100.0 * static_cast<double>(s.nis_above_95) / static_cast<double>(s.accepted)
                                    : std::nan("");
    std::snprintf(line, sizeof line, "| %s | %llu | %llu | %llu | %llu | %llu | %.2f | %.1f %% |\n", sensor.c_str(),
                  static_cast<unsigned long long>(s.total()), static_cast<unsigned long long>(s.accepted),
                  static_cast<unsigned long long>(s.rejected_gate),
                  static_cast<unsigned long long>(s.rejected_invalid + s.rejected_singular),
                  static_cast<unsigned long long>(s.rejected_late), s.meanNisPerDof(), share);
    md << line;
  }
  return md.str();
}

std::string videoMarkdown(const std::vector<fusion::RunResult>& runs) {
  const auto pooled = pooledSourceMetrics(runs);
  const auto found = pooled.find("video");
  if (found == pooled.end()) return "";
  const auto& m = found->second;
  auto get = [&](const char* key) {
    const auto it = m.find(key);
    return it == m.end() ? std::nan("") : it->second;
  };
  auto percent = [](double part, double whole) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f %%", whole > 0.0 ? 100.0 * part / whole : std::nan(""));
    return std::string(text);
  };
  auto count = [](double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.0f", v);
    return std::string(text);
  };
  std::ostringstream md;
  const bool images = m.count("frames_rendered") > 0;
  md << "\n## Video\n\n";
  if (!images) {
    md << "Angles simulated from the geometry (`--video geometry`): " << count(get("frames")) << " frames, "
       << count(get("frames_with_landmarks")) << " with a landmark in view, " << count(get("measurements"))
       << " landmark measurements" << (runs.size() > 1 ? " over all runs" : "") << ".\n";
    return md.str();
  }
  const double rendered = get("frames_rendered");
  md << "Frames rendered and the detector run on them (`--video images`)" << (runs.size() > 1 ? ", all runs" : "")
     << ":\n\n| | count | share |\n|---|---|---|\n"
     << "| video epochs | " << count(get("frames")) << " | |\n"
     << "| rendered (a threshold corner in view) | " << count(rendered) << " | " << percent(rendered, get("frames"))
     << " |\n"
     << "| with a detection | " << count(get("frames_with_detection")) << " | "
     << percent(get("frames_with_detection"), rendered) << " of rendered |\n"
     << "| tracked from the filter's prediction | " << count(get("tracked_frames")) << " | "
     << percent(get("tracked_frames"), rendered) << " |\n"
     << "| cold starts | " << count(get("cold_starts")) << " | " << percent(get("cold_starts"), rendered) << " |\n"
     << "| corners visible (truth) | " << count(get("corners_visible")) << " | |\n"
     << "| corners detected | " << count(get("corners_detected")) << " | "
     << percent(get("corners_detected"), get("corners_visible")) << " of visible |\n"
     << "| detected more than 5 px from the truth | " << count(get("detected_over_5px")) << " | "
     << percent(get("detected_over_5px"), get("corners_detected")) << " of detected |\n"
     << "| fused (accepted by the gate) | " << count(get("accepted")) << " | "
     << percent(get("accepted"), get("measurements")) << " of measured |\n"
     << "| gated | " << count(get("gated")) << " | " << percent(get("gated"), get("measurements")) << " |\n"
     << "| fused more than 5 px from the truth | " << count(get("accepted_over_5px")) << " | |\n";
  char line[256];
  std::snprintf(line, sizeof line,
                "\nTime per rendered frame: render %.1f ms (its own thread, ahead of the filter), detect %.1f ms; "
                "the filter waited %.1f ms per frame for the renderer.\n",
                get("render_ms_total") / rendered, get("detect_ms_total") / rendered, get("wait_ms_total") / rendered);
  md << line;
  return md.str();
}

std::optional<fusion::Window> videoWindow(const fusion::Scenario& scenario, const std::vector<fusion::RunResult>& runs,
                                          double t_end_s) {
  if (runs.empty() || scenario.trajectory.anchor == fusion::Anchor::Start) return std::nullopt;
  std::vector<fusion::InsState> truth;
  for (const auto& s : runs.front().truth) truth.push_back(fusion::makeInsState(s.t_s, s.position, s.v_n, s.euler_rad));
  // The runway's four threshold corners whichever landmarks the sensor uses,
  // so that runs with other landmark sets compare on the same samples.
  fusion::VideoSpec geometry = scenario.video;
  geometry.landmarks = fusion::LandmarkSet::Corners;
  const double first = fusion::firstVisibleTime_s(geometry, truth);
  if (!(first >= 0.0) || first >= t_end_s) return std::nullopt;
  return fusion::Window{"video", first, t_end_s};
}

}  // namespace hybridnav::app
