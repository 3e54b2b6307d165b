#pragma once
/// \file
/// The video measurement that vision hands to fusion: the two camera angles of
/// one runway corner, with their covariance.
///
/// Convention (thesis 4.2, eqs. 4.7 and 4.8; 5.87 and 5.88): with (x, y) the
/// undistorted normalised image coordinates of the corner (x = X_c / Z_c to
/// the right, y = Y_c / Z_c down, camera frame of camera.hpp),
///   tan(alpha_u) = x = (u - cx) / fx,   tan(alpha_v) = y = (v - cy) / fy,
/// i.e. each tangent is the metric image coordinate over the focal length.
/// The pixel covariance is carried through the undistortion and the arctangent
/// to first order (the Jacobian of the whole chain).
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <string>

#include "hybridnav/geometry/camera.hpp"

namespace hybridnav::geometry {

/// The four threshold corners of the landing runway, named as in the
/// renderer's groundtruth.csv (left and right as seen on approach).
enum class RunwayCorner { NearLeft = 0, NearRight = 1, FarLeft = 2, FarRight = 3 };
inline constexpr int kRunwayCornerCount = 4;

inline const char* cornerName(RunwayCorner c) {
  switch (c) {
    case RunwayCorner::NearLeft: return "near_left";
    case RunwayCorner::NearRight: return "near_right";
    case RunwayCorner::FarLeft: return "far_left";
    case RunwayCorner::FarRight: return "far_right";
  }
  return "unknown";
}

/// Corner of a name ("near_left" ...); false when the name is not a corner.
inline bool parseCornerName(const std::string& name, RunwayCorner& out) {
  for (int i = 0; i < kRunwayCornerCount; ++i)
    if (name == cornerName(static_cast<RunwayCorner>(i))) {
      out = static_cast<RunwayCorner>(i);
      return true;
    }
  return false;
}

struct VideoAngleMeasurement {
  double t_s = 0.0;  ///< seconds since scenario start
  RunwayCorner corner = RunwayCorner::NearLeft;
  double alpha_u_rad = 0.0;  ///< atan of the normalised x (to the right)
  double alpha_v_rad = 0.0;  ///< atan of the normalised y (down)
  Eigen::Matrix2d cov_rad2 = Eigen::Matrix2d::Identity();
  double confidence = 1.0;  ///< detector confidence in [0, 1]
};

/// Camera angles of an undistorted normalised point (x, y).
inline Eigen::Vector2d normalizedToAngles(const Eigen::Vector2d& xy) { return {std::atan(xy.x()), std::atan(xy.y())}; }

/// Camera angles of a measured (distorted) pixel and the Jacobian
/// d(alpha_u, alpha_v) / d(u, v) of the whole chain (undistortion included).
inline Eigen::Vector2d pixelToAngles(const CameraIntrinsics& k, const Eigen::Vector2d& uv_d,
                                     Eigen::Matrix2d* jacobian = nullptr) {
  const Eigen::Vector2d xy_d((uv_d.x() - k.cx) / k.fx, (uv_d.y() - k.cy) / k.fy);
  const Eigen::Vector2d xy = k.undistortNormalized(xy_d);
  if (jacobian) {
    // d xy / d xy_d is the inverse of the distortion Jacobian at xy:
    // xy_d = xy (1 + k1 r^2 + k2 r^4)  =>  J_dist = s I + xy (ds/dr^2) 2 xy^T.
    const double r2 = xy.squaredNorm();
    const double s = 1.0 + k.k1 * r2 + k.k2 * r2 * r2;
    const double ds_dr2 = k.k1 + 2.0 * k.k2 * r2;
    const Eigen::Matrix2d J_dist = s * Eigen::Matrix2d::Identity() + 2.0 * ds_dr2 * xy * xy.transpose();
    const Eigen::Matrix2d J_pix = Eigen::Vector2d(1.0 / k.fx, 1.0 / k.fy).asDiagonal();
    const Eigen::Vector2d datan(1.0 / (1.0 + xy.x() * xy.x()), 1.0 / (1.0 + xy.y() * xy.y()));
    *jacobian = datan.asDiagonal() * J_dist.inverse() * J_pix;
  }
  return normalizedToAngles(xy);
}

/// Distorted pixel of camera angles (the inverse of pixelToAngles).
inline Eigen::Vector2d anglesToPixel(const CameraIntrinsics& k, const Eigen::Vector2d& alpha) {
  const Eigen::Vector2d xy_d = k.distortNormalized({std::tan(alpha.x()), std::tan(alpha.y())});
  return {k.fx * xy_d.x() + k.cx, k.fy * xy_d.y() + k.cy};
}

/// The measurement of a pixel detection with covariance cov_px2 (px^2).
inline VideoAngleMeasurement pixelMeasurement(const CameraIntrinsics& k, double t_s, RunwayCorner corner,
                                              const Eigen::Vector2d& uv_d, const Eigen::Matrix2d& cov_px2,
                                              double confidence = 1.0) {
  VideoAngleMeasurement m;
  m.t_s = t_s;
  m.corner = corner;
  Eigen::Matrix2d J;
  const Eigen::Vector2d a = pixelToAngles(k, uv_d, &J);
  m.alpha_u_rad = a.x();
  m.alpha_v_rad = a.y();
  m.cov_rad2 = J * cov_px2 * J.transpose();
  m.confidence = confidence;
  return m;
}

}  // namespace hybridnav::geometry
