// Scene construction and ground-truth conventions.
#include <algorithm>
#include <catch2/catch.hpp>

#include "hybridnav/geometry/camera.hpp"
#include "hybridnav/geometry/rotation.hpp"
#include "hybridnav/render/ground_truth.hpp"
#include "hybridnav/render/scene.hpp"

namespace render = hybridnav::render;
using hybridnav::geometry::kDegToRad;

namespace {

render::RunwaySpec runway(double bearing_deg, double width_m = 45.0) {
  const Eigen::Vector3d d(std::cos(bearing_deg * kDegToRad), std::sin(bearing_deg * kDegToRad), 0.0);
  return render::RunwaySpec{.designator = "14R",
                            .reverse_designator = "32L",
                            .threshold_l = Eigen::Vector3d::Zero(),
                            .end_l = 3000.0 * d,
                            .width_m = width_m};
}

}  // namespace

TEST_CASE("runway specs with impossible geometry are rejected, naming the field", "[render][scene]") {
  CHECK_NOTHROW(runway(143.0).validate());
  CHECK_THROWS_WITH(runway(143.0, 0.0).validate(), Catch::Contains("width_m"));
  render::RunwaySpec same = runway(143.0);
  same.end_l = same.threshold_l;
  CHECK_THROWS_WITH(same.validate(), Catch::Contains("length"));
  render::RunwaySpec steep = runway(143.0);
  steep.end_l.z() = -400.0;
  CHECK_THROWS_WITH(steep.validate(), Catch::Contains("slope"));
}

TEST_CASE("threshold corners: left and right as seen on approach", "[render][scene]") {
  for (double bearing : {0.0, 90.0, 143.0, 323.0}) {
    const render::RunwaySpec r = runway(bearing);
    const auto corners = render::thresholdCorners(r);
    REQUIRE(corners.size() == 4);
    CHECK(corners[0].name == "near_left");
    CHECK(corners[1].name == "near_right");
    CHECK(corners[2].name == "far_left");
    CHECK(corners[3].name == "far_right");
    CHECK((corners[1].point_l - corners[0].point_l).norm() == Approx(45.0));
    CHECK((corners[2].point_l - corners[0].point_l).norm() == Approx(3000.0));
    // A camera on the extended centreline, 3 km out, 150 m up, looking along the runway.
    hybridnav::geometry::CameraIntrinsics k;
    hybridnav::geometry::CameraMount mount;
    mount.pitch_rad = -3.0 * kDegToRad;
    const Eigen::Vector3d body = -3000.0 * r.direction() + Eigen::Vector3d(0.0, 0.0, -150.0);
    const auto pose = hybridnav::geometry::CameraPose::fromBody(
        body, hybridnav::geometry::eulerToDcmBodyToLevel(0.0, 0.0, bearing * kDegToRad), mount);
    const auto p = render::projectLandmarks(k, pose, corners);
    for (const auto& c : p) CHECK(c.visible);
    CHECK(p[0].uv.x() < p[1].uv.x());  // near_left left of near_right
    CHECK(p[2].uv.x() < p[3].uv.x());
    CHECK(p[2].uv.y() < p[0].uv.y());  // far end higher in the image
    CHECK(p[0].range_m == Approx(std::hypot(3000.0, 150.0, 22.5)).epsilon(1e-3));
  }
}

TEST_CASE("corners behind the camera are flagged, not projected", "[render][scene]") {
  const render::RunwaySpec r = runway(0.0);
  hybridnav::geometry::CameraIntrinsics k;
  // Past the far end, looking away from the runway.
  const auto pose = hybridnav::geometry::CameraPose::fromBody(
      {3500.0, 0.0, -5.0}, hybridnav::geometry::eulerToDcmBodyToLevel(0.0, 0.0, 0.0), {});
  for (const auto& c : render::projectLandmarks(k, pose, render::thresholdCorners(r))) {
    CHECK_FALSE(c.in_front);
    CHECK_FALSE(c.visible);
    CHECK(std::isnan(c.uv.x()));
  }
}

