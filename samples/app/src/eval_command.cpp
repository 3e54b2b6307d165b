// `hybridnav eval-detector` and `hybridnav tune`.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hybridnav/app/arguments.hpp"
#include "hybridnav/app/camera_loader.hpp"
#include "hybridnav/app/config.hpp"
#include "hybridnav/app/detector_commands.hpp"
#include "hybridnav/app/detector_params.hpp"
#include "hybridnav/app/image_video.hpp"
#include "hybridnav/app/parallel.hpp"
#include "hybridnav/app/photo_labels.hpp"
#include "hybridnav/app/results.hpp"
#include "hybridnav/vision/evaluation.hpp"

#if HYBRIDNAV_HAVE_RENDER
#include "hybridnav/render/plots.hpp"
#endif

namespace hybridnav::app {
namespace {

namespace fs = std::filesystem;
using vision::ErrorStats;
using vision::EvaluationSummary;

// The detector's acceptance figures (docs/detector.md) (report.md pass/fail and the tuning score).
constexpr double kRequiredDetectionRate = 0.95;
constexpr double kRequiredRmsBelow4km_px = 0.7;
constexpr double kRequiredP95Below4km_px = 1.5;
constexpr double kRequiredGrossRate = 0.005;
constexpr double kNeesPerDofLow = 0.5, kNeesPerDofHigh = 2.0;

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}
std::string percent(double v, int decimals = 2) {
  return std::isfinite(v) ? fixed(100.0 * v, decimals) + " %" : "-";
}

std::function<void(double)> progressPrinter(const std::string& label, bool quiet) {
  if (quiet) return {};
  auto last = std::make_shared<int>(-1);
  return [label, last](double fraction) {
    const int decile = static_cast<int>(std::floor(fraction * 10.0 + 1e-9));
    if (decile <= *last) return;
    *last = decile;
    std::fprintf(stderr, "%s: %d%%\n", label.c_str(), 10 * decile);
  };
}

vision::Sequence loadSequenceOrFail(const std::string& dir) {
  try {
    return vision::loadSequence(dir);
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
}

/// The focal length fx (px) of the camera a rendered folder was made with
/// (its camera_used.yaml; 0 when it has none): DetectorParams::focal_px.
double framesFocalPx(const std::string& dir) {
  const fs::path camera = fs::path(dir) / "camera_used.yaml";
  return fs::exists(camera) ? loadCamera(camera.string()).intrinsics.fx : 0.0;
}

vision::DetectorParams paramsOrDefault(const std::string& path) {
  return path.empty() ? vision::DetectorParams{} : loadDetectorParams(path);
}

std::string statsJson(const ErrorStats& s) {
  std::ostringstream o;
  o << "{\"detection_rate\": " << jsonNumber(s.detection_rate) << ", \"rms_px\": " << jsonNumber(s.rms_px)
    << ", \"p95_px\": " << jsonNumber(s.p95_px) << ", \"gross_rate\": " << jsonNumber(s.gross_rate)
    << ", \"max_px\": " << jsonNumber(s.max_px) << ", \"rms_inliers_px\": " << jsonNumber(s.rms_inliers_px)
    << ", \"nees_mean\": " << jsonNumber(s.nees_mean) << ", \"nees_per_dof\": " << jsonNumber(s.nees_per_dof)
    << ", \"nees_per_dof_all\": " << jsonNumber(s.nees_per_dof_all) << ", \"eligible\": " << s.eligible
    << ", \"detected\": " << s.detected << ", \"matched\": " << s.matched
    << ", \"false_positives\": " << s.false_positives << ", \"gross\": " << s.gross << "}";
  return o.str();
}

struct Acceptance {
  bool detection, rms, p95, gross, nees;
  bool detection_approach;  ///< the detection rate while the threshold is ahead (reported, not in all())
  bool all() const { return detection && rms && p95 && gross && nees; }
};

Acceptance acceptance(const EvaluationSummary& s) {
  const ErrorStats& b = s.below_4km;
  return {s.overall.detection_rate >= kRequiredDetectionRate, b.rms_px <= kRequiredRmsBelow4km_px,
          b.p95_px <= kRequiredP95Below4km_px, s.overall.gross_rate <= kRequiredGrossRate,
          s.overall.nees_per_dof >= kNeesPerDofLow && s.overall.nees_per_dof <= kNeesPerDofHigh,
          s.approach.detection_rate >= kRequiredDetectionRate};
}

std::string paramsJson(const vision::DetectorParams& p) {
  std::string out = "{";
  for (const auto& info : vision::parameterTable())
    out += std::string(out.size() > 1 ? ", " : "") + "\"" + info.name + "\": " + jsonNumber(p.*info.member, 10);
  return out + "}";
}

struct RunInfo {
  std::string frames_dir;
  std::string visibility;
  std::string mode = "cold";
  double track_sigma_px = 3.0;
  std::string params_file;  ///< empty: defaults
  vision::DetectorParams params;
  double wall_s = 0.0;
};

/// detector_summary.json: the DESIGN.md keys first, then the extra ones.
std::string summaryJson(const EvaluationSummary& s, const RunInfo& info) {
  std::ostringstream o;
  const ErrorStats& a = s.overall;
  o << "{\"frames\": " << s.frames << ", \"corners_visible\": " << s.corners_visible
    << ", \"detection_rate\": " << jsonNumber(a.detection_rate) << ", \"rms_px\": " << jsonNumber(a.rms_px)
    << ", \"p95_px\": " << jsonNumber(a.p95_px) << ", \"max_px\": " << jsonNumber(a.max_px)
    << ", \"gross_rate\": " << jsonNumber(a.gross_rate) << ",\n \"by_range\": {";
  for (int b = 0; b < 4; ++b)
    o << (b ? ",\n   " : "\n   ") << "\"" << vision::kRangeBinNames[b] << "\": " << statsJson(s.by_range[b]);
  o << "},\n \"beyond_8km\": " << statsJson(s.by_range[4]);
  o << ",\n \"corners_eligible\": " << s.corners_eligible << ", \"nees_mean\": " << jsonNumber(a.nees_mean)
    << ", \"nees_per_dof\": " << jsonNumber(a.nees_per_dof) << ", \"nees_per_dof_all\": " << jsonNumber(a.nees_per_dof_all)
    << ", \"rms_inliers_px\": " << jsonNumber(a.rms_inliers_px) << ", \"false_positives\": " << a.false_positives;
  o << ",\n \"below_4km\": " << statsJson(s.below_4km);
  o << ",\n \"all_visible\": " << statsJson(s.all_visible);
  o << ",\n \"by_phase\": {\"approach\": " << statsJson(s.approach)
    << ",\n   \"past_threshold\": " << statsJson(s.past_threshold) << "}";
  o << ",\n \"by_corner\": {";
  for (int c = 0; c < geometry::kRunwayCornerCount; ++c)
    o << (c ? ",\n   " : "\n   ") << "\"" << geometry::cornerName(static_cast<vision::RunwayCorner>(c))
      << "\": " << statsJson(s.by_corner[c]);
  o << "},\n \"frames_without_runway\": " << s.frames_without_runway
    << ", \"false_detection_frames\": " << s.false_detection_frames
    << ", \"four_corner_frames\": " << s.four_corner_frames << ", \"four_corner_rate\": " << jsonNumber(s.four_corner_rate);
  o << ",\n \"missed_by_reason\": {";
  bool first_reason = true;
  for (const auto& [reason, count] : s.missed_by_reason) {
    o << (first_reason ? "" : ", ") << "\"" << jsonEscape(reason) << "\": " << count;
    first_reason = false;
  }
  o << "}"
    << ",\n \"time_ms_mean\": " << jsonNumber(s.time_ms_mean) << ", \"time_ms_p95\": " << jsonNumber(s.time_ms_p95)
    << ", \"time_ms_max\": " << jsonNumber(s.time_ms_max) << ", \"tracking_frames\": " << s.tracking_frames
    << ",\n \"visibility\": \"" << jsonEscape(info.visibility) << "\", \"mode\": \"" << info.mode << "\"";
  if (info.mode == "track") o << ", \"track_sigma_px\": " << jsonNumber(info.track_sigma_px);
  o << ", \"sequence\": \"" << jsonEscape(info.frames_dir) << "\", \"min_width_px\": " << jsonNumber(s.options.min_width_px)
    << ", \"gross_px\": " << jsonNumber(s.options.gross_px) << ", \"wall_s\": " << jsonNumber(info.wall_s);
  const Acceptance acc = acceptance(s);
  o << ",\n \"acceptance\": {\"detection_rate\": " << (acc.detection ? "true" : "false")
    << ", \"rms_below_4km\": " << (acc.rms ? "true" : "false")
    << ", \"p95_below_4km\": " << (acc.p95 ? "true" : "false") << ", \"gross_rate\": " << (acc.gross ? "true" : "false")
    << ", \"nees_per_dof\": " << (acc.nees ? "true" : "false") << ", \"all\": " << (acc.all() ? "true" : "false")
    << ", \"detection_rate_approach\": " << (acc.detection_approach ? "true" : "false") << "}";
  o << ",\n \"params_file\": \"" << jsonEscape(info.params_file) << "\", \"params\": " << paramsJson(info.params)
    << "}\n";
  return o.str();
}

std::string statsRow(const std::string& label, const ErrorStats& s) {
  std::ostringstream o;
  o << "| " << label << " | " << s.eligible << " | " << s.detected << " | " << percent(s.detection_rate) << " | "
    << fixed(s.rms_px, 3) << " | " << fixed(s.p95_px, 3) << " | " << fixed(s.max_px, 2) << " | " << s.false_positives
    << " | " << percent(s.gross_rate) << " | " << fixed(s.nees_per_dof, 2) << " |\n";
  return o.str();
}
const char* kStatsHeader =
    "| set | eligible | detected | detection | RMS (px) | p95 (px) | max (px) | false pos. | gross | NEES/dof |\n"
    "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";

std::string passFail(bool ok) {
  return ok ? "**pass**" : "**FAIL**";
}

std::string reportMarkdown(const EvaluationSummary& s, const RunInfo& info, const std::string& command_line) {
  std::ostringstream o;
  const Acceptance acc = acceptance(s);
  o << "# Runway detector evaluation\n\n"
    << "`" << command_line << "`\n\n"
    << "- sequence: `" << info.frames_dir << "` (" << s.frames << " frames, visibility " << info.visibility << ")\n"
    << "- mode: " << info.mode;
  if (info.mode == "track")
    o << " (prior of frame k: the detection of frame k-1, sigma at least " << fixed(info.track_sigma_px, 2)
      << " px; cold start after a frame without detection; " << s.tracking_frames << " frames tracked)";
  o << "\n- parameters: " << (info.params_file.empty() ? "defaults" : "`" + info.params_file + "`") << "\n"
    << "- eligible corners: visible, and the runway at least " << fixed(s.options.min_width_px, 0)
    << " px wide (the wider of its two ends in view, from the ground truth): "
    << s.corners_eligible << " of " << s.corners_visible << " visible corners\n"
    << "- gross: error > " << fixed(s.options.gross_px, 1)
    << " px, or a corner reported where it is not visible (false positive); gross rate over the reported "
       "corners\n"
    << "- NEES/dof: mean of e^T cov^-1 e over the non-gross matched corners, divided by 2 (1 when the "
       "reported covariance is consistent); with the gross ones: "
    << fixed(s.overall.nees_per_dof_all, 2) << "\n\n";
  o << "## Acceptance\n\n| criterion | measured | required | result |\n|---|---:|---:|---|\n"
    << "| detection rate (eligible corners) | " << percent(s.overall.detection_rate) << " | >= 95 % | "
    << passFail(acc.detection) << " |\n"
    << "| detection rate, approach (threshold ahead) | " << percent(s.approach.detection_rate) << " | >= 95 % | "
    << passFail(acc.detection_approach) << " |\n"
    << "| RMS error below 4 km | " << fixed(s.below_4km.rms_px, 3) << " px | <= 0.7 px | " << passFail(acc.rms)
    << " |\n"
    << "| p95 error below 4 km | " << fixed(s.below_4km.p95_px, 3) << " px | <= 1.5 px | " << passFail(acc.p95)
    << " |\n"
    << "| gross rate | " << percent(s.overall.gross_rate) << " | <= 0.5 % | " << passFail(acc.gross) << " |\n"
    << "| NEES per dof | " << fixed(s.overall.nees_per_dof, 2) << " | 0.5 - 2 | " << passFail(acc.nees) << " |\n\n"
    << "Overall: " << (acc.all() ? "**pass**" : "**FAIL**") << "\n\n";
  o << "## By range of the corner (eligible corners)\n\n" << kStatsHeader;
  for (int b = 0; b < vision::kRangeBinCount; ++b) o << statsRow(vision::kRangeBinNames[b], s.by_range[b]);
  o << statsRow("below 4 km", s.below_4km) << statsRow("**all eligible**", s.overall)
    << statsRow("all visible (no width rule)", s.all_visible) << "\n";
  o << "## By phase (eligible corners)\n\n" << kStatsHeader << statsRow("approach (threshold ahead)", s.approach)
    << statsRow("past the threshold (far corners)", s.past_threshold) << "\n"
    << "Past the threshold only the far end is in view, a row or two of pixels high at the horizon, and the "
       "edges meet it at 5 to 10 deg: an error of that row moves a far corner along its edge 6 to 11 times as "
       "far. Point-sampled frames know the row to within a pixel, and their far corners are too uncertain to "
       "report; anti-aliased frames hold it in the pixels' areas (far_end_by_grey, area_edges). Corners whose "
       "lines cross at less than min_corner_angle_deg, or whose fitted sigma exceeds max_sigma_px, are not "
       "reported.\n\n";
  o << "## By corner (eligible corners)\n\n" << kStatsHeader;
  for (int c = 0; c < geometry::kRunwayCornerCount; ++c)
    o << statsRow(geometry::cornerName(static_cast<vision::RunwayCorner>(c)), s.by_corner[c]);
  o << "\n## Frames\n\n"
    << "- all four corners reported when the far end is visible (all four visible, runway >= "
    << fixed(s.options.min_width_px, 0) << " px): " << s.four_corner_detected << " of " << s.four_corner_frames
    << " frames (" << percent(s.four_corner_rate, 1) << ")\n"
    << "- frames without runway (no corner visible): " << s.frames_without_runway
    << ", with a (false) detection: " << s.false_detection_frames << "\n";
  long missed = 0;
  for (const auto& entry : s.missed_by_reason) missed += entry.second;
  o << "- frames with an eligible corner and none reported: " << missed;
  const char* separator = " (";
  for (const auto& [reason, count] : s.missed_by_reason) {
    o << separator << reason << ": " << count;
    separator = "; ";
  }
  o << (missed > 0 ? ")" : "") << "\n"
    << "- detection time per frame: mean " << fixed(s.time_ms_mean, 1) << " ms, p95 " << fixed(s.time_ms_p95, 1)
    << " ms, max " << fixed(s.time_ms_max, 1) << " ms (image decoding excluded); wall " << fixed(info.wall_s, 1)
    << " s\n";
  return o.str();
}

void writeDetectionsCsv(const std::string& path, const std::vector<vision::MatchedCorner>& matched) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  std::fputs(
      "frame,t_s,corner,u_px,v_px,cov_uu,cov_uv,cov_vv,confidence,gt_u_px,gt_v_px,error_px,range_m,visible,"
      "eligible,nees\n",
      f);
  for (const auto& m : matched) {
    const auto& d = m.detection;
    std::fprintf(f, "%ld,%.4f,%s,%.4f,%.4f,%.6g,%.6g,%.6g,%.4f,%.4f,%.4f,%s,%.3f,%d,%d,%s\n", m.frame, m.t_s,
                 geometry::cornerName(d.corner), d.uv.x(), d.uv.y(), d.cov_px2(0, 0), d.cov_px2(0, 1), d.cov_px2(1, 1),
                 d.confidence, m.truth.uv.x(), m.truth.uv.y(),
                 std::isfinite(m.error_px) ? fixed(m.error_px, 4).c_str() : "nan", m.truth.range_m,
                 m.truth.visible ? 1 : 0, m.eligible ? 1 : 0, std::isfinite(m.nees) ? jsonNumber(m.nees).c_str() : "nan");
  }
  const bool bad = std::fflush(f) != 0 || std::ferror(f);
  std::fclose(f);
  if (bad) throw std::runtime_error(path + ": write error");
}

#if HYBRIDNAV_HAVE_RENDER
/// Draws the figures; a rendering failure (no OpenGL) is reported, not thrown.
template <typename Draw>
std::string drawFigures(const std::string& plots_dir, bool quiet, Draw&& draw_all) {
  std::ostringstream md;
  md << "\n## Figures\n\n";
  try {
    fs::create_directories(plots_dir);
    render::PlotRenderer plotter(960, 480);
    const std::string folder = fs::path(plots_dir).filename().string();
    auto draw = [&](const render::PlotSpec& spec, const std::string& name, const std::string& caption) {
      plotter.writePng(spec, (fs::path(plots_dir) / name).string());
      md << caption << "\n\n![" << spec.title << "](" << folder << "/" << name << ")\n\n";
    };
    draw_all(draw);
  } catch (const std::exception& e) {
    if (!quiet) std::fprintf(stderr, "plots: not drawn: %s\n", e.what());
    md << "Figures not drawn: " << e.what() << "\n";
  }
  return md.str();
}
#endif

std::string evaluationFigures(const std::string& plots_dir, const std::vector<vision::MatchedCorner>& matched,
                              bool quiet) {
#if HYBRIDNAV_HAVE_RENDER
  return drawFigures(plots_dir, quiet, [&](auto& draw) {
    std::vector<double> range, error;
    for (const auto& m : matched)
      if (std::isfinite(m.error_px) && m.eligible) range.push_back(m.truth.range_m), error.push_back(m.error_px);
    draw(render::detectorErrorPlot(range, error), "error_vs_range.png",
         "Error of each reported eligible corner against its range (gross errors included).");
    std::vector<double> range_in, error_in;
    for (std::size_t i = 0; i < range.size(); ++i)
      if (error[i] <= vision::StatsOptions{}.gross_px) range_in.push_back(range[i]), error_in.push_back(error[i]);
    render::PlotSpec inliers = render::detectorErrorPlot(range_in, error_in);
    inliers.title = "corner detection error against range (non-gross corners)";
    draw(inliers, "error_vs_range_inliers.png", "The same without the gross errors (> 5 px).");
    render::PlotSpec nees;
    nees.title = "normalised error against range";
    nees.x_label = "range to the corner (m)";
    nees.y_label = "e^T cov^-1 e / 2";
    std::vector<double> r2, n2;
    for (const auto& m : matched)
      if (std::isfinite(m.nees) && m.eligible) r2.push_back(m.truth.range_m), n2.push_back(0.5 * m.nees);
    nees.series.push_back({"reported corners", r2, n2, {0.8f, 0.3f, 0.1f}, 2.0f, render::SeriesStyle::Points});
    nees.axes_from_zero = true;
    draw(nees, "nees_vs_range.png",
         "Normalised squared error per dof of each eligible corner (mean 1 when consistent).");
  });
#else
  (void)plots_dir, (void)matched, (void)quiet;
  return "\n## Figures\n\nFigures not drawn: this build has no renderer (configure with -DHYBRIDNAV_BUILD_RENDER=ON "
         "and "
         "VTK).\n";
#endif
}

std::string commandLine(const std::string& command, const std::vector<std::string>& args) {
  std::string line = "build/bin/hybridnav " + command;
  for (const auto& a : args) line += " " + (a.find_first_of(" *?[]'\"$") == std::string::npos ? a : "'" + a + "'");
  return line;
}

// ------------------------------------------------------- frames over MPI ranks

// A detection crosses between ranks member by member; a member added to
// CornerDetection must be added to the messages below.
struct CornerDetectionMembers {
  vision::RunwayCorner corner;
  Eigen::Vector2d uv;
  Eigen::Matrix2d cov_px2;
  double confidence;
};
static_assert(sizeof(CornerDetectionMembers) == sizeof(vision::CornerDetection),
              "CornerDetection has another member: add it to encodeResults/decodeResults");
struct FrameResultMembers {
  std::vector<vision::CornerDetection> corners;
  bool tracking;
  double time_ms;
  std::string reason;
};
static_assert(sizeof(FrameResultMembers) == sizeof(vision::FrameResult),
              "FrameResult has another member: add it to encodeResults/decodeResults");

template <typename T>
void append(std::string& bytes, const T& value) {
  bytes.append(reinterpret_cast<const char*>(&value), sizeof value);
}
template <typename T>
T take(const std::string& bytes, std::size_t& at) {
  if (at + sizeof(T) > bytes.size()) throw std::runtime_error("detector results: truncated message");
  T value;
  std::memcpy(&value, bytes.data() + at, sizeof value);
  at += sizeof value;
  return value;
}

/// results[detector][i] for the frames of one rank, as bytes (doubles bit for bit).
std::string encodeResults(const std::vector<std::vector<vision::FrameResult>>& results) {
  std::string bytes;
  append(bytes, static_cast<std::uint64_t>(results.size()));
  for (const auto& per_detector : results) {
    append(bytes, static_cast<std::uint64_t>(per_detector.size()));
    for (const vision::FrameResult& f : per_detector) {
      append(bytes, static_cast<std::uint8_t>(f.tracking));
      append(bytes, f.time_ms);
      append(bytes, static_cast<std::uint64_t>(f.reason.size()));
      bytes.append(f.reason);
      append(bytes, static_cast<std::uint64_t>(f.corners.size()));
      for (const vision::CornerDetection& c : f.corners) {
        append(bytes, static_cast<std::int32_t>(c.corner));
        for (int i = 0; i < 2; ++i) append(bytes, c.uv[i]);
        for (int i = 0; i < 4; ++i) append(bytes, c.cov_px2(i));
        append(bytes, c.confidence);
      }
    }
  }
  return bytes;
}

std::vector<std::vector<vision::FrameResult>> decodeResults(const std::string& bytes) {
  std::size_t at = 0;
  std::vector<std::vector<vision::FrameResult>> results(take<std::uint64_t>(bytes, at));
  for (auto& per_detector : results) {
    per_detector.resize(take<std::uint64_t>(bytes, at));
    for (vision::FrameResult& f : per_detector) {
      f.tracking = take<std::uint8_t>(bytes, at) != 0;
      f.time_ms = take<double>(bytes, at);
      const auto reason_size = take<std::uint64_t>(bytes, at);
      if (reason_size > bytes.size() - at) throw std::runtime_error("detector results: truncated message");
      f.reason.assign(bytes, at, reason_size);
      at += reason_size;
      f.corners.resize(take<std::uint64_t>(bytes, at));
      for (vision::CornerDetection& c : f.corners) {
        c.corner = static_cast<vision::RunwayCorner>(take<std::int32_t>(bytes, at));
        for (int i = 0; i < 2; ++i) c.uv[i] = take<double>(bytes, at);
        for (int i = 0; i < 4; ++i) c.cov_px2(i) = take<double>(bytes, at);
        c.confidence = take<double>(bytes, at);
      }
    }
  }
  return results;
}

/// vision::runDetectors with the frames shared among the ranks of the job:
/// frame k to rank k mod N in cold mode, each rank on its own threads (each
/// frame is detected alone, so the split changes nothing), the results
/// gathered on rank 0 in frame order (empty on the other ranks). Tracking
/// carries each frame's detection to the next: rank 0 runs every frame. An
/// unreadable image on any rank is every rank's ConfigError.
std::vector<std::vector<vision::FrameResult>> runDetectorsOnRanks(const World& world, const vision::Sequence& sequence,
                                                                  const std::vector<vision::RunwayDetector>& detectors,
                                                                  vision::RunOptions options) {
  const bool share = options.mode == vision::EvaluationMode::Cold && world.size() > 1;
  if (options.threads <= 0) options.threads = defaultThreads(world);
  vision::Sequence mine = sequence;
  if (share) {
    mine.frames.clear();
    for (std::size_t k = static_cast<std::size_t>(world.rank()); k < sequence.frames.size();
         k += static_cast<std::size_t>(world.size()))
      mine.frames.push_back(sequence.frames[k]);
  }
  std::vector<std::vector<vision::FrameResult>> results;
  together(world, [&] {
    if (!share && !world.root()) return;
    try {
      results = vision::runDetectors(mine, detectors, options);
    } catch (const std::runtime_error& e) {
      throw ConfigError(e.what());
    }
  });
  if (!share) return results;
  const std::vector<std::string> parts = world.gather(encodeResults(results));
  results.clear();
  if (!world.root()) return results;
  results.assign(detectors.size(), std::vector<vision::FrameResult>(sequence.frames.size()));
  for (std::size_t r = 0; r < parts.size(); ++r) {
    const auto part = decodeResults(parts[r]);
    for (std::size_t d = 0; d < detectors.size(); ++d)
      for (std::size_t i = 0; i < part.at(d).size(); ++i) results[d][r + i * parts.size()] = part[d][i];
  }
  return results;
}

/// Progress of one rank: "label rank R/N: 40%" under MPI.
std::function<void(double)> rankProgress(const World& world, const std::string& label, bool quiet) {
  return progressPrinter(world.mpi() ? label + " " + world.label() : label, quiet);
}

/// Evaluates `params` on a sequence (its frames shared among the ranks) and
/// rank 0 writes detector_summary.json, report.md, detections.csv and plots/
/// into `file(name)`. The summary is rank 0's; the other ranks get an empty one.
EvaluationSummary evaluateAndWrite(const World& world, const vision::Sequence& sequence, const RunInfo& base,
                                   const vision::RunOptions& options,
                                   const std::function<std::string(const std::string&)>& file,
                                   const std::string& command_line, bool quiet) {
  const auto started = std::chrono::steady_clock::now();
  const auto all = runDetectorsOnRanks(world, sequence, {vision::RunwayDetector(base.params)}, options);
  const std::vector<vision::FrameResult> results = all.empty() ? std::vector<vision::FrameResult>{} : all.front();
  EvaluationSummary summary;
  onRoot(world, [&] {
    const auto frames = vision::evaluatedFrames(sequence, results);
    summary = vision::summarize(frames);
    const auto matched = vision::matchedCorners(frames);
    RunInfo info = base;
    info.visibility = sequence.visibility;
    info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    writeTextFile(file("detector_summary.json"), summaryJson(summary, info));
    writeDetectionsCsv(file("detections.csv"), matched);
    writeTextFile(file("report.md"),
                  reportMarkdown(summary, info, command_line) + evaluationFigures(file("plots"), matched, quiet));
  });
  return summary;
}

// ---------------------------------------------------------------- eval-detector

std::string evalHelp() {
  return "usage: hybridnav eval-detector --frames DIR --out DIR2 [--params F] [--mode cold|track]\n"
         "                               [--track-sigma PX] [--threads N] [--quiet]\n"
         "Runs the runway corner detector over every frame of a `hybridnav render` folder and compares each\n"
         "reported corner with the ground-truth corner of the same name (groundtruth.csv).\n"
         "  --frames DIR      rendered sequence (frames/, frames.csv, groundtruth.csv, config_used.yaml; its\n"
         "                    camera_used.yaml gives the detector the focal length, see detect --camera)\n"
         "  --params F        detector parameters YAML (see `hybridnav tune`, best_params.yaml; default:\n"
         "                    assets/detector/msaa4.yaml, for the renderer's default 4x anti-aliased frames)\n"
         "  --mode M          cold (default): every frame without prior; track: the prior of frame k is the\n"
         "                    detection of frame k-1 (cold start after a frame without detection, and\n"
         "                    again on a frame where tracking loses a corner)\n"
         "  --track-sigma PX  tracking: the prior's sigma is at least PX (default 3)\n"
         "  --threads N       worker threads over frames in cold mode (default: every core)\n"
         "  --out DIR2        result folder (required); written as DIR2.partial, renamed when complete\n"
         "  --quiet           no progress on stderr\n"
         "Writes detector_summary.json (DESIGN.md keys plus NEES, per corner, timing ...), report.md (tables,\n"
         "pass/fail against the acceptance: detection >= 95 %, RMS <= 0.7 px and p95 <= 1.5 px below 4 km,\n"
         "gross <= 0.5 %, NEES per dof in [0.5, 2]), detections.csv (one row per reported corner) and plots/.\n"
         "Eligible corners: visible and the runway at least 20 px wide (the wider of its two ends in view);\n"
         "the figures are also split by phase: approach (the threshold ahead) and past the threshold.\n";
}


// ------------------------------------------------------- eval-detector --images

/// Chi-square gate of 2 dof at 99 %: a gross corner whose normalised squared
/// error exceeds it would pass a filter's innovation test only if its
/// covariance were honest; above it, the corner is a confident false fix.
constexpr double kGateNees2dof = 9.21;
constexpr int kReliabilityBins = 10;

/// Width (px) of the end of the labelled runway a corner belongs to.
double endWidth_px(const std::array<vision::TruthCorner, geometry::kRunwayCornerCount>& t, vision::RunwayCorner c) {
  const bool near = c == vision::RunwayCorner::NearLeft || c == vision::RunwayCorner::NearRight;
  const auto& a = t[static_cast<std::size_t>(near ? vision::RunwayCorner::NearLeft : vision::RunwayCorner::FarLeft)];
  const auto& b = t[static_cast<std::size_t>(near ? vision::RunwayCorner::NearRight : vision::RunwayCorner::FarRight)];
  return (a.uv - b.uv).norm();
}

struct PhotoCorner {
  std::string image;
  vision::MatchedCorner m;
  double width_px = 0.0;
  double error_pct = std::numeric_limits<double>::quiet_NaN();  ///< of the corner's end width
};

std::string csvNumber(double v) { return std::isfinite(v) ? jsonNumber(v) : "nan"; }

struct ReliabilityRow {
  double lo = 0.0, hi = 0.0;
  long corners = 0, gross = 0, confident_false = 0;
  double rms_px = std::numeric_limits<double>::quiet_NaN(), rms_pct = std::numeric_limits<double>::quiet_NaN(),
         p95_pct = std::numeric_limits<double>::quiet_NaN(), nees_per_dof = std::numeric_limits<double>::quiet_NaN();
};

/// The reliability curve: the matched corners by reported confidence, in
/// kReliabilityBins equal bins over [0, 1]; what a confidence promises is
/// read off the error of the corners that reported it.
std::vector<ReliabilityRow> reliabilityCurve(const std::vector<PhotoCorner>& corners, double gross_px) {
  std::vector<ReliabilityRow> rows(kReliabilityBins);
  std::vector<std::vector<const PhotoCorner*>> in(kReliabilityBins);
  for (const auto& c : corners) {
    if (!std::isfinite(c.m.error_px)) continue;
    const int b = std::clamp(static_cast<int>(c.m.detection.confidence * kReliabilityBins), 0, kReliabilityBins - 1);
    in[static_cast<std::size_t>(b)].push_back(&c);
  }
  for (int b = 0; b < kReliabilityBins; ++b) {
    ReliabilityRow& r = rows[static_cast<std::size_t>(b)];
    r.lo = static_cast<double>(b) / kReliabilityBins;
    r.hi = static_cast<double>(b + 1) / kReliabilityBins;
    const auto& cs = in[static_cast<std::size_t>(b)];
    r.corners = static_cast<long>(cs.size());
    if (cs.empty()) continue;
    double e2 = 0.0, p2 = 0.0, nees = 0.0;
    std::vector<double> pct;
    for (const auto* c : cs) {
      e2 += c->m.error_px * c->m.error_px;
      p2 += c->error_pct * c->error_pct;
      pct.push_back(c->error_pct);
      nees += c->m.nees;
      if (c->m.error_px > gross_px) {
        ++r.gross;
        if (!(c->m.nees <= kGateNees2dof)) ++r.confident_false;
      }
    }
    const double n = static_cast<double>(cs.size());
    r.rms_px = std::sqrt(e2 / n);
    r.rms_pct = std::sqrt(p2 / n);
    r.p95_pct = vision::quantile(pct, 0.95);
    r.nees_per_dof = nees / n / 2.0;
  }
  return rows;
}

struct PhotoRun {
  std::vector<vision::EvaluatedFrame> frames;
  std::vector<std::string> images;  ///< per frame
  std::vector<std::pair<std::string, std::string>> skipped;  ///< image, why
};

/// Runs the detector (cold) on every labelled image. An image that cannot
/// be decoded is skipped and counted; a label outside its decoded image is
/// the label file's fault (ConfigError naming its entry).
PhotoRun runOnPhotographs(const std::string& images_dir, const std::vector<PhotoLabel>& labels,
                          const vision::RunwayDetector& detector, const std::function<void(double)>& progress) {
  PhotoRun run;
  for (const auto& l : labels) {
    const fs::path path = fs::path(images_dir) / l.image;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec))
      throw ConfigError(l.entry + ": image '" + l.image + "' is not in " + images_dir);
  }
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const PhotoLabel& l = labels[i];
    const std::string path = (fs::path(images_dir) / l.image).string();
    cv::Mat image;
    try {
      image = vision::readImage(path);
    } catch (const vision::ImageFileError& e) {
      run.skipped.emplace_back(l.image, e.what());
      continue;
    }
    PhotoLabel decoded = l;
    decoded.width_px = image.cols;
    decoded.height_px = image.rows;
    vision::EvaluatedFrame f;
    f.frame = static_cast<long>(i);
    for (int c = 0; c < geometry::kRunwayCornerCount; ++c) {
      auto& t = f.truth[static_cast<std::size_t>(c)];
      t.present = true;
      t.visible = l.has_runway;
      t.uv = l.has_runway ? l.corners[static_cast<std::size_t>(c)] : Eigen::Vector2d::Constant(std::nan(""));
      if (l.has_runway) {
        const Eigen::Vector2d& p = t.uv;
        if (p.x() < -0.5 || p.y() < -0.5 || p.x() > image.cols - 0.5 || p.y() > image.rows - 0.5)
          throw ConfigError(l.entry + ": " + geometry::cornerName(static_cast<vision::RunwayCorner>(c)) +
                            " is outside the " + std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                            " px image " + l.image + " (accepted 0 to width, 0 to height)");
      }
    }
    const vision::Detection d = detector.detect(image);
    f.result.corners = d.corners;
    f.result.time_ms = d.time_ms;
    f.result.reason = d.reason;
    run.frames.push_back(f);
    run.images.push_back(l.image);
    if (progress) progress(static_cast<double>(i + 1) / static_cast<double>(labels.size()));
  }
  return run;
}

