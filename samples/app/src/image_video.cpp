#include "hybridnav/app/image_video.hpp"

#include <filesystem>

#include "hybridnav/app/config.hpp"
#include "hybridnav/app/detector_params.hpp"

#if HYBRIDNAV_HAVE_RENDER
#include "hybridnav/app/render_command.hpp"
#include "hybridnav/pipeline/image_video_source.hpp"
#endif

namespace hybridnav::app {

std::string defaultDetectorParamsPath() {
  return (std::filesystem::path(assetsDir()) / "detector" / "msaa4.yaml").string();
}

fusion::SourceFactory imageVideoFactory(const LoadedScenario& loaded, const ImageVideoOptions& options) {
#if HYBRIDNAV_HAVE_RENDER
  if (loaded.scenario.trajectory.anchor == fusion::Anchor::Start)
    throw ConfigError(loaded.scenario.source_file +
                      ": --video images needs a scenario landing on a runway (trajectory.anchor: touchdown or runways)");
  pipeline::ImageSourceConfig config;
  config.aerodrome = loaded.aerodrome;
  config.render = renderOptions(loaded, options.backend, options.multisamples);
  config.noise_seed_follows_run = loaded.render.noise_seed_follows_run;
  config.detector = loadDetectorParams(options.params_file.empty() ? defaultDetectorParamsPath() : options.params_file);
  config.frames_dir = options.frames_dir;
  config.movie_path = options.movie_path;
  try {
    return pipeline::imageVideoSourceFactory(config);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(loaded.scenario.source_file + ": " + e.what());
  }
#else
  (void)loaded;
  (void)options;
  throw ConfigError("--video images: this build has no renderer (configure with -DHYBRIDNAV_BUILD_RENDER=ON and VTK)");
#endif
}

}  // namespace hybridnav::app
