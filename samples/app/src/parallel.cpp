#include "hybridnav/app/parallel.hpp"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <thread>

#if HYBRIDNAV_HAVE_MPI
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

#include "hybridnav/app/commands.hpp"

namespace hybridnav::app {
namespace {

long environmentNumber(const char* name) {
  const char* value = std::getenv(name);
  return value ? std::strtol(value, nullptr, 10) : 0;
}

World* started_world = nullptr;  // set when MPI was started

/// srun started several tasks of one step (SLURM_STEP_ID is set in the tasks of
/// srun, not in the batch script itself).
long slurmStepTasks() {
  return std::getenv("SLURM_STEP_ID") ? environmentNumber("SLURM_STEP_NUM_TASKS") : 0;
}

#if HYBRIDNAV_HAVE_MPI
bool launchedByMpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK") || std::getenv("PMI_RANK");
}

/// Waits for a non-blocking collective, sleeping between tests (see the header).
void waitGently(MPI_Request& request) {
  for (;;) {
    int done = 0;
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

int checkedInt(std::uint64_t n, const char* what) {
  if (n > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error(std::string(what) + ": more than 2 GB in one MPI message");
  return static_cast<int>(n);
}
#endif

}  // namespace

long launchedTasks() {
  // Open MPI's mpirun, a PMIx or PMI launcher (srun --mpi=pmix or pmi2, MPICH's hydra).
  return std::max({1L, environmentNumber("OMPI_COMM_WORLD_SIZE"), environmentNumber("PMI_SIZE"), slurmStepTasks()});
}

void finishParallel() {
  if (started_world) started_world->finish();
}

World& World::get() {
  static World world;
  if (!world.mpi_ && launchedTasks() > 1)
    throw ConfigError("this hybridnav was built without MPI, yet launched as " + std::to_string(launchedTasks()) +
                      " MPI tasks: each would run the whole command; install libopenmpi-dev and rebuild "
                      "(scripts/setup.sh), or run it without mpirun");
  if (world.size_ == 1 && slurmStepTasks() > 1)
    throw ConfigError("srun started " + std::to_string(slurmStepTasks()) +
                      " tasks that do not form one MPI job (each would run the whole command): use "
                      "srun --mpi=pmix (see scripts/slurm_campaign.sh) or mpirun");
  return world;
}

World::World() {
#if HYBRIDNAV_HAVE_MPI
  if (!launchedByMpi()) return;
  int provided = 0;
  // Only the main thread calls MPI; worker threads compute.
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  mpi_ = true;
  started_world = this;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, &local_size_);
  MPI_Comm_free(&node);
#endif
}

std::string World::label() const {
  return mpi_ ? "rank " + std::to_string(rank_) + "/" + std::to_string(size_) : std::string();
}

std::vector<std::string> World::gather(const std::string& bytes) const {
#if HYBRIDNAV_HAVE_MPI
  if (mpi_) {
    const auto mine = static_cast<unsigned long long>(bytes.size());
    std::vector<unsigned long long> sizes(root() ? static_cast<std::size_t>(size_) : 0);
    MPI_Request request;
    MPI_Igather(&mine, 1, MPI_UNSIGNED_LONG_LONG, sizes.data(), 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD, &request);
    waitGently(request);
    std::vector<int> counts, offsets;
    std::string all;
    if (root()) {
      std::uint64_t total = 0;
      for (const auto s : sizes) {
        offsets.push_back(checkedInt(total, "gather"));
        counts.push_back(checkedInt(s, "gather"));
        total += s;
      }
      all.resize(static_cast<std::size_t>(checkedInt(total, "gather")));
    }
    MPI_Igatherv(bytes.data(), checkedInt(mine, "gather"), MPI_CHAR, all.data(), counts.data(), offsets.data(),
                 MPI_CHAR, 0, MPI_COMM_WORLD, &request);
    waitGently(request);
    std::vector<std::string> out;
    for (std::size_t r = 0; r < counts.size(); ++r)
      out.push_back(all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(counts[r])));
    return out;
  }
#endif
  return {bytes};
}

std::string World::broadcast(const std::string& bytes) const {
#if HYBRIDNAV_HAVE_MPI
  if (mpi_) {
    auto size = static_cast<unsigned long long>(bytes.size());
    MPI_Request request;
    MPI_Ibcast(&size, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD, &request);
    waitGently(request);
    std::string out = root() ? bytes : std::string(static_cast<std::size_t>(size), '\0');
    MPI_Ibcast(out.data(), checkedInt(size, "broadcast"), MPI_CHAR, 0, MPI_COMM_WORLD, &request);
    waitGently(request);
    return out;
  }
#endif
  return bytes;
}

void World::finish() {
#if HYBRIDNAV_HAVE_MPI
  if (mpi_) {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  }
#endif
}

namespace {

/// A step's failure as text: exit code, then the message ("" when it succeeded).
std::string failureOf(const std::function<void()>& step) {
  try {
    step();
    return "";
  } catch (const CollectiveError& e) {
    return std::to_string(e.exitCode()) + e.what();
  } catch (const std::exception& e) {
    return (isInputError(e) ? "2" : "1") + std::string(e.what());
  }
}

[[noreturn]] void throwFailure(const std::string& failure) {
  throw CollectiveError(failure.substr(1), failure[0] - '0');
}

}  // namespace

void together(const World& world, const std::function<void()>& step) {
  const std::string mine = failureOf(step);
  if (!world.mpi()) {
    if (!mine.empty()) throwFailure(mine);
    return;
  }
  std::string verdict;
  if (world.root()) {
    const auto all = world.gather(mine);
    for (std::size_t r = 0; r < all.size() && verdict.empty(); ++r)
      if (!all[r].empty())
        verdict = r == 0 ? all[r] : all[r].substr(0, 1) + "rank " + std::to_string(r) + ": " + all[r].substr(1);
  } else {
    world.gather(mine);
  }
  verdict = world.broadcast(verdict);
  if (!verdict.empty()) throwFailure(verdict);
}

void onRoot(const World& world, const std::function<void()>& step) {
  const std::string mine = world.root() ? failureOf(step) : "";
  const std::string verdict = world.mpi() ? world.broadcast(mine) : mine;
  if (!verdict.empty()) throwFailure(verdict);
}

int defaultThreads(const World& world) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (!world.mpi()) return cores;
  cpu_set_t set;
  CPU_ZERO(&set);
  const int allowed = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : cores;
  return std::max(1, std::min(allowed, cores / std::max(1, world.localSize())));
}

}  // namespace hybridnav::app