std::string photoEvalHelp() {
  return "usage: hybridnav eval-detector --images DIR --labels F --out DIR2 [--params F] [--quiet]\n"
         "Runs the runway corner detector (cold) on labelled photographs and compares each reported corner\n"
         "with the labelled one of the same name.\n"
         "  --images DIR  folder of the images (PNG or JPEG) the labels name\n"
         "  --labels F    LabelMe JSON (a polygon labelled \"runway\" of 4 points; a file without one labels an\n"
         "                image without a runway), a folder of LabelMe files, or a LARD CSV (';'-separated,\n"
         "                columns image, width, height, x_A, y_A ... x_D, y_D); the two lowest points are\n"
         "                the near end; coordinates from the top-left pixel's corner (docs/detector.md,\n"
         "                \"Photographs\")\n"
         "Writes detector_summary.json, report.md, detections.csv (one row per reported corner, with its\n"
         "error in px and in percent of its end's width in the image), reliability.csv (error against\n"
         "reported confidence, 10 bins), skipped.csv (images that could not be decoded) and plots/.\n"
         "A label naming an image not in DIR, a polygon without 4 points or a point outside its image is an\n"
         "error (exit 2) naming the file and entry; an image that cannot be decoded is skipped and counted.\n";
}

int evalPhotographs(const std::string& images_dir, const std::string& labels_path, const std::string& out,
                    const std::string& params_file, bool quiet, const std::vector<std::string>& args) {
  std::error_code ec;
  if (!fs::is_directory(images_dir, ec)) throw ConfigError("--images " + images_dir + ": not a folder");
  RunInfo info;
  info.frames_dir = images_dir;
  info.params_file = params_file.empty() ? defaultDetectorParamsPath() : params_file;
  info.params = loadDetectorParams(info.params_file);
  const std::vector<PhotoLabel> labels = readPhotoLabels(labels_path);
  ResultDir dir(out);
  const auto started = std::chrono::steady_clock::now();
  const PhotoRun run =
      runOnPhotographs(images_dir, labels, vision::RunwayDetector(info.params), progressPrinter("eval-detector", quiet));
  const vision::StatsOptions stats;
  const EvaluationSummary s = vision::summarize(run.frames, stats);
  info.visibility = "photographs";
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  std::vector<PhotoCorner> corners;
  for (std::size_t i = 0; i < run.frames.size(); ++i)
    for (const auto& m : vision::matchedCorners({run.frames[i]}, stats)) {
      PhotoCorner c;
      c.image = run.images[i];
      c.m = m;
      c.m.frame = run.frames[i].frame;
      if (std::isfinite(m.error_px)) {
        c.width_px = endWidth_px(run.frames[i].truth, m.detection.corner);
        c.error_pct = 100.0 * m.error_px / c.width_px;
      }
      corners.push_back(c);
    }
  std::vector<double> pct;
  long confident_false = 0;
  for (const auto& c : corners) {
    if (std::isfinite(c.error_pct) && c.m.eligible) pct.push_back(c.error_pct);
    if (!std::isfinite(c.m.error_px) || (c.m.error_px > stats.gross_px && !(c.m.nees <= kGateNees2dof)))
      ++confident_false;  // a corner where no runway is, or far off and over-confident
  }
  double pct2 = 0.0;
  for (double v : pct) pct2 += v * v;
  const double rms_pct = pct.empty() ? std::nan("") : std::sqrt(pct2 / static_cast<double>(pct.size()));
  const double p95_pct = vision::quantile(pct, 0.95);
  const double max_pct = pct.empty() ? std::nan("") : *std::max_element(pct.begin(), pct.end());
  const auto curve = reliabilityCurve(corners, stats.gross_px);

  // detections.csv, reliability.csv, skipped.csv
  {
    std::ostringstream o;
    o << "image,corner,u_px,v_px,cov_uu,cov_uv,cov_vv,confidence,gt_u_px,gt_v_px,error_px,end_width_px,error_pct,"
         "eligible,nees\n";
    for (const auto& c : corners) {
      const auto& d = c.m.detection;
      o << c.image << "," << geometry::cornerName(d.corner) << "," << fixed(d.uv.x(), 4) << "," << fixed(d.uv.y(), 4)
        << "," << jsonNumber(d.cov_px2(0, 0)) << "," << jsonNumber(d.cov_px2(0, 1)) << ","
        << jsonNumber(d.cov_px2(1, 1)) << "," << fixed(d.confidence, 4) << ","
        << (std::isfinite(c.m.truth.uv.x()) ? fixed(c.m.truth.uv.x(), 4) : "nan") << ","
        << (std::isfinite(c.m.truth.uv.y()) ? fixed(c.m.truth.uv.y(), 4) : "nan") << ","
        << (std::isfinite(c.m.error_px) ? fixed(c.m.error_px, 4) : "nan") << ","
        << (std::isfinite(c.m.error_px) ? fixed(c.width_px, 3) : "nan") << ","
        << (std::isfinite(c.error_pct) ? fixed(c.error_pct, 4) : "nan") << "," << (c.m.eligible ? 1 : 0) << ","
        << (std::isfinite(c.m.nees) ? jsonNumber(c.m.nees) : "nan") << "\n";
    }
    writeTextFile(dir.file("detections.csv"), o.str());
  }
  {
    std::ostringstream o;
    o << "confidence_from,confidence_to,corners,rms_px,rms_pct,p95_pct,gross,gross_rate,confident_false,nees_per_dof\n";
    for (const auto& r : curve)
      o << fixed(r.lo, 1) << "," << fixed(r.hi, 1) << "," << r.corners << "," << csvNumber(r.rms_px) << ","
        << csvNumber(r.rms_pct) << "," << csvNumber(r.p95_pct) << "," << r.gross << ","
        << csvNumber(r.corners > 0 ? static_cast<double>(r.gross) / static_cast<double>(r.corners) : std::nan(""))
        << "," << r.confident_false << "," << csvNumber(r.nees_per_dof) << "\n";
    writeTextFile(dir.file("reliability.csv"), o.str());
  }
  {
    std::ostringstream o;
    o << "image,reason\n";
    for (const auto& [image, why] : run.skipped) {
      std::string reason = why;
      std::replace(reason.begin(), reason.end(), ',', ';');
      o << image << "," << reason << "\n";
    }
    writeTextFile(dir.file("skipped.csv"), o.str());
  }
  const ErrorStats& a = s.overall;
  std::ostringstream js;
  js << "{\"images\": " << labels.size() << ", \"evaluated\": " << run.frames.size()
     << ", \"skipped\": " << run.skipped.size() << ", \"corners_visible\": " << s.corners_visible
     << ", \"corners_eligible\": " << s.corners_eligible << ", \"detection_rate\": " << jsonNumber(a.detection_rate)
     << ", \"rms_px\": " << jsonNumber(a.rms_px) << ", \"p95_px\": " << jsonNumber(a.p95_px)
     << ", \"max_px\": " << jsonNumber(a.max_px) << ", \"gross_rate\": " << jsonNumber(a.gross_rate)
     << ", \"nees_per_dof\": " << jsonNumber(a.nees_per_dof) << ", \"nees_per_dof_all\": " << jsonNumber(a.nees_per_dof_all)
     << ",\n \"rms_pct\": " << jsonNumber(rms_pct) << ", \"p95_pct\": " << jsonNumber(p95_pct)
     << ", \"max_pct\": " << jsonNumber(max_pct) << ", \"confident_false_fixes\": " << confident_false
     << ", \"frames_without_runway\": " << s.frames_without_runway
     << ", \"false_detection_frames\": " << s.false_detection_frames << ",\n \"all_visible\": " << statsJson(s.all_visible)
     << ",\n \"time_ms_mean\": " << jsonNumber(s.time_ms_mean) << ", \"time_ms_max\": " << jsonNumber(s.time_ms_max)
     << ", \"gross_px\": " << jsonNumber(stats.gross_px) << ", \"min_width_px\": " << jsonNumber(stats.min_width_px)
     << ", \"gate_nees\": " << jsonNumber(kGateNees2dof) << ", \"images_dir\": \"" << jsonEscape(images_dir)
     << "\", \"labels\": \"" << jsonEscape(labels_path) << "\", \"params_file\": \"" << jsonEscape(info.params_file)
     << "\", \"params\": " << paramsJson(info.params) << "}\n";
  writeTextFile(dir.file("detector_summary.json"), js.str());

  std::ostringstream md;
  md << "# Runway detector on labelled photographs\n\n`" << commandLine("eval-detector", args) << "`\n\n"
     << "- images: `" << images_dir << "`, labels `" << labels_path << "`: " << labels.size() << " labelled, "
     << run.frames.size() << " evaluated, " << run.skipped.size() << " skipped (not decodable, skipped.csv)\n"
     << "- parameters: `" << info.params_file << "`; eligible corners: the labelled runway at least "
     << fixed(stats.min_width_px, 0) << " px wide: " << s.corners_eligible << " of " << s.corners_visible << "\n"
     << "- error in percent: of the width in the image of the corner's own end (resolution-independent)\n"
     << "- confident false fix: a corner reported where no runway is labelled, or more than "
     << fixed(stats.gross_px, 0) << " px off with e^T cov^-1 e above " << fixed(kGateNees2dof, 2)
     << " (chi-square, 2 dof, 99 %: a filter's gate would let it through)\n\n"
     << kStatsHeader << statsRow("eligible corners", a) << statsRow("all labelled corners", s.all_visible) << "\n"
     << "| error in percent of the end's width | RMS | p95 | max |\n|---|---:|---:|---:|\n| eligible corners | "
     << fixed(rms_pct, 2) << " % | " << fixed(p95_pct, 2) << " % | " << fixed(max_pct, 2) << " % |\n\n"
     << "- images without a runway: " << s.frames_without_runway << ", with a (false) detection: "
     << s.false_detection_frames << "; confident false fixes: " << confident_false << "\n"
     << "- detection time per image: mean " << fixed(s.time_ms_mean, 1) << " ms, max " << fixed(s.time_ms_max, 1)
     << " ms (decoding excluded); wall " << fixed(info.wall_s, 1) << " s\n\n"
     << "## Reliability (error against reported confidence, reliability.csv)\n\n"
     << "| confidence | corners | RMS (px) | RMS (%) | p95 (%) | gross | confident false | NEES/dof |\n"
     << "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& r : curve)
    if (r.corners > 0)
      md << "| " << fixed(r.lo, 1) << "-" << fixed(r.hi, 1) << " | " << r.corners << " | " << fixed(r.rms_px, 3)
         << " | " << fixed(r.rms_pct, 2) << " | " << fixed(r.p95_pct, 2) << " | " << r.gross << " | "
         << r.confident_false << " | " << fixed(r.nees_per_dof, 2) << " |\n";
#if HYBRIDNAV_HAVE_RENDER
  md << drawFigures(dir.file("plots"), quiet, [&](auto& draw) {
    render::PlotSpec spec;
    spec.title = "corner error against reported confidence";
    spec.x_label = "reported confidence";
    spec.y_label = "error (% of the end's width)";
    std::vector<double> x, y;
    for (const auto& c : corners)
      if (std::isfinite(c.error_pct)) x.push_back(c.m.detection.confidence), y.push_back(c.error_pct);
    if (x.empty()) throw std::runtime_error("no matched corner to plot");
    spec.series.push_back({"reported corners", x, y, {0.1f, 0.3f, 0.8f}, 3.0f, render::SeriesStyle::Points});
    spec.axes_from_zero = true;
    draw(spec, "reliability.png", "Error of each reported corner against its reported confidence.");
  });
#endif
  writeTextFile(dir.file("report.md"), md.str());
  writeDetectorParams(dir.file("params_used.yaml"), info.params, "Detector parameters used by eval-detector");
  dir.commit("eval-detector");
  if (!quiet)
    std::fprintf(stderr,
                 "eval-detector: %zu images (%zu skipped): detection %.2f %%, RMS %.3f px (%.2f %% of the width), "
                 "confident false fixes %ld; wrote %s\n",
                 labels.size(), run.skipped.size(), 100.0 * a.detection_rate, a.rms_px, rms_pct, confident_false,
                 dir.finalPath().c_str());
  return 0;
}

}  // namespace

