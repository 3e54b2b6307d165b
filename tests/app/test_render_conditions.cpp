// render.* scenario keys (image conditions) and the figures of run/montecarlo.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "hybridnav/app/commands.hpp"
#include "hybridnav/app/config.hpp"
#include "hybridnav/app/domain_randomization.hpp"
#include "hybridnav/app/results.hpp"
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

TEST_CASE("render.* camera keys: white balance, vignetting, JPEG, occluder; bad values named",
          "[app][scenario][render]") {
  const auto defaults = app::loadScenario(kApproach, {}).render;
  CHECK(defaults.white_balance == std::array<double, 3>{1.0, 1.0, 1.0});
  CHECK(defaults.vignetting == 0.0);
  CHECK(defaults.jpeg_quality == 0);
  CHECK(defaults.occluder == "none");
  CHECK(defaults.domain_randomization == 0);
  CHECK(defaults.randomization.empty());
  const auto set = app::loadScenario(kApproach, {"render.white_balance=[1.1,1,0.9]", "render.vignetting=0.3",
                                                 "render.jpeg_quality=75", "render.occluder=glare_shield"}).render;
  CHECK(set.white_balance[0] == 1.1);
  CHECK(set.white_balance[2] == 0.9);
  CHECK(set.vignetting == 0.3);
  CHECK(set.jpeg_quality == 75);
  CHECK(set.occluder == "glare_shield");
  auto error = [](const std::string& assignment) {
    try {
      app::loadScenario(kApproach, {assignment});
    } catch (const app::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  for (const auto& [assignment, key, accepted] : std::vector<std::array<std::string, 3>>{
           {"render.white_balance=[3,1,1]", "render.white_balance", "[0.5, 2]"},
           {"render.white_balance=[1,1]", "render.white_balance", "3"},
           {"render.vignetting=1.5", "render.vignetting", "0.95"},
           {"render.jpeg_quality=101", "render.jpeg_quality", "[0, 100]"},
           {"render.jpeg_quality=75.5", "render.jpeg_quality", "integer"},
           {"render.occluder=visor", "render.occluder", "glare_shield"},
           {"render.domain_randomization=-1", "render.domain_randomization", "integer"}}) {
    const std::string message = error(assignment);
    INFO(assignment << " -> " << message);
    CHECK(message.find(key) != std::string::npos);
    CHECK(message.find(accepted) != std::string::npos);
    CHECK(message.find('\n') == std::string::npos);
  }
}

TEST_CASE("render.domain_randomization: seeded draws from the table, explicit keys win", "[app][scenario][render]") {
  const auto a = app::loadScenario(kApproach, {"render.domain_randomization=101"});
  const auto again = app::loadScenario(kApproach, {"render.domain_randomization=101"});
  const auto other = app::loadScenario(kApproach, {"render.domain_randomization=102"});
  REQUIRE(a.render.randomization.size() == app::kRandomizedKeys.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.render.randomization.size(); ++i) {
    const auto& drawn = a.render.randomization[i];
    CHECK(drawn.key == app::kRandomizedKeys[i].key);
    CHECK(drawn.used);
    CHECK(drawn.value == again.render.randomization[i].value);
    differing += drawn.value != other.render.randomization[i].value;
    CHECK(a.used.at(drawn.key) == again.used.at(drawn.key));
  }
  CHECK(differing >= a.render.randomization.size() - 3);  // choices may coincide
  CHECK(a.used != other.used);
  CHECK(a.used.at("render.domain_randomization") == "101");
  CHECK(std::isfinite(a.render.visibility_m));  // haze is always drawn
  CHECK(a.render.visibility_m >= 8000.0);
  CHECK(a.render.visibility_m <= 60000.0);

  // Over many seeds every draw lies in its range, and every choice comes up.
  std::set<std::string> covers, occluders;
  int blast_pads = 0, jpegs = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const auto r = app::loadScenario(kApproach, {"render.domain_randomization=" + std::to_string(seed)}).render;
    covers.insert(r.ground_cover);
    occluders.insert(r.occluder);
    CHECK((r.blast_pad_m == 0.0 || (r.blast_pad_m >= 60.0 && r.blast_pad_m <= 300.0)));
    blast_pads += r.blast_pad_m > 0.0;
    CHECK((r.jpeg_quality == 0 || (r.jpeg_quality >= 60 && r.jpeg_quality <= 95)));
    jpegs += r.jpeg_quality > 0;
    CHECK(r.shoulder_m <= 10.0);
    CHECK((r.exposure_ev >= -1.5 && r.exposure_ev <= 1.0));
    for (double gain : r.white_balance) CHECK((gain >= 0.85 && gain <= 1.15));
    CHECK(r.vignetting <= 0.5);
    CHECK(r.blur_sigma_px <= 1.2);
    CHECK(r.noise_sigma_dn <= 6.0);
    CHECK(r.fog_color[2] > r.fog_color[0]);  // bluish
  }
  CHECK(covers.size() == 5);
  CHECK(occluders.size() == 3);
  CHECK((blast_pads > 60 && blast_pads < 140));  // half of 200
  CHECK((jpegs > 120 && jpegs < 180));          // three quarters

  // A key the user gives wins; the draw is reported as not used, the other draws unchanged.
  const auto overridden =
      app::loadScenario(kApproach, {"render.domain_randomization=101", "render.ground_cover=green"});
  CHECK(overridden.render.ground_cover == "green");
  for (std::size_t i = 0; i < overridden.render.randomization.size(); ++i) {
    const auto& drawn = overridden.render.randomization[i];
    CHECK(drawn.value == a.render.randomization[i].value);
    CHECK(drawn.used == (drawn.key != "render.ground_cover"));
  }
  CHECK(overridden.render.blast_pad_m == a.render.blast_pad_m);
  // The folder's config_used.yaml repeats the draw.
  const fs::path dir = fs::temp_directory_path() / "hybridnav_test_randomization";
  fs::create_directories(dir);
  app::writeConfigUsed((dir / "config_used.yaml").string(), a.used);
  const auto replayed = app::loadUsedScenario((dir / "config_used.yaml").string(), std::nullopt);
  CHECK(replayed.used == a.used);
  fs::remove_all(dir);

  const std::string json = app::randomizationJson(101, overridden.render.randomization);
  CHECK(json.find("\"seed\": 101") != std::string::npos);
  CHECK(json.find("{\"key\": \"render.ground_cover\", \"value\": \"" + a.render.randomization[0].value +
                  "\", \"used\": false}") != std::string::npos);
}

TEST_CASE("docs/renderer.md holds the randomization table verbatim", "[app][scenario][render]") {
  const std::string docs = readAll(fs::path(HYBRIDNAV_SOURCE_DIR) / "docs" / "renderer.md");
  const std::string table = app::randomizationTableMarkdown();
  INFO(table);
  CHECK(docs.find(table) != std::string::npos);
}

TEST_CASE("render: randomization.json lists the draw; a corner behind the glare shield is not visible",
          "[app][commands][render]") {
  const fs::path base = fs::temp_directory_path() / "hybridnav_test_render_occluder";
  fs::remove_all(base);
  // 342.2 s to 342.4 s: the near corners pass 880 to 970 px down the 1024 rows, into the glare shield.
  auto render = [&base](const std::string& name, const std::vector<std::string>& sets) {
    std::vector<std::string> args = {"--out", (base / name).string(), "--quiet", "--msaa", "0",
                                     "--from", "342.15", "--to", "342.45"};
    for (const auto& s : sets) args.insert(args.end(), {"--set", s});
    REQUIRE(app::runCommand("render", args) == 0);
    return readAll(base / name / "groundtruth.csv");
  };
  const std::string bare = render("bare", {});
  const std::string shielded = render("shielded", {"render.occluder=glare_shield", "render.domain_randomization=104"});
  auto near_left = [](const std::string& csv) {
    std::vector<std::string> rows;
    std::istringstream in(csv);
    for (std::string line; std::getline(in, line);)
      if (line.find(",near_left,") != std::string::npos) rows.push_back(line);
    return rows;
  };
  const auto bare_rows = near_left(bare), shielded_rows = near_left(shielded);
  REQUIRE(bare_rows.size() == 3);
  REQUIRE(shielded_rows.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    INFO(bare_rows[i] << " / " << shielded_rows[i]);
    CHECK(bare_rows[i].find(",1,") != std::string::npos);      // in the image
    CHECK(shielded_rows[i].find(",0,") != std::string::npos);  // behind the glare shield
  }
  const std::string json = readAll(base / "shielded" / "randomization.json");
  CHECK(json.find("\"seed\": 104") != std::string::npos);
  CHECK(json.find("{\"key\": \"render.occluder\", \"value\": ") != std::string::npos);
  CHECK(json.find("\"used\": false") != std::string::npos);  // the occluder given with --set
  CHECK_FALSE(fs::exists(base / "bare" / "randomization.json"));
  const std::string used = readAll(base / "shielded" / "config_used.yaml");
  CHECK(used.find("render.domain_randomization: 104") != std::string::npos);
  CHECK(used.find("render.occluder: glare_shield") != std::string::npos);
  fs::remove_all(base);
}
