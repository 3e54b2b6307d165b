// Image conditions: fog by Koschmieder's law from the depth buffer, sensor
// noise, blur, exposure, and defaults that change nothing.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "hybridnav/geometry/camera.hpp"
#include "hybridnav/geometry/rotation.hpp"
#include "hybridnav/render/conditions.hpp"
#include "hybridnav/render/ground_truth.hpp"
#include "hybridnav/render/renderer.hpp"

namespace {

using hybridnav::geometry::CameraIntrinsics;
using hybridnav::geometry::CameraMount;
using hybridnav::geometry::CameraPose;
using hybridnav::geometry::eulerToDcmBodyToLevel;
using hybridnav::geometry::kDegToRad;
namespace render = hybridnav::render;

double gray(const render::RgbImage& image, int u, int v) {
  const std::uint8_t* p = image.pixel(u, v);
  return (p[0] + p[1] + p[2]) / 3.0;
}

CameraIntrinsics smallCamera() {
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 500.0;
  k.cx = 319.5;
  k.cy = 239.5;
  return k;
}

/// Camera at the origin of l (NED) looking north, x of the image to the east.
CameraPose lookingNorth() {
  CameraPose pose;
  pose.position_l = Eigen::Vector3d::Zero();
  pose.C_c2l << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  return pose;
}

/// Panels facing the camera at the given ranges north, side by side, each
/// with a white west half and a black east half; a grey sky behind.
struct PanelScene {
  render::Scene scene;
  std::vector<double> ranges_m;
  std::vector<double> tan_east;  ///< direction of each panel's centre, east / north
};

PanelScene panels(const std::vector<double>& ranges_m) {
  PanelScene p;
  p.ranges_m = ranges_m;
  p.scene.sky_horizon = p.scene.sky_zenith = {0.5f, 0.5f, 0.5f};
  render::Surface& white = p.scene.add("white", render::Layer::Objects, {1.0f, 1.0f, 1.0f});
  render::Surface& black = p.scene.add("black", render::Layer::Objects, {0.0f, 0.0f, 0.0f});
  for (std::size_t i = 0; i < ranges_m.size(); ++i) {
    const double d = ranges_m[i], t = -0.45 + 0.3 * static_cast<double>(i), half = 0.08 * d;
    p.tan_east.push_back(t);
    const double e = t * d;
    white.addQuad({d, e - half, -half}, {d, e, -half}, {d, e, half}, {d, e - half, half});
    black.addQuad({d, e, -half}, {d, e + half, -half}, {d, e + half, half}, {d, e, half});
  }
  return p;
}

double stddevAround(const render::RgbImage& image, const Eigen::Vector2d& uv, int half) {
  std::vector<double> values;
  for (int dv = -half; dv <= half; ++dv)
    for (int du = -half; du <= half; ++du)
      values.push_back(
          gray(image, static_cast<int>(std::lround(uv.x())) + du, static_cast<int>(std::lround(uv.y())) + dv));
  const double mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  double sum = 0.0;
  for (double v : values) sum += (v - mean) * (v - mean);
  return std::sqrt(sum / static_cast<double>(values.size()));
}

}  // namespace

TEST_CASE("visibility names: clear, ICAO categories, metres", "[render][conditions]") {
  CHECK(std::isinf(*render::parseVisibility("clear")));
  CHECK(*render::parseVisibility("cat1") == 550.0);
  CHECK(*render::parseVisibility("cat2") == 300.0);
  CHECK(*render::parseVisibility("cat3") == 175.0);
  CHECK(*render::parseVisibility("800") == 800.0);
  CHECK_FALSE(render::parseVisibility("fog"));
  CHECK_FALSE(render::parseVisibility("-5"));
  CHECK_FALSE(render::parseVisibility("12m"));
  // At the visual range the contrast is at the 5 % threshold of the definition.
  CHECK(render::fogTransmittance(550.0, 550.0) == Approx(0.05).epsilon(1e-12));
  render::Conditions bad;
  bad.noise_sigma_dn = -1.0;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("noise_sigma_dn"));
}

