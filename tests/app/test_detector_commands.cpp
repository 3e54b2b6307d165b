// detect, eval-detector and tune: bad inputs give one-line errors naming the
// file or key; detect on an image without runway prints an empty list; the
// parameter YAML round-trips.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "command_capture.hpp"
#include "hybridnav/app/commands.hpp"
#include "hybridnav/app/config.hpp"
#include "hybridnav/app/detector_commands.hpp"
#include "hybridnav/app/detector_params.hpp"
#include "hybridnav/vision/evaluation.hpp"

using Catch::Matchers::Contains;
using hybridnav::app::runCommand;
namespace fs = std::filesystem;

namespace {

using hybridnav::test::Captured;
Captured run(const std::string& command, const std::vector<std::string>& args) {
  return hybridnav::test::runCaptured(command, args);
}

bool oneLine(const std::string& s) {
  return !s.empty() && s.find('\n') == s.size() - 1;
}

fs::path tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("hybridnav_detcmd_" + name);
  fs::remove_all(p);
  fs::remove_all(p.string() + ".partial");
  fs::create_directories(p);
  return p;
}

void writeFile(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

/// A small uniform grass-green image: no runway in it.
fs::path grassImage(const fs::path& dir, const std::string& name = "grass.png") {
  const cv::Mat image(48, 64, CV_8UC3, cv::Scalar(40, 120, 60));
  const fs::path p = dir / name;
  fs::create_directories(p.parent_path());
  REQUIRE(cv::imwrite(p.string(), image));
  return p;
}

/// A three-frame sequence of grass images, nothing visible.
fs::path grassSequence(const std::string& name) {
  const fs::path dir = tempDir(name);
  writeFile(dir / "config_used.yaml", "render.visibility: cat1\n");
  std::string frames = "frame,t_s,file,x_l_m,y_l_m,z_l_m,height_m,distance_to_threshold_m\n";
  std::string gt = "frame,t_s,corner,u_px,v_px,visible,range_m\n";
  for (int f = 0; f < 3; ++f) {
    const std::string file = "frames/00000" + std::to_string(f) + ".png";
    grassImage(dir, file);
    frames += std::to_string(f) + ",0," + file + ",0,0,-100,100,9000\n";
    for (const char* c : {"near_left", "near_right", "far_left", "far_right"})
      gt += std::to_string(f) + ",0," + c + ",nan,nan,0,9000\n";
  }
  writeFile(dir / "frames.csv", frames);
  writeFile(dir / "groundtruth.csv", gt);
  return dir;
}

}  // namespace

TEST_CASE("detect: an image without runway gives an empty list", "[app][detector]") {
  const fs::path dir = tempDir("detect_empty");
  const Captured c = run("detect", {"--image", grassImage(dir).string()});
  INFO(c.err);
  REQUIRE(c.code == 0);
  CHECK_THAT(c.out, Contains("{\"corners\": [], \"time_ms\": "));
  // Why nothing was found: an image of grass has no pavement outline.
  CHECK_THAT(c.out, Contains("\"reason\": \"no edge segment\"") || Contains("\"reason\": \"no pair of runway edges\""));
  CHECK(oneLine(c.out));
}

TEST_CASE("detect: bad inputs name the file or key", "[app][detector]") {
  const fs::path dir = tempDir("detect_bad");
  const std::string image = grassImage(dir).string();
  {
    const Captured c = run("detect", {"--image", (dir / "missing.png").string()});
    CHECK(c.code == 2);
    CHECK(oneLine(c.err));
    CHECK_THAT(c.err, Contains("missing.png"));
  }
  {
    writeFile(dir / "text.png", "not an image\n");
    const Captured c = run("detect", {"--image", (dir / "text.png").string()});
    CHECK(c.code == 2);
    CHECK(oneLine(c.err));
    CHECK_THAT(c.err, Contains("text.png: not a PNG or JPEG image"));
  }
  {
    writeFile(dir / "params.yaml", "canny_low: 20\ncanny_lo: 5\n");
    const Captured c = run("detect", {"--image", image, "--params", (dir / "params.yaml").string()});
    CHECK(c.code == 2);
    CHECK(oneLine(c.err));
    CHECK_THAT(c.err, Contains("params.yaml:2: canny_lo: unknown key (accepted: channel,"));
  }
  {
    writeFile(dir / "range.yaml", "min_confidence: 3\n");
    const Captured c = run("detect", {"--image", image, "--params", (dir / "range.yaml").string()});
    CHECK(c.code == 2);
    CHECK(oneLine(c.err));
    CHECK_THAT(c.err, Contains("range.yaml:1: min_confidence"));
    CHECK_THAT(c.err, Contains("[0, 1]"));
  }
  {
    writeFile(dir / "prior.yaml", "corners:\n  - {corner: near_middle, u_px: 1, v_px: 2, sigma_px: 3}\n");
    const Captured c = run("detect", {"--image", image, "--prior", (dir / "prior.yaml").string()});
    CHECK(c.code == 2);
    CHECK(oneLine(c.err));
    CHECK_THAT(c.err, Contains("prior.yaml:2: corners.0.corner: 'near_middle'"));
  }
  {
    writeFile(dir / "prior.json", "{\"corners\": [{\"corner\": \"far_left\", \"u_px\": 1, \"v_px\": 2}]}\n");
    const Captured c = run("detect", {"--image", image, "--prior", (dir / "prior.json").string()});
    CHECK(c.code == 2);
    CHECK_THAT(c.err, Contains("prior.json:1: corners.0: sigma_px or cov_px2 required"));
  }
  {
    // The default camera is 1280 x 1024: the 64 x 48 image does not fit it.
    const std::string camera = std::string(HYBRIDNAV_SOURCE_DIR) + "/assets/cameras/cockpit.yaml";
    const Captured c = run("detect", {"--image", image, "--camera", camera});
    CHECK(c.code == 2);
    CHECK_THAT(c.err, Contains("grass.png: 64 x 48 px, but the camera"));
  }
  CHECK(run("detect", {}).code == 2);
  CHECK(run("detect", {"--help"}).code == 0);
}

