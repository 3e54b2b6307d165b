#pragma once
/// \file
/// A Monte Carlo campaign (`hybridnav montecarlo`) in its result folder:
/// spread over the ranks of an MPI job, resumable, nothing lost.
///
/// While it runs, the folder is DIR.partial:
///   campaign.json       the manifest: program version and commit, the
///                       configuration (every key and option that decides a
///                       run's numbers, one `key: value` a line), first seed, runs
///   runs/seed_<S>.bin   one record per run, finished or failed
///                       (fusion/run_record.hpp), written atomically as the run ends
/// Seeds go round-robin to the ranks (the i-th seed still to run to rank i mod
/// N), each rank running its own on its threads. When every seed S .. S+N-1 has
/// a finished record, rank 0 reads the records in seed order and pools them:
/// the figures do not depend on how the runs were split, nor on which were
/// resumed. The result is then renamed DIR, runs/ removed, campaign.json kept
/// with the ranks and the time of each phase. A campaign that fails or is
/// killed leaves DIR.partial only, which `--resume` completes.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hybridnav/app/parallel.hpp"
#include "hybridnav/app/results.hpp"
#include "hybridnav/fusion/simulation.hpp"

namespace hybridnav::app {

/// Wall time and CPU time (every thread of the process) of a phase, for
/// campaign.json: the CPU time tells the work from the waiting on a loaded machine.
struct PhaseTime {
  double wall_s = 0.0;
  double cpu_s = 0.0;
};
/// Measures a phase from its construction.
class PhaseTimer {
 public:
  PhaseTimer();
  PhaseTime elapsed() const;

 private:
  double wall0_s_, cpu0_s_;
};

struct CampaignSpec {
  std::string out;  ///< --out DIR
  bool resume = false;
  int runs = 0;
  int threads = 0;  ///< per rank; 0: defaultThreads()
  bool quiet = false;
  std::uint64_t first_seed = 0;
  /// Every scenario key and option that decides a run's numbers, `key: value`
  /// lines (not --runs, --threads, --out or --quiet).
  std::string configuration;
  PhaseTime trajectory;  ///< how long this rank took to build the trajectory (campaign.json)
  /// Progress of a single process, the fraction of its runs done (ranks print their own lines).
  std::function<void(double)> progress;
};

/// The program's version and the commit it was built from ("0.1.0 (commit abc)").
std::string programVersion();

/// Test hooks read from the environment by `montecarlo` (docs/campaigns.md):
/// HYBRIDNAV_FAIL_SEED=S[,S2...] makes the runs of those seeds throw;
/// HYBRIDNAV_KILL_AFTER_RECORDS=K kills the process (SIGKILL, no clean-up)
/// once it has written K records, as a crash or a cancelled job would.
struct CampaignTestHooks {
  std::vector<std::uint64_t> fail_seeds;
  long kill_after_records = 0;
  static CampaignTestHooks fromEnvironment();
};

class Campaign {
 public:
  /// Collective. Checks that every rank has the same configuration and
  /// program version; rank 0 then prepares DIR.partial: a new one (refused
  /// when it holds an unfinished campaign and `resume` is not set), or with
  /// `resume` the unfinished one, after checking that its manifest has this
  /// configuration and version. Each rank checks that it sees the folder.
  /// Every refusal is a CollectiveError with exit code 2, nothing overwritten.
  Campaign(const World& world, const CampaignSpec& spec);

  /// A path inside DIR.partial (on every rank).
  std::string file(const std::string& name) const;

  /// Collective: runs the seeds without a finished record, shared among the
  /// ranks, each writing its records as its runs end. When a run failed, its
  /// failure record is written and every rank throws a CollectiveError (exit
  /// code 1) naming the failed and missing seeds; DIR.partial keeps the rest.
  void run(const fusion::Scenario& scenario, const fusion::Trajectory& trajectory, const fusion::RunOptions& options,
           const CampaignTestHooks& hooks = {});

  /// Rank 0: the runs of seeds S .. S+N-1, in seed order, read from their records.
  std::vector<fusion::RunResult> pooledRuns();
  /// Rank 0: the result folder being written.
  ResultDir& dir() { return *dir_; }
  /// Rank 0: a phase of the pooling (statistics, writing), for campaign.json.
  void addPhase(const std::string& name, const PhaseTime& time);
  /// Rank 0: completes campaign.json, renames DIR.partial to DIR and removes the records.
  void commit(const std::string& command);

  /// Runs this invocation skipped because their record was there (resume).
  std::size_t resumedRuns() const { return resumed_; }

 private:
  std::string recordPath(std::uint64_t seed) const;
  std::string campaignKey() const;
  void prepareFolder();                               ///< rank 0
  std::vector<std::uint64_t> seedsToRun() const;      ///< rank 0
  void writeManifest(const std::string& completion);  ///< rank 0

  const World& world_;
  CampaignSpec spec_;
  std::string partial_;
  std::string instance_;  ///< random id of this invocation, in the manifest
  std::optional<ResultDir> dir_;
  std::size_t resumed_ = 0;
  std::string phases_json_;  ///< per rank, gathered at the end of run()
  std::vector<std::pair<std::string, PhaseTime>> root_phases_;
};

}  // namespace hybridnav::app
