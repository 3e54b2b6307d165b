#include "hybridnav/app/plots.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include "hybridnav/fusion/montecarlo.hpp"
#include "hybridnav/geometry/rotation.hpp"

#if HYBRIDNAV_HAVE_RENDER
#include "hybridnav/render/plots.hpp"
#endif

namespace hybridnav::app {

#if HYBRIDNAV_HAVE_RENDER
namespace {

/// One plotted navigation parameter: how to read it from an error, a sigma
/// and epoch statistics (index in the 9-vectors of fusion::EpochStats).
struct Parameter {
  const char* file;
  const char* name;
  const char* unit;
  int index;     ///< 0-2 position n/e/d, 3-5 velocity n/e/d, 6-8 roll/pitch/yaw
  double scale;  ///< to the plotted unit (and -1 turns down into altitude)
};

constexpr double kRadToDeg = geometry::kRadToDeg;
const Parameter kParameters[] = {
    {"north", "north position", "m", 0, 1.0},    {"east", "east position", "m", 1, 1.0},
    {"altitude", "altitude", "m", 2, -1.0},      {"vn", "north velocity", "m/s", 3, 1.0},
    {"ve", "east velocity", "m/s", 4, 1.0},      {"vd", "vertical (down) velocity", "m/s", 5, 1.0},
    {"heading", "heading", "deg", 8, kRadToDeg},
};

double component(const fusion::NavError& e, int index) {
  return index < 3 ? e.position_n_m[index] : index < 6 ? e.velocity_n_mps[index - 3] : e.euler_rad[index - 6];
}
double component(const fusion::NavSigma& s, int index) {
  return index < 3 ? s.position_n_m[index] : index < 6 ? s.velocity_n_mps[index - 3] : s.euler_rad[index - 6];
}

/// The video log of a run (video.csv) as columns by name; empty without one.
std::map<std::string, std::vector<std::string>> videoColumns(const fusion::RunResult& run) {
  std::map<std::string, std::vector<std::string>> columns;
  const auto source = run.source_outputs.find("video");
  if (source == run.source_outputs.end()) return columns;
  const auto file = source->second.files.find("video.csv");
  if (file == source->second.files.end()) return columns;
  std::istringstream in(file->second);
  std::string line;
  std::vector<std::string> names;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::istringstream l(line);
    std::string f;
    while (std::getline(l, f, ',')) fields.push_back(f);
    if (names.empty()) {
      names = fields;
      continue;
    }
    for (std::size_t i = 0; i < names.size() && i < fields.size(); ++i) columns[names[i]].push_back(fields[i]);
  }
  return columns;
}

double number(const std::string& text) {
  try {
    return std::stod(text);
  } catch (const std::exception&) {
    return std::nan("");
  }
}

/// Per corner: detection error against the renderer's truth (px) and the
/// innovation's normalised size, against time.
std::vector<render::PlotSpec> videoPlots(const fusion::RunResult& run) {
  const auto c = videoColumns(run);
  if (c.empty() || !c.count("truth_u_px")) return {};
  const char* corners[] = {"near_left", "near_right", "far_left", "far_right"};
  const render::Color colours[] = {{0.1f, 0.3f, 0.8f}, {0.1f, 0.6f, 0.9f}, {0.8f, 0.3f, 0.1f}, {0.9f, 0.6f, 0.1f}};
  render::PlotSpec error{"video: detected minus true corner (image distance)", "t (s)", "error (px)", {}, false};
  render::PlotSpec nis{"video: normalised innovation squared of each fused corner (2 dof; gates: 9.21 at 99 %, images; 18.4 at 99.99 %)",
                       "t (s)", "NIS", {}, false};
  for (int k = 0; k < 4; ++k) {
    render::PlotSeries e{corners[k], {}, {}, colours[k], 2.0f, render::SeriesStyle::Points};
    render::PlotSeries q{corners[k], {}, {}, colours[k], 2.0f, render::SeriesStyle::Points};
    for (std::size_t i = 0; i < c.at("corner").size(); ++i) {
      if (c.at("corner")[i] != corners[k]) continue;
      const double t = number(c.at("t_s")[i]);
      const double du = number(c.at("det_u_px")[i]) - number(c.at("truth_u_px")[i]);
      const double dv = number(c.at("det_v_px")[i]) - number(c.at("truth_v_px")[i]);
      if (std::isfinite(du) && std::isfinite(dv)) {
        e.x.push_back(t);
        e.y.push_back(std::hypot(du, dv));
      }
      const double n = number(c.at("nis")[i]);
      if (std::isfinite(n)) {
        q.x.push_back(t);
        q.y.push_back(n);
      }
    }
    if (!e.x.empty()) error.series.push_back(e);
    if (!q.x.empty()) nis.series.push_back(q);
  }
  std::vector<render::PlotSpec> out;
  if (!error.series.empty()) out.push_back(error);
  if (!nis.series.empty()) out.push_back(nis);
  return out;
}

}  // namespace
#endif

