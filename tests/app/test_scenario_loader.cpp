// Scenario loading: shipped assets, overrides, and bad input named clearly.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hybridnav/app/config.hpp"
#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/simulation.hpp"
#include "hybridnav/geometry/rotation.hpp"

using namespace hybridnav;
using app::ConfigError;
namespace fs = std::filesystem;

namespace {
const std::string kAssets = std::string(HYBRIDNAV_SOURCE_DIR) + "/assets";
const std::string kApproach = kAssets + "/scenarios/lfbo_approach.yaml";

std::string tempFile(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("hybridnav_test_" + name);
  std::ofstream(p) << text;
  return p.string();
}
}  // namespace

TEST_CASE("the shipped scenarios load and validate", "[app][scenario]") {
  for (const char* name : {"lfbo_approach", "lfbo_flight", "schuler_check"}) {
    const auto loaded = app::loadScenario(kAssets + "/scenarios/" + name + ".yaml", {});
    CHECK(loaded.scenario.name == name);
    CHECK(!loaded.used.empty());
  }
  const auto approach = app::loadScenario(kApproach, {});
  CHECK(approach.scenario.trajectory.runway.name == "14R");
  CHECK(approach.scenario.trajectory.runway.true_bearing_rad * geometry::kRadToDeg == Approx(142.9).margin(0.1));
  // 489 ft MSL + 48.8 m geoid undulation.
  CHECK(approach.scenario.trajectory.runway.threshold_h_m == Approx(489 * 0.3048 + 48.8));
  CHECK(approach.scenario.baro.noise_sigma_m == 5.0);  // thesis Table 7
}

TEST_CASE("overrides with --set reach any key, and the DESIGN keys exist", "[app][scenario]") {
  const auto loaded = app::loadScenario(
      kApproach, {"sim.errors=off", "imu.class=C-", "imu.errors=off", "trajectory.segments.1.bank_deg=20",
                  "imu.gyro.bias_repeatability_degph=1.5", "init.position_sigma_m=[1, 2, 3]"});
  const auto& s = loaded.scenario;
  CHECK_FALSE(s.sim_errors);
  CHECK(s.imu_class == fusion::ImuClass::CMinus);
  CHECK_FALSE(s.imu_errors);
  CHECK(*s.trajectory.segments[1].bank_rad == Approx(20 * geometry::kDegToRad));
  CHECK(s.imu.gyro.bias_repeatability == Approx(1.5 * geometry::kDegToRad / 3600));
  CHECK(s.init.position_sigma_m.y() == 2.0);
  CHECK(loaded.used.at("imu.class") == "C-");
  CHECK(app::loadScenario(kApproach, {"gnss.mode=gps-l1"}).scenario.gnss.simulator.mode == fusion::gnss::GnssMode::GpsL1);
  // Class C- values from Table 5 where not overridden.
  CHECK(s.imu.accel.bias_repeatability == Approx(4000e-6 * 9.80665));
}

TEST_CASE("bad scenario input: one line naming the file, key and accepted values", "[app][scenario]") {
  using Catch::Contains;
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"imu.class=D"}),
                      Contains("lfbo_approach.yaml") && Contains("imu.class") && Contains("A, B+, B-, C+, C-"));
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"trajectory.segments.1.bank_deg=75"}),
                      Contains("trajectory.segments.1.bank_deg") && Contains("[-60, 60]"));
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"imu.rate_hz=-5"}), Contains("imu.rate_hz") && Contains("[1, 2000]"));
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"imu.clas=A"}), Contains("unknown key 'imu.clas'"));
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"sim.errors=maybe"}), Contains("sim.errors") && Contains("on or off"));
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"baro.noise_sigma_m=abc"}), Contains("baro.noise_sigma_m") && Contains("a number"));
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"trajectory.runway=09"}), Contains("trajectory.runway") && Contains("14R"));
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"trajectory.segments.9.kind=level"}), Contains("out of range"));
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"novalue"}), Contains("KEY=VALUE"));
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"gnss.mode=glonass"}), Contains("gnss.mode") && Contains("gps+gal-dual"));
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"gnss.start=yesterday"}), Contains("gnss.start") && Contains("YYYY-MM-DD"));
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"gnss.ephemeris=missing.rnx"}), Contains("gnss.ephemeris"));
  REQUIRE_THROWS_WITH(app::loadScenario("/nonexistent/x.yaml", {}), Contains("/nonexistent/x.yaml") && Contains("not found"));
  const std::string malformed = tempFile("malformed.yaml", "name: x\nimu: [unclosed\n");
  REQUIRE_THROWS_WITH(app::loadScenario(malformed, {}), Contains("malformed.yaml:") && Contains("malformed YAML"));
  const std::string missing_asset = tempFile("missing_asset.yaml", "aerodrome: nowhere.yaml\ntrajectory: {runway: 14R, segments: [{kind: touchdown, duration_s: 1}]}\n");
  REQUIRE_THROWS_WITH(app::loadScenario(missing_asset, {}), Contains("aerodrome") && Contains("nowhere.yaml"));
}

