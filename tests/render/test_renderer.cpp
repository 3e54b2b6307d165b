// Rendered images against the projected ground truth, backends against each
// other, and failures that must be reported rather than passed on.
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <array>
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "hybridnav/geometry/camera.hpp"
#include "hybridnav/geometry/rotation.hpp"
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
  return (p[0] + p[1] + p[2]) / (3.0 * 255.0);
}

/// Sub-pixel points of a dark/bright edge near the segment a-b: the 0.5
/// crossing of the intensity along image rows (steep edges) or columns,
/// interpolated linearly between pixel centres.
std::vector<Eigen::Vector2d> edgePoints(const render::RgbImage& image, const Eigen::Vector2d& a,
                                        const Eigen::Vector2d& b) {
  std::vector<Eigen::Vector2d> points;
  const Eigen::Vector2d d = b - a;
  const bool steep = std::abs(d.y()) > std::abs(d.x());
  const double span = steep ? std::abs(d.y()) : std::abs(d.x());
  for (double t = 0.15; t <= 0.85; t += 1.0 / span) {
    const Eigen::Vector2d p = a + t * d;
    const int fixed = static_cast<int>(std::lround(steep ? p.y() : p.x()));
    // Position of the predicted line on this row/column.
    const double s = steep ? a.x() + (fixed - a.y()) * d.x() / d.y() : a.y() + (fixed - a.x()) * d.y() / d.x();
    const int from = static_cast<int>(std::floor(s)) - 4, to = static_cast<int>(std::floor(s)) + 5;
    auto sample = [&](int k) { return steep ? gray(image, k, fixed) : gray(image, fixed, k); };
    const int limit = steep ? image.width : image.height;
    if (from < 0 || to >= limit) continue;
    std::optional<double> crossing;
    for (int k = from; k < to; ++k) {
      const double g0 = sample(k) - 0.5, g1 = sample(k + 1) - 0.5;
      if ((g0 < 0.0) != (g1 < 0.0)) {
        crossing = k + g0 / (g0 - g1);
        break;
      }
    }
    if (crossing) points.push_back(steep ? Eigen::Vector2d(*crossing, fixed) : Eigen::Vector2d(fixed, *crossing));
  }
  return points;
}

/// Line through points (total least squares) as n . x = c.
std::pair<Eigen::Vector2d, double> fitLine(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(scatter);
  const Eigen::Vector2d normal = solver.eigenvectors().col(0);
  return {normal, normal.dot(mean)};
}

/// Corners of the bright quad measured in the image, in the order of `predicted`.
/// With distortion the edge points are undistorted first (lines are straight
/// in the pinhole image) and the intersections distorted back.
std::vector<Eigen::Vector2d> measureCorners(const render::RgbImage& image, const CameraIntrinsics& k,
                                            const std::vector<Eigen::Vector2d>& predicted) {
  std::vector<std::pair<Eigen::Vector2d, double>> lines;
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    auto points = edgePoints(image, predicted[i], predicted[(i + 1) % predicted.size()]);
    REQUIRE(points.size() > 20);
    for (auto& p : points) p = k.undistortPixel(p);
    lines.push_back(fitLine(points));
  }
  std::vector<Eigen::Vector2d> corners;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& [n0, c0] = lines[(i + lines.size() - 1) % lines.size()];
    const auto& [n1, c1] = lines[i];
    Eigen::Matrix2d a;
    a << n0.transpose(), n1.transpose();
    const Eigen::Vector2d ideal = a.colPivHouseholderQr().solve(Eigen::Vector2d(c0, c1));
    // Back to the (distorted) image.
    const Eigen::Vector2d xy((ideal.x() - k.cx) / k.fx, (ideal.y() - k.cy) / k.fy);
    const Eigen::Vector2d xy_d = k.distortNormalized(xy);
    corners.emplace_back(k.fx * xy_d.x() + k.cx, k.fy * xy_d.y() + k.cy);
  }
  return corners;
}

