// The image-to-navigation loop: what the renderer draws and what the filter's
// landmarks say agree; a short image-based run renders, detects, tracks and
// fuses every frame, feeds no gross detection, and stamps each frame with its
// capture time.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>

#include "hybridnav/app/detector_params.hpp"
#include "hybridnav/app/image_video.hpp"
#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/simulation.hpp"
#include "hybridnav/fusion/video_model.hpp"
#include "hybridnav/fusion/video_source.hpp"
#include "hybridnav/pipeline/airport_scene.hpp"
#include "hybridnav/pipeline/image_video_source.hpp"
#include "hybridnav/render/ground_truth.hpp"

using namespace hybridnav;

namespace {

const std::string kApproach = std::string(HYBRIDNAV_SOURCE_DIR) + "/assets/scenarios/lfbo_approach.yaml";

/// Rows of a CSV text as field vectors (header first).
std::vector<std::vector<std::string>> csvRows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::istringstream l(line);
    std::string f;
    while (std::getline(l, f, ',')) fields.push_back(f);
    rows.push_back(fields);
  }
  return rows;
}

}  // namespace

TEST_CASE("the renderer's corners and the filter's landmarks are the same points", "[pipeline]") {
  const auto loaded = app::loadScenario(kApproach, {});
  const fusion::Trajectory trajectory(loaded.scenario.trajectory);
  const geometry::Runway& runway = loaded.scenario.trajectory.runway;
  const pipeline::LocalFrame frame(runway);
  const render::AirportSpec airport = pipeline::airportSpec(loaded.aerodrome, runway);
  const auto corners_l = render::thresholdCorners(airport.runways.front());
  const auto corners_e = fusion::runwayCorners_e(runway);
  const geometry::Camera& camera = loaded.scenario.video.camera;
  double worst = 0.0;
  int compared = 0;
  for (const double t : {200.0, 300.0, 345.0, 360.0, 385.0}) {
    const fusion::TrajectoryState s = trajectory.stateAt(t);
    const auto rendered = render::projectLandmarks(camera.intrinsics, pipeline::cameraPose(s, frame, camera.mount), corners_l);
    const fusion::InsState body = fusion::makeInsState(t, s.position, s.v_n, s.euler_rad);
    for (std::size_t c = 0; c < 4; ++c) {
      REQUIRE(rendered[c].name == corners_e[c].name);
      const auto uv = camera.intrinsics.project(fusion::landmarkInCamera(body, camera.mount, corners_e[c].position_e));
      if (!rendered[c].in_front) {
        CHECK_FALSE(uv.has_value());
        continue;
      }
      REQUIRE(uv.has_value());
      worst = std::max(worst, (*uv - rendered[c].uv).norm());
      ++compared;
    }
  }
  std::printf("renderer vs filter landmark pixels, %d corners from 10 km to the roll-out: worst %.2e px\n", compared,
              worst);
  CHECK(compared >= 14);
  CHECK(worst < 1e-6);
}

TEST_CASE("a short image-based run: rendered, detected, tracked, fused", "[pipeline]") {
  // 3 s on final, 2 km out, at 10 Hz: 31 frames.
  const auto loaded = app::loadScenario(kApproach, {"run.start_s=300", "run.duration_s=3"});
  app::ImageVideoOptions options;
  fusion::RunOptions run;
  run.sensors.gnss = true;
  run.sensors.baro = true;
  run.extra_sources.push_back(app::imageVideoFactory(loaded, options));
  const fusion::RunResult r = fusion::runScenario(loaded.scenario, run);
  const auto& metrics = r.source_outputs.at("video").metrics;
  INFO("frames " << metrics.at("frames") << ", rendered " << metrics.at("frames_rendered") << ", with detection "
                 << metrics.at("frames_with_detection") << ", cold starts " << metrics.at("cold_starts"));
  CHECK(metrics.at("frames") == 31);
  CHECK(metrics.at("frames_rendered") == 31);
  CHECK(metrics.at("frames_with_detection") == 31);
  CHECK(metrics.at("cold_starts") >= 1);  // the first frame
  CHECK(metrics.at("tracked_frames") >= 25);
  CHECK(metrics.at("corners_detected") >= 0.95 * metrics.at("corners_visible"));
  CHECK(metrics.at("accepted_over_5px") == 0);
  const auto& stats = r.statistics.at("video");
  CHECK(stats.accepted >= 110);
  CHECK(stats.rejected_late == 0);
  // video.csv: one row per frame and visible corner, the capture times on the 10 Hz grid.
  const auto rows = csvRows(r.source_outputs.at("video").files.at("video.csv"));
  REQUIRE(rows.size() > 100);
  CHECK(rows.front().size() == 20);
  double worst_error = 0.0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const double t = std::stod(rows[i][1]);
    CHECK(std::abs(t * 10.0 - std::round(t * 10.0)) < 1e-6);
    if (rows[i][7] != "nan" && rows[i][12] != "nan")
      worst_error = std::max(worst_error, std::hypot(std::stod(rows[i][7]) - std::stod(rows[i][12]),
                                                     std::stod(rows[i][8]) - std::stod(rows[i][13])));
  }
  std::printf("short image run: %g frames, %llu corners fused, worst detection error %.2f px\n", metrics.at("frames"),
              static_cast<unsigned long long>(stats.accepted), worst_error);
  CHECK(worst_error < 2.0);
}