TEST_CASE("bad runway assets are rejected", "[app][scenario]") {
  using Catch::Contains;
  const std::string zero_width = tempFile("rw_width.yaml",
      "icao: XXXX\nsource: test\nrunways:\n  - {name: 09, threshold: {lat_deg: 43, lon_deg: 1, elevation_ft: 0},"
      " end: {lat_deg: 43, lon_deg: 1.03, elevation_ft: 0}, width_m: 0}\n");
  REQUIRE_THROWS_WITH(app::loadAerodrome(zero_width), Contains("runways.0.width_m"));
  const std::string coincident = tempFile("rw_same.yaml",
      "icao: XXXX\nsource: test\nrunways:\n  - {name: 09, threshold: {lat_deg: 43, lon_deg: 1, elevation_ft: 0},"
      " end: {lat_deg: 43, lon_deg: 1, elevation_ft: 0}, width_m: 45}\n");
  REQUIRE_THROWS_WITH(app::loadAerodrome(coincident), Contains("runways.0.end") && Contains("length"));
  const std::string reserved = tempFile("rw_landmark.yaml",
      "icao: XXXX\nsource: test\nrunways:\n  - {name: 09, threshold: {lat_deg: 43, lon_deg: 1, elevation_ft: 0},"
      " end: {lat_deg: 43, lon_deg: 1.03, elevation_ft: 0}, width_m: 45}\n"
      "landmarks:\n  - {name: near_left, lat_deg: 43, lon_deg: 1, elevation_ft: 0}\n");
  REQUIRE_THROWS_WITH(app::loadAerodrome(reserved), Contains("landmarks.0.name"));
}

TEST_CASE("aerodrome landmarks load with ellipsoidal heights", "[app][scenario]") {
  const auto a = app::loadAerodrome(kAssets + "/runways/lfbo.yaml");
  REQUIRE(a.landmarks.size() == 3);
  CHECK(a.landmarks[0].name == "arp");
  CHECK(a.landmarks[0].h_m == Approx(499 * 0.3048 + 48.8));
  CHECK(a.landmarks[0].lat_rad * geometry::kRadToDeg == Approx(43.635));
}

