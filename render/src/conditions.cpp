#include "hybridnav/render/conditions.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hybridnav/render/renderer.hpp"

namespace hybridnav::render {
namespace {

/// ln(1 / 0.05): Koschmieder's constant for the 5 % contrast threshold.
const double kKoschmieder = std::log(20.0);

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// Standard normal quantiles at the centres of 2^16 equal-probability bins:
/// a draw is a table entry picked by 16 random bits, Gaussian to within the
/// bin width in probability (tails cut at 4.3 sigma), several times cheaper than
/// std::normal_distribution for the millions of draws of a frame.
const std::vector<float>& normalQuantiles() {
  static const std::vector<float> table = [] {
    constexpr int kSize = 1 << 16;
    std::vector<float> q(kSize);
    for (int i = 0; i < kSize; ++i) {
      const double p = (i + 0.5) / kSize;
      double lo = -10.0, hi = 10.0;  // bisection on Phi(x) = erfc(-x / sqrt 2) / 2
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      q[static_cast<std::size_t>(i)] = static_cast<float>(0.5 * (lo + hi));
    }
    return q;
  }();
  return table;
}

std::uint8_t toByte(float value) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
}

/// toByte for a value expected in [0, 255] (a blend of two bytes), without a
/// library call per channel: the same rounding, half away from zero (for such
/// a float, value + 0.5 is exact in double and truncation is then the
/// rounding). The clamp keeps anything else (a range or a fog colour out of
/// their bounds, NaN) defined: NaN gives 0.
inline std::uint8_t toByteInRange(float value) {
  const float x = std::min(255.0f, std::max(0.0f, value));  // std::max(0, NaN) is 0
  return static_cast<std::uint8_t>(static_cast<double>(x) + 0.5);
}

/// Separable Gaussian blur of one float plane, edges clamped.
void blurPlane(std::vector<float>& plane, int width, int height, double sigma_px) {
  const int radius = std::max(1, static_cast<int>(std::ceil(3.0 * sigma_px)));
  std::vector<float> kernel(static_cast<std::size_t>(2 * radius + 1));
  double sum = 0.0;
  for (int i = -radius; i <= radius; ++i) {
    const double w = std::exp(-0.5 * i * i / (sigma_px * sigma_px));
    kernel[static_cast<std::size_t>(i + radius)] = static_cast<float>(w);
    sum += w;
  }
  for (auto& k : kernel) k = static_cast<float>(static_cast<double>(k) / sum);
  std::vector<float> tmp(plane.size());
  auto at = [width](int u, int v) {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
  };
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      float acc = 0.0f;
      for (int i = -radius; i <= radius; ++i)
        acc += kernel[static_cast<std::size_t>(i + radius)] * plane[at(std::clamp(u + i, 0, width - 1), v)];
      tmp[at(u, v)] = acc;
    }
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      float acc = 0.0f;
      for (int i = -radius; i <= radius; ++i)
        acc += kernel[static_cast<std::size_t>(i + radius)] * tmp[at(u, std::clamp(v + i, 0, height - 1))];
      plane[at(u, v)] = acc;
    }
}

}  // namespace