int evalDetectorCommand(const std::vector<std::string>& args) {
  const World& world = World::get();
  std::string frames, out, params_file, mode = "cold", images, labels;
  double track_sigma = 3.0;
  long threads = 0;
  bool quiet = false, help = false, photographs = false;
  RunInfo info;
  vision::Sequence sequence;
  together(world, [&] {
    Arguments a;
    a.text("--frames", &frames).text("--out", &out).text("--params", &params_file).text("--mode", &mode);
    a.text("--images", &images).text("--labels", &labels);
    a.number("--track-sigma", 0.01, 1000.0, &track_sigma)
        .integer("--threads", 0, 256, &threads)
        .flag("--quiet", &quiet);
    a.parse(args);
    help = a.help();
    if (help) return;
    if (!images.empty() || !labels.empty()) {
      if (!frames.empty()) throw ConfigError("eval-detector: --frames and --images exclude each other (see --help)");
      if (images.empty() || labels.empty())
        throw ConfigError("eval-detector: --images DIR and --labels F go together (see --help)");
      if (out.empty()) throw ConfigError("eval-detector: --out DIR is required (see --help)");
      photographs = true;
      return;
    }
    if (frames.empty()) throw ConfigError("eval-detector: --frames DIR is required (see --help)");
    if (out.empty()) throw ConfigError("eval-detector: --out DIR is required (see --help)");
    if (mode != "cold" && mode != "track") throw ConfigError("--mode '" + mode + "': accepted cold or track");
    info.frames_dir = frames;
    info.mode = mode;
    info.track_sigma_px = track_sigma;
    info.params_file = params_file.empty() ? defaultDetectorParamsPath() : params_file;
    info.params = loadDetectorParams(info.params_file);
    info.params.focal_px = framesFocalPx(frames);
    sequence = loadSequenceOrFail(frames);
  });
  if (help) {
    if (world.root()) std::cout << evalHelp() << "\n" << photoEvalHelp();
    return 0;
  }
  // A folder of photographs is scored by one process (rank 0).
  if (photographs) return world.root() ? evalPhotographs(images, labels, out, params_file, quiet, args) : 0;
  std::optional<ResultDir> dir;
  onRoot(world, [&] { dir.emplace(out); });
  auto file = [&](const std::string& name) { return dir ? dir->file(name) : std::string(); };
  vision::RunOptions options;
  options.mode = mode == "track" ? vision::EvaluationMode::Track : vision::EvaluationMode::Cold;
  options.track_sigma_px = track_sigma;
  options.threads = static_cast<int>(threads);
  options.progress = rankProgress(world, "eval-detector", quiet);
  if (world.size() > 1 && mode == "track" && world.root() && !quiet)
    std::fprintf(stderr, "eval-detector: tracking runs the frames in order: rank 0 runs all of them\n");
  const EvaluationSummary s =
      evaluateAndWrite(world, sequence, info, options, file, commandLine("eval-detector", args), quiet);
  onRoot(world, [&] {
    writeDetectorParams(file("params_used.yaml"), info.params, "Detector parameters used by eval-detector");
    dir->commit("eval-detector");
    if (!quiet)
      std::fprintf(stderr, "eval-detector: detection %.2f %%, RMS %.3f px, p95 %.3f px, gross %.2f %%; wrote %s\n",
                   100.0 * s.overall.detection_rate, s.overall.rms_px, s.overall.p95_px, 100.0 * s.overall.gross_rate,
                   dir->finalPath().c_str());
  });
  return 0;
}