TEST_CASE("detect: a prior (tracking mode) on an image without runway", "[app][detector]") {
  const fs::path dir = tempDir("detect_prior");
  writeFile(dir / "prior.yaml",
            "corners:\n  - {corner: near_left, u_px: 20, v_px: 30, sigma_px: 3}\n"
            "  - {corner: near_right, u_px: 40, v_px: 30, cov_px2: [[9, 0], [0, 9]]}\n");
  const Captured c = run("detect", {"--image", grassImage(dir).string(), "--prior", (dir / "prior.yaml").string()});
  REQUIRE(c.code == 0);
  CHECK_THAT(c.out, Contains("\"corners\": []"));
}

TEST_CASE("eval-detector: a sequence without runway, and bad inputs", "[app][detector]") {
  const fs::path seq = grassSequence("eval_seq");
  const fs::path out = fs::temp_directory_path() / "hybridnav_detcmd_eval_out";
  fs::remove_all(out);
  const Captured c = run("eval-detector", {"--frames", seq.string(), "--out", out.string(), "--quiet"});
  REQUIRE(c.code == 0);
  std::ifstream in(out / "detector_summary.json");
  std::stringstream text;
  text << in.rdbuf();
  const std::string json = text.str();
  for (const char* key : {"\"frames\": 3", "\"corners_visible\": 0", "\"detection_rate\"", "\"rms_px\"", "\"p95_px\"",
                          "\"max_px\"", "\"gross_rate\"", "\"by_range\"", "\"0-1km\"", "\"1-2km\"", "\"2-4km\"",
                          "\"4-8km\"", "\"nees_per_dof\"", "\"visibility\": \"cat1\"", "\"mode\": \"cold\"",
                          "\"missed_by_reason\": {}"})  // no eligible corner, so no frame missed
    CHECK_THAT(json, Contains(key));
  for (const char* f : {"report.md", "detections.csv", "hybridnav.json"}) CHECK(fs::exists(out / f));
  std::ifstream csv(out / "detections.csv");
  std::string header;
  std::getline(csv, header);
  CHECK_THAT(header, Contains("frame,t_s,corner,u_px,v_px,cov_uu,cov_uv,cov_vv,confidence,gt_u_px,gt_v_px,error_px,"
                              "range_m,visible"));
  // Tracking mode runs too.
  CHECK(run("eval-detector", {"--frames", seq.string(), "--out", out.string(), "--quiet", "--mode", "track"}).code ==
        0);

  {
    const Captured bad = run("eval-detector", {"--frames", (seq / "nowhere").string(), "--out", out.string()});
    CHECK(bad.code == 2);
    CHECK(oneLine(bad.err));
    CHECK_THAT(bad.err, Contains("nowhere"));
  }
  {
    const fs::path broken = grassSequence("eval_broken");
    writeFile(broken / "groundtruth.csv", "frame,t_s,corner,u_px,v_px,visible,range_m\n0,0,near_left,1,2,yes,3\n");
    const Captured bad = run("eval-detector", {"--frames", broken.string(), "--out", out.string()});
    CHECK(bad.code == 2);
    CHECK(oneLine(bad.err));
    CHECK_THAT(bad.err, Contains("groundtruth.csv:2: column visible: 'yes'"));
  }
  {
    const Captured bad = run("eval-detector", {"--frames", seq.string(), "--out", out.string(), "--mode", "warm"});
    CHECK(bad.code == 2);
    CHECK_THAT(bad.err, Contains("--mode 'warm'"));
  }
}

