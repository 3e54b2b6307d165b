#include "hybridnav/render/conditions.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <vtkImageData.h>
#include <vtkJPEGReader.h>
#include <vtkJPEGWriter.h>
#include <vtkNew.h>
#include <vtkUnsignedCharArray.h>

#include <cstring>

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

/// Encodes the frame as a baseline JPEG of the given quality and decodes it
/// back (VTK's libjpeg; rows written top down, as a camera's encoder does, so
/// the 8x8 block grid starts at the top-left pixel).
void jpegRoundTrip(RgbImage& image, int quality) {
  const int w = image.width, h = image.height;
  const std::size_t row = static_cast<std::size_t>(w) * 3;
  vtkNew<vtkImageData> frame;
  frame->SetDimensions(w, h, 1);
  frame->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* pixels = static_cast<std::uint8_t*>(frame->GetScalarPointer());
  for (int y = 0; y < h; ++y)  // VTK rows run bottom up; the writer writes the top row first
    std::memcpy(pixels + static_cast<std::size_t>(h - 1 - y) * row, image.rgb.data() + static_cast<std::size_t>(y) * row,
                row);
  vtkNew<vtkJPEGWriter> writer;
  writer->SetInputData(frame);
  writer->SetQuality(quality);
  writer->ProgressiveOff();
  writer->WriteToMemoryOn();
  writer->Write();
  vtkUnsignedCharArray* encoded = writer->GetResult();
  if (encoded == nullptr || encoded->GetNumberOfValues() == 0)
    throw std::runtime_error("JPEG compression of a frame failed");
  vtkNew<vtkJPEGReader> reader;
  reader->SetMemoryBuffer(encoded->GetPointer(0));
  reader->SetMemoryBufferLength(static_cast<vtkIdType>(encoded->GetNumberOfValues()));
  reader->Update();
  vtkImageData* decoded = reader->GetOutput();
  int dims[3] = {0, 0, 0};
  decoded->GetDimensions(dims);
  if (dims[0] != w || dims[1] != h || decoded->GetNumberOfScalarComponents() != 3)
    throw std::runtime_error("JPEG decompression of a frame failed");
  const auto* back = static_cast<const std::uint8_t*>(decoded->GetScalarPointer());
  for (int y = 0; y < h; ++y)
    std::memcpy(image.rgb.data() + static_cast<std::size_t>(y) * row, back + static_cast<std::size_t>(h - 1 - y) * row,
                row);
}

}  // namespace

std::optional<OccluderKind> parseOccluder(const std::string& text) {
  if (text == "none") return OccluderKind::None;
  if (text == "glare_shield") return OccluderKind::GlareShield;
  if (text == "frame") return OccluderKind::Frame;
  return std::nullopt;
}

const char* occluderName(OccluderKind kind) {
  switch (kind) {
    case OccluderKind::GlareShield: return "glare_shield";
    case OccluderKind::Frame: return "frame";
    case OccluderKind::None: break;
  }
  return "none";
}

double Occluder::coverage(double u_px, double v_px, int width, int height) const {
  if (kind == OccluderKind::None) return 0.0;
  const double edge = std::max(1.0, edge_fraction * height);
  // Linear ramp across each edge, 0.5 on the edge itself (pixel edges at -0.5 and size - 0.5).
  auto beyond = [edge](double inside_by_px) { return std::clamp(inside_by_px / edge + 0.5, 0.0, 1.0); };
  double covered = beyond(v_px + 0.5 - (1.0 - glare_shield_fraction) * height);
  if (kind == OccluderKind::Frame) {
    const double pillar = pillar_fraction * width;
    covered = std::max({covered, beyond(pillar - (u_px + 0.5)), beyond((u_px + 0.5) - (width - pillar))});
  }
  return covered;
}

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
  for (float gain : {white_balance.r, white_balance.g, white_balance.b})
    if (!(gain >= 0.5f && gain <= 2.0f)) fail("white_balance", gain, "gains in [0.5, 2]");
  if (!(vignetting >= 0.0 && vignetting <= 0.95)) fail("vignetting", vignetting, "[0, 0.95]");
  if (!(jpeg_quality >= 0 && jpeg_quality <= 100)) fail("jpeg_quality", jpeg_quality, "0 (none) or 1 to 100");
  for (double fraction : {occluder.glare_shield_fraction, occluder.pillar_fraction, occluder.edge_fraction})
    if (!(fraction >= 0.0 && fraction <= 0.5)) fail("occluder fractions", fraction, "[0, 0.5] of the image");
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

