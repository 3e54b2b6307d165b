#pragma once
/// \file
/// summary.json, report.md and epoch_stats.csv of `run` (one run) and
/// `montecarlo` (N runs), in the formats of shared DESIGN.md.
#include <string>
#include <vector>

#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/montecarlo.hpp"

namespace hybridnav::app {

/// Bearing used for along/cross-track errors: the landing runway's, else the start heading.
double referenceBearing_rad(const fusion::Scenario& scenario);

std::string summaryJson(const LoadedScenario& loaded, const fusion::Trajectory& trajectory,
                        const std::vector<fusion::RunResult>& runs, const fusion::SensorSet& sensors, double wall_s);

/// report.md: a verdict table (requirement, measured, pass/fail) and the
/// command, then thesis-style tables (95th percentile per window against
/// Table 4). One run shows what it supports: its errors, the filter's sigma
/// and the update counts; runs > 1 add the consistency across runs.
std::string reportMarkdown(const LoadedScenario& loaded, const fusion::Trajectory& trajectory,
                           const std::vector<fusion::RunResult>& runs, const fusion::SensorSet& sensors,
                           double wall_s, const std::string& command_line);

/// `value` to the decimal place its standard error supports (the Particle
/// Data Group's rounding: the error to two significant digits when they read
/// 10 to 35, else one, and the value to the same place); 3 significant digits
/// without a finite positive error.
std::string formatMeasured(double value, double standard_error);
/// `value` to `digits` significant digits, without an exponent.
std::string formatSignificant(double value, int digits);

/// Standard error of the p-th percentile (0..100) of `sorted` when the
/// values hold `effective_samples` independent ones, from the spread of the
/// order statistics one binomial sigma either side of its rank (no assumed
/// distribution); nan with fewer than two values.
double percentileStandardError(const std::vector<double>& sorted, double p, double effective_samples);

/// Integrated autocorrelation time, in samples, of `series` (one per run)
/// pooled, about `mean`: 1 + 2 sum rho_k up to the first lag where rho_k
/// falls below 0.05, at most the longest series' length.
double correlationSamples(const std::vector<std::vector<double>>& series, double mean);

/// Per output epoch: mean and RMS across runs of the signed errors (NED m,
/// NED m/s, roll/pitch/yaw deg), and the mean filter one-sigma (nan without a filter).
void writeEpochStatsCsv(const std::string& path, const std::vector<fusion::EpochStats>& stats);

}  // namespace hybridnav::app
