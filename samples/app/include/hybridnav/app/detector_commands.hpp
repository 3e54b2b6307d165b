#pragma once
/// \file
/// The runway detector's subcommands: `eval-detector` (statistics of the
/// detector on a rendered sequence against its ground truth), `tune` (grid
/// search of the detector parameters) and `detect` (one image, JSON on
/// stdout). Each returns the exit code and throws ConfigError on bad input.
#include <string>
#include <vector>

namespace hybridnav::app {

int evalDetectorCommand(const std::vector<std::string>& args);
int tuneCommand(const std::vector<std::string>& args);
int detectCommand(const std::vector<std::string>& args);

}  // namespace hybridnav::app