// ------------------------------------------------------------------------- tune

namespace {

std::string tuneHelp() {
  return "usage: hybridnav tune --frames DIR[,DIR2...] --out DIR3 [--grid F] [--params F] [--score-frames DIR]\n"
         "                      [--every N] [--threads N] [--quiet]\n"
         "Grid search of the detector parameters on the tuning sequences (cold mode, the sequences pooled).\n"
         "  --frames LIST      comma list of rendered sequences to tune on\n"
         "  --grid F           YAML mapping parameter names to lists of values, e.g.\n"
         "                       max_pavement_level: [20, 30]\n"
         "                       profile_half_px: [3, 4, 6]\n"
         "                     (every combination is tried; default: max_pavement_level [20, 30, 45],\n"
         "                     blur_sigma_px [0.6, 0.8, 1.2], profile_half_px [3, 4, 6], min_contrast [8, 14],\n"
         "                     covariance_scale [0.5, 1, 2, 4]: 54 detector runs, 216 combinations)\n"
         "  --params F         base parameters for the keys the grid does not vary (default: built-in)\n"
         "  --score-frames DIR held-out sequence: the best parameters are evaluated on it (DIR3/heldout/)\n"
         "  --every N          use one frame in N of the tuning sequences (default 1: all)\n"
         "  --threads N        worker threads (default: every core)\n"
         "  --out DIR3         result folder (required)\n"
         "  --quiet            no progress on stderr\n"
         "Score: a combination is feasible when its gross rate is <= 0.5 % and its RMS and p95 errors below\n"
         "4 km are <= 0.7 and 1.5 px; score = detection rate of the eligible corners if feasible, detection\n"
         "rate - 1 if not (any feasible combination beats every infeasible one). Ties: the lower RMS, then\n"
         "NEES per dof nearer 1, then fewer values changed from the base parameters (a gate the tuning\n"
         "sequences never close is not tightened).\n"
         "covariance_scale only scales the reported covariance in cold mode, so its values are applied to the\n"
         "detections of each run rather than run again (exact; it decides the NEES tie-break); with a\n"
         "line_model_sigma_px above 0, which is not scaled, each value runs the detector again.\n"
         "Writes tuning.csv (one row per combination), tradeoff.png (plots/), best_params.yaml, report.md,\n"
         "and with --score-frames heldout/detector_summary.json, heldout/report.md, heldout/detections.csv.\n";
}

struct GridAxis {
  std::string name;
  std::vector<double> values;
};

std::vector<GridAxis> defaultGrid() {
  // The parameters that move the default (binarised-mask) pipeline; Canny and
  // Hough only serve the grey channel.
  return {{"max_pavement_level", {20, 30, 45}},
          {"blur_sigma_px", {0.6, 0.8, 1.2}},
          {"profile_half_px", {3, 4, 6}},
          {"min_contrast", {8, 14}},
          {"covariance_scale", {0.5, 1, 2, 4}}};
}

std::vector<GridAxis> loadGrid(const std::string& path) {
  const YAML::Node root = loadYamlFile(path, "grid file");
  if (!root.IsMap() || root.size() == 0)
    throw ConfigError(path + ": expected a mapping of detector parameter names to lists of values");
  std::vector<GridAxis> grid;
  for (const auto& item : root) {
    GridAxis axis;
    axis.name = item.first.as<std::string>();
    const std::string where = path + ":" + std::to_string(item.first.Mark().line + 1) + ": " + axis.name;
    const auto& table = vision::parameterTable();
    if (std::none_of(table.begin(), table.end(), [&](const auto& i) { return axis.name == i.name; }))
      throw ConfigError(where + ": unknown key (accepted: " + detectorParameterNames() + ")");
    const YAML::Node values = item.second;
    if (!(values.IsSequence() || values.IsScalar()) || (values.IsSequence() && values.size() == 0))
      throw ConfigError(where + ": expected a non-empty list of numbers");
    auto add = [&](const YAML::Node& v) {
      const double value = yamlNumber(v, where);
      vision::DetectorParams probe;
      try {
        vision::setParameter(probe, axis.name, value);
      } catch (const std::invalid_argument& e) {
        throw ConfigError(where + ": " + e.what());
      }
      axis.values.push_back(value);
    };
    if (values.IsScalar())
      add(values);
    else
      for (const auto& v : values) add(v);
    if (std::any_of(grid.begin(), grid.end(), [&](const GridAxis& g) { return g.name == axis.name; }))
      throw ConfigError(where + ": listed twice");
    grid.push_back(axis);
  }
  return grid;
}

struct Combination {
  vision::DetectorParams params;
  std::vector<double> values;  ///< one per grid axis
  std::size_t run = 0;         ///< detector run it shares (covariance_scale applied afterwards)
  double cov_factor = 1.0;     ///< on the run's covariances
  EvaluationSummary summary;
  bool feasible = false;
  double score = 0.0;
  int changed = 0;  ///< grid axes whose value differs from the base parameters'
};

double neesDistance(double nees_per_dof) {
  return std::isfinite(nees_per_dof) && nees_per_dof > 0.0 ? std::abs(std::log(nees_per_dof)) : 1e9;
}

/// Whether a ranks above b (score, then RMS, then NEES per dof nearer 1,
/// then fewer values changed from the base parameters: what the tuning
/// sequences cannot tell apart stays where it was; max_sigma_px, say, when
/// no corner of theirs comes near the gate).
bool better(const Combination& a, const Combination& b) {
  if (std::abs(a.score - b.score) > 1e-12) return a.score > b.score;
  const double ra = std::isfinite(a.summary.overall.rms_px) ? a.summary.overall.rms_px : 1e9;
  const double rb = std::isfinite(b.summary.overall.rms_px) ? b.summary.overall.rms_px : 1e9;
  if (std::abs(ra - rb) > 1e-12) return ra < rb;
  const double na = neesDistance(a.summary.overall.nees_per_dof), nb = neesDistance(b.summary.overall.nees_per_dof);
  if (std::abs(na - nb) > 1e-12) return na < nb;
  return a.changed < b.changed;
}

std::string tradeoffFigure(const std::string& plots_dir, const std::vector<Combination>& combos,
                           const Combination& best, bool quiet) {
#if HYBRIDNAV_HAVE_RENDER
  return drawFigures(plots_dir, quiet, [&](auto& draw) {
    render::PlotSpec p;
    p.title = "tuning: detection rate against RMS error";
    p.x_label = "RMS error of the eligible corners (px)";
    p.y_label = "detection rate (%)";
    render::PlotSeries feasible{"feasible", {}, {}, {0.1f, 0.5f, 0.1f}, 2.0f, render::SeriesStyle::Points};
    render::PlotSeries infeasible{"infeasible", {}, {}, {0.8f, 0.2f, 0.1f}, 2.0f, render::SeriesStyle::Points};
    render::PlotSeries chosen{"best", {}, {}, {0.1f, 0.2f, 0.9f}, 4.0f, render::SeriesStyle::Points};
    for (const auto& c : combos) {
      auto& s = c.feasible ? feasible : infeasible;
      s.x.push_back(c.summary.overall.rms_px);
      s.y.push_back(100.0 * c.summary.overall.detection_rate);
    }
    chosen.x.push_back(best.summary.overall.rms_px);
    chosen.y.push_back(100.0 * best.summary.overall.detection_rate);
    for (auto* s : {&feasible, &infeasible, &chosen})
      if (!s->x.empty()) p.series.push_back(*s);
    p.axes_from_zero = true;
    draw(p, "tradeoff.png",
         "Detection rate against RMS error of each combination (covariance_scale does not move "
         "the points).");
  });
#else
  (void)plots_dir, (void)combos, (void)best, (void)quiet;
  return "\n## Figures\n\nFigures not drawn: this build has no renderer.\n";
#endif
}

std::vector<std::string> splitList(const std::string& list) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(list);
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

TuneScore tuneScore(const EvaluationSummary& summary) {
  const ErrorStats& o = summary.overall;
  TuneScore t;
  t.feasible = o.gross_rate <= kRequiredGrossRate && summary.below_4km.rms_px <= kRequiredRmsBelow4km_px &&
               summary.below_4km.p95_px <= kRequiredP95Below4km_px;
  t.score = (std::isfinite(o.detection_rate) ? o.detection_rate : 0.0) - (t.feasible ? 0.0 : 1.0);
  return t;
}

namespace {

/// tune's options, sequences and combinations, the same on every rank.
struct TuneSetup {
  bool help = false, quiet = false;
  std::string out, grid_file;
  long every = 1, threads = 0;
  std::vector<GridAxis> grid;
  vision::DetectorParams base;
  std::vector<vision::Sequence> sequences;
  std::optional<vision::Sequence> heldout;
  std::vector<Combination> combos;
  std::vector<vision::RunwayDetector> detectors;  ///< one per distinct detector run
  std::vector<std::string> skipped;               ///< invalid combinations
};

TuneSetup tuneSetup(const std::vector<std::string>& args) {
  TuneSetup t;
  std::string frames, params_file, score_frames;
  Arguments a;
  a.text("--frames", &frames).text("--out", &t.out).text("--grid", &t.grid_file).text("--params", &params_file);
  a.text("--score-frames", &score_frames)
      .integer("--every", 1, 100000, &t.every)
      .integer("--threads", 0, 256, &t.threads);
  a.flag("--quiet", &t.quiet);
  a.parse(args);
  t.help = a.help();
  if (t.help) return t;
  const std::vector<std::string> dirs = splitList(frames);
  if (dirs.empty()) throw ConfigError("tune: --frames DIR[,DIR2...] is required (see --help)");
  if (t.out.empty()) throw ConfigError("tune: --out DIR is required (see --help)");
  t.grid = t.grid_file.empty() ? defaultGrid() : loadGrid(t.grid_file);
  t.base = paramsOrDefault(params_file);
  // One detector serves every folder: the focal length when their cameras share it, else unknown.
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const double focal = framesFocalPx(dirs[i]);
    if (i == 0) t.base.focal_px = focal;
    if (focal != t.base.focal_px) t.base.focal_px = 0.0;
  }
  for (const auto& d : dirs) {
    vision::Sequence s = loadSequenceOrFail(d);
    if (t.every > 1) {
      std::vector<vision::SequenceFrame> kept;
      for (std::size_t i = 0; i < s.frames.size(); i += static_cast<std::size_t>(t.every)) kept.push_back(s.frames[i]);
      s.frames = std::move(kept);
    }
    t.sequences.push_back(std::move(s));
  }
  if (!score_frames.empty()) t.heldout = loadSequenceOrFail(score_frames);