TEST_CASE("a corner error model loads into the geometry video; bad ones are named", "[app][scenario][video]") {
  const std::string axis = "{sigma_px: [0.1, 0.8], reported_px: [0.2, 1.5], pair_correlation: [0.5, -0.9], "
                           "components: [{fraction: 0.5, tau_s: 3}]}";
  const std::string line = "{along: " + axis + ", across: " + axis + "}";
  const std::string air_only = "range_edges_m: [2000]\nair: {near: " + line + ", far: " + line + "}\n";
  const std::string path = tempFile("corner_model.yaml", air_only);
  const auto loaded = app::loadScenario(kApproach, {"video.noise_model=" + path, "video.noise_model_seed=3"});
  const auto& model = loaded.scenario.video.corner_errors;
  REQUIRE(model);
  CHECK(model->range_edges_m == std::vector<double>{2000.0});
  CHECK(model->phases[1][1][0].sigma_px == std::vector<double>{0.1, 0.8});  // no ground phase: the air's
  CHECK(model->phases[0][0][1].components.at(0).tau_s == 3.0);
  CHECK(loaded.scenario.video.corner_errors_seed == 3u);
  CHECK_FALSE(app::loadScenario(kApproach, {}).scenario.video.corner_errors);

  // The geometry video then draws its errors and reports its covariance.
  fusion::RunOptions o;
  o.sensors.gnss = o.sensors.baro = o.sensors.video = true;
  const auto run = fusion::runScenario(app::loadScenario(kApproach, {"video.noise_model=" + path, "run.start_s=330"}).scenario, o);
  const std::string csv = run.source_outputs.at("video").files.at("video.csv");
  std::istringstream rows(csv);
  std::string row;
  std::getline(rows, row);
  int far_rows = 0;
  double e2 = 0.0;
  while (std::getline(rows, row)) {
    std::vector<std::string> f;
    std::stringstream cells(row);
    for (std::string cell; std::getline(cells, cell, ',');) f.push_back(cell);
    if (f.at(2).rfind("far_", 0) != 0 || std::stod(f.at(19)) < 2000.0) continue;  // far corners beyond 2 km
    ++far_rows;
    CHECK(std::stod(f.at(9)) == Approx(1.5 * 1.5));                                 // det_cov_uu_px2
    e2 += std::pow(std::stod(f.at(7)) - std::stod(f.at(12)), 2);                     // det_u - truth_u
  }
  REQUIRE(far_rows > 100);
  CHECK(std::sqrt(e2 / far_rows) == Approx(0.8).epsilon(0.35));  // a few correlation times only

  auto rejects = [&](const std::string& text, const std::string& expected) {
    const std::string bad = tempFile("corner_model_bad.yaml", text);
    REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"video.noise_model=" + bad}),
                        Catch::Contains(bad) && Catch::Contains(expected));
  };
  rejects("range_edges_m: [2000]\nair: {near: " + line + "}\n", "air.far.along.sigma_px");
  std::string short_list = air_only;
  short_list.replace(short_list.find("[0.1, 0.8]"), 10, "[0.1]");
  rejects(short_list, "one per range bin");
  rejects(air_only + "extra: 1\n", "extra");
  std::string with_mean = air_only;
  with_mean.replace(with_mean.find("{sigma_px"), 1, "{mean_px: [0.0, -0.02], ");
  CHECK(app::loadScenario(kApproach, {"video.noise_model=" + tempFile("corner_model_mean.yaml", with_mean)})
            .scenario.video.corner_errors->phases[0][0][0]
            .mean_px == std::vector<double>{0.0, -0.02});
  std::string bad_mean = air_only;
  bad_mean.replace(bad_mean.find("{sigma_px"), 1, "{mean_px: [0.0], ");
  rejects(bad_mean, "air.near.along.mean_px");
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"video.noise_model=/nonexistent.yaml"}),
                      Catch::Contains("video.noise_model") && Catch::Contains("white, or a corner error model file"));
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"video.noise_model_seed=3"}),
                      Catch::Contains("video.noise_model_seed"));
}

TEST_CASE("filter.iterations: 3 by default, 1 the plain EKF, out of range named", "[app][scenario]") {
  CHECK(app::loadScenario(kApproach, {}).scenario.filter_iterations == 3);
  CHECK(app::loadScenario(kApproach, {"filter.iterations=1"}).scenario.filter_iterations == 1);
  REQUIRE_THROWS_WITH(app::loadScenario(kApproach, {"filter.iterations=0"}), Catch::Contains("filter.iterations"));
}

TEST_CASE("a file name the system refuses (too long) is a one-line error, not an exception", "[app][scenario]") {
  const std::string long_name(5000, 'x');
  for (const std::string key : {"aerodrome", "video.camera", "video.noise_model", "gnss.ephemeris"})
    REQUIRE_THROWS_AS(app::loadScenario(kApproach, {key + "=" + long_name}), ConfigError);
  REQUIRE_THROWS_AS(app::loadScenario(kApproach, {"video.noise_model=/" + long_name}), ConfigError);
}