struct PoseCase {
  const char* name;
  CameraIntrinsics intrinsics;
  double roll_deg, pitch_deg, yaw_deg;
  Eigen::Vector3d position_l;
};

CameraIntrinsics intrinsics(double fx, double fy, double cx, double cy, double k1 = 0.0, double k2 = 0.0) {
  CameraIntrinsics k;
  k.width = 640;
  k.height = 512;
  k.fx = fx, k.fy = fy, k.cx = cx, k.cy = cy, k.k1 = k1, k.k2 = k2;
  return k;
}

// A 60 m x 400 m white "runway" on black, from 500 m to 900 m north of l's origin.
const std::vector<Eigen::Vector3d> kTarget = {
    {500.0, -30.0, 0.0}, {900.0, -30.0, 0.0}, {900.0, 30.0, 0.0}, {500.0, 30.0, 0.0}};

CameraPose poseOf(const PoseCase& c) {
  CameraMount mount;
  mount.pitch_rad = -12.0 * kDegToRad;
  return CameraPose::fromBody(
      c.position_l, eulerToDcmBodyToLevel(c.roll_deg * kDegToRad, c.pitch_deg * kDegToRad, c.yaw_deg * kDegToRad),
      mount);
}

double maxCornerError(const PoseCase& c, render::Backend backend, int multisamples) {
  render::RenderOptions options;
  options.backend = backend;
  options.multisamples = multisamples;
  render::SceneRenderer renderer(render::targetScene(kTarget), c.intrinsics, options);
  const CameraPose pose = poseOf(c);
  const render::RgbImage image = renderer.render(pose);
  std::vector<render::Landmark> landmarks;
  for (std::size_t i = 0; i < kTarget.size(); ++i) landmarks.push_back({std::to_string(i), kTarget[i]});
  const auto truth = render::projectLandmarks(c.intrinsics, pose, landmarks);
  std::vector<Eigen::Vector2d> predicted;
  for (const auto& t : truth) {
    REQUIRE(t.visible);
    predicted.push_back(t.uv);
  }
  const auto measured = measureCorners(image, c.intrinsics, predicted);
  double worst = 0.0;
  for (std::size_t i = 0; i < measured.size(); ++i) worst = std::max(worst, (measured[i] - predicted[i]).norm());
  return worst;
}

const PoseCase kCases[] = {
    {"level, centred", intrinsics(700.0, 700.0, 319.5, 255.5), 0.0, 0.0, 0.0, {0.0, 0.0, -150.0}},
    {"roll 15 deg, yaw 4 deg", intrinsics(700.0, 700.0, 319.5, 255.5), 15.0, 1.0, 4.0, {20.0, 5.0, -140.0}},
    {"offset principal point, fx != fy", intrinsics(640.0, 760.0, 290.0, 280.0), -8.0, 2.0, -3.0, {0.0, -10.0, -160.0}},
    {"roll -25 deg, pitch 6 deg", intrinsics(820.0, 700.0, 340.0, 230.0), -25.0, 6.0, 2.0, {60.0, 8.0, -120.0}},
    {"radial distortion", intrinsics(700.0, 700.0, 319.5, 255.5, -0.12, 0.03), 10.0, 0.0, 6.0, {0.0, 0.0, -150.0}},
};

}  // namespace

TEST_CASE("camera projection follows the pixel-centre convention", "[render][camera]") {
  const CameraIntrinsics k = intrinsics(700.0, 700.0, 319.5, 255.5);
  const Eigen::Vector2d centre = *k.project({0.0, 0.0, 10.0});
  CHECK(centre.x() == Approx(319.5));
  CHECK(centre.y() == Approx(255.5));
  CHECK(k.contains({-0.5, -0.5}));
  CHECK_FALSE(k.contains({639.5, 0.0}));
  CHECK_FALSE(k.project({0.0, 0.0, -1.0}).has_value());
  const CameraIntrinsics d = intrinsics(700.0, 700.0, 319.5, 255.5, -0.12, 0.03);
  const Eigen::Vector2d p = *d.project({3.0, -2.0, 10.0});
  const Eigen::Vector2d back = d.undistortPixel(p);
  CHECK((back - d.projectPinhole({3.0, -2.0, 10.0})).norm() < 1e-9);
}