std::optional<double> parseVisibility(const std::string& text) {
  if (text == "clear") return std::numeric_limits<double>::infinity();
  if (text == "cat1") return kRvrCat1_m;
  if (text == "cat2") return kRvrCat2_m;
  if (text == "cat3") return kRvrCat3_m;
  try {
    std::size_t used = 0;
    const double value = std::stod(text, &used);
    if (used == text.size() && value > 0.0 && std::isfinite(value)) return value;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

double fogTransmittance(double range_m, double visibility_m) {
  if (!(visibility_m < std::numeric_limits<double>::infinity())) return 1.0;
  if (!(range_m < std::numeric_limits<double>::infinity())) return 0.0;  // sky, NaN
  return std::exp(-kKoschmieder * range_m / visibility_m);
}

void Conditions::validate() const {
  auto fail = [](const std::string& field, double value, const std::string& accepted) {
    throw std::invalid_argument("image conditions: " + field + " = " + std::to_string(value) +
                                " is invalid (accepted: " + accepted + ")");
  };
  if (!(visibility_m >= 10.0)) fail("visibility_m", visibility_m, ">= 10 m, or infinite (clear)");
  for (float c : {fog_color.r, fog_color.g, fog_color.b})
    if (!(c >= 0.0f && c <= 1.0f)) fail("fog_color", c, "components in [0, 1]");
  if (!(exposure_ev >= -8.0 && exposure_ev <= 8.0)) fail("exposure_ev", exposure_ev, "[-8, 8] stops");
  if (!(blur_sigma_px >= 0.0 && blur_sigma_px <= 20.0)) fail("blur_sigma_px", blur_sigma_px, "[0, 20] px");
  if (!(noise_sigma_dn >= 0.0 && noise_sigma_dn <= 100.0)) fail("noise_sigma_dn", noise_sigma_dn, "[0, 100] DN");
}

void applyFog(RgbImage& image, const std::vector<float>& range_m, const Conditions& conditions) {
  if (!conditions.hasFog()) return;
  const std::size_t count = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  if (range_m.size() != count) throw std::invalid_argument("applyFog: the range image does not match the frame");
  const float fog[3] = {255.0f * conditions.fog_color.r, 255.0f * conditions.fog_color.g,
                        255.0f * conditions.fog_color.b};
  const float extinction = static_cast<float>(kKoschmieder / conditions.visibility_m);
  for (std::size_t i = 0; i < count; ++i) {
    const float d = range_m[i];
    const float t = std::isfinite(d) ? std::exp(-extinction * d) : 0.0f;
    std::uint8_t* p = image.rgb.data() + 3 * i;
    for (int c = 0; c < 3; ++c) p[c] = toByteInRange(t * static_cast<float>(p[c]) + (1.0f - t) * fog[c]);
  }
}

void applySensorEffects(RgbImage& image, const Conditions& conditions, std::uint64_t frame) {
  if (conditions.exposure_ev == 0.0 && conditions.blur_sigma_px == 0.0 && conditions.noise_sigma_dn == 0.0) return;
  const int w = image.width, h = image.height;
  const std::size_t count = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const float gain = static_cast<float>(std::exp2(conditions.exposure_ev));
  std::vector<float> plane(count);
  std::vector<float> out(count * 3);
  for (int c = 0; c < 3; ++c) {
    const auto channel = static_cast<std::size_t>(c);
    // The optics spread the light before the sensor applies its gain and saturates.
    for (std::size_t i = 0; i < count; ++i) plane[i] = static_cast<float>(image.rgb[3 * i + channel]);
    if (conditions.blur_sigma_px > 0.0) blurPlane(plane, w, h, conditions.blur_sigma_px);
    for (std::size_t i = 0; i < count; ++i) out[3 * i + channel] = std::min(255.0f, gain * plane[i]);
  }
  // Noise per pixel and channel in pixel order, so a frame's draws do not depend on the blur.
  if (conditions.noise_sigma_dn > 0.0) {
    const std::vector<float>& quantile = normalQuantiles();
    const float sigma = static_cast<float>(conditions.noise_sigma_dn);
    // SplitMix64 (Steele et al. 2014) on the stream's own counter: four 16-bit draws per output.
    std::uint64_t counter = splitmix64(conditions.noise_seed ^ splitmix64(frame));
    for (std::size_t i = 0; i < out.size(); i += 4) {
      const std::uint64_t bits = splitmix64(counter);
      counter += 0x9E3779B97F4A7C15ULL;
      for (std::size_t k = 0; k < 4 && i + k < out.size(); ++k)
        out[i + k] += sigma * quantile[static_cast<std::size_t>((bits >> (16 * k)) & 0xFFFFU)];
    }
  }
  for (std::size_t i = 0; i < out.size(); ++i) image.rgb[i] = toByte(out[i]);
}

}  // namespace hybridnav::render
