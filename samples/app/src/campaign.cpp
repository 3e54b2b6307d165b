#include "hybridnav/app/campaign.hpp"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "hybridnav/app/config.hpp"
#include "hybridnav/fusion/montecarlo.hpp"
#include "hybridnav/fusion/run_record.hpp"
#include "hybridnav_version.hpp"

namespace hybridnav::app {
namespace {

namespace fs = std::filesystem;

constexpr const char* kManifest = "campaign.json";
constexpr const char* kRuns = "runs";

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

double clock_s(clockid_t id) {
  timespec t{};
  clock_gettime(id, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Seconds since this process started (/proc/self/stat field 22, in clock
/// ticks since boot, against /proc/uptime): the start-up phase includes the
/// program's loading and MPI's start.
double processAge_s() {
  std::ifstream stat("/proc/self/stat"), uptime("/proc/uptime");
  std::string text;
  std::getline(stat, text);
  double up = 0.0;
  uptime >> up;
  const auto close = text.rfind(')');
  if (close == std::string::npos || !(up > 0.0)) return 0.0;
  std::istringstream fields(text.substr(close + 2));
  std::string field;
  for (int i = 3; i < 22 && fields >> field; ++i) {
  }
  unsigned long long start_ticks = 0;
  fields >> start_ticks;
  return std::max(0.0, up - static_cast<double>(start_ticks) / static_cast<double>(sysconf(_SC_CLK_TCK)));
}

/// Calls `attempt` until it does not throw, for up to a minute when other
/// machines wrote what it reads: a networked file system (NFS) may show a
/// file another client just wrote only once its attribute cache expires.
template <typename Attempt>
auto patiently(bool other_machines, Attempt&& attempt) {
  for (int tries = 1;; ++tries) {
    try {
      return attempt();
    } catch (const std::runtime_error&) {
      if (!other_machines || tries >= 60) throw;
      std::this_thread::sleep_for(std::chrono::seconds(1));
    }
  }
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

/// The first line where two configurations differ, as "A has `x` where B
/// has `y`", and how many others do.
std::string firstDifference(const std::string& theirs, const std::string& ours, const std::string& their_name,
                            const std::string& our_name) {
  const auto a = lines(theirs), b = lines(ours);
  std::string first;
  std::size_t others = 0;
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const std::string x = i < a.size() ? a[i] : "(nothing)", y = i < b.size() ? b[i] : "(nothing)";
    if (x == y) continue;
    if (first.empty())
      first = their_name + " has `" + x + "` where " + our_name + " has `" + y + "`";
    else
      ++others;
  }
  if (first.empty()) return their_name + " and " + our_name + " differ";
  return others ? first + " (and " + std::to_string(others) + " more lines differ)" : first;
}

/// Seeds as ranges: "3, 7-9, 12".
std::string seedList(std::vector<std::uint64_t> seeds) {
  std::sort(seeds.begin(), seeds.end());
  std::string out;
  for (std::size_t i = 0; i < seeds.size();) {
    std::size_t j = i;
    while (j + 1 < seeds.size() && seeds[j + 1] == seeds[j] + 1) ++j;
    out += (out.empty() ? "" : ", ") + std::to_string(seeds[i]) + (j > i ? "-" + std::to_string(seeds[j]) : "");
    i = j + 1;
  }
  return out;
}

void writeAtomically(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp";
  writeTextFile(temporary, text);
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec) throw std::runtime_error(path + ": cannot write (" + ec.message() + ")");
}

std::string encodeSeeds(const std::vector<std::uint64_t>& seeds) {
  std::string out;
  for (const auto s : seeds) out += std::to_string(s) + "\n";
  return out;
}
std::vector<std::uint64_t> decodeSeeds(const std::string& text) {
  std::vector<std::uint64_t> out;
  for (const auto& line : lines(text)) out.push_back(std::stoull(line));
  return out;
}

/// What one rank reports at the end of its runs: one item a line,
/// "finished S", "failed S message", "fatal message", "phase name seconds",
/// "threads N".
struct RankReport {
  std::vector<std::uint64_t> finished;
  std::vector<std::pair<std::uint64_t, std::string>> failed;
  std::string fatal;
  std::vector<std::pair<std::string, PhaseTime>> phases;
  std::size_t runs_done = 0;
  int threads = 0;

  std::string encode() const {
    std::ostringstream o;
    for (const auto s : finished) o << "finished " << s << "\n";
    for (const auto& [s, m] : failed) o << "failed " << s << " " << oneLine(m) << "\n";
    if (!fatal.empty()) o << "fatal " << oneLine(fatal) << "\n";
    for (const auto& [name, t] : phases)
      o << "phase " << name << " " << jsonNumber(t.wall_s) << " " << jsonNumber(t.cpu_s) << "\n";
    o << "runs_done " << runs_done << "\n";
    o << "threads " << threads << "\n";
    return o.str();
  }
  static RankReport decode(const std::string& text) {
    RankReport r;
    for (const auto& line : lines(text)) {
      std::istringstream in(line);
      std::string kind, rest;
      in >> kind;
      if (kind == "finished" || kind == "failed") {
        std::uint64_t seed = 0;
        in >> seed;
        std::getline(in >> std::ws, rest);
        if (kind == "finished")
          r.finished.push_back(seed);
        else
          r.failed.emplace_back(seed, rest);
      } else if (kind == "fatal") {
        std::getline(in >> std::ws, r.fatal);
      } else if (kind == "phase") {
        PhaseTime t;
        in >> rest >> t.wall_s >> t.cpu_s;
        r.phases.emplace_back(rest, t);
      } else if (kind == "runs_done") {
        in >> r.runs_done;
      } else if (kind == "threads") {
        in >> r.threads;
      }
    }
    return r;
  }
  static std::string oneLine(std::string m) {
    std::replace(m.begin(), m.end(), '\n', ' ');
    return m;
  }
};

}  // namespace

PhaseTimer::PhaseTimer() : wall0_s_(clock_s(CLOCK_MONOTONIC)), cpu0_s_(clock_s(CLOCK_PROCESS_CPUTIME_ID)) {}

PhaseTime PhaseTimer::elapsed() const {
  return {clock_s(CLOCK_MONOTONIC) - wall0_s_, clock_s(CLOCK_PROCESS_CPUTIME_ID) - cpu0_s_};
}

std::string programVersion() {
  return std::string(HYBRIDNAV_VERSION) + " (commit " + HYBRIDNAV_COMMIT + ")";
}

CampaignTestHooks CampaignTestHooks::fromEnvironment() {
  CampaignTestHooks hooks;
  if (const char* list = std::getenv("HYBRIDNAV_FAIL_SEED")) {
    std::istringstream in(list);
    for (std::string item; std::getline(in, item, ',');) {
      const auto n = parseNumber(item);
      if (!n || *n < 0 || *n != std::floor(*n))
        throw ConfigError("HYBRIDNAV_FAIL_SEED='" + std::string(list) +
                          "': accepted a comma list of seeds (test hook)");
      hooks.fail_seeds.push_back(static_cast<std::uint64_t>(*n));
    }
  }
  if (const char* k = std::getenv("HYBRIDNAV_KILL_AFTER_RECORDS")) {
    const auto n = parseNumber(k);
    if (!n || *n < 1 || *n != std::floor(*n))
      throw ConfigError("HYBRIDNAV_KILL_AFTER_RECORDS='" + std::string(k) + "': accepted a count >= 1 (test hook)");
    hooks.kill_after_records = static_cast<long>(*n);
  }
  return hooks;
}

Campaign::Campaign(const World& world, const CampaignSpec& spec) : world_(world), spec_(spec) {
  // Ranks given other files, arguments or builds would pool runs of different campaigns.
  const std::string agreement = "version: " + programVersion() + "\nruns: " + std::to_string(spec.runs) +
                                "\nresume: " + (spec.resume ? "yes" : "no") + "\nout: " + spec.out + "\n" +
                                spec.configuration;
  const std::vector<std::string> all = world.gather(agreement);
  onRoot(world, [&] {
    for (std::size_t r = 1; r < all.size(); ++r)
      if (all[r] != all[0])
        throw ConfigError("the ranks disagree on the campaign: " +
                          firstDifference(all[r], all[0], "rank " + std::to_string(r), "rank 0") +
                          " (every rank must read the same scenario, files and arguments with the same build)");
    prepareFolder();
  });
  const auto shared = lines(world.broadcast(world.root() ? partial_ + "\n" + instance_ : ""));
  partial_ = shared.at(0);
  instance_ = shared.at(1);
  together(world, [&] {
    // A rank on another machine must see the same folder (a shared file system).
    patiently(world.size() > 1, [&] {
      std::ifstream in(file(kManifest));
      std::stringstream text;
      text << in.rdbuf();
      if (text.str().find(instance_) != std::string::npos) return;
      char host[256] = "?";
      gethostname(host, sizeof host - 1);
      throw ConfigError("--out " + spec_.out + ": " + partial_ + " is not visible from " + host +
                        ": --out must be on a file system that every machine of the job shares");
    });
  });
}

std::string Campaign::file(const std::string& name) const {
  return (fs::path(partial_) / name).string();
}

std::string Campaign::recordPath(std::uint64_t seed) const {
  return file(std::string(kRuns) + "/seed_" + std::to_string(seed) + ".bin");
}

std::string Campaign::campaignKey() const {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(fusion::fnv1a64(programVersion() + "\n" + spec_.configuration)));
  return hex;
}

void Campaign::prepareFolder() {
  fs::path out = fs::path(spec_.out).lexically_normal();
  if (out.filename().empty()) out = out.parent_path();
  const std::string final_path = out.string(), partial = final_path + ".partial";
  const fs::path manifest = fs::path(partial) / kManifest;
  std::error_code ec;
  if (!spec_.resume) {
    if (fs::exists(manifest, ec))
      throw ConfigError("--out " + final_path + ": " + partial +
                        " holds an unfinished campaign: add --resume to complete it, or remove " + partial +
                        " to start again");
    dir_.emplace(spec_.out);
  } else {
    if (!fs::exists(manifest, ec)) {
      if (fs::exists(out / kManifest, ec))
        throw ConfigError("--resume: " + final_path + " is a complete campaign (no " + partial +
                          "): nothing to resume");
      throw ConfigError("--resume: no unfinished campaign in " + partial + " (no " + kManifest +
                        "): run without --resume to start one");
    }
    const YAML::Node m = loadYamlFile(manifest.string(), "campaign manifest");
    const std::string where = "--resume " + final_path + ": ";
    if (!m.IsMap() || !m["version"] || !m["configuration"])
      throw ConfigError(where + manifest.string() + " is not a campaign manifest (no version or configuration)");
    const std::string version = m["version"].as<std::string>();
    if (version != programVersion())
      throw ConfigError(where + "the campaign was run by hybridnav " + version + ", this is " + programVersion() +
                        ": runs of another build are not pooled; resume it with that build, or start again in "
                        "another --out");
    const std::string configuration = m["configuration"].as<std::string>();
    if (configuration != spec_.configuration)
      throw ConfigError(where + firstDifference(configuration, spec_.configuration, "the campaign", "this command") +
                        ": resume it with the same scenario, --set and options, or start again in another --out");
    dir_.emplace(spec_.out, true);
    dir_->keepUnfinished();
  }
  partial_ = fs::path(dir_->file(kManifest)).parent_path().string();
  fs::create_directories(file(kRuns), ec);
  const std::string probe = file(std::string(kRuns) + "/.write_test");
  if (!std::ofstream(probe) || !fs::remove(probe, ec))
    throw ConfigError("--out " + final_path + ": cannot write in " + file(kRuns) +
                      (ec ? " (" + ec.message() + ")" : std::string(" (permission denied?)")));
  std::random_device random;
  char id[32];
  std::snprintf(id, sizeof id, "%08x%08x", random(), random());
  instance_ = id;
  writeManifest("");
}

void Campaign::writeManifest(const std::string& completion) {
  std::ostringstream j;
  j << "{\"tool\": \"hybridnav montecarlo campaign\", \"version\": \"" << jsonEscape(programVersion())
    << "\", \"key\": \"" << campaignKey() << "\", \"instance\": \"" << instance_
    << "\",\n \"first_seed\": " << spec_.first_seed << ", \"runs\": " << spec_.runs << ",\n \"configuration\": \""
    << jsonEscape(spec_.configuration) << "\"" << completion << "}\n";
  writeAtomically(file(kManifest), j.str());
}

std::vector<std::uint64_t> Campaign::seedsToRun() const {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(file(kRuns), ec))
    if (entry.path().filename().string().find(".tmp.") != std::string::npos) fs::remove(entry.path(), ec);
  std::vector<std::uint64_t> todo;
  for (int k = 0; k < spec_.runs; ++k) {
    const std::uint64_t seed = spec_.first_seed + static_cast<std::uint64_t>(k);
    const std::string path = recordPath(seed);
    if (!fs::exists(path, ec)) {
      todo.push_back(seed);
      continue;
    }
    try {
      const fusion::RunRecord record = fusion::readRunRecord(path);
      if (record.campaign != campaignKey() || record.seed != seed)
        throw std::runtime_error("a record of another campaign");
      if (record.finished()) continue;
      if (!spec_.quiet)
        std::fprintf(stderr, "montecarlo: seed %llu failed before (%s): running it again\n",
                     static_cast<unsigned long long>(seed), record.error.c_str());
    } catch (const std::runtime_error& e) {
      if (!spec_.quiet) std::fprintf(stderr, "montecarlo: %s: running it again\n", e.what());
    }
    todo.push_back(seed);
  }
  return todo;
}

void Campaign::run(const fusion::Scenario& scenario, const fusion::Trajectory& trajectory,
                   const fusion::RunOptions& options, const CampaignTestHooks& hooks) {
  RankReport report;
  report.phases.emplace_back("startup", PhaseTime{processAge_s() - spec_.trajectory.wall_s,
                                                  clock_s(CLOCK_PROCESS_CPUTIME_ID) - spec_.trajectory.cpu_s});
  report.phases.emplace_back("trajectory", spec_.trajectory);
  std::vector<std::uint64_t> todo;
  onRoot(world_, [&] {
    dir_->keepUnfinished();  // from now on DIR.partial holds runs
    todo = seedsToRun();
    resumed_ = static_cast<std::size_t>(spec_.runs) - todo.size();
    if (!spec_.quiet && resumed_ > 0)
      std::fprintf(stderr, "montecarlo: %zu of %d runs already recorded in %s, %zu to run\n", resumed_, spec_.runs,
                   partial_.c_str(), todo.size());
  });
  todo = decodeSeeds(world_.broadcast(encodeSeeds(todo)));
  std::vector<std::uint64_t> mine;
  for (std::size_t i = static_cast<std::size_t>(world_.rank()); i < todo.size();
       i += static_cast<std::size_t>(world_.size()))
    mine.push_back(todo[i]);

  const auto started = Clock::now();
  const PhaseTimer runs_time;
  const std::string key = campaignKey(), label = world_.label();
  fusion::SeedRunOptions seed_options;
  seed_options.threads = spec_.threads > 0 ? spec_.threads : defaultThreads(world_);
  report.threads = std::min<int>(seed_options.threads, static_cast<int>(std::max<std::size_t>(mine.size(), 1)));
  seed_options.run = options;
  seed_options.files_seed = spec_.first_seed;
  seed_options.before_run = [&](std::uint64_t seed) {
    if (std::find(hooks.fail_seeds.begin(), hooks.fail_seeds.end(), seed) != hooks.fail_seeds.end())
      throw std::runtime_error("injected failure (HYBRIDNAV_FAIL_SEED test hook)");
  };
  long written = 0;
  seed_options.done = [&](fusion::SeedOutcome& outcome) {
    const double run_s = secondsSince(started);
    if (outcome.result) {
      fusion::writeRunRecord(recordPath(outcome.seed),
                             fusion::finishedRecord(key, outcome.seed, std::move(*outcome.result)));
      report.finished.push_back(outcome.seed);
    } else {
      std::string message = "unknown error";
      try {
        std::rethrow_exception(outcome.error);
      } catch (const std::exception& e) {
        message = e.what();
      } catch (...) {
      }
      fusion::writeRunRecord(recordPath(outcome.seed), fusion::failedRecord(key, outcome.seed, message));
      report.failed.emplace_back(outcome.seed, message);
      std::fprintf(stderr, "montecarlo%s%s: seed %llu failed: %s\n", label.empty() ? "" : " ", label.c_str(),
                   static_cast<unsigned long long>(outcome.seed), message.c_str());
    }
    if (hooks.kill_after_records > 0 && ++written >= hooks.kill_after_records) std::raise(SIGKILL);
    const std::size_t done = report.finished.size() + report.failed.size();
    if (spec_.quiet) return;
    if (!world_.mpi()) {
      if (spec_.progress) spec_.progress(static_cast<double>(done) / static_cast<double>(mine.size()));
    } else {
      std::fprintf(stderr, "montecarlo %s: %zu of %zu runs (seed %llu, %.1f s)\n", label.c_str(), done, mine.size(),
                   static_cast<unsigned long long>(outcome.seed), run_s);
    }
  };
  try {
    fusion::runSeeds(scenario, trajectory, mine, seed_options);
  } catch (const std::exception& e) {
    report.fatal = e.what();
  }
  report.phases.emplace_back("runs", runs_time.elapsed());
  report.runs_done = report.finished.size();

  // Rank 0 collects what every rank did; the ranks wait here for the slowest.
  const PhaseTimer waiting;
  const std::vector<std::string> reports = world_.gather(report.encode());
  const PhaseTime wait = waiting.elapsed();
  onRoot(world_, [&] {
    std::vector<std::uint64_t> finished, failed;
    std::string failures, fatal;
    std::ostringstream phases;
    for (std::size_t r = 0; r < reports.size(); ++r) {
      RankReport got = RankReport::decode(reports[r]);
      if (r == 0) got.phases.emplace_back("wait", wait);
      finished.insert(finished.end(), got.finished.begin(), got.finished.end());
      for (const auto& [seed, message] : got.failed) {
        failed.push_back(seed);
        if (failures.size() < 400)
          failures += (failures.empty() ? "" : "; ") + ("seed " + std::to_string(seed) + ": " + message);
      }
      if (!got.fatal.empty() && fatal.empty())
        fatal = (world_.mpi() ? "rank " + std::to_string(r) + ": " : "") + got.fatal;
      phases << (r ? ",\n    " : "\n    ") << "{\"rank\": " << r << ", \"threads\": " << got.threads
             << ", \"runs_done\": " << got.runs_done;
      for (const auto& [name, t] : got.phases)
        phases << ", \"" << name << "_s\": " << jsonNumber(t.wall_s) << ", \"" << name
               << "_cpu_s\": " << jsonNumber(t.cpu_s);
      phases << "}";
    }
    phases_json_ = phases.str();
    std::vector<std::uint64_t> missing;
    for (const auto seed : todo)
      if (std::find(finished.begin(), finished.end(), seed) == finished.end()) missing.push_back(seed);
    if (missing.empty()) return;
    const std::size_t kept = static_cast<std::size_t>(spec_.runs) - missing.size();
    std::string message = "campaign incomplete: ";
    if (!failed.empty())
      message +=
          std::to_string(failed.size()) + " of " + std::to_string(spec_.runs) + " runs failed (" + failures + "); ";
    if (!fatal.empty()) message += "stopped: " + fatal + "; ";
    message += "missing seeds " + seedList(missing) + "; " + partial_ + " keeps the " + std::to_string(kept) +
               " finished runs: complete it with --resume";
    throw std::runtime_error(message);
  });
}

std::vector<fusion::RunResult> Campaign::pooledRuns() {
  const PhaseTimer reading;
  std::vector<fusion::RunResult> runs;
  runs.reserve(static_cast<std::size_t>(spec_.runs));
  for (int k = 0; k < spec_.runs; ++k) {
    const std::uint64_t seed = spec_.first_seed + static_cast<std::uint64_t>(k);
    fusion::RunRecord record = patiently(world_.size() > 1, [&] { return fusion::readRunRecord(recordPath(seed)); });
    if (!record.finished() || record.campaign != campaignKey())
      throw std::runtime_error(recordPath(seed) + ": not a finished run of this campaign");
    runs.push_back(std::move(record.result));
  }
  addPhase("read_records", reading.elapsed());
  return runs;
}

void Campaign::addPhase(const std::string& name, const PhaseTime& time) {
  root_phases_.emplace_back(name, time);
}

void Campaign::commit(const std::string& command) {
  std::ostringstream j;
  j << ",\n \"complete\": true, \"ranks\": " << world_.size() << ", \"resumed_runs\": " << resumed_
    << ",\n \"phases\": [" << phases_json_ << "],\n \"pooling\": {";
  for (std::size_t i = 0; i < root_phases_.size(); ++i) {
    const auto& [name, t] = root_phases_[i];
    j << (i ? ", " : "") << "\"" << name << "_s\": " << jsonNumber(t.wall_s) << ", \"" << name
      << "_cpu_s\": " << jsonNumber(t.cpu_s);
  }
  j << "}";
  writeManifest(j.str());
  dir_->commit(command);
  std::error_code ec;
  fs::remove_all(fs::path(dir_->finalPath()) / kRuns, ec);
}

}  // namespace hybridnav::app