  // Every combination; those differing only in covariance_scale share one detector run.
  std::size_t total = 1;
  for (const auto& g : t.grid) total *= g.values.size();
  if (total > 5000)
    throw ConfigError((t.grid_file.empty() ? "--grid" : t.grid_file) + ": " + std::to_string(total) +
                      " combinations (accepted: at most 5000)");
  std::vector<std::size_t> index(t.grid.size(), 0);
  std::vector<double> base_values;  // each axis' value in the base parameters
  for (const auto& g : t.grid) base_values.push_back(vision::getParameter(t.base, g.name));
  for (std::size_t k = 0; k < total; ++k) {
    Combination c;
    c.params = t.base;
    for (std::size_t g = 0, rest = k; g < t.grid.size(); ++g) {
      // The last axis varies fastest.
      const std::size_t gi = t.grid.size() - 1 - g;
      index[gi] = rest % t.grid[gi].values.size();
      rest /= t.grid[gi].values.size();
    }
    for (std::size_t g = 0; g < t.grid.size(); ++g) {
      c.values.push_back(t.grid[g].values[index[g]]);
      vision::setParameter(c.params, t.grid[g].name, c.values.back());
      if (c.values.back() != base_values[g]) ++c.changed;
    }
    try {
      vision::validate(c.params);
    } catch (const std::invalid_argument& e) {
      t.skipped.push_back(e.what());
      continue;
    }
    // The detector run: these parameters with the base covariance_scale.
    // Scaling the covariances afterwards is exact only without a line model
    // error, which is added unscaled: with one, every scale runs on its own.
    vision::DetectorParams run_params = c.params;
    if (c.params.line_model_sigma_px == 0.0) {
      run_params.covariance_scale = t.base.covariance_scale;
      c.cov_factor = c.params.covariance_scale / t.base.covariance_scale;
    }
    std::size_t run = t.detectors.size();
    for (std::size_t r = 0; r < t.detectors.size(); ++r) {
      const auto& p = t.detectors[r].params();
      bool same = true;
      for (const auto& info : vision::parameterTable()) same = same && p.*info.member == run_params.*info.member;
      if (same) run = r;
    }
    if (run == t.detectors.size()) t.detectors.emplace_back(run_params);
    c.run = run;
    t.combos.push_back(c);
  }
  if (t.combos.empty())
    throw ConfigError((t.grid_file.empty() ? "--grid" : t.grid_file) + ": no valid combination (" +
                      (t.skipped.empty() ? "empty grid" : t.skipped.front()) + ")");
  return t;
}

}  // namespace