TEST_CASE("fog: contrast drops with range as exp(-ln(20) d / RVR)", "[render][conditions]") {
  const PanelScene p = panels({50.0, 150.0, 300.0, 600.0});
  const CameraIntrinsics k = smallCamera();
  const int samples = GENERATE(0, 4);  // the depth pass also with multisampling
  INFO("MSAA samples " << samples);
  render::RenderOptions clear_options, fog_options;
  clear_options.multisamples = fog_options.multisamples = samples;
  fog_options.conditions.visibility_m = render::kRvrCat1_m;
  render::SceneRenderer clear_renderer(p.scene, k, clear_options);
  render::SceneRenderer fog_renderer(p.scene, k, fog_options);
  const render::RgbImage clear = clear_renderer.render(lookingNorth());
  const render::RgbImage fog = fog_renderer.render(lookingNorth());
  const std::vector<float>& range = fog_renderer.rangeImage();
  REQUIRE(range.size() == static_cast<std::size_t>(k.width * k.height));
  const int v = static_cast<int>(k.cy);
  for (std::size_t i = 0; i < p.ranges_m.size(); ++i) {
    // Pixels a quarter panel west (white) and east (black) of the centre line.
    const double u_centre = k.cx + k.fx * p.tan_east[i], quarter = 0.04 * k.fx;
    const int u_white = static_cast<int>(std::lround(u_centre - quarter)),
              u_black = static_cast<int>(std::lround(u_centre + quarter));
    const double contrast_clear = gray(clear, u_white, v) - gray(clear, u_black, v);
    const double contrast_fog = gray(fog, u_white, v) - gray(fog, u_black, v);
    REQUIRE(contrast_clear > 250.0);
    const double x = (u_white - k.cx) / k.fx;
    const double true_range = p.ranges_m[i] * std::sqrt(1.0 + x * x);
    const float measured_range = range[static_cast<std::size_t>(v * k.width + u_white)];
    const double expected = render::fogTransmittance(true_range, render::kRvrCat1_m);
    std::printf("fog cat1, MSAA %d: range %6.1f m (depth buffer %7.2f m): contrast ratio %.4f, Koschmieder %.4f\n",
                samples, true_range, static_cast<double>(measured_range), contrast_fog / contrast_clear, expected);
    CHECK(static_cast<double>(measured_range) == Approx(true_range).epsilon(1e-3));
    CHECK(contrast_fog / contrast_clear == Approx(expected).margin(2.0 / 255.0));
  }
  // The sky (infinite range) is the fog colour.
  const std::uint8_t* sky = fog.pixel(5, 5);
  const render::Color f = fog_options.conditions.fog_color;
  CHECK(sky[0] == std::lround(255.0f * f.r));
  CHECK(sky[1] == std::lround(255.0f * f.g));
  CHECK(sky[2] == std::lround(255.0f * f.b));
}

TEST_CASE("fog: the far end of the runway fades, the near end keeps its contrast", "[render][conditions]") {
  render::AirportSpec spec;
  spec.runways.push_back(render::RunwaySpec{.designator = "14R",
                                            .reverse_designator = "32L",
                                            .threshold_l = {0.0, 0.0, 0.0},
                                            .end_l = {-2690.0, 2027.0, 0.9},  // 143 deg, 3368 m
                                            .width_m = 45.0});
  const render::Scene scene = render::buildAirportScene(spec);
  CameraIntrinsics k;  // 1280 x 1024 cockpit camera
  CameraMount mount;
  mount.pitch_rad = -5.0 * kDegToRad;
  const Eigen::Vector3d along = spec.runways[0].direction();
  const CameraPose pose =
      CameraPose::fromBody(-400.0 * along + Eigen::Vector3d(0.0, 0.0, -21.0),
                           eulerToDcmBodyToLevel(0.0, 1.0 * kDegToRad, std::atan2(along.y(), along.x())), mount);
  const double rvr_m = 1500.0;
  render::RenderOptions fog_options;
  fog_options.conditions.visibility_m = rvr_m;
  const render::RgbImage clear = render::SceneRenderer(scene, k).render(pose);
  const render::RgbImage fog = render::SceneRenderer(scene, k, fog_options).render(pose);
  const auto corners = render::projectLandmarks(k, pose, render::thresholdCorners(spec.runways[0]));
  for (const auto& c : corners) {
    REQUIRE(c.visible);
    const double ratio = stddevAround(fog, c.uv, 4) / stddevAround(clear, c.uv, 4);
    const double expected = render::fogTransmittance(c.range_m, rvr_m);
    std::printf("fog RVR %.0f m: %-10s range %6.0f m: local contrast ratio %.4f, Koschmieder %.4f\n", rvr_m,
                c.name.c_str(), c.range_m, ratio, expected);
    // The window spans a range of ranges; the law holds at its centre.
    CHECK(ratio == Approx(expected).margin(0.05));
  }
  CHECK(stddevAround(fog, corners[2].uv, 4) < 1.0);  // far corners: the marking has faded into the fog
  CHECK(stddevAround(fog, corners[3].uv, 4) < 1.0);
}

