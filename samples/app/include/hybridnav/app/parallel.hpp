#pragma once
/// \file
/// The processes of one invocation of the program: this process alone, or
/// the ranks of an MPI job (`mpirun -np N build/bin/hybridnav ...`, or
/// `srun --mpi=pmix` under Slurm). MPI is used only when the program was
/// built with it (HYBRIDNAV_HAVE_MPI) and started by an MPI launcher; then
/// rank 0 writes the results and the others compute their share. Without
/// MPI every call below is local and free.
///
/// Errors: a step that can fail on some ranks only is run through together()
/// or onRoot(), which turn a failure anywhere into the same CollectiveError
/// on every rank, so that no rank waits forever on one that gave up; rank 0
/// prints it once.
///
/// Waiting: a rank that waits for others (for the slowest rank's runs, for
/// rank 0's pooling) polls a non-blocking collective every millisecond
/// rather than spinning in a blocking one, so that it leaves its core to the
/// ranks still computing on the same machine.
#include <functional>
#include <string>
#include <vector>

#include "hybridnav/app/config.hpp"

namespace hybridnav::app {

class World {
 public:
  /// This invocation's world; the first call starts MPI when the process was
  /// launched by MPI. Throws ConfigError when it was launched as several
  /// tasks that cannot form one job: a build without MPI under mpirun, or
  /// srun tasks without an MPI plugin (each would run the whole campaign).
  static World& get();
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  /// Whether MPI was started (also true for `mpirun -np 1`).
  bool mpi() const { return mpi_; }
  /// Ranks of this job on this machine (1 without MPI).
  int localSize() const { return local_size_; }
  /// "rank R/N" under MPI, empty otherwise: the prefix of progress lines.
  std::string label() const;

  /// Each rank's `bytes`, in rank order, on rank 0; empty on the others.
  std::vector<std::string> gather(const std::string& bytes) const;
  /// Rank 0's `bytes`, on every rank.
  std::string broadcast(const std::string& bytes) const;
  /// Ends MPI if it was started (every rank, once, at the end of the program).
  void finish();

  World(const World&) = delete;
  World& operator=(const World&) = delete;

 private:
  World();
  int rank_ = 0, size_ = 1, local_size_ = 1;
  bool mpi_ = false;
};

/// Ends MPI if World::get() started it; the program calls it once, at its end.
void finishParallel();

/// The number of tasks the process was launched as (mpirun, srun --mpi):
/// 1 when it was started on its own.
long launchedTasks();

/// A failure that every rank of the job throws (see together()): the message
/// is printed once, by rank 0; the exit code is 2 for bad input, 1 otherwise.
class CollectiveError : public ConfigError {
 public:
  CollectiveError(const std::string& message, int exit_code) : ConfigError(message), exit_code_(exit_code) {}
  int exitCode() const { return exit_code_; }

 private:
  int exit_code_;
};

/// Runs `step` on every rank. If it throws on any rank, every rank throws the
/// CollectiveError of the lowest failing rank (its message prefixed with
/// "rank R: " when R is not 0): exit code 2 for a ConfigError or
/// std::invalid_argument, else 1.
void together(const World& world, const std::function<void()>& step);
/// Runs `step` on rank 0 only; a failure is every rank's, as in together().
void onRoot(const World& world, const std::function<void()>& step);

/// Worker threads of one process by default: the cores it may run on (its
/// CPU affinity, which mpirun and Slurm set), shared among the ranks of the
/// job on the same machine; at least 1. Without MPI, every core, as before.
int defaultThreads(const World& world);

}  // namespace hybridnav::app