TEST_CASE("image source: bad configuration is refused up front", "[pipeline]") {
  const auto loaded = app::loadScenario(kApproach, {});
  pipeline::ImageSourceConfig config;
  config.aerodrome = loaded.aerodrome;
  config.track_max_sigma_px = -1.0;
  CHECK_THROWS_AS(pipeline::imageVideoSourceFactory(config), std::invalid_argument);
  config.track_max_sigma_px = 40.0;
  config.render.multisamples = -3;
  CHECK_THROWS_AS(pipeline::imageVideoSourceFactory(config), std::invalid_argument);
  // A scenario that does not land has no runway to look at.
  const auto flight = app::loadScenario(std::string(HYBRIDNAV_SOURCE_DIR) + "/assets/scenarios/schuler_check.yaml", {});
  CHECK_THROWS_AS(app::imageVideoFactory(flight, {}), app::ConfigError);
}

TEST_CASE("image source: each run of a campaign draws its own image noise", "[pipeline]") {
  // A campaign loads the scenario once and runs it with seeds seed, seed + 1,
  // ... (fusion::runSeeds): the sensor noise must follow each run's seed
  // unless render.noise_seed was set apart from sim.seed.
  auto detections = [](const std::vector<std::string>& overrides, std::uint64_t run_seed) {
    std::vector<std::string> all = {"run.start_s=300", "run.duration_s=0.3", "render.noise_sigma_dn=4"};
    all.insert(all.end(), overrides.begin(), overrides.end());
    auto loaded = app::loadScenario(kApproach, all);
    fusion::RunOptions run;
    run.sensors.gnss = true;
    run.extra_sources.push_back(app::imageVideoFactory(loaded, {}));
    fusion::Scenario scenario = loaded.scenario;
    scenario.seed = run_seed;
    const fusion::RunResult r = fusion::runScenario(scenario, run);
    std::string det;  // the detected pixels of every row
    for (const auto& row : csvRows(r.source_outputs.at("video").files.at("video.csv")))
      if (row.size() > 8) det += row[7] + "," + row[8] + ";";
    return det;
  };
  const std::string a = detections({}, 1), b = detections({}, 2), a_again = detections({}, 1);
  CHECK(a.size() > 40);
  CHECK(a == a_again);  // seeded
  CHECK(a != b);
  // Set apart from sim.seed, the noise seed is every run's.
  CHECK(detections({"render.noise_seed=7"}, 1) == detections({"render.noise_seed=7"}, 2));
}

TEST_CASE("image source: detections are gated at 99 % unless the scenario says otherwise", "[pipeline]") {
  auto gateOf = [](const std::vector<std::string>& overrides) {
    std::vector<std::string> all = {"run.start_s=300", "run.duration_s=0.2"};
    all.insert(all.end(), overrides.begin(), overrides.end());
    const auto loaded = app::loadScenario(kApproach, all);
    const fusion::Trajectory trajectory(loaded.scenario.trajectory);
    struct NoTruth : fusion::TruthHistory {
      fusion::TrajectoryState at(double) const override { throw std::out_of_range("no truth in this test"); }
    } truth;
    const fusion::RunContext context{loaded.scenario, trajectory, truth, {}, 300.0, 300.2, false};
    const auto source = app::imageVideoFactory(loaded, {})(context);
    const auto gate = source->gate();
    REQUIRE(gate.has_value());
    return gate->probability;
  };
  CHECK(gateOf({}) == pipeline::kDetectionGateProbability);
  CHECK(pipeline::kDetectionGateProbability == 0.99);
  CHECK(gateOf({"video.gate_probability=0.999"}) == 0.999);
}
