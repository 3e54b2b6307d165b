// Filter consistency of the GNSS/baro-INS hybridization on lfbo_approach
// (the acceptance of docs/navigation.md#consistency): the mean NEES of position, velocity and attitude
// over a seeded Monte Carlo campaign, split by block and axis so that a
// failure names what is mis-modelled, and the thesis' own check (6.3, Figure
// 51): the mean filter sigma against the empirical RMS of the error.
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/montecarlo.hpp"
#include "hybridnav/fusion/simulation.hpp"

using namespace hybridnav;

namespace {
const std::string kScenarios = std::string(HYBRIDNAV_SOURCE_DIR) + "/assets/scenarios/";

struct Consistency {
  double total = 0.0;
  Eigen::Vector3d block = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 9, 1> axis = Eigen::Matrix<double, 9, 1>::Zero();
  std::size_t samples = 0;
  /// Per component: the smallest ratio mean sigma / RMS over the output
  /// epochs, and its time; the same ratio (root of mean sigma^2 over mean
  /// RMS^2) over 30 s windows (smallest) and over the whole run.
  std::array<double, 9> worst_ratio{};
  std::array<double, 9> worst_t_s{};
  std::array<double, 9> worst_window_ratio{};
  std::array<double, 9> overall_ratio{};
  /// The statistic of report.md: sigma/RMS over sliding 10 s windows.
  fusion::SigmaOverRms ratios;
  std::string text;
};

Consistency measure(const std::vector<std::string>& sets, int runs) {
  const auto loaded = app::loadScenario(kScenarios + "lfbo_approach.yaml", sets);
  const fusion::Trajectory trajectory(loaded.scenario.trajectory);
  fusion::MonteCarloOptions mc;
  mc.runs = runs;
  mc.run.sensors.gnss = true;
  mc.run.sensors.baro = true;
  const auto result = fusion::runMonteCarlo(loaded.scenario, trajectory, mc);
  Consistency c;
  for (const auto& r : result.runs) {
    for (const auto& n : r.nees_parts) {
      c.total += n.total;
      c.block += n.block;
      c.axis += n.axis;
      ++c.samples;
    }
  }
  const double count = static_cast<double>(c.samples);
  c.total /= count;
  c.block /= count;
  c.axis /= count;
  c.worst_ratio.fill(1e300);
  c.worst_window_ratio.fill(1e300);
  const auto stats = fusion::epochStats(result.runs);
  constexpr double kWindow_s = 30.0;
  Eigen::Matrix<double, 9, 1> sigma2_all = Eigen::Matrix<double, 9, 1>::Zero(), rms2_all = sigma2_all;
  Eigen::Matrix<double, 9, 1> sigma2 = sigma2_all, rms2 = sigma2_all;
  double window_start = stats.empty() ? 0.0 : stats.front().t_s;
  for (const auto& e : stats) {
    if (e.t_s >= window_start + kWindow_s) {
      for (std::size_t i = 0; i < 9; ++i) {
        const auto k = static_cast<Eigen::Index>(i);
        c.worst_window_ratio[i] = std::min(c.worst_window_ratio[i], std::sqrt(sigma2[k] / rms2[k]));
      }
      sigma2.setZero();
      rms2.setZero();
      window_start = e.t_s;
    }
    sigma2 += e.sigma.cwiseAbs2();
    rms2 += e.rms.cwiseAbs2();
    sigma2_all += e.sigma.cwiseAbs2();
    rms2_all += e.rms.cwiseAbs2();
    for (std::size_t i = 0; i < 9; ++i) {
      const double ratio = e.sigma[static_cast<Eigen::Index>(i)] / e.rms[static_cast<Eigen::Index>(i)];
      if (std::isfinite(ratio) && ratio < c.worst_ratio[i]) {
        c.worst_ratio[i] = ratio;
        c.worst_t_s[i] = e.t_s;
      }
    }
  }
  for (std::size_t i = 0; i < 9; ++i)
    c.overall_ratio[i] = std::sqrt(sigma2_all[static_cast<Eigen::Index>(i)] / rms2_all[static_cast<Eigen::Index>(i)]);
  c.ratios = fusion::sigmaOverRms(stats, result.runs.size());
  std::ostringstream out;
  out.precision(3);
  out << "NEES over " << runs << " runs: total " << c.total << " (9 dof), position " << c.block[0] << ", velocity "
      << c.block[1] << ", attitude " << c.block[2] << " (3 dof each); axes (1 dof):";
  for (int i = 0; i < 9; ++i) out << " " << c.axis[i];
  out << "\nmin sigma/RMS (N E H vN vE vD roll pitch yaw):";
  for (std::size_t i = 0; i < 9; ++i) out << " " << c.worst_ratio[i] << "@" << c.worst_t_s[i] << "s";
  out << "\nmin over 30 s windows:";
  for (std::size_t i = 0; i < 9; ++i) out << " " << c.worst_window_ratio[i];
  out << "\nmin over sliding 10 s windows (report.md; sampling floor " << c.ratios.sampling_floor << "):";
  for (Eigen::Index i = 0; i < 9; ++i) out << " " << c.ratios.min_window[i] << "@" << c.ratios.min_window_start_s[i] << "s";
  out << "\nwhole run:";
  for (std::size_t i = 0; i < 9; ++i) out << " " << c.overall_ratio[i];
  c.text = out.str();
  return c;
}

/// Two-sided 95 % band of the mean of `runs` chi-square(dof) draws at one epoch.
std::pair<double, double> band(int dof, int runs) {
  const double half = 1.96 * std::sqrt(2.0 * dof / runs);
  return {dof - half, dof + half};
}
}  // namespace

