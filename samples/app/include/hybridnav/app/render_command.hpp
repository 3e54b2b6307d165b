#pragma once
/// \file
/// `hybridnav render`: the approach images and their ground truth.
#include <optional>
#include <string>
#include <vector>

#include "hybridnav/app/scenario_loader.hpp"

#if HYBRIDNAV_HAVE_RENDER
#include "hybridnav/render/renderer.hpp"
#endif

namespace hybridnav::app {

#if HYBRIDNAV_HAVE_RENDER
/// The renderer's options of a scenario: the render.* conditions and
/// render.msaa (overridden by `multisamples`), on `backend` (osmesa or egl).
/// Throws ConfigError for an unknown backend.
render::RenderOptions renderOptions(const LoadedScenario& loaded, const std::string& backend,
                                    std::optional<int> multisamples);
#endif

/// Runs `hybridnav render ARGS`; returns the exit code (throws ConfigError on bad input).
int renderCommand(const std::vector<std::string>& args);

}  // namespace hybridnav::app