int tuneCommand(const std::vector<std::string>& args) {
  const World& world = World::get();
  TuneSetup setup;
  together(world, [&] { setup = tuneSetup(args); });
  if (setup.help) {
    if (world.root()) std::cout << tuneHelp();
    return 0;
  }
  const bool quiet = setup.quiet;
  const long every = setup.every, threads = setup.threads;
  const std::vector<GridAxis>& grid = setup.grid;
  const std::vector<vision::Sequence>& sequences = setup.sequences;
  const std::optional<vision::Sequence>& heldout = setup.heldout;
  const std::vector<vision::RunwayDetector>& detectors = setup.detectors;
  const std::vector<std::string>& skipped = setup.skipped;
  std::vector<Combination>& combos = setup.combos;
  std::optional<ResultDir> dir;
  onRoot(world, [&] { dir.emplace(setup.out); });
  auto file = [&](const std::string& name) { return dir ? dir->file(name) : std::string(); };
  const auto started = std::chrono::steady_clock::now();
  if (!quiet && world.root())
    std::fprintf(stderr, "tune: %zu combinations (%zu detector runs, %zu invalid skipped) on %zu sequence(s)\n",
                 combos.size(), detectors.size(), skipped.size(), sequences.size());
  // results[run] = evaluated frames of every tuning sequence, pooled (on rank 0).
  std::vector<std::vector<vision::EvaluatedFrame>> pooled(detectors.size());
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    vision::RunOptions options;
    options.threads = static_cast<int>(threads);
    options.progress = rankProgress(world, "tune " + sequences[s].dir, quiet);
    const auto results = runDetectorsOnRanks(world, sequences[s], detectors, options);
    for (std::size_t r = 0; r < results.size(); ++r) {
      auto frames_r = vision::evaluatedFrames(sequences[s], results[r]);
      pooled[r].insert(pooled[r].end(), frames_r.begin(), frames_r.end());
    }
  }
  // Rank 0 scores the combinations, writes the tuning files and says which is best.
  std::size_t best = 0;
  const std::string command_line = commandLine("tune", args);
  std::ostringstream md;
  onRoot(world, [&] {
    for (Combination& c : combos) {
      std::vector<vision::EvaluatedFrame> frames_c = pooled[c.run];
      if (c.cov_factor != 1.0)
        for (auto& f : frames_c)
          for (auto& d : f.result.corners) d.cov_px2 *= c.cov_factor;
      c.summary = vision::summarize(frames_c);
      const TuneScore t = tuneScore(c.summary);
      c.feasible = t.feasible;
      c.score = t.score;
    }
    for (std::size_t k = 1; k < combos.size(); ++k)
      if (better(combos[k], combos[best])) best = k;
    const Combination& chosen = combos[best];

    {
      std::string header;
      for (const auto& g : grid) header += g.name + ",";
      header +=
          "detection_rate,rms_px,p95_px,max_px,gross_rate,nees_per_dof,p95_below_4km_px,rms_below_4km_px,"
          "four_corner_rate,false_detection_frames,time_ms_mean,feasible,score,best";
      CsvWriter csv(file("tuning.csv"), header);
      for (std::size_t k = 0; k < combos.size(); ++k) {
        const Combination& c = combos[k];
        const ErrorStats& o = c.summary.overall;
        std::vector<double> row = c.values;
        row.insert(row.end(), {o.detection_rate, o.rms_px, o.p95_px, o.max_px, o.gross_rate, o.nees_per_dof,
                               c.summary.below_4km.p95_px, c.summary.below_4km.rms_px, c.summary.four_corner_rate,
                               static_cast<double>(c.summary.false_detection_frames), c.summary.time_ms_mean,
                               c.feasible ? 1.0 : 0.0, c.score, k == best ? 1.0 : 0.0});
        csv.row(row, 8);
      }
      csv.close();
    }
    writeDetectorParams(file("best_params.yaml"), chosen.params,
                        "Best detector parameters of `" + command_line +
                            "`\n(score: maximum detection rate with gross "
                            "<= 0.5 %, RMS and p95 below 4 km <= 0.7 and 1.5 px; ties by RMS)");
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    md << "# Detector tuning\n\n`" << command_line << "`\n\n"
       << "- tuning sequences (pooled, cold mode" << (every > 1 ? ", one frame in " + std::to_string(every) : "")
       << "): ";
    for (const auto& s : sequences)
      md << "`" << s.dir << "` (" << s.frames.size() << " frames, " << s.visibility << ") ";
    md << "\n- " << combos.size() << " combinations, " << detectors.size() << " detector runs, " << skipped.size()
       << " invalid combinations skipped" << (skipped.empty() ? "" : " (e.g. " + skipped.front() + ")") << "; "
       << fixed(wall_s, 1) << " s\n"
       << "- score: feasible when gross <= 0.5 %, RMS and p95 below 4 km <= 0.7 and 1.5 px; score = detection rate "
          "if feasible, "
          "detection rate - 1 otherwise; ties by RMS, then NEES per dof nearest 1\n"
       << "- best: " << (chosen.feasible ? "feasible" : "**no feasible combination**, the best infeasible one")
       << "\n\n"
       << "| parameter | value |\n|---|---:|\n";
    for (std::size_t g = 0; g < grid.size(); ++g)
      md << "| " << grid[g].name << " | " << jsonNumber(chosen.values[g]) << " |\n";
    const ErrorStats& o = chosen.summary.overall;
    const double consistent_scale = chosen.params.covariance_scale * o.nees_per_dof;
    md << "\nOn the tuning sequences: detection " << percent(o.detection_rate) << ", RMS " << fixed(o.rms_px, 3)
       << " px, p95 " << fixed(o.p95_px, 3) << " px, RMS below 4 km " << fixed(chosen.summary.below_4km.rms_px, 3)
       << " px, p95 below 4 km " << fixed(chosen.summary.below_4km.p95_px, 3) << " px, gross " << percent(o.gross_rate)
       << ", NEES per dof " << fixed(o.nees_per_dof, 2) << " (covariance_scale " << jsonNumber(consistent_scale, 3)
       << " would give exactly 1).\n\n";
    std::vector<std::size_t> order(combos.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return better(combos[x], combos[y]); });
    md << "## Ten best combinations\n\n|";
    for (const auto& g : grid) md << " " << g.name << " |";
    md << " detection | RMS (px) | p95 (px) | gross | NEES/dof | feasible |\n|";
    for (std::size_t g = 0; g < grid.size() + 6; ++g) md << "---:|";
    md << "\n";
    for (std::size_t k = 0; k < std::min<std::size_t>(10, order.size()); ++k) {
      const Combination& c = combos[order[k]];
      md << "|";
      for (double v : c.values) md << " " << jsonNumber(v) << " |";
      md << " " << percent(c.summary.overall.detection_rate) << " | " << fixed(c.summary.overall.rms_px, 3) << " | "
         << fixed(c.summary.overall.p95_px, 3) << " | " << percent(c.summary.overall.gross_rate) << " | "
         << fixed(c.summary.overall.nees_per_dof, 2) << " | " << (c.feasible ? "yes" : "no") << " |\n";
    }
    if (heldout) fs::create_directories(file("heldout"));
  });
  best = std::stoul(world.broadcast(std::to_string(best)));
  const Combination& chosen = combos[best];
  if (heldout) {
    RunInfo info;
    info.frames_dir = heldout->dir;
    info.params_file = dir ? dir->finalPath() + "/best_params.yaml" : "";
    info.params = chosen.params;
    info.params.focal_px = framesFocalPx(heldout->dir);  // as eval-detector scores that folder
    vision::RunOptions options;
    options.threads = static_cast<int>(threads);
    options.progress = rankProgress(world, "tune held-out " + heldout->dir, quiet);
    const EvaluationSummary h = evaluateAndWrite(
        world, *heldout, info, options, [&](const std::string& name) { return file("heldout/" + name); },
        command_line + "  (held-out evaluation of best_params.yaml)", quiet);
    const Acceptance acc = acceptance(h);
    md << "\n## Held-out sequence\n\n`" << heldout->dir << "` (" << h.frames << " frames, " << heldout->visibility
       << "): detection " << percent(h.overall.detection_rate) << " (approach, threshold ahead: "
       << percent(h.approach.detection_rate) << "), RMS below 4 km " << fixed(h.below_4km.rms_px, 3)
       << " px, p95 below 4 km " << fixed(h.below_4km.p95_px, 3) << " px, gross " << percent(h.overall.gross_rate)
       << ", NEES per dof " << fixed(h.overall.nees_per_dof, 2) << ": " << (acc.all() ? "**pass**" : "**FAIL**")
       << " (details in [heldout/report.md](heldout/report.md)).\n";
  }
  onRoot(world, [&] {
    writeTextFile(file("report.md"), md.str() + tradeoffFigure(file("plots"), combos, chosen, quiet));
    dir->commit("tune");
    const ErrorStats& o = chosen.summary.overall;
    if (!quiet)
      std::fprintf(stderr, "tune: best detection %.2f %% (RMS %.3f px, %s); wrote %s\n", 100.0 * o.detection_rate,
                   o.rms_px, chosen.feasible ? "feasible" : "infeasible", dir->finalPath().c_str());
  });
  return 0;
}

}  // namespace hybridnav::app
