#pragma once
/// \file
/// Monte Carlo: the same scenario run with seeds seed, seed + 1, ...
/// (run k of a campaign is `hybridnav run --seed seed+k`), in parallel, and
/// the statistics of the thesis (6.3): 95th percentile of the absolute error
/// over every 1 Hz sample of every run in a window, and per-epoch mean and
/// RMS of the error across runs.
#include <cmath>
#include <exception>
#include <functional>
#include <optional>
#include <vector>

#include "hybridnav/fusion/evaluation.hpp"
#include "hybridnav/fusion/simulation.hpp"

namespace hybridnav::fusion {

struct MonteCarloOptions {
  int runs = 100;
  int threads = 0;  ///< 0: every core
  RunOptions run;   ///< sensors etc. (its progress callback is not used; source files of the first run only)
  /// Called after each finished run with (finished, total), from worker threads (serialised).
  std::function<void(int, int)> progress;
};

struct MonteCarloResult {
  std::vector<std::uint64_t> seeds;
  std::vector<RunResult> runs;
  double wall_s = 0.0;
};

/// Runs the campaign. Exceptions of a run are rethrown after all threads stop.
MonteCarloResult runMonteCarlo(const Scenario& scenario, const Trajectory& trajectory,
                               const MonteCarloOptions& options);

/// What became of one seed of runSeeds.
struct SeedOutcome {
  std::size_t index = 0;  ///< in the list of seeds
  std::uint64_t seed = 0;
  std::optional<RunResult> result;  ///< the finished run, or
  std::exception_ptr error;         ///< what the run threw
};

struct SeedRunOptions {
  int threads = 0;  ///< 0: every core
  RunOptions run;   ///< its progress callback is not used
  /// The seed whose run keeps the sources' files (with run.source_files): a campaign's first.
  std::optional<std::uint64_t> files_seed;
  /// Called on the worker thread before each run with its seed; what it
  /// throws fails that run (a test hook injects failures with it).
  std::function<void(std::uint64_t)> before_run;
  /// Called with each outcome as its run ends, from the worker threads one at
  /// a time. What it throws stops the campaign: no further run starts, and
  /// runSeeds rethrows it once the running ones have ended.
  std::function<void(SeedOutcome&)> done;
  bool stop_on_failure = false;  ///< a failed run stops handing out seeds
};

/// Runs the scenario once per seed (the scenario's seed replaced) on a pool
/// of threads that take the seeds in list order.
void runSeeds(const Scenario& scenario, const Trajectory& trajectory, const std::vector<std::uint64_t>& seeds,
              const SeedRunOptions& options);

/// Window statistics pooled over the runs (all 1 Hz samples of all runs).
WindowStats windowStats(const Window& window, const std::vector<RunResult>& runs, double runway_bearing_rad);

/// Mean and RMS across runs of each signed error component at each output
/// epoch: position north/east/down (m), velocity north/east/down (m/s),
/// roll/pitch/yaw (rad), in that order.
struct EpochStats {
  double t_s = 0.0;
  Eigen::Matrix<double, 9, 1> mean = Eigen::Matrix<double, 9, 1>::Zero();
  Eigen::Matrix<double, 9, 1> rms = Eigen::Matrix<double, 9, 1>::Zero();
  /// Mean across runs of the filter's one-sigma (north, east, height, v_n,
  /// v_e, v_d, roll, pitch, yaw); NaN without a filter (thesis 6.3 compares
  /// it with the RMS).
  Eigen::Matrix<double, 9, 1> sigma = Eigen::Matrix<double, 9, 1>::Constant(std::nan(""));
};
std::vector<EpochStats> epochStats(const std::vector<RunResult>& runs);

/// The consistency criterion (docs/navigation.md#consistency), mean filter sigma against the empirical
/// RMS (thesis 6.3, Figure 51), per component of EpochStats: the ratio
/// sqrt(sum sigma^2 / sum RMS^2) pooled over the whole run, and its minimum
/// over sliding windows of `window_s` (a window starts at every epoch from
/// `skip_s` after the first, the convergence; windows that would run past the
/// end are not formed).
///
/// Why windows, and what they do not buy: with N runs the RMS of one epoch
/// is uncertain by about 1/sqrt(2N) (7 % at 100 runs), and the minimum over
/// thousands of epochs picks the low tail. Pooling over a window smooths the
/// epoch-to-epoch noise, but the errors of one run are correlated over tens
/// of seconds (position, attitude: the whole run), so a window still has
/// about N degrees of freedom: a consistent filter's minimum lies a few
/// such sigmas below 1. `sampling_floor` is the one-sided 5 % quantile of
/// the ratio of one window (N dof) for a filter exactly at the limit:
/// limit * sqrt(N / chi2_N(0.95)), 0.81 for 0.9 at 100 runs.
struct SigmaOverRms {
  double window_s = 10.0;
  double skip_s = 10.0;
  double limit = 0.9;
  double sampling_floor = std::nan("");
  Eigen::Matrix<double, 9, 1> whole_run = Eigen::Matrix<double, 9, 1>::Constant(std::nan(""));
  Eigen::Matrix<double, 9, 1> min_window = Eigen::Matrix<double, 9, 1>::Constant(std::nan(""));
  Eigen::Matrix<double, 9, 1> min_window_start_s = Eigen::Matrix<double, 9, 1>::Constant(std::nan(""));
  /// min_window >= limit for every component with a filter sigma.
  bool passes() const;
};
/// NaN ratios without a filter (EpochStats::sigma NaN). `runs` is N of the campaign.
SigmaOverRms sigmaOverRms(const std::vector<EpochStats>& stats, std::size_t runs, double window_s = 10.0,
                          double skip_s = 10.0, double limit = 0.9);

}  // namespace hybridnav::fusion
