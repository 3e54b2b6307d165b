#include "hybridnav/fusion/montecarlo.hpp"

#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/validation.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

namespace hybridnav::fusion {

MonteCarloResult runMonteCarlo(const Scenario& scenario, const Trajectory& trajectory,
                               const MonteCarloOptions& options) {
  if (options.runs < 1) failKey("--runs", options.runs, "a count >= 1");
  scenario.validate();
  const auto started = std::chrono::steady_clock::now();
  MonteCarloResult result;
  const auto n = static_cast<std::size_t>(options.runs);
  result.runs.resize(n);
  for (std::size_t k = 0; k < n; ++k) result.seeds.push_back(scenario.seed + k);
  SeedRunOptions seed_options;
  seed_options.threads = options.threads;
  seed_options.run = options.run;
  seed_options.files_seed = scenario.seed;  // the files of the first run only
  seed_options.stop_on_failure = true;
  std::exception_ptr failure;
  int finished = 0;
  seed_options.done = [&](SeedOutcome& outcome) {
    if (outcome.error) {
      if (!failure) failure = outcome.error;
      return;
    }
    result.runs[outcome.index] = std::move(*outcome.result);
    if (options.progress) options.progress(++finished, options.runs);
  };
  runSeeds(scenario, trajectory, result.seeds, seed_options);
  if (failure) std::rethrow_exception(failure);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

void runSeeds(const Scenario& scenario, const Trajectory& trajectory, const std::vector<std::uint64_t>& seeds,
              const SeedRunOptions& options) {
  const std::size_t n = seeds.size();
  if (n == 0) return;
  RunOptions run_options = options.run;
  run_options.progress = {};
  const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
  const unsigned threads = std::min<unsigned>(options.threads > 0 ? static_cast<unsigned>(options.threads) : hardware,
                                              static_cast<unsigned>(n));
  std::atomic<std::size_t> next{0};
  std::mutex mutex;  // serialises options.done
  std::exception_ptr stopped;
  auto worker = [&]() {
    for (std::size_t k = next++; k < n; k = next++) {
      SeedOutcome outcome;
      outcome.index = k;
      outcome.seed = seeds[k];
      try {
        if (options.before_run) options.before_run(seeds[k]);
        Scenario s = scenario;
        s.seed = seeds[k];
        RunOptions o = run_options;
        o.source_files = run_options.source_files && options.files_seed == seeds[k];
        outcome.result = runScenario(s, trajectory, o);
      } catch (...) {
        outcome.error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mutex);
      if (outcome.error && options.stop_on_failure) next = n;  // stop handing out work
      try {
        if (options.done) options.done(outcome);
      } catch (...) {
        if (!stopped) stopped = std::current_exception();
        next = n;
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned i = 0; i < threads; ++i) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (stopped) std::rethrow_exception(stopped);
}

WindowStats windowStats(const Window& window, const std::vector<RunResult>& runs, double runway_bearing_rad) {
  WindowStats stats;
  stats.window = window;
  std::map<std::string, std::vector<double>> values;
  for (const RunResult& run : runs) {
    for (std::size_t i = 0; i < run.truth.size() && i < run.nav.size(); ++i) {
      const double t = run.truth[i].t_s;
      if (t < window.t_start_s - 1e-9 || t > window.t_end_s + 1e-9) continue;
      if (std::abs(t - std::round(t)) > 1e-6) continue;
      for (const auto& [k, v] : errorComponents(navError(run.nav[i], run.truth[i]), runway_bearing_rad))
        values[k].push_back(v);
      ++stats.samples;
    }
  }
  for (auto& [k, v] : values) {
    stats.p95[k] = percentile(v, 95.0);
    stats.max[k] = *std::max_element(v.begin(), v.end());
    double sum2 = 0.0;
    for (double x : v) sum2 += x * x;
    stats.rms[k] = std::sqrt(sum2 / static_cast<double>(v.size()));
  }
  return stats;
}

std::vector<EpochStats> epochStats(const std::vector<RunResult>& runs) {
  std::vector<EpochStats> out;
  if (runs.empty()) return out;
  std::size_t epochs = runs.front().truth.size();
  for (const auto& r : runs) epochs = std::min(epochs, r.truth.size());
  out.resize(epochs);
  const double count = static_cast<double>(runs.size());
  for (std::size_t i = 0; i < epochs; ++i) {
    out[i].t_s = runs.front().truth[i].t_s;
    bool sigmas = true;
    for (const auto& r : runs) sigmas = sigmas && i < r.sigma.size();
    if (sigmas) out[i].sigma.setZero();
    for (const auto& r : runs) {
      if (sigmas) {
        Eigen::Matrix<double, 9, 1> s;
        s << r.sigma[i].position_n_m, r.sigma[i].velocity_n_mps, r.sigma[i].euler_rad;
        out[i].sigma += s / count;
      }
      const NavError e = navError(r.nav[i], r.truth[i]);
      Eigen::Matrix<double, 9, 1> x;
      x << e.position_n_m, e.velocity_n_mps, e.euler_rad;
      out[i].mean += x / count;
      out[i].rms += x.cwiseAbs2() / count;
    }
    out[i].rms = out[i].rms.cwiseSqrt();
  }
  return out;
}

bool SigmaOverRms::passes() const {
  for (Eigen::Index i = 0; i < 9; ++i)
    if (std::isfinite(min_window[i]) && min_window[i] < limit) return false;
  return true;
}

SigmaOverRms sigmaOverRms(const std::vector<EpochStats>& stats, std::size_t runs, double window_s, double skip_s,
                          double limit) {
  SigmaOverRms out;
  out.window_s = window_s;
  out.skip_s = skip_s;
  out.limit = limit;
  if (runs > 0) {
    const int dof = static_cast<int>(runs);
    out.sampling_floor = limit * std::sqrt(static_cast<double>(dof) / chiSquareQuantile(0.95, dof));
  }
  if (stats.empty() || !stats.front().sigma.allFinite()) return out;
  // Prefix sums of sigma^2 and RMS^2: each window is one difference.
  const std::size_t n = stats.size();
  std::vector<Eigen::Matrix<double, 9, 1>> sigma2(n + 1, Eigen::Matrix<double, 9, 1>::Zero()), rms2 = sigma2;
  for (std::size_t k = 0; k < n; ++k) {
    sigma2[k + 1] = sigma2[k] + stats[k].sigma.cwiseAbs2();
    rms2[k + 1] = rms2[k] + stats[k].rms.cwiseAbs2();
  }
  out.whole_run = (sigma2[n].array() / rms2[n].array()).sqrt();
  const double t0 = stats.front().t_s, t_last = stats.back().t_s;
  std::size_t end = 0;
  for (std::size_t a = 0; a < n; ++a) {
    const double t_a = stats[a].t_s;
    if (t_a < t0 + skip_s - 1e-9) continue;
    if (t_a + window_s > t_last + 1e-9) break;
    end = std::max(end, a);
    while (end < n && stats[end].t_s < t_a + window_s - 1e-9) ++end;
    for (Eigen::Index i = 0; i < 9; ++i) {
      const double ratio = std::sqrt((sigma2[end][i] - sigma2[a][i]) / (rms2[end][i] - rms2[a][i]));
      if (std::isfinite(ratio) && !(ratio >= out.min_window[i])) {
        out.min_window[i] = ratio;
        out.min_window_start_s[i] = t_a;
      }
    }
  }
  return out;
}

}  // namespace hybridnav::fusion
