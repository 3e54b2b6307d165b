#pragma once
/// \file
/// Checks of a finished run before anything is written: a run whose filter
/// or INS produced a non-finite value is an internal failure, never a
/// result; and where the navigation file's orbits end during a run, the
/// epochs left without any usable orbit are counted for the report.
#include <cstdint>
#include <string>
#include <vector>

#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/simulation.hpp"

namespace hybridnav::app {

/// Throws std::runtime_error (an internal failure, exit code 1) naming the
/// seed, the first time and the quantity that is not finite in the
/// navigation output, its one-sigma, the truth or the NEES of `run`.
void requireFiniteRun(const fusion::RunResult& run, std::uint64_t seed);

/// GNSS epochs of one run at which the navigation file (gnss.ephemeris) gives
/// no satellite of the mode a usable orbit.
struct GnssCoverageLoss {
  long epochs = 0;               ///< GNSS epochs of the run
  long epochs_without_orbit = 0;  ///< of which without any usable orbit
  double first_loss_t_s = -1.0;  ///< seconds since scenario start of the first such epoch (-1: none)
};

/// The loss of `run` (zero for the nominal constellations). Throws
/// ConfigError naming the file when the run's first epoch already has no
/// usable orbit (the file does not cover the run's start).
GnssCoverageLoss gnssCoverageLoss(const LoadedScenario& loaded, const fusion::RunResult& run, std::uint64_t seed);

}  // namespace hybridnav::app
