#pragma once
/// \file
/// Domain randomization of the rendered world (render.domain_randomization):
/// a seed draws, once per sequence, every randomized render.* key from the one
/// table below (Tobin et al. 2017, "Domain randomization for transferring deep
/// neural networks from simulation to the real world": vary what the detector
/// must not depend on, so that reality is one more variation). Keys the
/// scenario or --set give keep their value. docs/renderer.md shows the table
/// verbatim.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace hybridnav::app {

/// How a randomized key is drawn.
enum class DrawKind {
  Uniform,  ///< a number, uniform in [min, max]
  Triple,   ///< a list [a, b, c], each uniform in its own [min, max]
  Choice,   ///< one of `choices` ('|'-separated), equally likely
};

struct RandomizedKey {
  std::string_view key;
  DrawKind kind = DrawKind::Uniform;
  std::array<double, 3> min{};  ///< per component (one for Uniform)
  std::array<double, 3> max{};
  double step = 0.0;             ///< drawn numbers are multiples of it past min (0: Choice)
  double off_probability = 0.0;  ///< chance of `off` instead of a draw from the range
  std::string_view off;          ///< the value meaning "none" (with off_probability > 0)
  std::string_view choices;      ///< Choice: the values
  std::string_view meaning;
};

namespace randomized {
constexpr RandomizedKey uniform(std::string_view key, double min, double max, double step, std::string_view meaning,
                                double off_probability = 0.0, std::string_view off = {}) {
  return {key, DrawKind::Uniform, {min, 0, 0}, {max, 0, 0}, step, off_probability, off, {}, meaning};
}
constexpr RandomizedKey triple(std::string_view key, std::array<double, 3> min, std::array<double, 3> max, double step,
                               std::string_view meaning) {
  return {key, DrawKind::Triple, min, max, step, 0.0, {}, {}, meaning};
}
constexpr RandomizedKey choice(std::string_view key, std::string_view choices, std::string_view meaning) {
  return {key, DrawKind::Choice, {}, {}, 0.0, 0.0, {}, choices, meaning};
}
}  // namespace randomized

/// The ranges, in the order the keys are reported. Each key draws from its own
/// stream (the seed and the key's name), so adding a row leaves the other
/// rows' draws unchanged.
inline constexpr std::array kRandomizedKeys = {
    randomized::choice("render.ground_cover", "green|dry|soil|snow|wet", "ground cover of the grass and fields"),
    randomized::uniform("render.shoulder_m", 0.0, 10.0, 0.1, "paved shoulders, m (Annex 14, 3.2: 7.5 m for code E)"),
    randomized::uniform("render.blast_pad_m", 60.0, 300.0, 1.0, "blast pad before each threshold, m; none half the time",
                        0.5, "0"),
    randomized::uniform("render.exposure_ev", -1.5, 1.0, 0.01, "exposure change, stops"),
    randomized::triple("render.white_balance", {0.85, 0.85, 0.85}, {1.15, 1.15, 1.15}, 0.001,
                       "red, green, blue gains"),
    randomized::uniform("render.vignetting", 0.0, 0.5, 0.01, "light lost in the image corners (cos^4 law)"),
    randomized::uniform("render.blur_sigma_px", 0.0, 1.2, 0.01, "optical blur, px"),
    randomized::uniform("render.noise_sigma_dn", 0.0, 6.0, 0.1, "sensor noise, 8-bit DN"),
    randomized::uniform("render.jpeg_quality", 60.0, 95.0, 1.0, "JPEG quality; no compression a quarter of the time",
                        0.25, "0"),
    randomized::uniform("render.visibility", 8000.0, 60000.0, 100.0,
                        "haze: visibility, m (Koschmieder, as the fog; 5 % contrast)"),
    randomized::triple("render.fog_color", {0.66, 0.71, 0.78}, {0.76, 0.79, 0.88}, 0.001,
                       "haze colour near grey-blue, linear RGB"),
    randomized::choice("render.occluder", "none|glare_shield|frame", "cockpit structure in view"),
};

/// One drawn key: its value as scenario text (YAML), and whether it was used
/// (false: the scenario or --set gave the key, which wins).
struct DrawnValue {
  std::string key;
  std::string value;
  bool used = true;
};

/// Draws every row of kRandomizedKeys for `seed` (not 0), deterministically on
/// every platform (SplitMix64 streams, no std:: distribution).
std::vector<DrawnValue> drawWorld(std::uint64_t seed);

/// The draws as JSON: {"seed": N, "keys": [{"key": K, "value": V, "used": B}, ...]}.
std::string randomizationJson(std::uint64_t seed, const std::vector<DrawnValue>& drawn);

/// The table as a markdown table (docs/renderer.md holds it verbatim).
std::string randomizationTableMarkdown();

}  // namespace hybridnav::app
