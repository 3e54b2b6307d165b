// Monte Carlo campaigns: run records hold a run bit for bit; pooling the
// records gives the statistics of pooling the runs; a campaign over MPI ranks,
// killed and resumed, or with a failed run, gives the same summary.json as
// one process straight through, or says which seeds are missing.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "hybridnav/app/commands.hpp"
#include "hybridnav/app/report.hpp"
#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/montecarlo.hpp"
#include "hybridnav/fusion/run_record.hpp"

using namespace hybridnav;
namespace fs = std::filesystem;

namespace {

const std::string kProgram = std::string(HYBRIDNAV_BINARY_DIR) + "/bin/hybridnav";
// A short window (the last 50 s of the approach and the roll-out) keeps each run under a second.
const std::string kShort = "--runs 4 --set run.start_s=340 --quiet";

fs::path freshDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("hybridnav_campaign_" + name);
  fs::remove_all(p);
  fs::remove_all(p.string() + ".partial");
  return p;
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// summary.json without its wall-clock fields: "wall_s" and the whole "timing"
/// object (run-loop and render seconds), on however many lines it spans.
std::string withoutTiming(const std::string& summary) {
  std::istringstream in(summary);
  std::string out;
  int timing_depth = 0;
  for (std::string line; std::getline(in, line);) {
    if (timing_depth > 0 || line.find("\"timing\"") != std::string::npos) {
      for (const char c : line) timing_depth += (c == '{') - (c == '}');
      continue;
    }
    if (line.find("\"wall_s\"") == std::string::npos) out += line + "\n";
  }
  return out;
}

struct Outcome {
  int exit_code = -1;
  bool killed = false;  ///< by SIGKILL (directly, or as reported by the shell or mpirun)
  std::string err;
};

/// Runs a shell command line (the program, or mpirun with it) with the
/// environment assignments `env`, stderr captured.
Outcome shell(const std::string& line, const std::string& env = "") {
  // ctest runs test cases as processes side by side: a file of this process's own.
  const fs::path err = fs::temp_directory_path() / ("hybridnav_campaign_stderr_" + std::to_string(getpid()) + ".txt");
  const int status = std::system((env + " timeout 600 " + line + " >/dev/null 2>" + err.string()).c_str());
  Outcome o;
  o.err = readAll(err);
  fs::remove(err);
  if (WIFSIGNALED(status)) {
    o.killed = WTERMSIG(status) == SIGKILL;
  } else if (WIFEXITED(status)) {
    o.exit_code = WEXITSTATUS(status);
    o.killed = o.exit_code == 128 + SIGKILL;
  }
  return o;
}

std::string program(const std::string& args) {
  return kProgram + " montecarlo " + args;
}

/// The program under mpirun with `ranks` ranks (as root and on 2 cores: the flags are needed).
std::string mpirun(int ranks, const std::string& args) {
  return std::string(HYBRIDNAV_MPIEXEC) + " --allow-run-as-root --oversubscribe -np " + std::to_string(ranks) + " " +
         program(args);
}

/// The lines of the program's own messages (mpirun adds its banners).
std::vector<std::string> programErrors(const std::string& err) {
  std::vector<std::string> out;
  std::istringstream in(err);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("hybridnav montecarlo: error:", 0) == 0) out.push_back(line);
  return out;
}

std::size_t records(const fs::path& out) {
  const fs::path runs = out.string() + ".partial/runs";
  std::size_t n = 0;
  if (fs::is_directory(runs))
    for (const auto& e : fs::directory_iterator(runs)) n += e.path().extension() == ".bin" ? 1 : 0;
  return n;
}

/// A reference campaign of kShort straight through in one process.
const std::string& straightSummary() {
  static const std::string summary = [] {
    const fs::path out = freshDir("straight_" + std::to_string(getpid()));
    const Outcome o = shell(program("--out " + out.string() + " " + kShort));
    REQUIRE(o.exit_code == 0);
    return withoutTiming(readAll(out / "summary.json"));
  }();
  return summary;
}

bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

template <typename A, typename B>
bool sameBitsAll(const A& a, const B& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!sameBits(a[i], b[i])) return false;
  return true;
}

bool sameSample(const fusion::NavSample& a, const fusion::NavSample& b) {
  return sameBits(a.t_s, b.t_s) && sameBits(a.position.lat_rad, b.position.lat_rad) &&
         sameBits(a.position.lon_rad, b.position.lon_rad) && sameBits(a.position.h_m, b.position.h_m) &&
         sameBitsAll(a.v_n, b.v_n) && sameBitsAll(a.euler_rad, b.euler_rad);
}

app::LoadedScenario shortScenario() {
  return app::loadScenario(std::string(HYBRIDNAV_SOURCE_DIR) + "/assets/scenarios/lfbo_approach.yaml",
                           {"run.start_s=360", "sim.seed=7"});
}

}  // namespace

TEST_CASE("a run record holds the run's statistics bit for bit, and refuses damage", "[app][campaign]") {
  const app::LoadedScenario loaded = shortScenario();
  fusion::RunOptions options;
  options.sensors.gnss = options.sensors.baro = options.sensors.wss = options.sensors.video = true;
  const fusion::RunResult run = fusion::runScenario(loaded.scenario, options);
  REQUIRE(run.truth.size() > 100);
  REQUIRE(run.sigma.size() == run.nav.size());
  REQUIRE(!run.nees.empty());
  REQUIRE(run.source_outputs.count("video"));
  REQUIRE(!run.source_outputs.at("video").files.empty());

  const std::string bytes = fusion::encodeRunRecord(fusion::finishedRecord("key", 7, run));
  const fusion::RunRecord back = fusion::decodeRunRecord(bytes);
  CHECK(back.finished());
  CHECK(back.campaign == "key");
  CHECK(back.seed == 7);
  const fusion::RunResult& r = back.result;
  REQUIRE(r.truth.size() == run.truth.size());
  REQUIRE(r.nav.size() == run.nav.size());
  bool samples = true;
  for (std::size_t i = 0; i < run.truth.size(); ++i)
    samples = samples && sameSample(r.truth[i], run.truth[i]) && sameSample(r.nav[i], run.nav[i]) &&
              sameBitsAll(r.sigma[i].position_n_m, run.sigma[i].position_n_m) &&
              sameBitsAll(r.sigma[i].velocity_n_mps, run.sigma[i].velocity_n_mps) &&
              sameBitsAll(r.sigma[i].euler_rad, run.sigma[i].euler_rad);
  CHECK(samples);
  CHECK(r.nees == run.nees);
  CHECK(r.nees_t_s == run.nees_t_s);
  REQUIRE(r.statistics.size() == run.statistics.size());
  for (const auto& [sensor, s] : run.statistics) {
    INFO(sensor);
    const auto& t = r.statistics.at(sensor);
    CHECK(t.accepted == s.accepted);
    CHECK(t.rejected_gate == s.rejected_gate);
    CHECK(t.rejected_late == s.rejected_late);
    CHECK(t.nis_above_95 == s.nis_above_95);
    CHECK(sameBits(t.nis_sum, s.nis_sum));
    CHECK(t.dof_sum == s.dof_sum);
  }
  for (const auto& [source, outputs] : run.source_outputs) {
    CHECK(r.source_outputs.at(source).files == outputs.files);
    CHECK(r.source_outputs.at(source).metrics.size() == outputs.metrics.size());
    for (const auto& [name, v] : outputs.metrics) CHECK(sameBits(r.source_outputs.at(source).metrics.at(name), v));
  }
  CHECK(sameBits(r.filter_wall_s, run.filter_wall_s));
  CHECK(sameBits(r.touchdown_t_s, run.touchdown_t_s));
  CHECK(r.gnss_start.week == run.gnss_start.week);
  CHECK(sameBits(r.gnss_start.sow, run.gnss_start.sow));

  // A failed run's record keeps its seed and message.
  const fusion::RunRecord failed =
      fusion::decodeRunRecord(fusion::encodeRunRecord(fusion::failedRecord("key", 9, "boom")));
  CHECK_FALSE(failed.finished());
  CHECK(failed.seed == 9);
  CHECK(failed.error == "boom");

  // Damage of any kind is refused, with the reason.
  auto refusal = [](const std::string& b) {
    try {
      fusion::decodeRunRecord(b);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  std::string flipped = bytes;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x10);
  CHECK(refusal(flipped).find("checksum") != std::string::npos);
  CHECK(refusal(bytes.substr(0, bytes.size() - 1)).find("truncated") != std::string::npos);
  CHECK(refusal("GIF89a...").find("not a hybridnav run record") != std::string::npos);
  CHECK(refusal(bytes.substr(0, 30)).find("not a hybridnav run record") != std::string::npos);

  // Written atomically: the record, and no temporary file beside it.
  const fs::path dir = freshDir("record");
  fs::create_directories(dir);
  fusion::writeRunRecord((dir / "seed_7.bin").string(), fusion::finishedRecord("key", 7, run));
  CHECK(readAll(dir / "seed_7.bin") == bytes);
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}) == 1);
  CHECK(fusion::readRunRecord((dir / "seed_7.bin").string()).result.nav.size() == run.nav.size());
  CHECK_THROWS_WITH(fusion::readRunRecord((dir / "seed_8.bin").string()), Catch::Contains("seed_8.bin: cannot open"));
}

