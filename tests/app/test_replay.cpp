// Same seed, same outputs: two runs, montecarlo on 1 and 2 threads, and a run
// repeated from its own folder (`run --replay DIR`) give byte-identical files
// apart from the timing fields (wall_s, wall time, summary.json's timing) and the command line that
// report.md and hybridnav.json quote.
#include <catch2/catch.hpp>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "exit_code_support.hpp"
#include "hybridnav/app/commands.hpp"

using hybridnav::app::runCommand;
namespace fs = std::filesystem;

namespace {

fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("hybridnav_replay_" + name);
  fs::remove_all(p);
  fs::remove_all(p.string() + ".partial");
  return p;
}

/// A file's text without the lines that hold timing or the command line.
std::string comparable(const fs::path& file) {
  std::istringstream in(hybridnav_test::slurp(file));
  std::string out, line;
  int timing_depth = 0;  // inside summary.json's "timing" object (wall-clock seconds)
  while (std::getline(in, line)) {
    if (timing_depth > 0 || line.find("\"timing\"") != std::string::npos) {
      for (const char c : line) timing_depth += (c == '{') - (c == '}');
      continue;
    }
    if (line.find("\"wall_s\"") != std::string::npos || line.rfind("- wall time ", 0) == 0 ||
        line.rfind("Reproduce: ", 0) == 0)
      continue;
    out += line + "\n";
  }
  return out;
}

/// Every file of `a` equals the one of `b` (same set of files), hybridnav.json
/// (the arguments) and a campaign's campaign.json (how it ran: its instance,
/// ranks, threads and phase times) excepted.
void requireSameFiles(const fs::path& a, const fs::path& b) {
  std::set<std::string> names_a, names_b;
  for (const auto& e : fs::recursive_directory_iterator(a)) names_a.insert(fs::relative(e.path(), a).string());
  for (const auto& e : fs::recursive_directory_iterator(b)) names_b.insert(fs::relative(e.path(), b).string());
  REQUIRE(names_a == names_b);
  int compared = 0;
  for (const auto& name : names_a) {
    if (fs::is_directory(a / name) || name == "hybridnav.json" || name == "campaign.json") continue;
    INFO(name);
    CHECK(comparable(a / name) == comparable(b / name));
    ++compared;
  }
  CHECK(compared >= 8);
}

}  // namespace

TEST_CASE("run twice with the same seed: byte-identical outputs", "[app][replay]") {
  const fs::path a = fresh("run_a"), b = fresh("run_b");
  const std::vector<std::string> common = {"--quiet", "--seed", "5", "--set", "run.duration_s=60"};
  std::vector<std::string> args = {"--out", a.string()};
  args.insert(args.end(), common.begin(), common.end());
  REQUIRE(runCommand("run", args) == 0);
  args[1] = b.string();
  REQUIRE(runCommand("run", args) == 0);
  requireSameFiles(a, b);
}

TEST_CASE("montecarlo on 1 and on 2 threads: byte-identical outputs", "[app][replay]") {
  const fs::path one = fresh("mc_1"), two = fresh("mc_2");
  REQUIRE(runCommand("montecarlo", {"--out", one.string(), "--quiet", "--runs", "4", "--threads", "1", "--set",
                                    "run.duration_s=40"}) == 0);
  REQUIRE(runCommand("montecarlo", {"--out", two.string(), "--quiet", "--runs", "4", "--threads", "2", "--set",
                                    "run.duration_s=40"}) == 0);
  requireSameFiles(one, two);
}

TEST_CASE("run --replay DIR repeats a run exactly from its own folder", "[app][replay]") {
  const fs::path original = fresh("original"), replayed = fresh("replayed"), from_mc = fresh("from_mc"),
                 mc = fresh("mc");
  // Non-default keys of every kind: a list, a text, a number written with 17 digits, a choice.
  REQUIRE(runCommand("run", {"--out", original.string(), "--quiet", "--seed", "11", "--sensors", "gnss", "--set",
                             "run.duration_s=50", "--set", "init.position_sigma_m=[3.3,1.1,0.7]", "--set",
                             "imu.class=B+", "--set", "baro.noise_sigma_m=0.1234567890123456"}) == 0);
  const std::string record = hybridnav_test::slurp(original / "hybridnav.json");
  CHECK_THAT(record, Catch::Contains("\"sensors\": \"gnss\""));
  CHECK_THAT(record, Catch::Contains("\"runs\": [{\"seed\": 11, \"gnss_start\": {\"week\": "));
  CHECK_THAT(hybridnav_test::slurp(original / "config_used.yaml"), Catch::Contains("#   seed 11: GPS week "));
  REQUIRE(runCommand("run", {"--replay", original.string(), "--out", replayed.string(), "--quiet"}) == 0);
  requireSameFiles(original, replayed);
  CHECK_THAT(hybridnav_test::slurp(replayed / "report.md"), Catch::Contains("aiding: gnss, simulated"));

  // Run k of a montecarlo folder: --replay DIR --seed S+k.
  REQUIRE(runCommand("montecarlo", {"--out", mc.string(), "--quiet", "--runs", "2", "--seed", "20", "--set",
                                    "run.duration_s=30"}) == 0);
  const fs::path single = fresh("single");
  REQUIRE(runCommand("run", {"--out", single.string(), "--quiet", "--seed", "21", "--set", "run.duration_s=30"}) == 0);
  REQUIRE(runCommand("run", {"--replay", mc.string(), "--seed", "21", "--out", from_mc.string(), "--quiet"}) == 0);
  requireSameFiles(single, from_mc);

  // --replay takes its scenario from the folder.
  CHECK(runCommand("run", {"--replay", original.string(), "--out", fresh("x").string(), "--set", "imu.class=A"}) == 2);
  CHECK(runCommand("run", {"--replay", fs::temp_directory_path().string(), "--out", fresh("y").string()}) == 2);
}
