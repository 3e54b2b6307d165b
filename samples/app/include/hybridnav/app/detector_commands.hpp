#pragma once
/// \file
/// The runway detector's subcommands: `eval-detector` (statistics of the
/// detector on a rendered sequence against its ground truth), `tune` (grid
/// search of the detector parameters) and `detect` (one image, JSON on
/// stdout). Each returns the exit code and throws ConfigError on bad input.
#include <string>
#include <vector>

#include "hybridnav/vision/detector.hpp"

namespace hybridnav::vision {
struct EvaluationSummary;
}

namespace hybridnav::app {

/// `tune`'s score of one combination on the tuning sequence: feasible when
/// its gross rate is at most 0.5 % and its RMS and p95 errors below 4 km at
/// most 0.7 and 1.5 px (docs/detector.md; no corner below 4 km is not feasible);
/// score = detection rate of the eligible corners, minus 1 when infeasible.
struct TuneScore {
  bool feasible = false;
  double score = 0.0;
};
TuneScore tuneScore(const vision::EvaluationSummary& summary);

/// Predicted corners of `detect --prior F` (YAML or JSON
/// `{corners: [{corner, u_px, v_px, sigma_px | cov_px2}, ...]}`); ConfigError
/// naming the file, line and key otherwise.
std::vector<vision::CornerPrior> loadCornerPriors(const std::string& path);
/// The same from text; `name` is used in messages.
std::vector<vision::CornerPrior> parseCornerPriors(const std::string& yaml, const std::string& name);

int evalDetectorCommand(const std::vector<std::string>& args);
int tuneCommand(const std::vector<std::string>& args);
int detectCommand(const std::vector<std::string>& args);

}  // namespace hybridnav::app