TEST_CASE("camera intrinsics validation names the bad field", "[render][camera]") {
  CameraIntrinsics k = intrinsics(700.0, 700.0, 319.5, 255.5);
  k.fy = -3.0;
  CHECK_THROWS_WITH(k.validate(), Catch::Contains("fy"));
  k = intrinsics(700.0, 700.0, 900.0, 255.5);
  CHECK_THROWS_WITH(k.validate(), Catch::Contains("cx"));
  k = intrinsics(700.0, 700.0, 319.5, 255.5, -3.0);
  CHECK_THROWS_WITH(k.validate(), Catch::Contains("k1"));
}

TEST_CASE("rendered target corners match the projected ground truth within 0.3 px", "[render]") {
  for (const PoseCase& c : kCases) {
    for (int samples : {0, 4}) {
      // Without anti-aliasing an exactly horizontal edge carries no sub-pixel
      // information: the measurement, not the rendering, would be limited.
      if (samples == 0 && std::string(c.name) == "level, centred") continue;
      const double error = maxCornerError(c, render::Backend::OSMesa, samples);
      INFO(c.name << ", " << samples << " MSAA samples: max corner error " << error << " px");
      std::printf("corner error %-36s MSAA %d: %.3f px\n", c.name, samples, error);
      CHECK(error < 0.3);
    }
  }
}

TEST_CASE("OSMesa and EGL frames agree", "[render][egl]") {
  // EGL (libegl-mesa0, installed by scripts/setup.sh) must be there: a
  // missing backend fails the test rather than skipping the comparison.
  std::string reason;
  const bool egl_available = render::OffscreenContext::available(render::Backend::Egl, &reason);
  INFO("EGL: " << reason);
  REQUIRE(egl_available);
  const PoseCase& c = kCases[1];
  render::AirportSpec spec;
  spec.runways.push_back(render::RunwaySpec{.designator = "36",
                                            .reverse_designator = "18",
                                            .threshold_l = {0.0, 0.0, 0.0},
                                            .end_l = {3000.0, 0.0, 0.0},
                                            .width_m = 45.0});
  const render::Scene scene = render::buildAirportScene(spec);
  render::RenderOptions options;
  options.backend = render::Backend::OSMesa;
  render::SceneRenderer osmesa(scene, c.intrinsics, options);
  options.backend = render::Backend::Egl;
  render::SceneRenderer egl(scene, c.intrinsics, options);
  // Interleaved on purpose: GL entry points are process-wide and must follow
  // the backend of each frame.
  const render::RgbImage a = osmesa.render(poseOf(c));
  const render::RgbImage b = egl.render(poseOf(c));
  CHECK(osmesa.render(poseOf(c)).rgb == a.rgb);
  CHECK(egl.render(poseOf(c)).rgb == b.rgb);
  REQUIRE(a.rgb.size() == b.rgb.size());
  int max_diff = 0;
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) {
    const int diff = std::abs(static_cast<int>(a.rgb[i]) - static_cast<int>(b.rgb[i]));
    max_diff = std::max(max_diff, diff);
    differing += diff != 0;
  }
  std::printf("OSMesa vs EGL: max difference %d levels, %zu of %zu bytes differ\n", max_diff, differing, a.rgb.size());
  // Stated bound: same Mesa llvmpipe rasteriser behind both, so identical
  // frames are expected; allow one level on 0.1 % of the bytes.
  CHECK(max_diff <= 1);
  CHECK(differing <= a.rgb.size() / 1000);
}