TEST_CASE("tune's score: detection among the combinations accurate below 4 km, as the acceptance requires", "[app][detector]") {
  hybridnav::vision::EvaluationSummary s;
  s.overall.detection_rate = 0.9;
  s.overall.gross_rate = 0.0;
  s.below_4km.rms_px = 0.69;
  s.below_4km.p95_px = 1.49;
  CHECK(hybridnav::app::tuneScore(s).feasible);
  CHECK(hybridnav::app::tuneScore(s).score == Approx(0.9));
  auto infeasible = [](hybridnav::vision::EvaluationSummary t) {
    const hybridnav::app::TuneScore score = hybridnav::app::tuneScore(t);
    return !score.feasible && score.score == Approx(t.overall.detection_rate - 1.0);
  };
  hybridnav::vision::EvaluationSummary t = s;
  t.below_4km.rms_px = 0.71;  // every other figure fine: the RMS below 4 km alone decides
  CHECK(infeasible(t));
  t = s;
  t.below_4km.p95_px = 1.51;
  CHECK(infeasible(t));
  t = s;
  t.overall.gross_rate = 0.006;
  CHECK(infeasible(t));
  t = s;
  t.below_4km.rms_px = std::numeric_limits<double>::quiet_NaN();  // nothing reported below 4 km
  t.below_4km.p95_px = std::numeric_limits<double>::quiet_NaN();
  CHECK(infeasible(t));
  // Any feasible combination beats every infeasible one, whatever its detection.
  t = s;
  t.overall.detection_rate = 1.0;
  t.below_4km.rms_px = 0.8;
  hybridnav::vision::EvaluationSummary low = s;
  low.overall.detection_rate = 0.1;
  CHECK(hybridnav::app::tuneScore(low).score > hybridnav::app::tuneScore(t).score);
}

TEST_CASE("tune: a small grid on a sequence, and bad grids", "[app][detector]") {
  const fs::path seq = grassSequence("tune_seq");
  const fs::path dir = tempDir("tune_cfg");
  const fs::path out = fs::temp_directory_path() / "hybridnav_detcmd_tune_out";
  fs::remove_all(out);
  writeFile(dir / "grid.yaml", "hough_threshold: [12, 18]\ncovariance_scale: [1, 2]\n");
  const Captured c = run("tune", {"--frames", seq.string(), "--out", out.string(), "--grid",
                                  (dir / "grid.yaml").string(), "--score-frames", seq.string(), "--quiet"});
  REQUIRE(c.code == 0);
  std::ifstream csv(out / "tuning.csv");
  std::string header, line;
  std::getline(csv, header);
  CHECK_THAT(header, Contains("hough_threshold,covariance_scale,detection_rate,rms_px,p95_px"));
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  CHECK(rows == 4);
  CHECK(fs::exists(out / "best_params.yaml"));
  CHECK(fs::exists(out / "heldout" / "detector_summary.json"));
  CHECK_NOTHROW(hybridnav::app::loadDetectorParams((out / "best_params.yaml").string()));

  // A gate no corner comes near leaves every combination tied: the base
  // parameters' value is kept, wherever it stands in the grid.
  writeFile(dir / "base.yaml", "max_sigma_px: 100\n");
  writeFile(dir / "gates.yaml", "max_sigma_px: [60, 100, 80]\n");
  fs::remove_all(out);
  REQUIRE(run("tune", {"--frames", seq.string(), "--out", out.string(), "--grid", (dir / "gates.yaml").string(),
                       "--params", (dir / "base.yaml").string(), "--quiet"})
              .code == 0);
  CHECK(hybridnav::app::loadDetectorParams((out / "best_params.yaml").string()).max_sigma_px == 100.0);

  writeFile(dir / "bad_key.yaml", "hough_thresold: [12, 18]\n");
  Captured bad =
      run("tune", {"--frames", seq.string(), "--out", out.string(), "--grid", (dir / "bad_key.yaml").string()});
  CHECK(bad.code == 2);
  CHECK(oneLine(bad.err));
  CHECK_THAT(bad.err, Contains("bad_key.yaml:1: hough_thresold: unknown key (accepted:"));
  writeFile(dir / "bad_value.yaml", "blur_sigma_px: [1, 99]\n");
  bad = run("tune", {"--frames", seq.string(), "--out", out.string(), "--grid", (dir / "bad_value.yaml").string()});
  CHECK(bad.code == 2);
  CHECK_THAT(bad.err, Contains("bad_value.yaml:1: blur_sigma_px"));
  CHECK_THAT(bad.err, Contains("[0, 5]"));
  bad = run("tune", {"--out", out.string()});
  CHECK(bad.code == 2);
  CHECK_THAT(bad.err, Contains("--frames"));
}