TEST_CASE("Annex 14 threshold stripes by runway width", "[render][scene]") {
  // 12 stripes for 45 m, 8 for 30 m (each stripe one quad, two triangles),
  // counted in the first 40 m past the threshold and off the edge lines.
  for (auto [width, stripes] : {std::pair{45.0, 12}, std::pair{30.0, 8}, std::pair{18.0, 4}}) {
    render::Scene scene;
    render::addRunwayMarkings(scene, runway(0.0, width));
    const render::Surface& white = scene.surfaces.front();
    int count = 0;
    for (const auto& t : white.triangles) {
      const Eigen::Vector3d centre =
          (white.vertices_l[static_cast<std::size_t>(t[0])] + white.vertices_l[static_cast<std::size_t>(t[1])] +
           white.vertices_l[static_cast<std::size_t>(t[2])]) /
          3.0;
      if (centre.x() > 6.0 && centre.x() < 36.0 && std::abs(centre.y()) < 0.5 * width - 1.0 &&
          std::abs(centre.y()) > 0.5)
        ++count;
    }
    CHECK(count == 2 * stripes);
  }
}

TEST_CASE("a building between the camera and a corner hides it", "[render][scene]") {
  const render::RunwaySpec r = runway(0.0);
  render::AirportSpec spec;
  spec.runways.push_back(r);
  render::BuildingSpec b;  // 40 m tall, 300 m before the threshold, left of the axis
  b.base_centre_l = {-300.0, -25.0, 0.0};
  b.length_m = 20.0;
  b.width_m = 20.0;
  b.height_m = 40.0;
  spec.buildings.push_back(b);
  const render::Scene scene = render::buildAirportScene(spec);
  hybridnav::geometry::CameraIntrinsics k;
  const auto pose = hybridnav::geometry::CameraPose::fromBody(
      {-1000.0, -30.0, -30.0}, hybridnav::geometry::eulerToDcmBodyToLevel(0.0, -2.0 * kDegToRad, 0.0), {});
  const auto p = render::projectLandmarks(k, pose, render::thresholdCorners(r), &scene);
  CHECK(p[0].occluded);  // near_left, behind the building
  CHECK_FALSE(p[0].visible);
  CHECK_FALSE(p[1].occluded);
  CHECK(p[1].visible);
  const auto without = render::projectLandmarks(k, pose, render::thresholdCorners(r));
  CHECK(without[0].visible);
}

TEST_CASE("the world around the runways: ground cover, shoulders and blast pads; defaults unchanged",
          "[render][scene]") {
  for (const char* name : {"green", "dry", "soil", "snow", "wet"}) {
    const auto cover = render::parseGroundCover(name);
    REQUIRE(cover);
    CHECK(std::string(render::groundCoverName(*cover)) == name);
  }
  CHECK_FALSE(render::parseGroundCover("sand"));
  render::AirportSpec spec;
  spec.runways.push_back(runway(0.0));
  const render::Scene green = render::buildAirportScene(spec);
  // Mean texel of the fields (texture 0) and the airport grass (1), RGB.
  auto mean = [](const render::Texture& t) {
    double m[3] = {0, 0, 0};
    for (std::size_t i = 0; i < t.rgb.size(); ++i) m[i % 3] += t.rgb[i];
    const double n = static_cast<double>(t.rgb.size() / 3);
    return std::array<double, 3>{m[0] / n, m[1] / n, m[2] / n};
  };
  const auto g = mean(green.textures[1]);
  CHECK(g[1] > g[2] + 20.0);  // green: the vegetation index 2 (G - B) reads it
  spec.world.ground_cover = render::GroundCover::Snow;
  const render::Scene snow = render::buildAirportScene(spec);
  for (int t : {0, 1}) {
    const auto s = mean(snow.textures[static_cast<std::size_t>(t)]);
    CHECK(s[0] > 200.0);
    CHECK(s[2] >= s[1]);  // no vegetation index left
  }
  spec.world.ground_cover = render::GroundCover::Dry;
  const auto d = mean(render::buildAirportScene(spec).textures[1]);
  CHECK(d[0] > d[1]);  // straw: red above green
  // No shoulders or pads by default; with them, one more pavement surface.
  auto named = [](const render::Scene& s) {
    return std::count_if(s.surfaces.begin(), s.surfaces.end(),
                         [](const render::Surface& x) { return x.name == "shoulders and blast pads"; });
  };
  CHECK(named(green) == 0);
  spec.world.blast_pad_m = 120.0;
  spec.world.shoulder_m = 7.5;
  CHECK(named(render::buildAirportScene(spec)) == 1);
}
