// eval-detector --images: synthetic photographs (the stored rendered frames,
// JPEG-compressed) labelled in LabelMe JSON and in LARD CSV give the same
// figures, which agree with the detector run directly on the JPEGs; the
// outline's points are named by their place whatever their order; an image
// without a runway and an undecodable one are counted; bad labels are
// one-line errors naming the file and entry.
#include <yaml-cpp/yaml.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "command_capture.hpp"
#include "hybridnav/app/commands.hpp"
#include "hybridnav/app/config.hpp"
#include "hybridnav/app/detector_params.hpp"
#include "hybridnav/app/image_video.hpp"
#include "hybridnav/app/photo_labels.hpp"
#include "hybridnav/vision/evaluation.hpp"

using Catch::Matchers::Contains;
using Eigen::Vector2d;
using namespace hybridnav;
namespace fs = std::filesystem;

namespace {

using hybridnav::test::Captured;
Captured run(const std::vector<std::string>& args) { return hybridnav::test::runCaptured("eval-detector", args); }

bool oneLine(const std::string& s) { return !s.empty() && s.find('\n') == s.size() - 1; }

void writeFile(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string point(const Vector2d& p) {
  std::ostringstream o;
  o.precision(10);
  o << "[" << p.x() + 0.5 << ", " << p.y() + 0.5 << "]";  // from the pixel's corner
  return o.str();
}

/// A LabelMe file; `outline` empty: no runway shape (a "tower" instead).
std::string labelMe(const std::string& image, const std::vector<Vector2d>& outline, int w = 1280, int h = 1024) {
  std::ostringstream o;
  o << "{\"version\": \"5.2.1\", \"flags\": {}, \"shapes\": [";
  if (outline.empty()) {
    o << "{\"label\": \"tower\", \"points\": [[10, 10], [20, 30]], \"shape_type\": \"rectangle\"}";
  } else {
    o << "{\"label\": \"runway\", \"points\": [";
    for (std::size_t i = 0; i < outline.size(); ++i) o << (i ? ", " : "") << point(outline[i]);
    o << "], \"group_id\": null, \"shape_type\": \"polygon\", \"flags\": {}}";
  }
  o << "], \"imagePath\": \"../images/" << image << "\", \"imageData\": null, \"imageHeight\": " << h
    << ", \"imageWidth\": " << w << "}\n";
  return o.str();
}

YAML::Node summaryOf(const fs::path& dir) { return YAML::LoadFile((dir / "detector_summary.json").string()); }

}  // namespace

TEST_CASE("photo labels: the outline's points named by their place in the image", "[app][photos]") {
  const Vector2d nl(100, 500), nr(300, 505), fl(190, 300), fr(215, 301);
  for (const auto& order : std::vector<std::vector<Vector2d>>{{nl, nr, fr, fl}, {fr, nl, fl, nr}, {fl, fr, nr, nl}}) {
    const auto c = app::cornersFromOutline(order);
    CHECK(c[0] == nl);
    CHECK(c[1] == nr);
    CHECK(c[2] == fl);
    CHECK(c[3] == fr);
  }
  CHECK_THROWS_AS(app::cornersFromOutline({nl, nr, fl}), std::invalid_argument);
  CHECK_THROWS_AS(app::cornersFromOutline({nl, nl, nl, nl}), std::invalid_argument);
}

TEST_CASE("eval-detector --images: LabelMe and LARD labels of JPEG photographs", "[app][photos][detector]") {
  const fs::path root = fs::temp_directory_path() / "hybridnav_photo_eval";
  fs::remove_all(root);
  fs::create_directories(root / "images");
  fs::create_directories(root / "labelme");
  const std::string data = std::string(HYBRIDNAV_SOURCE_DIR) + "/tests/data/lfbo_frames";
  const vision::Sequence seq = vision::loadSequence(data);
  const vision::RunwayDetector detector(app::loadDetectorParams(app::defaultDetectorParamsPath()));
  std::ostringstream lard;
  lard << "image;height;width;type;x_A;y_A;x_B;y_B;x_C;y_C;x_D;y_D\n";
  long expected_corners = 0, runway_images = 0;
  double expected_e2 = 0.0;
  for (const auto& f : seq.frames) {
    const std::string name = std::to_string(f.frame) + ".jpg";
    const cv::Mat png = cv::imread(f.image_path);
    REQUIRE(cv::imwrite((root / "images" / name).string(), png, {cv::IMWRITE_JPEG_QUALITY, 85}));
    const bool visible = f.truth[0].visible && f.truth[1].visible && f.truth[2].visible && f.truth[3].visible;
    std::vector<Vector2d> outline;
    if (visible) {
      ++runway_images;
      // A polygon drawn round the runway: near left, near right, far right, far left.
      outline = {f.truth[0].uv, f.truth[1].uv, f.truth[3].uv, f.truth[2].uv};
      // LARD: reading order (by rows, then columns).
      std::vector<Vector2d> reading = outline;
      std::sort(reading.begin(), reading.end(),
                [](const Vector2d& a, const Vector2d& b) { return a.y() < b.y() || (a.y() == b.y() && a.x() < b.x()); });
      lard.precision(10);
      lard << name << ";" << png.rows << ";" << png.cols << ";real";
      for (const auto& p : reading) lard << ";" << p.x() + 0.5 << ";" << p.y() + 0.5;
      lard << "\n";
      // What the command should find: the detector on the decoded JPEG.
      const vision::Detection d = detector.detect(cv::imread((root / "images" / name).string()));
      for (const auto& c : d.corners) {
        ++expected_corners;
        expected_e2 += (c.uv - f.truth[static_cast<std::size_t>(c.corner)].uv).squaredNorm();
      }
    }
    writeFile(root / "labelme" / (std::to_string(f.frame) + ".json"), labelMe(name, outline));
  }
  REQUIRE(runway_images == 3);
  REQUIRE(expected_corners > 0);
  // An image that cannot be decoded (a truncated download): skipped and counted.
  {
    const fs::path jpeg = root / "images" / "665.jpg";
    std::string bytes(static_cast<std::size_t>(fs::file_size(jpeg)), '\0');
    std::ifstream(jpeg, std::ios::binary).read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    writeFile(root / "images" / "broken.jpg", bytes.substr(0, bytes.size() / 3));
    writeFile(root / "labelme" / "broken.json",
              labelMe("broken.jpg", {Vector2d(600, 700), Vector2d(700, 700), Vector2d(660, 500), Vector2d(640, 500)}));
  }
  writeFile(root / "lard.csv", lard.str());

  const Captured a = run({"--images", (root / "images").string(), "--labels", (root / "labelme").string(), "--out",
                          (root / "out_labelme").string(), "--quiet"});
  INFO(a.err);
  REQUIRE(a.code == 0);
  const Captured b = run({"--images", (root / "images").string(), "--labels", (root / "lard.csv").string(), "--out",
                          (root / "out_lard").string(), "--quiet"});
  INFO(b.err);
  REQUIRE(b.code == 0);
  const YAML::Node sa = summaryOf(root / "out_labelme"), sb = summaryOf(root / "out_lard");
  CHECK(sa["images"].as<int>() == 5);
  CHECK(sa["evaluated"].as<int>() == 4);
  CHECK(sa["skipped"].as<int>() == 1);
  CHECK(sa["frames_without_runway"].as<int>() == 1);
  CHECK(sa["false_detection_frames"].as<int>() == 0);
  CHECK(sa["confident_false_fixes"].as<int>() == 0);
  CHECK(sa["corners_visible"].as<int>() == 12);
  CHECK(sb["images"].as<int>() == 3);
  CHECK(sb["corners_visible"].as<int>() == 12);
  // The same corners from either format, and the RMS the detector gives on the JPEGs.
  const double rms = std::sqrt(expected_e2 / static_cast<double>(expected_corners));
  CHECK(sa["all_visible"]["detected"].as<long>() == expected_corners);
  CHECK(sb["all_visible"]["detected"].as<long>() == expected_corners);
  CHECK(sa["all_visible"]["rms_px"].as<double>() == Approx(rms).epsilon(1e-4));
  CHECK(sb["all_visible"]["rms_px"].as<double>() == Approx(rms).epsilon(1e-4));
  CHECK(rms < 2.0);
  // detections.csv: the error in percent is the error over its end's labelled width.
  {
    std::ifstream in(root / "out_lard" / "detections.csv");
    std::string line;
    std::getline(in, line);
    long rows = 0;
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
      REQUIRE(f.size() == 15);
      const long frame = std::stol(f[0]);
      const auto it = std::find_if(seq.frames.begin(), seq.frames.end(), [&](const auto& s) { return s.frame == frame; });
      REQUIRE(it != seq.frames.end());
      const bool near = f[1] == "near_left" || f[1] == "near_right";
      const double width = (it->truth[near ? 0 : 2].uv - it->truth[near ? 1 : 3].uv).norm();
      CHECK(std::stod(f[11]) == Approx(width).margin(1e-3));
      CHECK(std::stod(f[12]) == Approx(100.0 * std::stod(f[10]) / width).epsilon(1e-3));
      ++rows;
    }
    CHECK(rows == expected_corners);
  }
  // reliability.csv: every matched corner in one confidence bin.
  {
    std::ifstream in(root / "out_labelme" / "reliability.csv");
    std::string line;
    std::getline(in, line);
    long total = 0, bins = 0;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::vector<std::string> f;
      for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
      REQUIRE(f.size() == 10);
      total += std::stol(f[2]);
      ++bins;
    }
    CHECK(bins == 10);
    CHECK(total == expected_corners);
  }
  CHECK(fs::exists(root / "out_labelme" / "skipped.csv"));

  SECTION("bad labels: one line naming the file and entry, exit 2, nothing written") {
    auto bad = [&](const std::string& labels_name, const std::string& text, const std::string& expected) {
      const fs::path p = root / labels_name;
      writeFile(p, text);
      const fs::path out = root / ("out_bad_" + labels_name);
      const Captured c = run({"--images", (root / "images").string(), "--labels", p.string(), "--out", out.string()});
      INFO(c.err);
      CHECK(c.code == 2);
      CHECK(oneLine(c.err));
      CHECK_THAT(c.err, Contains(expected));
      CHECK_FALSE(fs::exists(out));
    };
    bad("three.json", labelMe("560.jpg", {Vector2d(1, 2), Vector2d(3, 4), Vector2d(5, 1)}),
        "three.json: shapes[0]: runway polygon: 3 points");
    bad("missing.json", labelMe("nowhere.jpg", {Vector2d(600, 700), Vector2d(700, 700), Vector2d(660, 500), Vector2d(640, 500)}),
        "missing.json: image 'nowhere.jpg' is not in");
    bad("outside.json", labelMe("560.jpg", {Vector2d(600, 1700), Vector2d(700, 700), Vector2d(660, 500), Vector2d(640, 500)}),
        "outside.json: shapes[0]: near_left (600.5, 1700.5) is outside the 1280 x 1024 px image");
    bad("columns.csv", "image;width;height;x_A;y_A\n560.jpg;1280;1024;1;2\n", "columns.csv:1: no column 'x_B'");
    bad("number.csv", "image;width;height;x_A;y_A;x_B;y_B;x_C;y_C;x_D;y_D\n560.jpg;1280;1024;1;2;3;x;5;6;7;8\n",
        "number.csv:2: y_B 'x': expected a number");
    bad("twice.csv",
        "image;width;height;x_A;y_A;x_B;y_B;x_C;y_C;x_D;y_D\n560.jpg;1280;1024;10;20;50;20;0;90;60;90\n"
        "560.jpg;1280;1024;10;20;50;20;0;90;60;90\n",
        "twice.csv:3: image '560.jpg' is labelled twice");
  }
  fs::remove_all(root);
}

