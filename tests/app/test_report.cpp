// report.md of run and montecarlo: the verdict table first, what one run
// supports, and numbers to the precision their uncertainty supports.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "hybridnav/app/commands.hpp"
#include "hybridnav/app/report.hpp"
#include "hybridnav/fusion/evaluation.hpp"

using namespace hybridnav::app;
namespace fs = std::filesystem;

namespace {
std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

fs::path freshDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("hybridnav_report_" + name);
  fs::remove_all(p);
  return p;
}

/// Standard deviation of `values`.
double spread(const std::vector<double>& values) {
  double mean = 0.0, sum2 = 0.0;
  for (double v : values) mean += v / static_cast<double>(values.size());
  for (double v : values) sum2 += (v - mean) * (v - mean);
  return std::sqrt(sum2 / static_cast<double>(values.size() - 1));
}
}  // namespace

TEST_CASE("formatMeasured rounds to the place of the standard error", "[app][report]") {
  CHECK(formatMeasured(2.4366, 0.16) == "2.44");    // 16: two digits of the error
  CHECK(formatMeasured(2.4366, 0.6) == "2.4");      // 6: one
  CHECK(formatMeasured(0.12345, 0.019) == "0.123");
  CHECK(formatMeasured(1234.0, 56.0) == "1230");
  CHECK(formatMeasured(70.4, 60.0) == "70");
  CHECK(formatMeasured(8.3612, std::nan("")) == "8.36");  // no error: 3 significant digits
  CHECK(formatSignificant(0.645897, 2) == "0.65");
  CHECK(formatSignificant(290.067, 2) == "290");
  CHECK(formatMeasured(std::nan(""), 1.0) == "n/a");
}

TEST_CASE("percentileStandardError matches the spread of the percentile over repeated samples",
          "[app][report]") {
  // |N(0, 1)|, 1000 independent samples: the 95th percentile's standard error,
  // measured over 400 seeded repetitions, against the estimate from one sample.
  std::mt19937_64 rng(42);
  std::normal_distribution<double> normal;
  std::vector<double> percentiles, estimates;
  for (int rep = 0; rep < 400; ++rep) {
    std::vector<double> v(1000);
    for (double& x : v) x = std::abs(normal(rng));
    std::sort(v.begin(), v.end());
    percentiles.push_back(hybridnav::fusion::percentile(v, 95.0));
    estimates.push_back(percentileStandardError(v, 95.0, 1000.0));
  }
  double mean_estimate = 0.0;
  for (double e : estimates) mean_estimate += e / static_cast<double>(estimates.size());
  const double measured = spread(percentiles);  // about 1.86 / sqrt(1000) = 0.059
  CHECK(mean_estimate == Approx(measured).epsilon(0.15));
  // Ten times fewer independent samples among the same values: sqrt(10) times the error.
  std::vector<double> v(1000);
  for (double& x : v) x = std::abs(normal(rng));
  std::sort(v.begin(), v.end());
  CHECK(percentileStandardError(v, 95.0, 100.0) > 2.0 * percentileStandardError(v, 95.0, 1000.0));
}

TEST_CASE("correlationSamples recovers the integrated autocorrelation time of an AR(1) series",
          "[app][report]") {
  // x_k = phi x_{k-1} + w: tau = (1 + phi) / (1 - phi) = 19 for phi = 0.9; the
  // sum stops where rho = phi^k falls below 0.05 (k = 29), leaving out
  // 2 phi^29 / (1 - phi) = 0.94 of it.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  std::vector<std::vector<double>> series(50);
  for (auto& x : series) {
    double state = normal(rng) / std::sqrt(1.0 - 0.81);
    for (int k = 0; k < 2000; ++k) x.push_back(state = 0.9 * state + normal(rng));
  }
  CHECK(correlationSamples(series, 0.0) == Approx(19.0 - 0.94).epsilon(0.1));
  // White noise: one sample per sample.
  for (auto& x : series)
    for (double& v : x) v = normal(rng);
  CHECK(correlationSamples(series, 0.0) == Approx(1.0).margin(0.1));
}

TEST_CASE("run's report: verdict first, no across-run consistency, no spurious digits", "[app][report]") {
  const fs::path out = freshDir("run");
  REQUIRE(runCommand("run", {"--out", out.string(), "--quiet", "--set", "run.duration_s=60"}) == 0);
  const std::string md = readText(out / "report.md");
  // Title, the command, then the verdict table.
  std::istringstream lines(md);
  std::string title, blank, command, blank2, header;
  std::getline(lines, title), std::getline(lines, blank), std::getline(lines, command), std::getline(lines, blank2);
  std::getline(lines, header);
  CHECK(command.rfind("Reproduce: `build/bin/hybridnav run --out ", 0) == 0);
  CHECK(header == "| requirement | measured | verdict |");
  CHECK(md.find("95 % north error <= 130 m") != std::string::npos);
  // One run supports its errors, the filter's sigma, the update counts ...
  CHECK(md.find("RMS error / RMS filter sigma") != std::string::npos);
  CHECK(md.find("## Updates by sensor") != std::string::npos);
  // ... and no statistic across runs.
  CHECK(md.find("smallest 10 s window") == std::string::npos);
  CHECK(md.find("NEES") == std::string::npos);
  // No number with six significant digits (the wall time, window bounds).
  CHECK_FALSE(std::regex_search(md, std::regex("[0-9]\\.[0-9]{5}")));
  CHECK(std::regex_search(md, std::regex("wall time [0-9.]+ s\n")));
}

TEST_CASE("montecarlo's report keeps the consistency across runs", "[app][report]") {
  const fs::path out = freshDir("mc");
  REQUIRE(runCommand("montecarlo", {"--out", out.string(), "--quiet", "--runs", "3", "--threads", "2", "--set",
                                    "run.duration_s=40"}) == 0);
  const std::string md = readText(out / "report.md");
  CHECK(md.find("| requirement | measured | verdict |") != std::string::npos);
  CHECK(md.find("mean NEES of position, velocity, attitude in [") != std::string::npos);
  CHECK(md.find("| component | whole run | smallest 10 s window | window start (s) | |") != std::string::npos);
  CHECK(md.find("Final horizontal error: median ") != std::string::npos);
  CHECK_FALSE(std::regex_search(md, std::regex("[0-9]\\.[0-9]{5}")));
}
