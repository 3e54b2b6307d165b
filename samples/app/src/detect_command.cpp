// `hybridnav detect`: the runway corners of one image, JSON on stdout.
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hybridnav/app/arguments.hpp"
#include "hybridnav/app/camera_loader.hpp"
#include "hybridnav/app/config.hpp"
#include "hybridnav/app/detector_commands.hpp"
#include "hybridnav/app/detector_params.hpp"
#include "hybridnav/app/image_video.hpp"
#include "hybridnav/app/results.hpp"
#include "hybridnav/geometry/video_measurement.hpp"
#include "hybridnav/vision/detector.hpp"
#include "hybridnav/vision/evaluation.hpp"

namespace hybridnav::app {
namespace {

std::string detectHelp() {
  return "usage: hybridnav detect --image F [--camera F] [--prior F] [--params F]\n"
         "Detects the landing runway's threshold corners in one complete PNG or JPEG image of at most\n"
         "8192 x 8192 px and prints on stdout\n"
         "  {\"corners\": [{\"corner\": \"near_left\", \"u_px\": 0, \"v_px\": 0, \"cov_px2\": [[0,0],[0,0]],\n"
         "                \"confidence\": 0}], \"time_ms\": 0}\n"
         "(an empty list when nothing is found); u right, v down, the centre of the top-left pixel is (0, 0);\n"
         "\"markings\": one line of what the runway's painted markings said (side and threshold stripes found,\n"
         "edges or threshold moved onto them), when a runway was found and checked; \"lines\": the runway's fitted\n"
         "edges and end lines (\"left\", \"right\", \"near\", \"far\": a point \"u_px\", \"v_px\" and the unit direction\n"
         "\"du\", \"dv\"), when found; \"contrast\": the image searched (\"vegetation\" index or \"grey\" level, see the\n"
         "parameter channel); \"reason\": why no corner\n"
         "was reported (absent when some were).\n"
         "  --camera F   camera asset (format of assets/cameras/cockpit.yaml): each corner adds its camera angles\n"
         "               \"alpha_u_rad\", \"alpha_v_rad\" (tan alpha = normalised undistorted coordinate) and\n"
         "               \"cov_rad2\"; the image must have the camera's size; its focal length bounds the runway\n"
         "               length the two ends' widths may imply (parameter max_length_widths; without a camera\n"
         "               a 120 deg field of view is assumed)\n"
         "  --prior F    YAML or JSON predicted corners, tracking mode (search near them):\n"
         "               {corners: [{corner: near_left, u_px: 612.3, v_px: 540.1, sigma_px: 3}, ...]}\n"
         "               (or cov_px2: [[a, b], [b, c]] instead of sigma_px)\n"
         "  --params F   detector parameters YAML (see `hybridnav tune`, best_params.yaml; default:\n"
         "               assets/detector/msaa4.yaml, tuned for 4x anti-aliased frames, render's default;\n"
         "               assets/detector/point_sampled.yaml for point-sampled ones)\n";
}

std::string matrixJson(const Eigen::Matrix2d& m, int digits) {
  return "[[" + jsonNumber(m(0, 0), digits) + ", " + jsonNumber(m(0, 1), digits) + "], [" + jsonNumber(m(1, 0), digits) + ", " +
         jsonNumber(m(1, 1), digits) + "]]";
}

}  // namespace

std::vector<vision::CornerPrior> priorsFromNode(const YAML::Node& root, const std::string& path) {
  auto line = [&](const YAML::Node& n) { return path + ":" + std::to_string(n.Mark().line + 1) + ": "; };
  if (!root.IsMap() || !root["corners"] || !root["corners"].IsSequence())
    throw ConfigError(path + ": expected {corners: [{corner, u_px, v_px, sigma_px | cov_px2}, ...]}");
  for (const auto& item : root)
    if (item.first.as<std::string>() != "corners")
      throw ConfigError(line(item.first) + item.first.as<std::string>() + ": unknown key (accepted: corners)");
  std::vector<vision::CornerPrior> priors;
  std::size_t i = 0;
  for (const auto& entry : root["corners"]) {
    const std::string key = "corners." + std::to_string(i++);
    if (!entry.IsMap()) throw ConfigError(line(entry) + key + ": expected a mapping");
    for (const auto& item : entry) {
      const std::string k = item.first.as<std::string>();
      if (k != "corner" && k != "u_px" && k != "v_px" && k != "sigma_px" && k != "cov_px2")
        throw ConfigError(line(item.first) + key + "." + k +
                          ": unknown key (accepted: corner, u_px, v_px, sigma_px, cov_px2)");
    }
    vision::CornerPrior prior;
    const YAML::Node name = entry["corner"];
    const std::string text = name && name.IsScalar() ? name.as<std::string>() : "";
    if (!geometry::parseCornerName(text, prior.corner))
      throw ConfigError(line(name ? name : entry) + key + ".corner: '" + text +
                        "' (accepted: near_left, near_right, far_left, far_right)");
    for (const char* k : {"u_px", "v_px"})
      if (!entry[k]) throw ConfigError(line(entry) + key + "." + k + ": required");
    prior.uv = {yamlNumber(entry["u_px"], line(entry["u_px"]) + key + ".u_px"),
                yamlNumber(entry["v_px"], line(entry["v_px"]) + key + ".v_px")};
    if (entry["sigma_px"] && entry["cov_px2"])
      throw ConfigError(line(entry) + key + ": give sigma_px or cov_px2, not both");
    if (entry["sigma_px"]) {
      const double s = yamlNumber(entry["sigma_px"], line(entry["sigma_px"]) + key + ".sigma_px");
      if (!(s > 0.0 && s <= 1000.0))
        throw ConfigError(line(entry["sigma_px"]) + key + ".sigma_px: " + std::to_string(s) +
                          " (accepted: (0, 1000] px)");
      prior.cov_px2 = Eigen::Matrix2d::Identity() * s * s;
    } else if (entry["cov_px2"]) {
      const YAML::Node c = entry["cov_px2"];
      const std::string where = line(c) + key + ".cov_px2";
      if (!c.IsSequence() || c.size() != 2 || !c[0].IsSequence() || c[0].size() != 2 || !c[1].IsSequence() ||
          c[1].size() != 2)
        throw ConfigError(where + ": expected [[a, b], [b, c]]");
      for (int r = 0; r < 2; ++r)
        for (int q = 0; q < 2; ++q) prior.cov_px2(r, q) = yamlNumber(c[r][q], where);
      if (std::abs(prior.cov_px2(0, 1) - prior.cov_px2(1, 0)) > 1e-9 * prior.cov_px2.norm() ||
          !(prior.cov_px2(0, 0) > 0.0) || !(prior.cov_px2.determinant() > 0.0))
        throw ConfigError(where + ": not a symmetric positive definite matrix");
    } else {
      throw ConfigError(line(entry) + key + ": sigma_px or cov_px2 required");
    }
    priors.push_back(prior);
  }
  return priors;
}

std::vector<vision::CornerPrior> loadCornerPriors(const std::string& path) {
  return priorsFromNode(loadYamlFile(path, "prior file"), path);
}

std::vector<vision::CornerPrior> parseCornerPriors(const std::string& yaml, const std::string& name) {
  return priorsFromNode(parseYamlText(yaml, name), name);
}

int detectCommand(const std::vector<std::string>& args) {
  std::string image_path, camera_path, prior_path, params_path;
  Arguments a;
  a.text("--image", &image_path).text("--camera", &camera_path).text("--prior", &prior_path);
  a.text("--params", &params_path);
  a.parse(args);
  if (a.help()) {
    std::cout << detectHelp();
    return 0;
  }
  if (image_path.empty()) throw ConfigError("detect: --image F is required (see --help)");
  vision::DetectorParams params = loadDetectorParams(params_path.empty() ? defaultDetectorParamsPath() : params_path);
  std::optional<geometry::Camera> camera;
  if (!camera_path.empty()) camera = loadCamera(camera_path);
  const std::vector<vision::CornerPrior> priors =
      prior_path.empty() ? std::vector<vision::CornerPrior>{} : loadCornerPriors(prior_path);
  cv::Mat image;
  try {
    image = vision::readImage(image_path);
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
  if (camera && (image.cols != camera->intrinsics.width || image.rows != camera->intrinsics.height))
    throw ConfigError(image_path + ": " + std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                      " px, but the camera " + camera_path + " is " + std::to_string(camera->intrinsics.width) + " x " +
                      std::to_string(camera->intrinsics.height) + " px");
  if (camera) params.focal_px = camera->intrinsics.fx;
  const vision::RunwayDetector detector(params);
  const auto t0 = std::chrono::steady_clock::now();
  const vision::Detection detection = detector.detect(image, priors);
  const double time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream o;
  o << "{\"corners\": [";
  for (std::size_t i = 0; i < detection.corners.size(); ++i) {
    const vision::CornerDetection& c = detection.corners[i];
    o << (i ? ", " : "") << "{\"corner\": \"" << geometry::cornerName(c.corner) << "\", \"u_px\": " << jsonNumber(c.uv.x(), 10)
      << ", \"v_px\": " << jsonNumber(c.uv.y(), 10) << ", \"cov_px2\": " << matrixJson(c.cov_px2, 6)
      << ", \"confidence\": " << jsonNumber(c.confidence, 4);
    if (camera) {
      const geometry::VideoAngleMeasurement m =
          geometry::pixelMeasurement(camera->intrinsics, 0.0, c.corner, c.uv, c.cov_px2, c.confidence);
      o << ", \"alpha_u_rad\": " << jsonNumber(m.alpha_u_rad, 10) << ", \"alpha_v_rad\": " << jsonNumber(m.alpha_v_rad, 10)
        << ", \"cov_rad2\": " << matrixJson(m.cov_rad2, 6);
    }
    o << "}";
  }
  o << "], \"time_ms\": " << jsonNumber(time_ms, 4);
  if (!detection.contrast.empty()) o << ", \"contrast\": \"" << detection.contrast << "\"";
  // The fitted lines (the runway found, whether or not its corners were
  // reported): a point on each and its unit direction, for overlays.
  const std::pair<const char*, const std::optional<vision::ImageLine>*> lines[] = {
      {"left", &detection.left}, {"right", &detection.right}, {"near", &detection.near_line}, {"far", &detection.far_line}};
  bool any_line = false;
  for (const auto& [name, line] : lines) {
    if (!*line) continue;
    o << (any_line ? ", " : ", \"lines\": {") << "\"" << name << "\": {\"u_px\": " << jsonNumber((*line)->centroid.x(), 8)
      << ", \"v_px\": " << jsonNumber((*line)->centroid.y(), 8) << ", \"du\": " << jsonNumber((*line)->direction.x(), 8)
      << ", \"dv\": " << jsonNumber((*line)->direction.y(), 8) << ", \"points\": " << (*line)->points << "}";
    any_line = true;
  }
  if (any_line) o << "}";
  if (detection.markings) o << ", \"markings\": \"" << detection.markings->summary() << "\"";
  if (!detection.reason.empty()) o << ", \"reason\": \"" << jsonEscape(detection.reason) << "\"";
  o << "}\n";
  std::cout << o.str();
  return 0;
}

}  // namespace hybridnav::app