TEST_CASE("photo labels: the LARD file `export --format lard` writes reads back as the ground truth",
          "[app][photos]") {
  const fs::path root = fs::temp_directory_path() / "hybridnav_photo_lard_export";
  fs::remove_all(root);
  fs::create_directories(root);
  const std::string data = std::string(HYBRIDNAV_SOURCE_DIR) + "/tests/data/lfbo_frames";
  REQUIRE(app::runCommand("export", {"--from", data, "--format", "lard", "--out", (root / "lard.csv").string()}) == 0);
  const auto labels = app::readLardCsv((root / "lard.csv").string());
  const vision::Sequence seq = vision::loadSequence(data);
  REQUIRE(labels.size() == 3);  // the frames showing the whole runway
  for (const auto& l : labels) {
    const long frame = std::stol(fs::path(l.image).stem().string());
    const auto it = std::find_if(seq.frames.begin(), seq.frames.end(), [&](const auto& f) { return f.frame == frame; });
    REQUIRE(it != seq.frames.end());
    for (int c = 0; c < 4; ++c) {
      INFO(l.entry << " corner " << c);
      CHECK((l.corners[static_cast<std::size_t>(c)] - it->truth[static_cast<std::size_t>(c)].uv).norm() < 1e-3);
    }
  }
  fs::remove_all(root);
}
