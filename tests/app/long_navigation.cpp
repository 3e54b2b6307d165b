// The foundation's acceptance figures, measured on the shipped scenarios
// (README "Measured"): perfect-sensor accuracy, the Schuler period, and the
// free-inertial drift of the IMU classes.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/evaluation.hpp"
#include "hybridnav/fusion/montecarlo.hpp"
#include "hybridnav/fusion/simulation.hpp"
#include "hybridnav/geometry/rotation.hpp"

using namespace hybridnav;

namespace {
const std::string kScenarios = std::string(HYBRIDNAV_SOURCE_DIR) + "/assets/scenarios/";
constexpr double kNauticalMile_m = 1852.0;

struct FinalError {
  double position_m, velocity_mps, attitude_deg;
};

FinalError finalError(const fusion::RunResult& r) {
  const fusion::NavError e = fusion::navError(r.nav.back(), r.truth.back());
  return {e.position_n_m.norm(), e.velocity_n_mps.norm(), e.euler_rad.cwiseAbs().maxCoeff() * geometry::kRadToDeg};
}

fusion::RunResult run(const std::string& scenario, const std::vector<std::string>& sets, bool baro) {
  const auto loaded = app::loadScenario(kScenarios + scenario, sets);
  fusion::RunOptions options;
  options.sensors.baro = baro;
  return fusion::runScenario(loaded.scenario, options);
}
}  // namespace

TEST_CASE("perfect sensors: lfbo_approach to 0.5 m, 0.01 m/s, 0.001 deg", "[long][acceptance]") {
  for (bool baro : {true, false}) {
    const FinalError e = finalError(run("lfbo_approach.yaml", {"sim.errors=off"}, baro));
    INFO((baro ? "baro loop" : "free inertial") << ": " << e.position_m << " m, " << e.velocity_mps << " m/s, "
                                                << e.attitude_deg << " deg");
    CHECK(e.position_m < 0.5);
    CHECK(e.velocity_mps < 0.01);
    CHECK(e.attitude_deg < 0.001);
  }
}

TEST_CASE("perfect sensors: lfbo_flight to 20 m after 2.5 h", "[long][acceptance]") {
  const fusion::RunResult r = run("lfbo_flight.yaml", {"sim.errors=off"}, true);
  CHECK(r.truth.back().t_s >= 2.5 * 3600.0 - 1.0);
  const FinalError e = finalError(r);
  INFO(e.position_m << " m, " << e.velocity_mps << " m/s, " << e.attitude_deg << " deg after " << r.truth.back().t_s << " s");
  CHECK(e.position_m < 20.0);
}

TEST_CASE("schuler_check: the horizontal error oscillates at 84.4 min", "[long][acceptance]") {
  const fusion::RunResult r = run("schuler_check.yaml", {}, true);
  std::vector<double> t, north;
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    t.push_back(r.truth[i].t_s);
    north.push_back(fusion::navError(r.nav[i], r.truth[i]).position_n_m.x());
  }
  const auto period = fusion::oscillationPeriod_s(t, north);
  REQUIRE(period);
  INFO("period " << *period / 60.0 << " min");
  CHECK(std::abs(*period / 60.0 - 84.4) < 1.0);
  // Amplitude: 0.1 m/s / omega_s ~ 80 m.
  const double amplitude = *std::max_element(north.begin(), north.end());
  CHECK(amplitude == Approx(0.1 * 84.4 * 60.0 / (2 * M_PI)).epsilon(0.15));
}

TEST_CASE("free-inertial drift over 1 h of lfbo_flight cruise, by IMU class", "[long][acceptance]") {
  // The INS is initialised from the truth (plus initial errors) at the start
  // of the cruise and coasts for an hour with the baro loop.
  const std::vector<std::string> window = {"run.start_s=1100", "run.duration_s=3600", "output.rate_hz=1"};
  auto drifts = [&](const std::string& imu_class, int seeds, bool baro, double* worst_vertical) {
    auto sets = window;
    sets.push_back("imu.class=" + imu_class);
    const auto loaded = app::loadScenario(kScenarios + "lfbo_flight.yaml", sets);
    const fusion::Trajectory trajectory(loaded.scenario.trajectory);
    std::vector<double> horizontal;
    for (int seed = 1; seed <= seeds; ++seed) {
      fusion::Scenario s = loaded.scenario;
      s.seed = static_cast<std::uint64_t>(seed);
      fusion::RunOptions options;
      options.sensors.baro = baro;
      const fusion::RunResult r = fusion::runScenario(s, trajectory, options);
      const fusion::NavError e = fusion::navError(r.nav.back(), r.truth.back());
      horizontal.push_back(e.position_n_m.head<2>().norm());
      for (std::size_t i = 0; i < r.truth.size(); ++i)
        *worst_vertical = std::max(*worst_vertical, std::abs(r.nav[i].position.h_m - r.truth[i].position.h_m));
    }
    return fusion::percentile(horizontal, 50.0) / kNauticalMile_m;
  };
  double vertical_a = 0.0, vertical_c = 0.0, vertical_free = 0.0;
  const double median_a = drifts("A", 20, true, &vertical_a);
  const double median_c = drifts("C-", 5, true, &vertical_c);
  drifts("A", 3, false, &vertical_free);
  INFO("median drift after 1 h: class A " << median_a << " NM, class C- " << median_c << " NM; worst height error: "
                                          << vertical_a << " m (A, baro loop), " << vertical_free << " m (A, free)");
  CHECK(median_a > 0.3);
  CHECK(median_a < 3.0);
  CHECK(median_c > 20.0 * median_a);
  CHECK(vertical_a < 30.0);
  CHECK(vertical_free > 300.0);
}

