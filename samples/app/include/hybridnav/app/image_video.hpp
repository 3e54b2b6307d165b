#pragma once
/// \file
/// `--video images`: the image-based video source of pipeline/ configured
/// from a scenario (render.* conditions, video.* sensor, the aerodrome) and
/// the command's options; and the renderer options every command that
/// renders shares.
#include <optional>
#include <string>

#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/simulation.hpp"

namespace hybridnav::app {

struct ImageVideoOptions {
  std::string params_file;  ///< detector parameters; empty: defaultDetectorParamsPath()
  std::string frames_dir;   ///< keep the frames there (a render folder); empty: not kept
  std::string movie_path;   ///< the annotated movie; empty: none
  std::string backend = "osmesa";
  std::optional<int> multisamples;  ///< overrides render.msaa
};

/// The detector parameters tuned for the renderer's default frames (4x MSAA):
/// assets/detector/msaa4.yaml.
std::string defaultDetectorParamsPath();

/// The per-run factory of the image-based video source. Throws ConfigError on
/// bad options, or when this build has no renderer.
fusion::SourceFactory imageVideoFactory(const LoadedScenario& loaded, const ImageVideoOptions& options);

}  // namespace hybridnav::app