std::string writeResultPlots(const std::string& plots_dir, const std::vector<fusion::RunResult>& runs, bool quiet) {
  std::ostringstream md;
  md << "\n## Figures\n\n";
#if HYBRIDNAV_HAVE_RENDER
  if (runs.empty()) return md.str() + "No run.\n";
  const std::string folder = std::filesystem::path(plots_dir).filename().string();
  try {
    const auto started = std::chrono::steady_clock::now();
    std::filesystem::create_directories(plots_dir);
    render::PlotRenderer plotter(960, 420);
    int count = 0;
    auto draw = [&](const render::PlotSpec& spec, const std::string& name) {
      plotter.writePng(spec, (std::filesystem::path(plots_dir) / name).string());
      md << "![" << spec.title << "](" << folder << "/" << name << ")\n\n";
      ++count;
    };
    const fusion::RunResult& first = runs.front();
    md << "Navigation error of the first run with the filter's +-3 sigma envelope"
       << (first.sigma.empty() ? " (no filter in this run: error only)" : "") << ".\n\n";
    const std::size_t n = std::min(first.truth.size(), first.nav.size());
    std::vector<double> t(n);
    std::vector<fusion::NavError> errors(n);
    for (std::size_t i = 0; i < n; ++i) {
      errors[i] = fusion::navError(first.nav[i], first.truth[i]);
      t[i] = errors[i].t_s;
    }
    for (const Parameter& p : kParameters) {
      std::vector<double> error(n), sigma(n, std::nan(""));
      for (std::size_t i = 0; i < n; ++i) {
        error[i] = p.scale * component(errors[i], p.index);
        if (i < first.sigma.size()) sigma[i] = std::abs(p.scale) * component(first.sigma[i], p.index);
      }
      draw(render::errorSigmaPlot(p.name, p.unit, t, error, sigma), std::string("error_") + p.file + ".png");
    }
    const std::vector<render::PlotSpec> video = videoPlots(first);
    if (!video.empty()) {
      md << "Video of the first run (video.csv): each measured corner's distance from its true position "
            "(the renderer's ground truth, or the noise-free geometry), and the NIS of each corner the filter "
            "took.\n\n";
      draw(video[0], "video_error.png");
      if (video.size() > 1) draw(video[1], "video_nis.png");
    }
    if (runs.size() > 1) {
      const std::vector<fusion::EpochStats> stats = fusion::epochStats(runs);
      md << "RMS of the error across the " << runs.size()
         << " runs against the mean filter one-sigma, per epoch (close curves: a consistent filter).\n\n";
      std::vector<double> te(stats.size()), rms(stats.size()), sigma(stats.size());
      for (const Parameter& p : kParameters) {
        for (std::size_t i = 0; i < stats.size(); ++i) {
          te[i] = stats[i].t_s;
          rms[i] = std::abs(p.scale) * stats[i].rms[p.index];
          sigma[i] = std::abs(p.scale) * stats[i].sigma[p.index];
        }
        draw(render::rmsSigmaPlot(p.name, p.unit, te, rms, sigma, static_cast<int>(runs.size())),
             std::string("rms_sigma_") + p.file + ".png");
      }
    }
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (!quiet) std::fprintf(stderr, "plots: %d figures in %.2f s\n", count, wall_s);
  } catch (const std::exception& e) {
    if (!quiet) std::fprintf(stderr, "plots: not drawn: %s\n", e.what());
    md << "Figures not drawn: " << e.what() << "\n";
  }
#else
  (void)plots_dir, (void)runs, (void)quiet;
  md << "Figures not drawn: this build has no renderer (configure with -DHYBRIDNAV_BUILD_RENDER=ON and VTK).\n";
#endif
  return md.str();
}

}  // namespace hybridnav::app
