// Coasting: every satellite masked for 60 s on final
// (gnss.outage_start_s, gnss.outage_duration_s). The run must not fail, the
// filter's covariance must grow through the outage (INS and baro loop alone,
// clock free-running), and when the satellites return the errors must come
// back within the filter's sigma.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "hybridnav/app/config.hpp"
#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/simulation.hpp"

using namespace hybridnav;

namespace {
const std::string kApproach = std::string(HYBRIDNAV_SOURCE_DIR) + "/assets/scenarios/lfbo_approach.yaml";
constexpr double kOutageStart_s = 240.0;  // on the glide slope (descent 131-338 s)
constexpr double kOutage_s = 60.0;

std::size_t sampleAt(const fusion::RunResult& r, double t_s) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < r.truth.size(); ++i)
    if (std::abs(r.truth[i].t_s - t_s) < std::abs(r.truth[best].t_s - t_s)) best = i;
  return best;
}

double horizontalSigma(const fusion::NavSigma& s) {
  return s.position_n_m.head<2>().norm();
}
}  // namespace

TEST_CASE("the outage keys load, default to none and are checked", "[app][coasting]") {
  CHECK_FALSE(app::loadScenario(kApproach, {}).scenario.gnss.outage_start_s.has_value());
  const auto loaded = app::loadScenario(kApproach, {"gnss.outage_start_s=240", "gnss.outage_duration_s=60"});
  REQUIRE(loaded.scenario.gnss.outage_start_s.has_value());
  CHECK(*loaded.scenario.gnss.outage_start_s == 240.0);
  CHECK(loaded.scenario.gnss.outage_duration_s == 60.0);
  CHECK(loaded.scenario.gnss.inOutage(240.0));
  CHECK(loaded.scenario.gnss.inOutage(299.0));
  CHECK_FALSE(loaded.scenario.gnss.inOutage(300.0));
  CHECK_FALSE(loaded.scenario.gnss.inOutage(239.0));
  CHECK_THROWS_AS(app::loadScenario(kApproach, {"gnss.outage_start_s=240", "gnss.outage_duration_s=-5"}),
                  app::ConfigError);
  CHECK_THROWS_AS(app::loadScenario(kApproach, {"gnss.outage_duration_s=60"}), app::ConfigError);
}

TEST_CASE("60 s without satellites on final: no failure, P grows, the errors return within sigma", "[app][coasting]") {
  for (const int seed : {1, 2, 3}) {
    auto loaded = app::loadScenario(
        kApproach, {"gnss.outage_start_s=" + std::to_string(kOutageStart_s),
                    "gnss.outage_duration_s=" + std::to_string(kOutage_s), "sim.seed=" + std::to_string(seed)});
    fusion::RunOptions options;
    options.sensors.gnss = true;
    options.sensors.baro = true;
    options.keep_gnss_epochs = true;
    const fusion::RunResult r = fusion::runScenario(loaded.scenario, options);
    INFO("seed " << seed);
    REQUIRE(r.sigma.size() == r.nav.size());
    // The epochs of the outage are empty, the others are not.
    for (const auto& epoch : r.gnss) {
      const double t = epoch.time.sow - r.gnss.front().time.sow;
      if (t >= kOutageStart_s && t < kOutageStart_s + kOutage_s - 0.5)
        CHECK(epoch.measurements.empty());
      else if (t < kOutageStart_s - 0.5)
        CHECK(!epoch.measurements.empty());
    }
    const std::size_t before = sampleAt(r, kOutageStart_s - 1.0);
    const std::size_t end = sampleAt(r, kOutageStart_s + kOutage_s - 0.5);
    const double growth = horizontalSigma(r.sigma[end]) / horizontalSigma(r.sigma[before]);
    INFO("horizontal sigma " << horizontalSigma(r.sigma[before]) << " m before, " << horizontalSigma(r.sigma[end])
                             << " m at the end of the outage");
    CHECK(growth > 1.3);
    // The covariance grows monotonically through the outage (no update shrinks it).
    for (std::size_t i = before + 1; i <= end; ++i)
      CHECK(horizontalSigma(r.sigma[i]) >= horizontalSigma(r.sigma[i - 1]) * (1.0 - 1e-9));
    // Recovery: 20 s after the satellites return, every position and
    // velocity error is within 3 sigma and the sigma is back near its level.
    const std::size_t settled = sampleAt(r, kOutageStart_s + kOutage_s + 20.0);
    const std::size_t touchdown = sampleAt(r, r.touchdown_t_s);
    CHECK(horizontalSigma(r.sigma[settled]) < 1.5 * horizontalSigma(r.sigma[before]));
    double worst = 0.0;
    for (std::size_t i = settled; i <= touchdown; ++i) {
      const fusion::NavError e = fusion::navError(r.nav[i], r.truth[i]);
      for (int k = 0; k < 3; ++k) {
        worst = std::max(worst, std::abs(e.position_n_m[k]) / r.sigma[i].position_n_m[k]);
        worst = std::max(worst, std::abs(e.velocity_n_mps[k]) / r.sigma[i].velocity_n_mps[k]);
      }
    }
    INFO("worst |error| / sigma after recovery " << worst);
    CHECK(worst < 3.0);
  }
}
