// render.* scenario keys (image conditions) and the figures of run/montecarlo.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hybridnav/app/commands.hpp"
#include "hybridnav/app/config.hpp"
#include "hybridnav/app/scenario_loader.hpp"

using namespace hybridnav;
namespace fs = std::filesystem;

namespace {
const std::string kApproach = std::string(HYBRIDNAV_SOURCE_DIR) + "/assets/scenarios/lfbo_approach.yaml";

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}
}  // namespace

TEST_CASE("render.* keys: defaults change nothing, RVR by category or metres, bad values named",
          "[app][scenario][render]") {
  const auto defaults = app::loadScenario(kApproach, {}).render;
  CHECK(std::isinf(defaults.visibility_m));
  CHECK(defaults.noise_sigma_dn == 0.0);
  CHECK(defaults.blur_sigma_px == 0.0);
  CHECK(defaults.exposure_ev == 0.0);
  CHECK(app::loadScenario(kApproach, {"render.visibility=cat1"}).render.visibility_m == 550.0);
  CHECK(app::loadScenario(kApproach, {"render.visibility=cat2"}).render.visibility_m == 300.0);
  CHECK(app::loadScenario(kApproach, {"render.visibility=cat3"}).render.visibility_m == 175.0);
  CHECK(app::loadScenario(kApproach, {"render.visibility=800"}).render.visibility_m == 800.0);
  const auto noisy = app::loadScenario(kApproach, {"render.noise_sigma_dn=3", "sim.seed=17", "render.blur_sigma_px=0.8",
                                                   "render.exposure_ev=-0.5", "render.fog_color=[0.5,0.5,0.6]"});
  CHECK(noisy.render.noise_sigma_dn == 3.0);
  CHECK(noisy.render.noise_seed == 17);  // default: the scenario seed
  CHECK(noisy.render.blur_sigma_px == 0.8);
  CHECK(noisy.render.exposure_ev == -0.5);
  CHECK(noisy.render.fog_color[2] == 0.6);
  CHECK(noisy.used.at("render.visibility") == "clear");
  CHECK_THROWS_WITH(app::loadScenario(kApproach, {"render.visibility=fog"}),
                    Catch::Contains("render.visibility") && Catch::Contains("cat1"));
  CHECK_THROWS_WITH(app::loadScenario(kApproach, {"render.visibility=-3"}), Catch::Contains("render.visibility"));
  CHECK_THROWS_WITH(app::loadScenario(kApproach, {"render.noise_sigma_dn=-1"}),
                    Catch::Contains("render.noise_sigma_dn"));
  CHECK_THROWS_WITH(app::loadScenario(kApproach, {"render.fog_color=[2,0,0]"}), Catch::Contains("render.fog_color"));
  CHECK_THROWS_WITH(app::loadScenario(kApproach, {"render.fogg=1"}), Catch::Contains("render.fogg"));
  // The world around the runways: today's by default.
  CHECK(defaults.ground_cover == "green");
  CHECK(defaults.shoulder_m == 0.0);
  CHECK(defaults.blast_pad_m == 0.0);
  const auto world = app::loadScenario(kApproach, {"render.ground_cover=snow", "render.shoulder_m=7.5",
                                                   "render.blast_pad_m=120"}).render;
  CHECK(world.ground_cover == "snow");
  CHECK(world.shoulder_m == 7.5);
  CHECK(world.blast_pad_m == 120.0);
  CHECK_THROWS_WITH(app::loadScenario(kApproach, {"render.ground_cover=sand"}),
                    Catch::Contains("render.ground_cover") && Catch::Contains("dry"));
  CHECK_THROWS_WITH(app::loadScenario(kApproach, {"render.blast_pad_m=-5"}), Catch::Contains("render.blast_pad_m"));
}

TEST_CASE("run puts its figures in plots/ and report.md shows them", "[app][commands][render]") {
  const fs::path out = fs::temp_directory_path() / "hybridnav_cmd_plots";
  fs::remove_all(out);
  REQUIRE(app::runCommand("run", {"--out", out.string(), "--quiet", "--set", "run.duration_s=20"}) == 0);
  const std::string report = readAll(out / "report.md");
  REQUIRE(report.find("## Figures") != std::string::npos);
  // The figures need the renderer (VTK, OSMesa): a build without it fails here.
  REQUIRE(report.find("this build has no renderer") == std::string::npos);
  for (const char* name : {"north", "east", "altitude", "vn", "ve", "vd", "heading"}) {
    const std::string file = std::string("plots/error_") + name + ".png";
    CHECK(fs::exists(out / file));
    CHECK(fs::file_size(out / file) > 5000);
    CHECK(report.find("](" + file + ")") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(out / "plots" / "rms_sigma_north.png"));  // one run: no RMS across runs
}
