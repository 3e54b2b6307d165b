// One exit-code rule for every subcommand, tested per class of bad input on
// the program itself: 2 and exactly one line on stderr naming the file, key
// or value and what is accepted, no result folder; 1 only for an internal
// failure (requireFiniteRun: a non-finite filter output).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "exit_code_support.hpp"
#include "hybridnav/app/commands.hpp"
#include "hybridnav/app/run_checks.hpp"

using hybridnav_test::ProgramResult;
using hybridnav_test::runProgram;
namespace fs = std::filesystem;

namespace {

const std::string kSource = HYBRIDNAV_SOURCE_DIR;
const std::string kApproach = kSource + "/assets/scenarios/lfbo_approach.yaml";
const std::string kGnssData = kSource + "/tests/data/gnss/";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("hybridnav_exit_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

/// The default scenario's text with `from` replaced by `to` (which must occur).
std::string approachWith(const std::string& from, const std::string& to) {
  std::string text = hybridnav_test::slurp(kApproach);
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  // Relative references of the shipped scenario, made absolute for a copy elsewhere.
  for (std::size_t p = text.find("../"); p != std::string::npos; p = text.find("../", p + 1))
    text.replace(p, 3, kSource + "/assets/");
  return text;
}

/// Checks the bad-input answer: exit code 2, one line, naming each of `names`.
void requireBadInput(const ProgramResult& r, const std::vector<std::string>& names) {
  INFO("stderr: " << r.err);
  CHECK(r.exit_code == 2);
  CHECK(r.errLines() == 1);
  for (const auto& n : names) CHECK_THAT(r.err, Catch::Contains(n));
}

}  // namespace

TEST_CASE("options: unknown, missing, empty and out-of-range values are exit code 2", "[app][exit]") {
  const fs::path dir = scratch("options");
  requireBadInput(runProgram({"run", "--out", "o", "--bogus"}, dir), {"--bogus"});
  requireBadInput(runProgram({"run", "--out"}, dir), {"--out", "a value is required"});
  requireBadInput(runProgram({"run", "--out", "o", "--sensors", ""}, dir), {"--sensors", "empty value"});
  requireBadInput(runProgram({"montecarlo", "--out", "o", "--runs", "0"}, dir), {"--runs", "[1, 100000]"});
  requireBadInput(runProgram({"run", "--out", "o", "--seed", "1.5"}, dir), {"--seed"});
  requireBadInput(runProgram({"render", "--out", "o", "--from", "300", "--to", "200"}, dir), {"--from", "--to"});
  requireBadInput(runProgram({"render", "--out", "o", "--msaa", "2.5"}, dir), {"--msaa", "integer"});
  // Inside the accepted 0 to 16, but more than llvmpipe (Mesa's software rasteriser) offers: 4.
  requireBadInput(runProgram({"render", "--quiet", "--out", "o", "--msaa", "8", "--to", "0"}, dir),
                  {"--msaa 8", "more than this OpenGL implementation offers"});
  requireBadInput(runProgram({"detect"}, dir), {"--image"});
  requireBadInput(runProgram({"frobnicate"}, dir), {"unknown command 'frobnicate'", "accepted: simulate"});
  // --help states the rule, for the program and every command.
  const ProgramResult help = runProgram({"--help"}, dir);
  CHECK(help.exit_code == 0);
  CHECK_THAT(help.out, Catch::Contains("2 bad input of any kind"));
  for (const char* command : {"simulate", "run", "montecarlo", "render", "detect", "eval-detector", "tune"})
    CHECK_THAT(runProgram({command, "--help"}, dir).out, Catch::Contains("Exit code: 0 done; 2 bad input"));
  CHECK_FALSE(fs::exists(dir / "o"));
}

TEST_CASE("scenario files: every class of bad content is exit code 2 naming the file and key", "[app][exit]") {
  const fs::path dir = scratch("scenario");
  auto runWith = [&](const std::string& name, const std::string& text, std::vector<std::string> extra = {}) {
    write(dir / name, text);
    std::vector<std::string> args = {"run", "--quiet", "--out", "o", "--scenario", (dir / name).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return runProgram(args, dir);
  };
  requireBadInput(runProgram({"run", "--out", "o", "--scenario", "missing.yaml"}, dir), {"missing.yaml", "not found"});
  requireBadInput(runProgram({"run", "--out", "o", "--scenario", dir.string()}, dir), {"is a directory"});
  requireBadInput(runWith("malformed.yaml", "sim: {errors: [on\n"), {"malformed.yaml", "malformed YAML"});
  // Duplicate keys: YAML keeps both and a lookup takes the first.
  requireBadInput(runWith("duplicate.yaml", approachWith("  seed: 1\n", "  seed: 3\n  seed: 4\n")),
                  {"duplicate.yaml:", "'seed' given twice"});
  requireBadInput(runWith("empty.yaml", approachWith("  seed: 1\n", "  seed:\n")), {"empty.yaml:", "'seed' has no value"});
  requireBadInput(runWith("unknown.yaml", approachWith("sim:\n", "foo: {}\nsim:\n")), {"unknown key 'foo'"});
  requireBadInput(runWith("complex.yaml", approachWith("sim:\n", "? [a, b]\n: 1\nsim:\n")), {"complex.yaml:", "plain name"});
  requireBadInput(runWith("seed.yaml", approachWith("  seed: 1\n", "  seed: 1.5\n")), {"'sim.seed' = '1.5'", "integer"});
  requireBadInput(runWith("kind.yaml", approachWith("- {kind: level, duration_s: 62", "- {duration_s: 62")),
                  {"kind.yaml", "'trajectory.segments.0.kind' = (missing)"});
  requireBadInput(runWith("aerodrome.yaml", approachWith("aerodrome: ", "aerodrome: " + dir.string() + " #")),
                  {"'aerodrome'", "(a directory)"});
  // --set: empty values, indexes past any list, rates off the IMU grid, absurd sigmas.
  requireBadInput(runProgram({"run", "--out", "o", "--set", "imu.rate_hz="}, dir), {"imu.rate_hz", "empty value"});
  requireBadInput(runProgram({"run", "--out", "o", "--set", "trajectory.segments.18446744073709551617.kind=level"}, dir),
                  {"index 18446744073709551617 out of range"});
  requireBadInput(runProgram({"run", "--out", "o", "--set", "imu.rate_hz=99.7"}, dir),
                  {"lfbo_approach.yaml", "'gnss.rate_hz' = 1", "imu.rate_hz / N"});
  requireBadInput(runProgram({"run", "--out", "o", "--set", "gnss.rate_hz=0.503"}, dir), {"'gnss.rate_hz' = 0.503"});
  requireBadInput(runProgram({"run", "--out", "o", "--set", "baro.rate_hz=0.3"}, dir), {"'baro.rate_hz' = 0.3"});
  requireBadInput(runProgram({"run", "--out", "o", "--set", "init.position_sigma_m=[1e30,1,1]"}, dir),
                  {"'init.position_sigma_m'", "[0, 10000] m"});
  requireBadInput(runProgram({"run", "--out", "o", "--set", "init.attitude_sigma_deg=[1,1,90]"}, dir),
                  {"'init.attitude_sigma_deg'"});
  CHECK_FALSE(fs::exists(dir / "o"));
}

TEST_CASE("navigation files: content errors, eras and coverage are exit code 2 or a stated loss", "[app][exit]") {
  const fs::path dir = scratch("navigation");
  // sqrt(A) = 1e99: the navigation file and its line are named, not the scenario.
  requireBadInput(runProgram({"run", "--out", "o", "--set", "gnss.ephemeris=" + kGnssData + "absurd_sqrta_nav.rnx"}, dir),
                  {"absurd_sqrta_nav.rnx:13: invalid G05 record", "sqrt_a"});
  // The records cover 2024-01-15 00:00 to 04:10; the default start is 2026.
  requireBadInput(runProgram({"run", "--out", "o", "--set", "gnss.ephemeris=" + kGnssData + "mixed_nav_305.rnx"}, dir),
                  {"mixed_nav_305.rnx: the file's GPS or Galileo orbits are usable from GPS week 2297"});
  // A start inside the file whose spread runs past it: also refused up front.
  const std::vector<std::string> inside = {"--set", "gnss.start=2024-01-15T01:00:00", "--set",
                                           "gnss.ephemeris=" + kGnssData + "mixed_nav_305.rnx"};
  std::vector<std::string> args = {"run", "--quiet", "--out", "o"};
  args.insert(args.end(), inside.begin(), inside.end());
  requireBadInput(runProgram(args, dir), {"gnss.start_spread_s (86400 s)"});
  // Coverage that ends during the run (G05 until 04:00, E11 until 04:10): a counted loss in the report.
  args = {"run", "--quiet", "--out", "ends", "--set", "gnss.start=2024-01-15T04:05:00", "--set", "gnss.start_spread_s=0",
          "--set", "gnss.ephemeris=" + kGnssData + "mixed_nav_305.rnx"};
  const ProgramResult ends = runProgram(args, dir);
  INFO(ends.err);
  REQUIRE(ends.exit_code == 0);
  const std::string report = hybridnav_test::slurp(dir / "ends" / "report.md");
  CHECK_THAT(report, Catch::Contains("GNSS orbit coverage"));
  CHECK_THAT(report, Catch::Contains("no usable orbit at 90 of 391 GNSS epochs, from t = 301 s"));
  CHECK_THAT(hybridnav_test::slurp(dir / "ends" / "summary.json"),
             Catch::Contains("\"gnss_coverage\": {\"epochs\": 391, \"epochs_without_orbit\": 90"));
  // YUMA: the week (249, modulo 1024) resolves near gnss.start unless given.
  args = {"simulate", "--quiet", "--out", "yuma", "--set", "gnss.start=2024-01-19T08:00:00", "--set",
          "gnss.start_spread_s=600", "--set", "run.duration_s=2", "--set", "gnss.mode=gps-l1", "--set",
          "gnss.ephemeris=" + kGnssData + "sample_almanac.alm"};
  REQUIRE(runProgram(args, dir).exit_code == 0);
  CHECK_THAT(hybridnav_test::slurp(dir / "yuma" / "config_used.yaml"), Catch::Contains("gnss.yuma_week: 2297\n"));
  CHECK(hybridnav_test::slurp(dir / "yuma" / "gnss.csv").find(",2297,G01,") != std::string::npos);
  // An era given far from the start puts the almanac outside its usable span: refused.
  args.push_back("--set");
  args.push_back("gnss.yuma_week=0");
  requireBadInput(runProgram(args, dir), {"sample_almanac.alm: the file's GPS orbits are usable from GPS week 248"});
}

TEST_CASE("result folders: only hybridnav's own are replaced, long names refused", "[app][exit]") {
  const fs::path dir = scratch("folders");
  fs::create_directories(dir / "victim.partial");
  write(dir / "victim.partial" / "thesis.tex", "years of work");
  requireBadInput(runProgram({"run", "--out", "victim", "--set", "run.duration_s=2"}, dir),
                  {"victim.partial exists and was not made by hybridnav"});
  CHECK(hybridnav_test::slurp(dir / "victim.partial" / "thesis.tex") == "years of work");
  write(dir / "notes.txt", "mine");
  requireBadInput(runProgram({"run", "--out", "notes.txt", "--set", "run.duration_s=2"}, dir), {"not a hybridnav result"});
  requireBadInput(runProgram({"run", "--out", std::string(300, 'a')}, dir), {"300 characters", "at most 247"});
  // A partial folder hybridnav left (it holds its marker) is replaced.
  fs::create_directories(dir / "mine.partial");
  write(dir / "mine.partial" / ".hybridnav-partial", "");
  CHECK(runProgram({"run", "--quiet", "--out", "mine", "--set", "run.duration_s=2"}, dir).exit_code == 0);
  CHECK(fs::exists(dir / "mine" / "hybridnav.json"));
  CHECK_FALSE(fs::exists(dir / "mine" / ".hybridnav-partial"));
  CHECK_FALSE(fs::exists(dir / "mine.partial"));
}

TEST_CASE("detector inputs: truncated, oversized and misplaced files are exit code 2", "[app][exit]") {
  const fs::path dir = scratch("detector");
  const cv::Mat frame = cv::imread(kSource + "/tests/data/lfbo_frames/frames/000620.png");
  REQUIRE(!frame.empty());
  std::vector<unsigned char> jpeg;
  REQUIRE(cv::imencode(".jpg", frame, jpeg));
  write(dir / "whole.jpg", std::string(jpeg.begin(), jpeg.end()));
  write(dir / "truncated.jpg", std::string(jpeg.begin(), jpeg.begin() + static_cast<long>(jpeg.size() / 2)));
  CHECK(runProgram({"detect", "--image", "whole.jpg"}, dir).exit_code == 0);
  requireBadInput(runProgram({"detect", "--image", "truncated.jpg"}, dir), {"truncated.jpg", "ends early"});
  // A PNG whose header says 20000 x 20000 px: refused before decoding.
  std::string png = "\x89PNG\r\n\x1a\n";
  png += std::string("\0\0\0\x0dIHDR", 8) + std::string("\0\0\x4e\x20\0\0\x4e\x20\x08\x02\0\0\0", 13) + "CRC!";
  png += std::string("\0\0\0\0IEND", 8) + "CRC!";
  write(dir / "huge.png", png);
  requireBadInput(runProgram({"detect", "--image", "huge.png"}, dir), {"huge.png: 20000 x 20000 px", "8192"});
  requireBadInput(runProgram({"detect", "--image", "whole.jpg", "--prior", dir.string()}, dir), {"is a directory"});
  write(dir / "complex.yaml", "? [canny_low, canny_high]\n: 3\n");
  requireBadInput(runProgram({"detect", "--image", "whole.jpg", "--params", "complex.yaml"}, dir),
                  {"complex.yaml:1:", "plain name"});
  write(dir / "camera.yaml", "intrinsics: {width_px: 16384, height_px: 1024, fx_px: 1545, fy_px: 1545}\n");
  requireBadInput(runProgram({"detect", "--image", "whole.jpg", "--camera", "camera.yaml"}, dir),
                  {"'intrinsics.width_px' = 16384", "[16, 8192]"});
}

TEST_CASE("a run whose filter produced a non-finite value is an internal failure, not a result", "[app][exit]") {
  hybridnav::fusion::RunResult run;
  run.truth.resize(3);
  run.nav.resize(3);
  run.sigma.resize(3);
  for (std::size_t i = 0; i < 3; ++i) {
    run.truth[i].t_s = run.nav[i].t_s = static_cast<double>(i);
    run.sigma[i].position_n_m.setZero();
    run.sigma[i].velocity_n_mps.setZero();
    run.sigma[i].euler_rad.setZero();
  }
  CHECK_NOTHROW(hybridnav::app::requireFiniteRun(run, 7));
  run.sigma[2].position_n_m.x() = std::nan("");
  try {
    hybridnav::app::requireFiniteRun(run, 7);
    FAIL("no error");
  } catch (const std::runtime_error& e) {
    CHECK_THAT(e.what(), Catch::Contains("seed 7 produced a non-finite filter one-sigma at t = 2 s"));
    CHECK_FALSE(hybridnav::app::isInputError(e));  // exit code 1
  }
  run.sigma[2].position_n_m.x() = 0.0;
  run.nav[1].v_n.z() = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(hybridnav::app::requireFiniteRun(run, 7), Catch::Contains("navigation estimate"));
}