TEST_CASE("runSeeds: every seed once, a failing run reported with its seed, the others kept", "[app][campaign]") {
  const app::LoadedScenario loaded = shortScenario();
  const fusion::Trajectory trajectory(loaded.scenario.trajectory);
  fusion::SeedRunOptions options;
  options.threads = 2;
  options.run.sensors.gnss = options.run.sensors.baro = true;
  options.before_run = [](std::uint64_t seed) {
    if (seed == 12) throw std::runtime_error("injected");
  };
  std::map<std::uint64_t, fusion::SeedOutcome> outcomes;
  options.done = [&](fusion::SeedOutcome& o) { outcomes[o.seed] = std::move(o); };
  fusion::runSeeds(loaded.scenario, trajectory, {10, 11, 12, 13}, options);
  REQUIRE(outcomes.size() == 4);
  for (const std::uint64_t seed : {10, 11, 13}) CHECK(outcomes[seed].result.has_value());
  CHECK_FALSE(outcomes[12].result);
  CHECK_THROWS_WITH(std::rethrow_exception(outcomes[12].error), "injected");
  // A run with seed S is the run of `hybridnav run --seed S`.
  fusion::Scenario s = loaded.scenario;
  s.seed = 13;
  const fusion::RunResult alone = fusion::runScenario(s, trajectory, options.run);
  CHECK(sameSample(alone.nav.back(), outcomes[13].result->nav.back()));

  // What `done` throws stops the campaign and is rethrown.
  options.before_run = {};
  options.threads = 1;
  int calls = 0;
  options.done = [&](fusion::SeedOutcome&) {
    ++calls;
    throw std::runtime_error("disk full");
  };
  CHECK_THROWS_WITH(fusion::runSeeds(loaded.scenario, trajectory, {10, 11, 12}, options), "disk full");
  CHECK(calls == 1);
}