CameraMaps cameraMaps(const Conditions& conditions, int w, int h) {
  CameraMaps maps;
  maps.width = w;
  maps.height = h;
  const std::size_t count = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (conditions.occluder.kind != OccluderKind::None) {
    maps.occluder_share.resize(count);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u)
        maps.occluder_share[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u)] =
            static_cast<float>(conditions.occluder.coverage(u, v, w, h));
  }
  if (conditions.vignetting > 0.0) {
    // cos^4 law with tan^2 of the corner ray's angle k: 1 / (1 + k)^2 = 1 - strength.
    const double k = 1.0 / std::sqrt(1.0 - conditions.vignetting) - 1.0;
    const double cu = 0.5 * (w - 1), cv = 0.5 * (h - 1), corner2 = cu * cu + cv * cv;
    maps.transmission.resize(count);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const double r2 = ((u - cu) * (u - cu) + (v - cv) * (v - cv)) / std::max(corner2, 1.0);
        const double falloff = 1.0 + k * r2;
        maps.transmission[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u)] =
            static_cast<float>(1.0 / (falloff * falloff));
      }
  }
  return maps;
}

void applySensorEffects(RgbImage& image, const Conditions& conditions, std::uint64_t frame, const CameraMaps* maps) {
  if (conditions.cameraIsIdentity()) return;
  const int w = image.width, h = image.height;
  const std::size_t count = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const bool occluded = conditions.occluder.kind != OccluderKind::None;
  const bool float_stage = occluded || conditions.vignetting > 0.0 || conditions.blur_sigma_px > 0.0 ||
                           conditions.exposure_ev != 0.0 || conditions.white_balance.r != 1.0f ||
                           conditions.white_balance.g != 1.0f || conditions.white_balance.b != 1.0f ||
                           conditions.noise_sigma_dn > 0.0;
  if (float_stage) {
    CameraMaps own;
    if (!maps || maps->width != w || maps->height != h) {
      own = cameraMaps(conditions, w, h);
      maps = &own;
    }
    const std::vector<float>& occluder_share = maps->occluder_share;
    const std::vector<float>& transmission = maps->transmission;
    const float exposure = static_cast<float>(std::exp2(conditions.exposure_ev));
    const float balance[3] = {conditions.white_balance.r, conditions.white_balance.g, conditions.white_balance.b};
    const float occluder_dn[3] = {255.0f * conditions.occluder.color.r, 255.0f * conditions.occluder.color.g,
                                  255.0f * conditions.occluder.color.b};
    std::vector<float> plane(count);
    std::vector<float> out(count * 3);
    for (int c = 0; c < 3; ++c) {
      const auto channel = static_cast<std::size_t>(c);
      for (std::size_t i = 0; i < count; ++i) plane[i] = static_cast<float>(image.rgb[3 * i + channel]);
      // The cockpit in front of the lens, then the lens' falloff and spread, then
      // the sensor's gain and saturation.
      if (!occluder_share.empty())
        for (std::size_t i = 0; i < count; ++i)
          plane[i] += occluder_share[i] * (occluder_dn[c] - plane[i]);
      if (!transmission.empty())
        for (std::size_t i = 0; i < count; ++i) plane[i] *= transmission[i];
      if (conditions.blur_sigma_px > 0.0) blurPlane(plane, w, h, conditions.blur_sigma_px);
      const float gain = exposure * balance[c];  // times 1 is exact: no white balance, no change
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
  if (conditions.jpeg_quality > 0) jpegRoundTrip(image, conditions.jpeg_quality);
}

}  // namespace hybridnav::render