TEST_CASE("tune: covariance_scale values share a detector run only without a line model error",
          "[app][detector]") {
  // Scaling the covariances after one run is exact for covariance_scale
  // alone (NEES exactly inversely proportional); line_model_sigma_px is
  // added unscaled, so with it each scale must run the detector itself.
  const std::string seq = std::string(HYBRIDNAV_SOURCE_DIR) + "/tests/data/lfbo_frames";
  const fs::path dir = tempDir("tune_model");
  writeFile(dir / "grid.yaml", "covariance_scale: [1, 4]\n");
  auto neesRatio = [&](const std::string& base) {
    writeFile(dir / "base.yaml", base);
    const fs::path out = fs::temp_directory_path() / "hybridnav_detcmd_tune_model_out";
    fs::remove_all(out);
    const Captured c = run("tune", {"--frames", seq, "--out", out.string(), "--grid", (dir / "grid.yaml").string(),
                                    "--params", (dir / "base.yaml").string(), "--quiet"});
    REQUIRE(c.code == 0);
    std::ifstream csv(out / "tuning.csv");
    std::string line;
    std::getline(csv, line);  // header: covariance_scale, detection_rate, rms_px, p95_px, max_px, gross_rate, nees_per_dof
    std::vector<double> nees;
    while (std::getline(csv, line)) {
      std::stringstream ss(line);
      std::string cell;
      for (int k = 0; k <= 6 && std::getline(ss, cell, ','); ++k)
        if (k == 6) nees.push_back(std::stod(cell));
    }
    REQUIRE(nees.size() == 2);
    REQUIRE(nees[1] > 0.0);
    return nees[0] / nees[1];
  };
  CHECK(neesRatio("edge_quantisation_px: 0.25\n") == Approx(4.0).epsilon(1e-6));
  const double with_model = neesRatio("edge_quantisation_px: 0.25\nline_model_sigma_px: 0.3\n");
  CHECK(with_model < 3.5);
  CHECK(with_model > 1.0);
}

TEST_CASE("detector parameter YAML round-trips", "[app][detector]") {
  hybridnav::vision::DetectorParams p;
  p.canny_low = 17;
  p.canny_high = 61;
  p.covariance_scale = 1.75;
  const std::string yaml = hybridnav::app::detectorParamsYaml(p, "test");
  CHECK_THAT(yaml, Contains("# test"));
  const auto q = hybridnav::app::parseDetectorParams(yaml, "round.yaml");
  for (const auto& info : hybridnav::vision::parameterTable()) CHECK(q.*info.member == p.*info.member);
  CHECK_THROWS_AS(hybridnav::app::parseDetectorParams("canny_low: 80\ncanny_high: 40\n", "pair.yaml"),
                  hybridnav::app::ConfigError);
  CHECK_THROWS_WITH(hybridnav::app::parseDetectorParams("canny_low: abc\n", "text.yaml"),
                    Contains("text.yaml:1: canny_low: 'abc' is not a number"));
}

TEST_CASE("detect on a stored LFBO frame with the camera_used.yaml of its render", "[app][detector]") {
  const std::string dir = std::string(HYBRIDNAV_SOURCE_DIR) + "/tests/data/lfbo_frames";
  const Captured c = run("detect", {"--image", dir + "/frames/000620.png", "--camera", dir + "/camera_used.yaml"});
  INFO(c.err);
  REQUIRE(c.code == 0);
  for (const char* corner : {"near_left", "near_right", "far_left", "far_right"}) CHECK_THAT(c.out, Contains(corner));
  CHECK_THAT(c.out, Contains("\"alpha_u_rad\""));
  // A field of view that contradicts the focal length is refused, naming the key.
  const fs::path bad = fs::temp_directory_path() / "hybridnav_camera_bad_fov.yaml";
  std::ifstream in(dir + "/camera_used.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const auto at = yaml.find("horizontal_fov_deg: ");
  REQUIRE(at != std::string::npos);
  yaml.replace(at, yaml.find('\n', at) - at, "horizontal_fov_deg: 60");
  std::ofstream(bad) << yaml;
  const Captured b = run("detect", {"--image", dir + "/frames/000620.png", "--camera", bad.string()});
  CHECK(b.code != 0);
  CHECK_THAT(b.err, Contains("intrinsics.horizontal_fov_deg"));
}