namespace {
/// A frame of one grey level.
render::RgbImage flatImage(int width, int height, std::uint8_t level) {
  render::RgbImage flat;
  flat.width = width;
  flat.height = height;
  flat.rgb.assign(static_cast<std::size_t>(width * height * 3), level);
  return flat;
}
}  // namespace

TEST_CASE("noise has the configured sigma, is seeded, and differs per frame", "[render][conditions]") {
  const render::RgbImage flat = flatImage(400, 300, 128);
  render::Conditions c;
  c.noise_sigma_dn = 4.0;
  c.noise_seed = 42;
  render::RgbImage a = flat, b = flat, other_frame = flat;
  render::applySensorEffects(a, c, 7);
  render::applySensorEffects(b, c, 7);
  render::applySensorEffects(other_frame, c, 8);
  CHECK(a.rgb == b.rgb);
  CHECK(a.rgb != other_frame.rgb);
  double sum = 0.0, sum2 = 0.0;
  for (std::uint8_t v : a.rgb) {
    const double e = static_cast<double>(v) - 128.0;
    sum += e, sum2 += e * e;
  }
  const double n = static_cast<double>(a.rgb.size());
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  // Rounding to integers adds 1/12 DN^2 of variance.
  std::printf("noise: configured 4 DN, measured %.4f DN (mean %.4f)\n", sigma, mean);
  CHECK(sigma == Approx(std::sqrt(16.0 + 1.0 / 12.0)).epsilon(0.01));
  CHECK(std::abs(mean) < 0.02);
}

TEST_CASE("blur spreads an edge by its sigma; exposure scales by 2^EV", "[render][conditions]") {
  render::RgbImage edge;
  edge.width = 200;
  edge.height = 20;
  edge.rgb.resize(static_cast<std::size_t>(edge.width * edge.height * 3));
  for (int v = 0; v < edge.height; ++v)
    for (int u = 0; u < edge.width; ++u)
      for (int ch = 0; ch < 3; ++ch)
        edge.rgb[static_cast<std::size_t>((v * edge.width + u) * 3 + ch)] = u < 100 ? 40 : 200;
  render::Conditions c;
  c.blur_sigma_px = 3.0;
  render::RgbImage blurred = edge;
  render::applySensorEffects(blurred, c, 0);
  // 10 % to 90 % rise of a Gaussian-blurred step: 2 * 1.2816 sigma.
  auto crossing = [&](double level) {
    for (int u = 1; u < blurred.width; ++u) {
      const double g0 = gray(blurred, u - 1, 10), g1 = gray(blurred, u, 10);
      if (g0 < level && g1 >= level) return u - 1 + (level - g0) / (g1 - g0);
    }
    return -1.0;
  };
  const double rise = crossing(40.0 + 0.9 * 160.0) - crossing(40.0 + 0.1 * 160.0);
  std::printf("blur sigma 3 px: 10-90 %% rise %.3f px (expected %.3f)\n", rise, 2.0 * 1.2816 * 3.0);
  CHECK(rise == Approx(2.0 * 1.2816 * 3.0).margin(0.25));

  render::Conditions exposure;
  exposure.exposure_ev = 1.0;
  render::RgbImage brighter = edge;
  render::applySensorEffects(brighter, exposure, 0);
  CHECK(gray(brighter, 10, 10) == 80.0);
  CHECK(gray(brighter, 150, 10) == 255.0);  // saturated
}

TEST_CASE("default conditions leave frames unchanged", "[render][conditions]") {
  const render::Conditions defaults;
  CHECK(defaults.isIdentity());
  const PanelScene p = panels({50.0, 150.0});
  render::RenderOptions explicit_clear;
  explicit_clear.conditions.visibility_m = *render::parseVisibility("clear");
  explicit_clear.conditions.noise_sigma_dn = 0.0;
  const render::RgbImage a = render::SceneRenderer(p.scene, smallCamera()).render(lookingNorth(), 3);
  const render::RgbImage b = render::SceneRenderer(p.scene, smallCamera(), explicit_clear).render(lookingNorth(), 4);
  render::RgbImage c = a;
  render::applySensorEffects(c, defaults, 5);
  render::applyFog(c, {}, defaults);
  CHECK(a.rgb == b.rgb);
  CHECK(a.rgb == c.rgb);
}