TEST_CASE("montecarlo pools its records into the summary.json of the runs pooled in memory", "[app][campaign]") {
  const fs::path out = freshDir("pooled");
  REQUIRE(app::runCommand("montecarlo", {"--out", out.string(), "--runs", "3", "--seed", "4", "--quiet", "--set",
                                         "run.start_s=350"}) == 0);
  const std::string written = readAll(out / "summary.json");
  // The same campaign pooled as before records existed: RunResults in memory.
  const app::LoadedScenario loaded = app::loadScenario(
      std::string(HYBRIDNAV_SOURCE_DIR) + "/assets/scenarios/lfbo_approach.yaml", {"run.start_s=350", "sim.seed=4"});
  const fusion::Trajectory trajectory(loaded.scenario.trajectory);
  fusion::MonteCarloOptions mc;
  mc.runs = 3;
  mc.run.sensors.gnss = mc.run.sensors.baro = true;
  const auto runs = fusion::runMonteCarlo(loaded.scenario, trajectory, mc).runs;
  const std::string in_memory = app::summaryJson(loaded, trajectory, runs, mc.run.sensors, 0.0);
  CHECK(withoutTiming(written) == withoutTiming(in_memory));
  // The result folder is the one of before: no records left, the manifest kept.
  CHECK_FALSE(fs::exists(out / "runs"));
  CHECK_FALSE(fs::exists(out.string() + ".partial"));
  CHECK(readAll(out / "campaign.json").find("\"complete\": true") != std::string::npos);
}

TEST_CASE("mpirun -np 2 gives the summary.json of one process", "[app][campaign][mpi]") {
  if (!HYBRIDNAV_HAVE_MPI)
    FAIL("built without MPI (libopenmpi-dev, scripts/setup.sh): the campaign is not distributed");
  const fs::path out = freshDir("mpi2");
  const Outcome o = shell(mpirun(2, "--out " + out.string() + " " + kShort));
  INFO(o.err);
  REQUIRE(o.exit_code == 0);
  CHECK(withoutTiming(readAll(out / "summary.json")) == straightSummary());
  // Both ranks ran runs.
  const std::string manifest = readAll(out / "campaign.json");
  CHECK(manifest.find("\"ranks\": 2") != std::string::npos);
  CHECK(std::regex_search(manifest, std::regex("\"rank\": 1, \"threads\": 1, [^}]*\"runs_done\": 2")));
}

TEST_CASE("a campaign killed halfway and resumed gives the summary.json of one straight through",
          "[app][campaign][mpi]") {
  if (!HYBRIDNAV_HAVE_MPI)
    FAIL("built without MPI (libopenmpi-dev, scripts/setup.sh): the campaign is not distributed");
  SECTION("one process killed after 2 records, resumed over 2 ranks") {
    const fs::path out = freshDir("killed1");
    const Outcome killed =
        shell(program("--out " + out.string() + " --threads 1 " + kShort), "HYBRIDNAV_KILL_AFTER_RECORDS=2");
    CHECK(killed.killed);
    CHECK_FALSE(fs::exists(out));  // nothing that looks complete
    CHECK(records(out) == 2);
    const Outcome resumed = shell(mpirun(2, "--out " + out.string() + " --resume " + kShort));
    INFO(resumed.err);
    REQUIRE(resumed.exit_code == 0);
    CHECK(withoutTiming(readAll(out / "summary.json")) == straightSummary());
    CHECK(readAll(out / "campaign.json").find("\"resumed_runs\": 2") != std::string::npos);
  }
  SECTION("an MPI job whose ranks are killed after a record each, resumed in one process") {
    const fs::path out = freshDir("killed2");
    const Outcome killed = shell(mpirun(2, "--out " + out.string() + " " + kShort), "HYBRIDNAV_KILL_AFTER_RECORDS=1");
    CHECK(killed.exit_code != 0);
    CHECK_FALSE(fs::exists(out));
    CHECK(records(out) >= 1);
    CHECK(records(out) < 4);
    const Outcome resumed = shell(program("--out " + out.string() + " --resume " + kShort));
    INFO(resumed.err);
    REQUIRE(resumed.exit_code == 0);
    CHECK(withoutTiming(readAll(out / "summary.json")) == straightSummary());
  }
}