TEST_CASE("a frame with nothing rendered is an error, not an image", "[render]") {
  const PoseCase& c = kCases[0];
  render::SceneRenderer renderer(render::targetScene(kTarget), c.intrinsics);
  // Looking up at the black sky: a uniform frame.
  CameraPose up = poseOf(c);
  up.C_c2l = eulerToDcmBodyToLevel(0.0, 80.0 * kDegToRad, 0.0) * CameraMount::C_c2s();
  CHECK_THROWS_AS(renderer.render(up), render::RenderError);
  CHECK_THROWS_WITH(renderer.render(up), Catch::Contains("uniform"));
}

TEST_CASE("more multisamples than the OpenGL implementation offers is an error, not fewer", "[render]") {
  // llvmpipe offers 4: VTK would clamp 16 to it without a word.
  render::RenderOptions options;
  options.multisamples = 16;
  CHECK_THROWS_AS(render::SceneRenderer(render::targetScene(kTarget), kCases[0].intrinsics, options),
                  render::RenderError);
  CHECK_THROWS_WITH(render::SceneRenderer(render::targetScene(kTarget), kCases[0].intrinsics, options),
                    Catch::Contains("multisamples = 16") && Catch::Contains("accepted"));
}

TEST_CASE("a context that cannot be made is a one-line error", "[render]") {
  CHECK_THROWS_WITH(render::OffscreenContext(render::Backend::OSMesa, 0, 100), Catch::Contains("size"));
  // Mesa reads its environment once per process: each failure is provoked in
  // a child run of this program (the hidden test below).
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string osmesa = "MESA_GL_VERSION_OVERRIDE=3.0 HYBRIDNAV_EXPECT_FAILURE=osmesa '" + self +
                             "' '[.context-failure]' > /dev/null 2>&1";
  CHECK(std::system(osmesa.c_str()) == 0);
  REQUIRE(render::OffscreenContext::available(render::Backend::Egl));
  // Under LeakSanitizer: Mesa's EGL leaks on this failure path, and as its
  // frames have no frame pointers the leak cannot be matched to libEGL_mesa
  // by scripts/lsan.supp; leak checking is off in this child only.
  const std::string egl = "ASAN_OPTIONS=\"${ASAN_OPTIONS:-}:detect_leaks=0\" GALLIUM_DRIVER=none "
                          "HYBRIDNAV_EXPECT_FAILURE=egl '" +
                          self + "' '[.context-failure]' > /dev/null 2>&1";
  CHECK(std::system(egl.c_str()) == 0);
}

TEST_CASE("child: no usable OpenGL gives a one-line RenderError", "[.context-failure]") {
  const char* backend_name = std::getenv("HYBRIDNAV_EXPECT_FAILURE");
  REQUIRE(backend_name != nullptr);
  const auto backend = render::parseBackend(backend_name);
  REQUIRE(backend.has_value());
  render::RenderOptions options;
  options.backend = *backend;
  std::string message;
  try {
    render::SceneRenderer renderer(render::targetScene(kTarget), kCases[0].intrinsics, options);
    renderer.render(poseOf(kCases[0]));
  } catch (const render::RenderError& e) {
    message = e.what();
  }
  std::printf("%s\n", message.c_str());
  REQUIRE(!message.empty());
  CHECK(message.find('\n') == std::string::npos);
}

