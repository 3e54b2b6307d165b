#pragma once
/// \file
/// Exact image positions of named landmarks (the runway threshold corners and
/// any other point of the asset), from the same camera model and pose the
/// renderer uses.
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "hybridnav/geometry/camera.hpp"
#include "hybridnav/render/conditions.hpp"
#include "hybridnav/render/scene.hpp"

namespace hybridnav::render {

struct Landmark {
  std::string name;
  Eigen::Vector3d point_l = Eigen::Vector3d::Zero();
};

/// The four threshold corners of a runway: near_left, near_right (the landing
/// threshold), far_left, far_right (the opposite threshold), left and right as
/// seen on approach.
std::vector<Landmark> thresholdCorners(const RunwaySpec& runway);

struct LandmarkProjection {
  std::string name;
  Eigen::Vector2d uv = Eigen::Vector2d::Constant(std::nan(""));  ///< pixels (pixel-centre convention), with distortion
  bool in_front = false;                                         ///< in front of the camera (z_c > 0)
  bool in_image = false;                                         ///< projects inside the image
  bool occluded = false;  ///< hidden by an object (a building) of the scene, if one was given, or by the occluder
  bool visible = false;   ///< in front, in the image and not occluded
  double range_m = 0.0;   ///< distance from the optical centre
};

/// Projects the landmarks. With `scene`, a landmark is occluded when the
/// segment from the optical centre to it crosses a triangle of the Objects
/// layer (ground layers lie under the landmarks and hide nothing); it is
/// also occluded where the cockpit `occluder` (conditions.hpp) hides its
/// image position.
std::vector<LandmarkProjection> projectLandmarks(const geometry::CameraIntrinsics& intrinsics,
                                                 const geometry::CameraPose& pose,
                                                 const std::vector<Landmark>& landmarks, const Scene* scene = nullptr,
                                                 const Occluder& occluder = {});

}  // namespace hybridnav::render
