// `hybridnav export`: KML and GeoJSON read back by GDAL, COCO keypoints and
// LARD metadata checked against their formats and the renderer's ground truth.
#include <yaml-cpp/yaml.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "hybridnav/app/commands.hpp"

using hybridnav::app::runCommand;
namespace fs = std::filesystem;

namespace {
const fs::path kFrames = fs::path(HYBRIDNAV_SOURCE_DIR) / "tests/data/lfbo_frames";

fs::path freshDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("hybridnav_export_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

/// A command's standard output; the test fails if it cannot be run.
std::string commandOutput(const std::string& command) {
  std::FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string out;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) out += buffer;
  const int status = pclose(pipe);
  INFO(command << "\n" << out);
  REQUIRE(status == 0);
  return out;
}

/// Feature count of each layer, from `ogrinfo -so -al` (GDAL, Debian gdal-bin).
std::map<std::string, long> ogrLayers(const fs::path& file) {
  std::istringstream in(commandOutput("ogrinfo -ro -so -al '" + file.string() + "'"));
  std::map<std::string, long> layers;
  std::string line, layer;
  while (std::getline(in, line)) {
    if (line.rfind("Layer name: ", 0) == 0) layer = line.substr(12);
    if (line.rfind("Feature Count: ", 0) == 0) layers[layer] = std::stol(line.substr(15));
  }
  return layers;
}

std::vector<std::string> splitLine(const std::string& line, char separator) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, separator);) out.push_back(cell);
  if (!line.empty() && line.back() == separator) out.emplace_back();
  return out;
}

long dataRows(const fs::path& csv) {
  std::ifstream in(csv);
  long rows = -1;  // the header
  for (std::string line; std::getline(in, line);) rows += line.empty() ? 0 : 1;
  return rows;
}

/// runCommand's exit code and what it printed on stderr.
std::pair<int, std::string> runCapturingErrors(const std::string& command, const std::vector<std::string>& args) {
  std::ostringstream captured;
  std::streambuf* old = std::cerr.rdbuf(captured.rdbuf());
  const int code = runCommand(command, args);
  std::cerr.rdbuf(old);
  return {code, captured.str()};
}

/// Ground truth of the stored frames: (frame, corner) -> (u, v, visible).
std::map<std::pair<long, std::string>, std::array<double, 3>> groundTruth() {
  std::ifstream in(kFrames / "groundtruth.csv");
  std::string line;
  std::getline(in, line);
  std::map<std::pair<long, std::string>, std::array<double, 3>> truth;
  while (std::getline(in, line)) {
    const auto f = splitLine(line, ',');
    truth[{std::stol(f[0]), f[2]}] = {std::stod(f[3]), std::stod(f[4]), std::stod(f[5])};
  }
  return truth;
}
}  // namespace

TEST_CASE("export kml and geojson: GDAL reads the tracks, the runways and every point", "[app][export]") {
  const fs::path dir = freshDir("tracks");
  const fs::path run = dir / "run";
  REQUIRE(runCommand("run", {"--out", run.string(), "--quiet", "--set", "run.duration_s=20"}) == 0);
  const long samples = dataRows(run / "truth.csv");
  REQUIRE(samples == 201);  // 20 s at 10 Hz
  const fs::path kml = dir / "run.kml";
  REQUIRE(runCommand("export", {"--from", run.string(), "--format", "kml", "--out", kml.string()}) == 0);
  CHECK_FALSE(fs::exists(kml.string() + ".partial"));
  const auto layers = ogrLayers(kml);
  CHECK(layers.at("navigation points") == samples);
  CHECK(layers.at("tracks") == 2);
  CHECK(layers.at("runways") == 2);  // LFBO 14R/32L and 14L/32R
  // The error is an attribute of each point.
  const std::string first = commandOutput("ogrinfo -ro -al -fid 1 '" + kml.string() + "' 'navigation points'");
  CHECK(first.find("horizontal_error_m (Real) = ") != std::string::npos);
  CHECK(first.find("POINT Z (1.") != std::string::npos);  // lon first, near Toulouse

  const fs::path thinned = dir / "thinned.kml";
  REQUIRE(runCommand("export", {"--from", run.string(), "--format", "kml", "--out", thinned.string(), "--every",
                                "10"}) == 0);
  CHECK(ogrLayers(thinned).at("navigation points") == 21);

  const fs::path geojson = dir / "run.geojson";
  REQUIRE(runCommand("export", {"--from", run.string(), "--format", "geojson", "--out", geojson.string()}) == 0);
  CHECK(ogrLayers(geojson).begin()->second == 2 + 2 + samples);
  // RFC 7946: longitude, latitude, ellipsoidal height, as in truth.csv.
  const YAML::Node collection = YAML::LoadFile(geojson.string());
  CHECK(collection["type"].as<std::string>() == "FeatureCollection");
  const YAML::Node truth_line = collection["features"][2];
  REQUIRE(truth_line["properties"]["kind"].as<std::string>() == "truth");
  std::ifstream truth(run / "truth.csv");
  std::string header, row;
  std::getline(truth, header), std::getline(truth, row);
  const auto f = splitLine(row, ',');
  const YAML::Node p0 = truth_line["geometry"]["coordinates"][0];
  CHECK(p0[0].as<double>() == Approx(std::stod(f[2])).margin(1e-8));  // lon_deg
  CHECK(p0[1].as<double>() == Approx(std::stod(f[1])).margin(1e-8));  // lat_deg
  CHECK(p0[2].as<double>() == Approx(std::stod(f[3])).margin(1e-3));  // h_m
  // Exterior rings counterclockwise (RFC 7946 section 3.1.6): positive shoelace area.
  const YAML::Node ring = collection["features"][0]["geometry"]["coordinates"][0];
  double twice_area = 0.0;
  for (std::size_t i = 0; i + 1 < ring.size(); ++i)
    twice_area += ring[i][0].as<double>() * ring[i + 1][1].as<double>() -
                  ring[i + 1][0].as<double>() * ring[i][1].as<double>();
  CHECK(twice_area > 0.0);
}

