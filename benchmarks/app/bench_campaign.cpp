// The phases of a Monte Carlo campaign on the default scenario (the LFBO
// approach, GNSS and baro, 10 Hz output over 390 s): what every rank repeats
// (building the trajectory), what is shared among the ranks (a run, writing
// its record), and what rank 0 does alone at the end (reading N records,
// pooling them into summary.json and report.md, the figures). Their ratio is
// the serial fraction of docs/campaigns.md.
//   build/bin/bench_campaign --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "hybridnav/app/plots.hpp"
#include "hybridnav/app/report.hpp"
#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/montecarlo.hpp"
#include "hybridnav/fusion/run_record.hpp"

namespace {

using namespace hybridnav;
namespace fs = std::filesystem;

const app::LoadedScenario& scenario() {
  static const app::LoadedScenario loaded = app::loadScenario(app::defaultScenarioPath(), {});
  return loaded;
}
const fusion::Trajectory& trajectory() {
  static const fusion::Trajectory t(scenario().scenario.trajectory);
  return t;
}
fusion::RunOptions gnssBaro() {
  fusion::RunOptions o;
  o.sensors.gnss = o.sensors.baro = true;
  return o;
}
/// Four runs of the campaign (seeds 1 to 4), computed once.
const std::vector<fusion::RunResult>& someRuns() {
  static const std::vector<fusion::RunResult> runs = [] {
    fusion::MonteCarloOptions mc;
    mc.runs = 4;
    mc.run = gnssBaro();
    return fusion::runMonteCarlo(scenario().scenario, trajectory(), mc).runs;
  }();
  return runs;
}
/// N runs for the pooling benchmarks (the four, repeated: pooling reads every sample alike).
std::vector<fusion::RunResult> runs(std::size_t n) {
  std::vector<fusion::RunResult> out;
  for (std::size_t k = 0; k < n; ++k) out.push_back(someRuns()[k % someRuns().size()]);
  return out;
}

void BM_Trajectory(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(fusion::Trajectory(scenario().scenario.trajectory));
}
BENCHMARK(BM_Trajectory)->Unit(benchmark::kMillisecond);

void BM_Run(benchmark::State& state) {
  fusion::Scenario s = scenario().scenario;
  for (auto _ : state) {
    ++s.seed;
    benchmark::DoNotOptimize(fusion::runScenario(s, trajectory(), gnssBaro()));
  }
}
BENCHMARK(BM_Run)->Unit(benchmark::kMillisecond);

void BM_WriteRecord(benchmark::State& state) {
  const std::string path = (fs::temp_directory_path() / ("bench_record_" + std::to_string(getpid()))).string();
  const fusion::RunRecord record = fusion::finishedRecord("key", 1, someRuns().front());
  for (auto _ : state) fusion::writeRunRecord(path, record);
  state.counters["bytes"] = static_cast<double>(fs::file_size(path));
  fs::remove(path);
}
BENCHMARK(BM_WriteRecord)->Unit(benchmark::kMillisecond);

void BM_ReadRecords(benchmark::State& state) {
  const std::string path = (fs::temp_directory_path() / ("bench_record_" + std::to_string(getpid()))).string();
  fusion::writeRunRecord(path, fusion::finishedRecord("key", 1, someRuns().front()));
  for (auto _ : state)
    for (int k = 0; k < state.range(0); ++k) benchmark::DoNotOptimize(fusion::readRunRecord(path));
  fs::remove(path);
}
BENCHMARK(BM_ReadRecords)->Arg(100)->Unit(benchmark::kMillisecond);

void BM_Pool(benchmark::State& state) {
  const auto pooled = runs(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(fusion::epochStats(pooled));
    benchmark::DoNotOptimize(app::summaryJson(scenario(), trajectory(), pooled, gnssBaro().sensors, 0.0));
    benchmark::DoNotOptimize(app::reportMarkdown(scenario(), trajectory(), pooled, gnssBaro().sensors, 0.0, ""));
  }
}
BENCHMARK(BM_Pool)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond);

void BM_Figures(benchmark::State& state) {
  const auto pooled = runs(static_cast<std::size_t>(state.range(0)));
  const std::string dir = (fs::temp_directory_path() / ("bench_plots_" + std::to_string(getpid()))).string();
  for (auto _ : state) benchmark::DoNotOptimize(app::writeResultPlots(dir, pooled, true));
  fs::remove_all(dir);
}
BENCHMARK(BM_Figures)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