TEST_CASE("GNSS/baro-INS, class A, gps+gal-dual: Table 4 met over 20 runs, NEES reported", "[long][acceptance]") {
  const auto loaded = app::loadScenario(kScenarios + "lfbo_approach.yaml", {"imu.class=A", "gnss.mode=gps+gal-dual"});
  const fusion::Trajectory trajectory(loaded.scenario.trajectory);
  fusion::MonteCarloOptions mc;
  mc.runs = 20;
  mc.run.sensors.gnss = true;
  mc.run.sensors.baro = true;
  const auto result = fusion::runMonteCarlo(loaded.scenario, trajectory, mc);
  double nees = 0.0;
  std::size_t epochs = 0;
  for (const auto& r : result.runs) {
    for (double v : r.nees) nees += v, ++epochs;
    CHECK(r.sigma.size() == r.nav.size());
  }
  nees /= static_cast<double>(epochs);
  const auto windows = fusion::standardWindows(trajectory, 0.0, trajectory.duration_s());
  for (const auto& w : windows) {
    const auto stats = fusion::windowStats(w, result.runs, loaded.scenario.trajectory.runway.true_bearing_rad);
    for (const auto& [key, required] : fusion::requiredAccuracy95()) {
      INFO(w.name << " " << key << ": 95 % " << stats.p95.at(key) << " required " << required);
      CHECK(stats.p95.at(key) <= required);
    }
  }
  INFO("mean NEES " << nees << " (9 dof) over " << epochs << " epochs");
  // Inside the 95 % band of the mean of 20 chi-square(9) draws, 9 +- 1.96
  // sqrt(18 / 20) (tests/app/long_consistency.cpp splits it by block).
  CHECK(nees > 9.0 - 1.96 * std::sqrt(18.0 / 20.0));
  CHECK(nees < 9.0 + 1.96 * std::sqrt(18.0 / 20.0));
}

TEST_CASE("open loop (the thesis' architecture) runs and keeps the position requirement", "[long][acceptance]") {
  const auto loaded = app::loadScenario(kScenarios + "lfbo_approach.yaml", {"filter.closed_loop=off"});
  CHECK_FALSE(loaded.scenario.filter_closed_loop);
  const fusion::Trajectory trajectory(loaded.scenario.trajectory);
  fusion::MonteCarloOptions mc;
  mc.runs = 10;
  mc.run.sensors.gnss = true;
  mc.run.sensors.baro = true;
  const auto result = fusion::runMonteCarlo(loaded.scenario, trajectory, mc);
  const auto all = fusion::windowStats({"all", 0.0, trajectory.duration_s()}, result.runs,
                                       loaded.scenario.trajectory.runway.true_bearing_rad);
  INFO("open loop, 10 runs: 95 % north " << all.p95.at("north_m") << " m, east " << all.p95.at("east_m")
                                         << " m, hvel " << all.p95.at("hvel_mps") << " m/s, vvel "
                                         << all.p95.at("vvel_mps") << " m/s, heading " << all.p95.at("heading_deg"));
  CHECK(all.p95.at("north_m") < 130.0);
  CHECK(all.p95.at("east_m") < 130.0);
  CHECK(all.p95.at("alt_m") < 45.0);
}

TEST_CASE("a close-in first video fix: the iterated update keeps roll-out velocity, one linearisation does not",
          "[long][acceptance][video]") {
  // CAT II: the runway comes out of the fog 70 m before the threshold, for two
  // frames of the near corners, each placed to 0.04 px across its edge and
  // 0.17 px along it (the detector's ellipses close in), from a position known
  // to about 2 m. Linearised once, the angles' curvature over those 2 m (0.6 px)
  // is 15 sigma of the measurement.
  const std::string axis_along = "{sigma_px: [0.17], reported_px: [0.17], pair_correlation: [0]}";
  const std::string axis_across = "{sigma_px: [0.04], reported_px: [0.04], pair_correlation: [0]}";
  const std::string line = "{along: " + axis_along + ", across: " + axis_across + "}";
  const std::string model_path = (std::filesystem::temp_directory_path() / "hybridnav_close_in_model.yaml").string();
  std::ofstream(model_path) << "range_edges_m: []\nair: {near: " << line << ", far: " << line << "}\n";
  auto rolloutVelocity95 = [&](bool video, int iterations) {
    std::vector<std::string> sets = {"filter.iterations=" + std::to_string(iterations)};
    if (video) sets.insert(sets.end(), {"video.max_range_m=75", "video.noise_model=" + model_path, "video.bias_sigma_px=0.07"});
    const auto loaded = app::loadScenario(kScenarios + "lfbo_approach.yaml", sets);
    const fusion::Trajectory trajectory(loaded.scenario.trajectory);
    fusion::MonteCarloOptions mc;
    mc.runs = 100;
    mc.run.sensors.gnss = mc.run.sensors.baro = true;
    mc.run.sensors.video = video;
    const auto result = fusion::runMonteCarlo(loaded.scenario, trajectory, mc);
    for (const auto& w : fusion::standardWindows(trajectory, 0.0, trajectory.duration_s()))
      if (w.name == "rollout")
        return fusion::windowStats(w, result.runs, loaded.scenario.trajectory.runway.true_bearing_rad).p95.at("hvel_mps");
    FAIL("no roll-out window");
    return 0.0;
  };
  const double baseline = rolloutVelocity95(false, 3), ekf = rolloutVelocity95(true, 1), iekf = rolloutVelocity95(true, 3);
  std::printf("close-in first fix, roll-out 95 %% horizontal velocity: GNSS+baro %.4f, EKF %.4f, iterated %.4f m/s\n",
              baseline, ekf, iekf);
  CHECK(ekf > 1.1 * baseline);
  CHECK(iekf < baseline);
}