TEST_CASE("export coco: required fields, cross-references, keypoints from the ground truth", "[app][export]") {
  const fs::path dir = freshDir("coco");
  const fs::path out = dir / "runway_keypoints.json";
  REQUIRE(runCommand("export", {"--from", kFrames.string(), "--format", "coco", "--out", out.string()}) == 0);
  const YAML::Node coco = YAML::LoadFile(out.string());
  for (const char* key : {"info", "licenses", "images", "annotations", "categories"}) CHECK(coco[key]);
  REQUIRE(coco["categories"].size() == 1);
  const YAML::Node category = coco["categories"][0];
  CHECK(category["name"].as<std::string>() == "runway");
  CHECK(category["keypoints"].as<std::vector<std::string>>() ==
        std::vector<std::string>{"near_left", "near_right", "far_left", "far_right"});
  for (const auto& edge : category["skeleton"])
    for (const auto& k : edge) CHECK((k.as<int>() >= 1 && k.as<int>() <= 4));
  std::map<long, std::pair<int, int>> sizes;
  for (const auto& image : coco["images"]) {
    const long id = image["id"].as<long>();
    CHECK(sizes.count(id) == 0);
    sizes[id] = {image["width"].as<int>(), image["height"].as<int>()};
    CHECK(fs::exists(dir / image["file_name"].as<std::string>()));
  }
  CHECK(sizes.size() == 4);
  const auto truth = groundTruth();
  const std::vector<std::string> names = {"near_left", "near_right", "far_left", "far_right"};
  std::set<long> annotation_ids;
  long labelled_total = 0;
  for (const auto& a : coco["annotations"]) {
    const long id = a["id"].as<long>();
    CHECK(id >= 1);  // COCOeval takes 0 for "unmatched"
    CHECK(annotation_ids.insert(id).second);
    REQUIRE(sizes.count(a["image_id"].as<long>()) == 1);
    CHECK(a["category_id"].as<int>() == category["id"].as<int>());
    CHECK(a["iscrowd"].as<int>() == 0);
    const auto [w, h] = sizes.at(a["image_id"].as<long>());
    const auto k = a["keypoints"].as<std::vector<double>>();
    REQUIRE(k.size() == 12);
    int labelled = 0;
    for (std::size_t c = 0; c < 4; ++c) {
      const double x = k[3 * c], y = k[3 * c + 1];
      const int v = static_cast<int>(k[3 * c + 2]);
      CHECK((v >= 0 && v <= 2));
      const auto& t = truth.at({a["image_id"].as<long>(), names[c]});
      if (v == 0) {
        CHECK(x == 0.0);
        CHECK(y == 0.0);
        continue;
      }
      ++labelled;
      // Pixel indices: the image spans [-0.5, size - 0.5).
      CHECK((x >= -0.5 && x < w - 0.5 && y >= -0.5 && y < h - 0.5));
      CHECK(x == Approx(t[0]).margin(1e-3));
      CHECK(y == Approx(t[1]).margin(1e-3));
      CHECK((v == 2) == (t[2] == 1.0));
    }
    CHECK(a["num_keypoints"].as<int>() == labelled);
    labelled_total += labelled;
    const auto box = a["bbox"].as<std::vector<double>>();
    REQUIRE(box.size() == 4);
    CHECK((box[0] >= 0.0 && box[1] >= 0.0 && box[2] >= 0.0 && box[3] >= 0.0));
    CHECK((box[0] + box[2] <= w + 1e-9 && box[1] + box[3] <= h + 1e-9));
    CHECK(a["area"].as<double>() <= box[2] * box[3] + 1e-6);
  }
  // Frame 100 (19 km out) shows no corner: an image without annotation.
  CHECK(annotation_ids.size() == 3);
  CHECK(labelled_total > 0);
}