namespace {

/// A mid-grey frame with a bright square in the middle (edges for the codec).
render::RgbImage testFrame(int width = 320, int height = 240) {
  render::RgbImage image;
  image.width = width;
  image.height = height;
  image.rgb.resize(static_cast<std::size_t>(width * height * 3));
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u)
      for (int ch = 0; ch < 3; ++ch) {
        const bool square = std::abs(u - width / 2) < width / 5 && std::abs(v - height / 2) < height / 5;
        image.rgb[static_cast<std::size_t>((v * width + u) * 3 + ch)] =
            static_cast<std::uint8_t>(square ? 200 : 100 + 10 * ch);
      }
  return image;
}

double channelMean(const render::RgbImage& image, int channel) {
  double sum = 0.0;
  for (std::size_t i = static_cast<std::size_t>(channel); i < image.rgb.size(); i += 3) sum += image.rgb[i];
  return sum / static_cast<double>(image.rgb.size() / 3);
}

}  // namespace

TEST_CASE("white balance scales each channel by its gain; unit gains change nothing", "[render][conditions]") {
  const render::RgbImage frame = testFrame();
  render::Conditions c;
  render::RgbImage unchanged = frame;
  c.white_balance = {1.0f, 1.0f, 1.0f};
  render::applySensorEffects(unchanged, c, 0);
  CHECK(unchanged.rgb == frame.rgb);
  c.white_balance = {1.1f, 1.0f, 0.9f};
  render::RgbImage balanced = frame;
  render::applySensorEffects(balanced, c, 0);
  CHECK(balanced.rgb != frame.rgb);
  CHECK(balanced.pixel(5, 5)[0] == 110);  // 100 * 1.1
  CHECK(balanced.pixel(5, 5)[1] == 110);  // 110 * 1.0
  CHECK(balanced.pixel(5, 5)[2] == 108);  // 120 * 0.9
  CHECK(channelMean(balanced, 1) == Approx(channelMean(frame, 1)));
}

TEST_CASE("vignetting: the corners lose the given fraction, the centre nothing, by the cos^4 law",
          "[render][conditions]") {
  const render::RgbImage flat = flatImage(401, 301, 200);
  render::Conditions c;
  c.vignetting = 0.4;
  render::RgbImage vignetted = flat;
  render::applySensorEffects(vignetted, c, 0);
  CHECK(vignetted.pixel(200, 150)[0] == 200);
  CHECK(vignetted.pixel(0, 0)[0] == 120);  // 200 * (1 - 0.4)
  CHECK(vignetted.pixel(400, 300)[1] == 120);
  // Halfway to the corner: 1 / (1 + k / 4)^2 with (1 + k)^2 = 1 / 0.6.
  const double k = 1.0 / std::sqrt(0.6) - 1.0;
  CHECK(vignetted.pixel(100, 75)[2] == std::lround(200.0 / ((1.0 + 0.25 * k) * (1.0 + 0.25 * k))));
  c.vignetting = 0.0;
  render::RgbImage unchanged = flat;
  render::applySensorEffects(unchanged, c, 0);
  CHECK(unchanged.rgb == flat.rgb);
  c.vignetting = 0.96;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("vignetting"));
}

TEST_CASE("JPEG: each frame goes through the codec, closer to the original at higher quality",
          "[render][conditions]") {
  const render::RgbImage frame = testFrame();
  auto rms = [&frame](const render::RgbImage& other) {
    double sum = 0.0;
    for (std::size_t i = 0; i < frame.rgb.size(); ++i) {
      const double e = static_cast<double>(other.rgb[i]) - frame.rgb[i];
      sum += e * e;
    }
    return std::sqrt(sum / static_cast<double>(frame.rgb.size()));
  };
  render::Conditions c;
  render::RgbImage none = frame;
  render::applySensorEffects(none, c, 0);
  CHECK(none.rgb == frame.rgb);
  c.jpeg_quality = 95;
  render::RgbImage fine = frame;
  render::applySensorEffects(fine, c, 0);
  c.jpeg_quality = 20;
  render::RgbImage coarse = frame;
  render::applySensorEffects(coarse, c, 0);
  std::printf("JPEG: RMS error %.3f DN at quality 95, %.3f DN at 20\n", rms(fine), rms(coarse));
  CHECK(fine.rgb != frame.rgb);
  CHECK(fine.width == frame.width);
  CHECK(rms(fine) > 0.0);
  CHECK(rms(fine) < 3.0);
  CHECK(rms(coarse) > rms(fine));
  // Top rows stay top rows: the square's top edge is where it was.
  CHECK(std::abs(static_cast<int>(fine.pixel(160, 240 / 2 - 48 + 3)[0]) - 200) < 12);
  CHECK(std::abs(static_cast<int>(fine.pixel(160, 240 / 2 - 48 - 4)[0]) - 100) < 12);
  c.jpeg_quality = 101;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("jpeg_quality"));
}

