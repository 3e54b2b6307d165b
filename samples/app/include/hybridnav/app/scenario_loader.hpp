#pragma once
/// \file
/// Loads a scenario YAML (and the aerodrome asset it names) into
/// fusion::Scenario, applying --set overrides, converting the human units of
/// the file (deg, deg/h, ug, ppm, urad, ft) to SI once, here.
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "hybridnav/app/config.hpp"
#include "hybridnav/app/domain_randomization.hpp"
#include "hybridnav/fusion/gnss_ephemeris.hpp"
#include "hybridnav/fusion/scenario.hpp"
#include "hybridnav/geometry/runway.hpp"

namespace hybridnav::app {

/// The assets folder: $HYBRIDNAV_ASSETS, else the source tree's assets/.
std::string assetsDir();
/// The default scenario (assets/scenarios/lfbo_approach.yaml).
std::string defaultScenarioPath();

/// Loads an aerodrome asset. Throws ConfigError naming the file and key.
geometry::Aerodrome loadAerodrome(const std::string& path);

/// Loads a corner error model (video.noise_model: a detector's measured
/// error per range bin, axis and threshold line, fusion/corner_error_model.hpp;
/// docs/formats.md). Throws ConfigError naming the file and key.
fusion::CornerErrorModel loadCornerErrorModel(const std::string& path);

/// Conditions of the rendered images (render.* keys), handed by the program to
/// hybridnav::render::Conditions (conditions.hpp, which documents them); the
/// defaults leave frames unchanged.
struct RenderConditionsSpec {
  double visibility_m = std::numeric_limits<double>::infinity();  ///< runway visual range; inf: clear
  std::array<double, 3> fog_color{0.74, 0.75, 0.77};             ///< linear RGB in [0, 1]
  double exposure_ev = 0.0;                                        ///< stops
  double blur_sigma_px = 0.0;
  double noise_sigma_dn = 0.0;  ///< 8-bit digital numbers
  std::uint64_t noise_seed = 1;
  /// The noise seed is the run's seed (not set apart from sim.seed): each run
  /// of a Monte Carlo campaign then draws its own sensor noise.
  bool noise_seed_follows_run = true;
  /// Multisample anti-aliasing samples per pixel (0 or 1: point sampled): a
  /// camera integrates the scene over each pixel, so 4 by default.
  int multisamples = 4;
  /// The world around the runways (render/scene.hpp WorldSpec): render.ground_cover
  /// (green, dry, soil, snow, wet), render.shoulder_m, render.blast_pad_m.
  std::string ground_cover = "green";
  double shoulder_m = 0.0;
  double blast_pad_m = 0.0;
  /// The camera and the cockpit: render.white_balance (gains), render.vignetting
  /// (light lost in the corners, 0 to 0.95), render.jpeg_quality (0: none),
  /// render.occluder (none, glare_shield, frame).
  std::array<double, 3> white_balance{1.0, 1.0, 1.0};
  double vignetting = 0.0;
  int jpeg_quality = 0;
  std::string occluder = "none";
  /// render.domain_randomization: the seed of the world's draw (0: none), and
  /// every value drawn (domain_randomization.hpp), used or overridden.
  std::uint64_t domain_randomization = 0;
  std::vector<DrawnValue> randomization;
};

struct LoadedScenario {
  fusion::Scenario scenario;
  RenderConditionsSpec render;
  geometry::Aerodrome aerodrome;
  /// Every key used with its value (defaults included), for config_used.yaml.
  std::map<std::string, std::string> used;
  /// The orbits of gnss.ephemeris when it names a file (read and checked at
  /// load: every field in range, usable over every start epoch the seeds can
  /// draw); empty for the nominal constellations.
  std::vector<fusion::gnss::KeplerEphemeris> ephemerides;
};

/// "GPS week W, S s (YYYY-MM-DD hh:mm:ss.sss GPS)", S at full precision
/// (17 digits) when `exact`, to the millisecond otherwise.
std::string describeGpsTime(const fusion::gnss::GpsTime& t, bool exact = true);

/// Loads `path`, applies `overrides` ("KEY=VALUE"), validates, and rejects
/// unknown keys. Throws ConfigError with a one-line message.
LoadedScenario loadScenario(const std::string& path, const std::vector<std::string>& overrides);
/// The same from a result folder's config_used.yaml (every key the run used,
/// numbers written to read back bit-identical, file paths absolute), with
/// another run seed if `seed` is given (render.noise_seed follows it when it
/// was the run seed).
LoadedScenario loadUsedScenario(const std::string& config_used_path, std::optional<std::uint64_t> seed);

}  // namespace hybridnav::app