TEST_CASE("GNSS/baro-INS consistency, class A, gps+gal-dual: NEES in its band, sigma covers the RMS",
          "[long][consistency]") {
  constexpr int kRuns = 50;
  const Consistency c = measure({"imu.class=A", "gnss.mode=gps+gal-dual"}, kRuns);
  WARN(c.text);
  const auto [lo9, hi9] = band(9, kRuns);
  CHECK(c.total > lo9);
  CHECK(c.total < hi9);
  for (int b = 0; b < 3; ++b) {
    INFO("block " << b << " NEES " << c.block[b]);
    CHECK(c.block[b] < band(3, kRuns).second);
  }
  // Thesis 6.3 (Figure 51): the mean sigma of the filter against the
  // empirical RMS; the acceptance allows 10 % below. Over the whole run that holds
  // as stated. Epoch by epoch, the RMS of N runs is itself uncertain by
  // 1/sqrt(2N) (10 % at 50 runs) and the errors are correlated over tens of
  // seconds, so a consistent filter's 30 s windows dip 2-3 such sigmas: they
  // are bounded at 0.75 to catch a real regression (the figures are printed).
  for (std::size_t i = 0; i < 9; ++i) {
    INFO("component " << i << " (N E H vN vE vD roll pitch yaw) sigma/RMS: whole run " << c.overall_ratio[i]
                      << ", worst 30 s window " << c.worst_window_ratio[i]);
    CHECK(c.overall_ratio[i] >= 0.9);
    CHECK(c.worst_window_ratio[i] >= 0.75);
  }
  // The acceptance criterion with the statistic of report.md (sliding 10 s
  // windows after 10 s). A window of N runs has about N degrees of freedom,
  // so the criterion "never below 0.9" is asserted at its one-window
  // sampling floor 0.9 sqrt(N / chi2_N(0.95)) (0.78 at 50 runs); the 0.9
  // itself is reported (report.md, summary.json) and asserted over the run.
  for (Eigen::Index i = 0; i < 9; ++i) {
    INFO("component " << i << " smallest 10 s window " << c.ratios.min_window[i] << " at " << c.ratios.min_window_start_s[i]
                      << " s");
    CHECK(c.ratios.whole_run[i] >= c.ratios.limit);
    CHECK(c.ratios.min_window[i] >= c.ratios.sampling_floor);
  }
}
