#include "hybridnav/render/ground_truth.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace hybridnav::render {

std::vector<Landmark> thresholdCorners(const RunwaySpec& runway) {
  const Eigen::Vector3d half_right = runway.right() * (0.5 * runway.width_m);
  return {{"near_left", runway.threshold_l - half_right},
          {"near_right", runway.threshold_l + half_right},
          {"far_left", runway.end_l - half_right},
          {"far_right", runway.end_l + half_right}};
}

namespace {

/// Whether the segment origin -> origin + direction (parameter in (0, 1))
/// crosses the triangle a, b, c (Moller-Trumbore).
bool segmentHitsTriangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  const Eigen::Vector3d p = direction.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-12) return false;
  const Eigen::Vector3d t = origin - a;
  const double u = t.dot(p) / det;
  if (u < 0.0 || u > 1.0) return false;
  const Eigen::Vector3d q = t.cross(e1);
  const double v = direction.dot(q) / det;
  if (v < 0.0 || u + v > 1.0) return false;
  const double s = e2.dot(q) / det;
  return s > 1e-6 && s < 1.0 - 1e-6;
}

bool occludedBy(const Scene& scene, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector3d d = to - from;
  for (const auto& surface : scene.surfaces) {
    if (surface.layer != Layer::Objects) continue;
    for (const auto& t : surface.triangles)
      if (segmentHitsTriangle(from, d, surface.vertices_l[static_cast<std::size_t>(t[0])],
                              surface.vertices_l[static_cast<std::size_t>(t[1])],
                              surface.vertices_l[static_cast<std::size_t>(t[2])]))
        return true;
  }
  return false;
}

}  // namespace

std::vector<LandmarkProjection> projectLandmarks(const geometry::CameraIntrinsics& intrinsics,
                                                 const geometry::CameraPose& pose,
                                                 const std::vector<Landmark>& landmarks, const Scene* scene,
                                                 const Occluder& occluder) {
  std::vector<LandmarkProjection> out;
  out.reserve(landmarks.size());
  for (const auto& landmark : landmarks) {
    LandmarkProjection p;
    p.name = landmark.name;
    const Eigen::Vector3d p_c = pose.toCamera(landmark.point_l);
    p.range_m = p_c.norm();
    if (const auto uv = intrinsics.project(p_c)) {
      p.in_front = true;
      p.uv = *uv;
      // With distortion, a point far outside the field of view can fold back
      // into the image: require the undistorted ray inside the pinhole bounds too.
      const Eigen::Vector2d ideal = intrinsics.projectPinhole(p_c);
      const double margin = 0.5 * std::max(intrinsics.width, intrinsics.height);
      const bool plausible = std::abs(ideal.x() - intrinsics.cx) < intrinsics.width + margin &&
                             std::abs(ideal.y() - intrinsics.cy) < intrinsics.height + margin;
      p.in_image = plausible && intrinsics.contains(p.uv);
    }
    p.occluded = p.in_front && p.in_image &&
                 (occluder.hides(p.uv.x(), p.uv.y(), intrinsics.width, intrinsics.height) ||
                  (scene != nullptr && occludedBy(*scene, pose.position_l, landmark.point_l)));
    p.visible = p.in_front && p.in_image && !p.occluded;
    out.push_back(p);
  }
  return out;
}

}  // namespace hybridnav::render