TEST_CASE("a failing run is reported with its seed, the campaign incomplete and resumable", "[app][campaign]") {
  const fs::path out = freshDir("failing");
  const std::string args = "--out " + out.string() + " " + kShort;
  const Outcome failed = shell(program(args), "HYBRIDNAV_FAIL_SEED=3");
  CHECK(failed.exit_code == 1);
  CHECK(failed.err.find("seed 3 failed: injected failure") != std::string::npos);
  const auto errors = programErrors(failed.err);
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].find("1 of 4 runs failed (seed 3: injected failure") != std::string::npos);
  CHECK(errors[0].find("missing seeds 3;") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  CHECK(records(out) == 4);  // three finished and the failure's record

  // Bad input never touches the records: a new campaign over them, a resume of another configuration.
  const std::string before = readAll(out.string() + ".partial/runs/seed_2.bin");
  const Outcome again = shell(program(args));
  CHECK(again.exit_code == 2);
  CHECK(programErrors(again.err).size() == 1);
  CHECK(again.err.find("holds an unfinished campaign: add --resume") != std::string::npos);
  const Outcome other = shell(program(args + " --resume --set imu.class=C-"));
  CHECK(other.exit_code == 2);
  REQUIRE(programErrors(other.err).size() == 1);
  CHECK(other.err.find("where this command has") != std::string::npos);
  // Another version of the program (its manifest says so).
  const fs::path manifest = out.string() + ".partial/campaign.json";
  const std::string saved = readAll(manifest);
  std::ofstream(manifest) << std::regex_replace(saved, std::regex("\"version\": \"[^\"]*\""),
                                                "\"version\": \"0.0.1 (commit 000000000000)\"");
  const Outcome version = shell(program(args + " --resume"));
  CHECK(version.exit_code == 2);
  CHECK(version.err.find("the campaign was run by hybridnav 0.0.1 (commit 000000000000)") != std::string::npos);
  std::ofstream(manifest) << saved;
  CHECK(readAll(out.string() + ".partial/runs/seed_2.bin") == before);

  // Resumed without the failure: the failed seed runs again, the result is the straight one.
  const Outcome resumed = shell(program(args + " --resume"));
  INFO(resumed.err);
  REQUIRE(resumed.exit_code == 0);
  CHECK(resumed.err.empty());  // --quiet
  CHECK(withoutTiming(readAll(out / "summary.json")) == straightSummary());
  CHECK(readAll(out / "campaign.json").find("\"resumed_runs\": 3") != std::string::npos);
  CHECK(readAll(out / "report.md").find("--resume") == std::string::npos);  // its command reproduces it
  // Nothing left to resume.
  const Outcome complete = shell(program(args + " --resume"));
  CHECK(complete.exit_code == 2);
  CHECK(complete.err.find("is a complete campaign") != std::string::npos);
}