TEST_CASE("airport scene: the threshold corners of the ground truth are the runway's corners in the image",
          "[render][scene]") {
  render::AirportSpec spec;
  spec.runways.push_back(render::RunwaySpec{.designator = "14R",
                                            .reverse_designator = "32L",
                                            .threshold_l = {0.0, 0.0, 0.0},
                                            .end_l = {-2690.0, 2027.0, 0.9},  // 143 deg, 3368 m
                                            .width_m = 45.0});
  render::addSyntheticSurroundings(spec);
  const render::Scene scene = render::buildAirportScene(spec);
  CameraIntrinsics k;  // 1280 x 1024 cockpit camera
  CameraMount mount;
  mount.pitch_rad = -5.0 * kDegToRad;
  const Eigen::Vector3d along = spec.runways[0].direction();
  const CameraPose pose =
      CameraPose::fromBody(-900.0 * along + Eigen::Vector3d(0.0, 0.0, -60.0),
                           eulerToDcmBodyToLevel(0.0, 1.0 * kDegToRad, std::atan2(along.y(), along.x())), mount);
  render::RenderOptions options;
  options.multisamples = 4;
  const render::RgbImage image = render::SceneRenderer(scene, k, options).render(pose);
  const auto corners = render::projectLandmarks(k, pose, render::thresholdCorners(spec.runways[0]));
  // Asphalt is grey (r ~ g ~ b), grass green (g > b + 25): sample 3 px inside
  // and outside each near corner along the threshold line, across the image.
  auto is_grass = [&](const Eigen::Vector2d& uv) {
    const std::uint8_t* p = image.pixel(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
    return p[1] > p[2] + 25;
  };
  const Eigen::Vector2d left = corners[0].uv, right = corners[1].uv;
  REQUIRE(corners[0].visible);
  REQUIRE(corners[1].visible);
  const Eigen::Vector2d across = (right - left).normalized();
  const Eigen::Vector2d below(0.0, 3.0);  // before the threshold: grass
  CHECK(is_grass(left - 3.0 * across));
  CHECK(is_grass(right + 3.0 * across));
  CHECK(is_grass(0.5 * (left + right) + below));
  CHECK_FALSE(is_grass(left + 3.0 * across - below));
  CHECK_FALSE(is_grass(right - 3.0 * across - below));
}

TEST_CASE("an object behind nearer ground is hidden by it, not drawn over every ground layer", "[render][scene]") {
  // A blue pavement from 20 m to 200 m ahead of a camera 2 m up, and a red
  // wall 1 km ahead whose foot is sunk 20 m (as a distant town sits lower on
  // a curved earth): between 0.010 and 0.022 rad below the horizon the line
  // of sight meets the pavement before the wall.
  render::Scene scene;
  scene.sky_horizon = scene.sky_zenith = {0.0f, 0.0f, 0.0f};
  scene.add("pavement", render::Layer::Pavement, {0.0f, 0.0f, 1.0f})
      .addQuad({20.0, -30.0, 0.0}, {200.0, -30.0, 0.0}, {200.0, 30.0, 0.0}, {20.0, 30.0, 0.0});
  scene.add("wall", render::Layer::Objects, {1.0f, 0.0f, 0.0f})
      .addQuad({1000.0, -300.0, 20.0}, {1000.0, 300.0, 20.0}, {1000.0, 300.0, -20.0}, {1000.0, -300.0, -20.0});
  const CameraIntrinsics k = intrinsics(700.0, 700.0, 319.5, 255.5);
  const CameraPose pose = CameraPose::fromBody({0.0, 0.0, -2.0}, Eigen::Matrix3d::Identity(), CameraMount{});
  for (int samples : {0, 4}) {
    render::RenderOptions options;
    options.multisamples = samples;
    const render::RgbImage image = render::SceneRenderer(scene, k, options).render(pose);
    auto at_depression = [&](double rad) {
      const std::uint8_t* p = image.pixel(320, static_cast<int>(std::lround(255.5 + 700.0 * rad)));
      return std::array<int, 3>{p[0], p[1], p[2]};
    };
    INFO(samples << " MSAA samples");
    CHECK(at_depression(0.005) == std::array<int, 3>{255, 0, 0});      // wall above the pavement's far end
    CHECK(at_depression(0.016) == std::array<int, 3>{0, 0, 255});  // pavement in front of the wall
    CHECK(at_depression(0.050) == std::array<int, 3>{0, 0, 255});
  }
}
