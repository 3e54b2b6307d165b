#pragma once
/// \file
/// Image conditions, applied to a rendered frame in physical order: the
/// atmosphere (fog, or haze: the same law with a visibility of tens of km and
/// a bluish-grey colour), the cockpit structure in front of the lens
/// (occluder), the lens (vignetting, blur), the sensor and its processing
/// (exposure and white-balance gains, saturation, noise, quantisation), and
/// last the video encoder (JPEG).
///
/// Fog follows Koschmieder's law (ICAO Doc 9328, Manual of Runway Visual Range
/// Observing and Reporting Practices, ch. 2 and appendix on Koschmieder): an
/// object at range d keeps the fraction t = exp(-sigma d) of its own radiance
/// and takes (1 - t) of the horizon (fog) radiance, so its contrast against
/// any background at the same range drops by t. The extinction coefficient
/// follows from the visual range V at the 5 % contrast threshold:
/// sigma = ln(20) / V (about 3 / V). Frame values are the scene's linear
/// colours (scene.hpp), so the blend is done on them directly.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "hybridnav/render/scene.hpp"

namespace hybridnav::render {

struct RgbImage;

/// Runway visual ranges of the ICAO approach categories (lower limits, m).
inline constexpr double kRvrCat1_m = 550.0;
inline constexpr double kRvrCat2_m = 300.0;
inline constexpr double kRvrCat3_m = 175.0;

/// "clear" (infinite), "cat1" (550 m), "cat2" (300 m), "cat3" (175 m), or a
/// positive number of metres; std::nullopt otherwise.
std::optional<double> parseVisibility(const std::string& text);

/// Koschmieder transmittance exp(-ln(20) range / visibility); 1 when the
/// visibility is infinite, 0 for an infinite range with finite visibility.
double fogTransmittance(double range_m, double visibility_m);

/// Cockpit structure in front of the camera, seen as an out-of-focus dark
/// shape: none, the glare shield (a band along the bottom of the image), or
/// the window frame (the glare shield and a pillar along each side).
enum class OccluderKind { None, GlareShield, Frame };
/// "none", "glare_shield", "frame"; std::nullopt otherwise.
std::optional<OccluderKind> parseOccluder(const std::string& text);
const char* occluderName(OccluderKind kind);

/// The occluder's shape in fractions of the image; its edges ramp linearly
/// over `edge_fraction` of the image height (the blur of a structure tens of
/// centimetres from a lens focused at infinity).
struct Occluder {
  OccluderKind kind = OccluderKind::None;
  double glare_shield_fraction = 0.15;  ///< height of the bottom band, of the image height
  double pillar_fraction = 0.07;        ///< width of each side pillar, of the image width
  double edge_fraction = 0.02;          ///< soft-edge width, of the image height
  Color color{0.035f, 0.035f, 0.04f};   ///< a dark matte cockpit surface, linear RGB

  /// Fraction of the light at pixel (u, v) (pixel-centre convention) that
  /// comes from the occluder rather than the scene, in [0, 1]; 0 everywhere
  /// for OccluderKind::None.
  double coverage(double u_px, double v_px, int width, int height) const;
  /// Whether the point at (u, v) is hidden: more than half covered (past the
  /// soft edge's middle).
  bool hides(double u_px, double v_px, int width, int height) const {
    return coverage(u_px, v_px, width, height) > 0.5;
  }
};

struct Conditions {
  /// Runway visual range, m; infinity: clear air (no fog).
  double visibility_m = std::numeric_limits<double>::infinity();
  /// Radiance of the fog (horizon sky) towards which distant objects fade.
  Color fog_color{0.74f, 0.75f, 0.77f};
  /// Exposure change in stops: values times 2^exposure_ev, clipped at 255.
  double exposure_ev = 0.0;
  /// Gaussian blur standard deviation, px (0: none).
  double blur_sigma_px = 0.0;
  /// Additive Gaussian sensor noise standard deviation, 8-bit digital numbers (0: none).
  double noise_sigma_dn = 0.0;
  /// Seed of the noise; frame k draws from the stream (noise_seed, k), so a
  /// frame's noise does not depend on which other frames were rendered.
  std::uint64_t noise_seed = 1;
  /// White balance: gains of the red, green and blue channels, applied with
  /// the exposure gain before saturation ({1, 1, 1}: none).
  Color white_balance{1.0f, 1.0f, 1.0f};
  /// Vignetting: fraction of the light lost in the image corners, in [0, 0.95]
  /// (0: none). The falloff follows the cos^4 law of natural vignetting
  /// (S. F. Ray, Applied Photographic Optics), 1 / (1 + k r^2)^2 with r the
  /// distance from the image centre over the half diagonal, k set by the
  /// strength: the law of a lens whose corner ray makes the angle atan(sqrt k).
  double vignetting = 0.0;
  /// JPEG quality (1 to 100) of an encode and decode of each frame through
  /// libjpeg's baseline codec (ITU-T T.81, 4:2:0 chroma); 0: no compression.
  int jpeg_quality = 0;
  Occluder occluder;

  bool hasFog() const { return visibility_m < std::numeric_limits<double>::infinity(); }
  /// Whether the camera part (applySensorEffects) changes nothing.
  bool cameraIsIdentity() const {
    return occluder.kind == OccluderKind::None && vignetting == 0.0 && blur_sigma_px == 0.0 && exposure_ev == 0.0 &&
           white_balance.r == 1.0f && white_balance.g == 1.0f && white_balance.b == 1.0f && noise_sigma_dn == 0.0 &&
           jpeg_quality == 0;
  }
  /// Whether applying these conditions leaves every frame unchanged.
  bool isIdentity() const { return !hasFog() && cameraIsIdentity(); }
  /// Throws std::invalid_argument naming the field and the accepted range.
  void validate() const;
};

/// Blends each pixel towards the fog colour by its range (m, row-major,
/// same size as the image; infinite or NaN for the sky).
void applyFog(RgbImage& image, const std::vector<float>& range_m, const Conditions& conditions);

/// What the occluder and the vignetting do to each pixel of a w x h frame:
/// the share of the occluder's light and the lens' transmission (empty when
/// off). They depend on the conditions and the size only: a sequence computes
/// them once.
struct CameraMaps {
  int width = 0, height = 0;
  std::vector<float> occluder_share, transmission;
};
CameraMaps cameraMaps(const Conditions& conditions, int width, int height);

/// The cockpit and the camera: occluder, vignetting, blur, exposure and white
/// balance, noise (drawn for `frame`), JPEG, in that order. `maps`: those of
/// cameraMaps(conditions, image size), or null to compute them here.
void applySensorEffects(RgbImage& image, const Conditions& conditions, std::uint64_t frame,
                        const CameraMaps* maps = nullptr);

}  // namespace hybridnav::render