TEST_CASE("campaign bad input: exit 2, one line, nothing written", "[app][campaign]") {
  SECTION("--resume without a campaign") {
    const fs::path out = freshDir("nothing");
    const Outcome o = shell(program("--out " + out.string() + " --resume " + kShort));
    CHECK(o.exit_code == 2);
    CHECK(programErrors(o.err).size() == 1);
    CHECK(o.err.find("no unfinished campaign") != std::string::npos);
    CHECK_FALSE(fs::exists(out.string() + ".partial"));
  }
  SECTION("a folder that cannot be written") {
    const Outcome o = shell(program("--out /proc/hybridnav_campaign/mc " + kShort));
    CHECK(o.exit_code == 2);
    CHECK(programErrors(o.err).size() == 1);
  }
  SECTION("a test hook with a bad value") {
    const Outcome o = shell(program("--out " + freshDir("hook").string() + " " + kShort), "HYBRIDNAV_FAIL_SEED=x");
    CHECK(o.exit_code == 2);
    CHECK(o.err.find("HYBRIDNAV_FAIL_SEED='x'") != std::string::npos);
  }
  SECTION("ranks that disagree on the configuration") {
    if (!HYBRIDNAV_HAVE_MPI) FAIL("built without MPI (libopenmpi-dev, scripts/setup.sh)");
    const fs::path out = freshDir("disagree");
    // Two programs of one job (mpirun's MPMD form) given different scenario keys.
    const std::string line = std::string(HYBRIDNAV_MPIEXEC) + " --allow-run-as-root --oversubscribe -np 1 " +
                             program("--out " + out.string() + " " + kShort) + " : -np 1 " +
                             program("--out " + out.string() + " " + kShort + " --set imu.class=B+");
    const Outcome o = shell(line);
    CHECK(o.exit_code == 2);
    const auto errors = programErrors(o.err);
    REQUIRE(errors.size() == 1);
    CHECK(errors[0].find("the ranks disagree on the campaign: rank 1 has") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
    CHECK_FALSE(fs::exists(out.string() + ".partial"));
  }
}

namespace {

/// The lines of a text file without those holding any of `timing` (and the
/// command-line lines, which name the result folder).
std::string withoutLines(const fs::path& p, const std::vector<std::string>& timing) {
  std::istringstream in(readAll(p));
  std::string out;
  for (std::string line; std::getline(in, line);) {
    bool keep = line.find("build/bin/hybridnav") == std::string::npos;
    for (const auto& t : timing) keep = keep && line.find(t) == std::string::npos;
    if (keep) out += line + "\n";
  }
  return out;
}

/// tuning.csv without its time_ms_mean column.
std::string withoutTimeColumn(const fs::path& p) {
  std::istringstream in(readAll(p));
  std::string out, header;
  std::getline(in, header);
  std::vector<std::string> names;
  std::stringstream h(header);
  for (std::string name; std::getline(h, name, ',');) names.push_back(name);
  const auto column = std::find(names.begin(), names.end(), "time_ms_mean") - names.begin();
  for (std::string line = header; !line.empty() || std::getline(in, line); line.clear()) {
    std::stringstream fields(line);
    long i = 0;
    for (std::string field; std::getline(fields, field, ','); ++i)
      if (i != column) out += field + ",";
    out += "\n";
  }
  return out;
}

std::string detector(const std::string& command, const std::string& args) {
  return kProgram + " " + command + " " + args;
}

}  // namespace

TEST_CASE("eval-detector and tune over 2 ranks write the files of one process", "[app][campaign][mpi]") {
  if (!HYBRIDNAV_HAVE_MPI) FAIL("built without MPI (libopenmpi-dev, scripts/setup.sh): the frames are not distributed");
  const std::string data = std::string(HYBRIDNAV_SOURCE_DIR) + "/tests/data/";
  const std::string ranks = std::string(HYBRIDNAV_MPIEXEC) + " --allow-run-as-root --oversubscribe -np 2 ";
  const std::vector<std::string> timing = {"time_ms", "wall_s", "wall "};
  SECTION("eval-detector, cold (frames shared) and tracking (rank 0 runs them in order)") {
    for (const std::string mode : {"cold", "track"}) {
      INFO(mode);
      const fs::path one = freshDir("eval_one_" + mode), two = freshDir("eval_two_" + mode);
      const std::string args = "--frames " + data + "lfbo_frames --quiet --mode " + mode + " --out ";
      REQUIRE(shell(detector("eval-detector", args + one.string())).exit_code == 0);
      const Outcome o = shell(ranks + detector("eval-detector", args + two.string()));
      INFO(o.err);
      REQUIRE(o.exit_code == 0);
      CHECK(readAll(one / "detections.csv") == readAll(two / "detections.csv"));
      CHECK(withoutLines(one / "detector_summary.json", timing) == withoutLines(two / "detector_summary.json", timing));
      CHECK(withoutLines(one / "report.md", timing) == withoutLines(two / "report.md", timing));
    }
  }
  SECTION("tune on two sequences with a held-out one") {
    const fs::path grid = freshDir("tune_grid");
    fs::create_directories(grid);
    std::ofstream(grid / "grid.yaml") << "min_contrast: [8, 14]\ncovariance_scale: [1, 2]\nblur_sigma_px: [0.6, 1.2]\n";
    const std::string args = "--frames " + data + "lfbo_frames," + data + "lfbo_rollout_14L --score-frames " + data +
                             "lfbo_rollout_clear --grid " + (grid / "grid.yaml").string() + " --quiet --out ";
    const fs::path one = freshDir("tune_one"), two = freshDir("tune_two");
    REQUIRE(shell(detector("tune", args + one.string())).exit_code == 0);
    const Outcome o = shell(ranks + detector("tune", args + two.string()));
    INFO(o.err);
    REQUIRE(o.exit_code == 0);
    CHECK(withoutTimeColumn(one / "tuning.csv") == withoutTimeColumn(two / "tuning.csv"));
    CHECK(withoutLines(one / "best_params.yaml", {}) == withoutLines(two / "best_params.yaml", {}));
    CHECK(withoutLines(one / "report.md", {" s\n", "combinations, "}) ==
          withoutLines(two / "report.md", {" s\n", "combinations, "}));
    CHECK(readAll(one / "heldout/detections.csv") == readAll(two / "heldout/detections.csv"));
    // The held-out summary names the result folder's best_params.yaml.
    const std::regex params_file("\"params_file\": \"[^\"]*\"");
    CHECK(std::regex_replace(withoutLines(one / "heldout/detector_summary.json", timing), params_file, "") ==
          std::regex_replace(withoutLines(two / "heldout/detector_summary.json", timing), params_file, ""));
  }
  SECTION("bad input on every rank: one line, exit 2") {
    const fs::path out = freshDir("eval_bad");
    const Outcome o = shell(ranks + detector("eval-detector", "--frames " + data + "nowhere --out " + out.string()));
    CHECK(o.exit_code == 2);
    std::size_t lines = 0;
    std::istringstream in(o.err);
    for (std::string line; std::getline(in, line);) lines += line.rfind("hybridnav eval-detector: error:", 0) == 0;
    CHECK(lines == 1);
    CHECK_FALSE(fs::exists(out));
    CHECK_FALSE(fs::exists(out.string() + ".partial"));
  }
}

TEST_CASE("scripts/slurm_campaign.sh completes a cancelled campaign when submitted again", "[app][campaign][mpi]") {
  if (!HYBRIDNAV_HAVE_MPI)
    FAIL("built without MPI (libopenmpi-dev, scripts/setup.sh): the campaign is not distributed");
  // The batch script as Slurm would run it (2 tasks of 1 core), launching with mpirun.
  const std::string env = "SLURM_NTASKS=2 SLURM_CPUS_PER_TASK=1 HYBRIDNAV=" + kProgram +
                          " HYBRIDNAV_LAUNCH=mpirun HYBRIDNAV_MPIRUN_FLAGS='--allow-run-as-root --oversubscribe'";
  const fs::path out = freshDir("slurm");
  const std::string line =
      "bash " + std::string(HYBRIDNAV_SOURCE_DIR) + "/scripts/slurm_campaign.sh --out " + out.string() + " " + kShort;
  const Outcome cancelled = shell(line, env + " HYBRIDNAV_KILL_AFTER_RECORDS=1");
  CHECK(cancelled.exit_code != 0);
  CHECK(cancelled.err.find("submit the same command again") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  const Outcome again = shell(line, env);
  INFO(again.err);
  REQUIRE(again.exit_code == 0);
  CHECK(again.err.find("resuming it") != std::string::npos);
  CHECK(withoutTiming(readAll(out / "summary.json")) == straightSummary());
}
