#pragma once
/// \file
/// The per-sensor parts of summary.json and report.md: update outcomes and
/// innovation statistics (NIS) of each measurement source, pooled over the
/// runs, the sources' own metrics, and the window in which video is available.
#include <optional>
#include <string>
#include <vector>

#include "hybridnav/fusion/evaluation.hpp"
#include "hybridnav/fusion/simulation.hpp"

namespace hybridnav::app {

/// Every source's statistics summed over the runs.
fusion::UpdateStatistics pooledStatistics(const std::vector<fusion::RunResult>& runs);

/// Each source's metrics over the runs: counts summed, times (names ending
/// in _t_s) the earliest, per-run draws (survey offset, boresight) as their
/// RMS over the runs.
std::map<std::string, std::map<std::string, double>> pooledSourceMetrics(const std::vector<fusion::RunResult>& runs);

/// `"sensor_updates": {...}, "sources": {...}, "updates": {...}` members of summary.json (no trailing comma).
std::string sensorStatisticsJson(const std::vector<fusion::RunResult>& runs);

/// The report's table of update outcomes and NIS per sensor, and its reading.
std::string sensorStatisticsMarkdown(const std::vector<fusion::RunResult>& runs);

/// The report's video section: frames, detections, tracking, gating and
/// timing of the video source (empty without video).
std::string videoMarkdown(const std::vector<fusion::RunResult>& runs);

/// The part of the run in which the scenario's camera sees a landmark (video
/// may be used): from the first truth sample of the first run at which it
/// sees one of the runway's four threshold corners (video.camera,
/// max_range_m, edge_margin_px; whichever landmarks the sensor measures) to
/// t_end_s, whether or not the runs used video; none for a scenario not
/// landing on a runway.
std::optional<fusion::Window> videoWindow(const fusion::Scenario& scenario, const std::vector<fusion::RunResult>& runs,
                                          double t_end_s);

}  // namespace hybridnav::app