TEST_CASE("occluders darken the glare shield band and the window pillars with a soft edge", "[render][conditions]") {
  for (const char* name : {"none", "glare_shield", "frame"}) {
    const auto kind = render::parseOccluder(name);
    REQUIRE(kind);
    CHECK(std::string(render::occluderName(*kind)) == name);
  }
  CHECK_FALSE(render::parseOccluder("visor"));
  const render::RgbImage frame = testFrame(400, 300);
  render::Conditions c;
  c.occluder.kind = render::OccluderKind::GlareShield;
  render::RgbImage shield = frame;
  render::applySensorEffects(shield, c, 0);
  const int edge_v = static_cast<int>(300 * (1.0 - c.occluder.glare_shield_fraction));  // 255
  CHECK(shield.pixel(200, 299)[0] == 9);                                                  // 0.035 * 255
  CHECK(shield.pixel(5, 5)[0] == frame.pixel(5, 5)[0]);                                   // sky part untouched
  CHECK(shield.pixel(5, edge_v - 10)[0] == frame.pixel(5, edge_v - 10)[0]);
  CHECK(shield.pixel(5, edge_v)[0] < frame.pixel(5, edge_v)[0]);  // soft edge: partly covered
  CHECK(shield.pixel(5, edge_v)[0] > 9);
  CHECK(shield.pixel(2, 100)[0] == frame.pixel(2, 100)[0]);  // no pillars
  CHECK(c.occluder.coverage(10, edge_v - 0.5, 400, 300) == Approx(0.5));
  CHECK(c.occluder.hides(10, edge_v + 1, 400, 300));
  CHECK_FALSE(c.occluder.hides(10, edge_v - 1, 400, 300));

  c.occluder.kind = render::OccluderKind::Frame;
  render::RgbImage window = frame;
  render::applySensorEffects(window, c, 0);
  CHECK(window.pixel(2, 100)[0] == 9);    // left pillar
  CHECK(window.pixel(397, 100)[0] == 9);  // right pillar
  CHECK(window.pixel(200, 299)[0] == 9);  // and the glare shield
  CHECK(window.pixel(200, 100)[0] == frame.pixel(200, 100)[0]);

  c.occluder.kind = render::OccluderKind::None;
  render::RgbImage none = frame;
  render::applySensorEffects(none, c, 0);
  CHECK(none.rgb == frame.rgb);
}

TEST_CASE("a corner behind the glare shield is not visible in the ground truth", "[render][conditions]") {
  const CameraIntrinsics k = smallCamera();
  const CameraPose pose = lookingNorth();
  // Two points 100 m ahead: one near the image centre, one in the bottom rows (v about 455).
  const std::vector<render::Landmark> points = {{"centre", {100.0, 0.0, 0.0}}, {"low", {100.0, 0.0, 43.0}}};
  render::Occluder shield;
  shield.kind = render::OccluderKind::GlareShield;
  const auto bare = render::projectLandmarks(k, pose, points);
  const auto shielded = render::projectLandmarks(k, pose, points, nullptr, shield);
  REQUIRE(bare[1].in_image);
  CHECK(bare[1].uv.y() > 0.85 * k.height);
  CHECK(bare[1].visible);
  CHECK(shielded[1].in_image);
  CHECK(shielded[1].occluded);
  CHECK_FALSE(shielded[1].visible);
  CHECK(shielded[0].visible);
}

TEST_CASE("the camera effects change a rendered frame when on, and not at their defaults", "[render][conditions]") {
  const PanelScene p = panels({50.0, 150.0});
  const render::RgbImage plain = render::SceneRenderer(p.scene, smallCamera()).render(lookingNorth(), 3);
  auto rendered = [&](const render::Conditions& conditions) {
    render::RenderOptions options;
    options.conditions = conditions;
    return render::SceneRenderer(p.scene, smallCamera(), options).render(lookingNorth(), 3);
  };
  render::Conditions defaults;
  CHECK(rendered(defaults).rgb == plain.rgb);
  render::Conditions balance, vignette, jpeg, occluder;
  balance.white_balance = {1.1f, 0.95f, 0.9f};
  vignette.vignetting = 0.3;
  jpeg.jpeg_quality = 80;
  occluder.occluder.kind = render::OccluderKind::Frame;
  for (const render::Conditions* c : {&balance, &vignette, &jpeg, &occluder}) CHECK(rendered(*c).rgb != plain.rgb);
}