TEST_CASE("export lard: the LARD metadata columns, corners in reading order", "[app][export]") {
  const fs::path dir = freshDir("lard");
  const fs::path out = dir / "lard.csv";
  REQUIRE(runCommand("export", {"--from", kFrames.string(), "--format", "lard", "--out", out.string()}) == 0);
  std::ifstream in(out);
  std::string header;
  std::getline(in, header);
  // Labels.default_cols of github.com/deel-ai/LARD, src/labeling/labels.py.
  CHECK(header ==
        "image;height;width;type;original_dataset;scenario;airport;runway;time_to_landing;weather;night;time;"
        "slant_distance;along_track_distance;height_above_runway;lateral_path_angle;vertical_path_angle;yaw;pitch;"
        "roll;watermark_height;x_A;y_A;x_B;y_B;x_C;y_C;x_D;y_D");
  int rows = 0;
  for (std::string line; std::getline(in, line);) {
    const auto f = splitLine(line, ';');
    REQUIRE(f.size() == 29);
    ++rows;
    CHECK(fs::exists(dir / f[0]));
    CHECK(f[6] == "LFBO");
    CHECK(f[7] == "14R");
    const double width = std::stod(f[2]);
    double previous = -1.0;
    for (int c = 0; c < 4; ++c) {
      const double x = std::stod(f[21 + 2 * c]), y = std::stod(f[22 + 2 * c]);
      CHECK((x >= 0.0 && x <= width && y >= 0.0 && y <= std::stod(f[1])));
      CHECK(x + y * width >= previous);  // read order
      previous = x + y * width;
    }
    // On the 3 deg approach, from 305 m past the threshold.
    CHECK(std::stod(f[16]) == Approx(3.0).margin(0.3));
  }
  CHECK(rows == 3);  // frames 560, 620, 665 show the whole runway; 100 none of it
}

TEST_CASE("export: bad input is a one-line error naming it, exit code 2", "[app][export]") {
  const fs::path dir = freshDir("bad");
  auto expectError = [](const std::vector<std::string>& args, const std::string& named) {
    const auto [code, text] = runCapturingErrors("export", args);
    INFO(text);
    CHECK(code == 2);
    CHECK(text.find(named) != std::string::npos);
    CHECK(std::count(text.begin(), text.end(), '\n') == 1);
  };
  const fs::path empty = dir / "empty";
  fs::create_directories(empty);
  expectError({"--from", empty.string(), "--format", "kml", "--out", (dir / "x.kml").string()},
              "not a hybridnav result folder");
  // A render folder without its ground truth.
  const fs::path no_truth = dir / "no_truth";
  fs::copy(kFrames, no_truth, fs::copy_options::recursive);
  fs::remove(no_truth / "groundtruth.csv");
  expectError({"--from", no_truth.string(), "--format", "coco", "--out", (dir / "x.json").string()}, "groundtruth.csv");
  // The wrong kind of folder for the format.
  expectError({"--from", kFrames.string(), "--format", "kml", "--out", (dir / "x.kml").string()}, "truth.csv");
  expectError({"--from", kFrames.string(), "--format", "shp", "--out", (dir / "x.shp").string()}, "'shp'");
  // An --out that cannot be written: nothing is left behind.
  const std::string unwritable = (dir / "no_such_folder" / "x.json").string();
  expectError({"--from", kFrames.string(), "--format", "coco", "--out", unwritable}, unwritable);
  CHECK_FALSE(fs::exists(dir / "x.kml"));
  CHECK_FALSE(fs::exists(dir / "x.json"));
  CHECK(runCommand("export", {"--help"}) == 0);
}
