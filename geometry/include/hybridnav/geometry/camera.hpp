#pragma once
/// \file
/// Camera model shared by the renderer, the detector and the video measurement
/// model: pinhole intrinsics with optional radial distortion, and the mount of
/// the camera on the aircraft body.
///
/// Frames (letters as in rotation.hpp):
///   c camera: z along the optical axis (out of the lens), x to the right of
///     the image, y down the image. Right-handed.
///   s sensor mount: x along the optical axis, y right, z down; the boresight
///     angles roll/pitch/yaw give C_s2b with the same z-y-x convention as the
///     body attitude (eulerToDcmBodyToLevel), so a camera "looking forward and
///     5 deg down" has pitch = -5 deg.
///
/// Pixel convention: u to the right, v down, and the CENTRE of pixel (0, 0) is
/// at (u, v) = (0, 0) (the OpenCV convention); pixel (i, j) covers
/// [i - 0.5, i + 0.5) x [j - 0.5, j + 0.5), so the image spans
/// [-0.5, width - 0.5) x [-0.5, height - 0.5). An exactly centred principal
/// point is therefore cx = (width - 1) / 2.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>

#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::geometry {

/// Pinhole intrinsics with the two-coefficient radial model
///   x_d = x (1 + k1 r^2 + k2 r^4), r^2 = x^2 + y^2, (x, y) = (X/Z, Y/Z),
/// applied in normalised coordinates before the focal lengths (Brown-Conrady
/// radial terms, as OpenCV's k1, k2).
struct CameraIntrinsics {
  /// Largest image side, px (as vision::kMaxImageSide_px for image files).
  static constexpr int kMaxSide_px = 8192;
  int width = 1280;    ///< pixels
  int height = 1024;   ///< pixels
  double fx = 1545.0;  ///< focal length along u, pixels
  double fy = 1545.0;  ///< focal length along v, pixels
  double cx = 639.5;   ///< principal point, pixels (pixel-centre convention above)
  double cy = 511.5;
  double k1 = 0.0;  ///< radial distortion, dimensionless
  double k2 = 0.0;

  bool hasDistortion() const { return k1 != 0.0 || k2 != 0.0; }

  /// Horizontal and vertical full field of view through the principal point (rad).
  double horizontalFov_rad() const { return std::atan((cx + 0.5) / fx) + std::atan((width - 0.5 - cx) / fx); }
  double verticalFov_rad() const { return std::atan((cy + 0.5) / fy) + std::atan((height - 0.5 - cy) / fy); }

  /// Throws std::invalid_argument naming the offending field and the accepted range.
  void validate() const {
    auto fail = [](const std::string& field, double value, const std::string& accepted) {
      throw std::invalid_argument("camera intrinsics: " + field + " = " + std::to_string(value) +
                                  " is invalid (accepted: " + accepted + ")");
    };
    // 8192 px at most: a frame then takes 200 MB and its working images in the
    // renderer and the detector a few GB.
    if (width < 16 || width > kMaxSide_px) fail("width", width, "integer in [16, 8192] px");
    if (height < 16 || height > kMaxSide_px) fail("height", height, "integer in [16, 8192] px");
    // Focal lengths: between a 170 deg and a 0.01 deg field of view.
    const double f_min = 0.5 * std::max(width, height) / std::tan(85.0 * kDegToRad);
    char focal_range[64];
    std::snprintf(focal_range, sizeof focal_range, "[%.1f, 1e7) px", f_min);
    if (!(fx >= f_min && fx < 1e7)) fail("fx", fx, focal_range);
    if (!(fy >= f_min && fy < 1e7)) fail("fy", fy, focal_range);
    if (!(fx / fy > 0.2 && fx / fy < 5.0)) fail("fx/fy", fx / fy, "(0.2, 5)");
    if (!(cx >= -0.5 && cx <= width - 0.5)) fail("cx", cx, "[-0.5, width - 0.5] px");
    if (!(cy >= -0.5 && cy <= height - 0.5)) fail("cy", cy, "[-0.5, height - 0.5] px");
    if (!(std::abs(k1) < 10.0)) fail("k1", k1, "|k1| < 10");
    if (!(std::abs(k2) < 100.0)) fail("k2", k2, "|k2| < 100");
    // The radial map must stay monotonic over the image corners, otherwise
    // undistortion is ambiguous: d(r (1 + k1 r^2 + k2 r^4))/dr > 0.
    const double x_max = std::max(cx + 0.5, width - 0.5 - cx) / fx;
    const double y_max = std::max(cy + 0.5, height - 0.5 - cy) / fy;
    const double r2 = x_max * x_max + y_max * y_max;
    if (!(1.0 + 3.0 * k1 * r2 + 5.0 * k2 * r2 * r2 > 0.0))
      fail("k1", k1,
           std::string("a radial model monotonic out to the image corners (with k2 = ") + std::to_string(k2) + ")");
  }

  /// Applies the radial model to normalised coordinates (X/Z, Y/Z).
  Eigen::Vector2d distortNormalized(const Eigen::Vector2d& xy) const {
    const double r2 = xy.squaredNorm();
    return xy * (1.0 + k1 * r2 + k2 * r2 * r2);
  }

  /// Inverse of distortNormalized by Newton iterations on the radius (exact
  /// to ~1e-12 within the monotonic range checked by validate()).
  Eigen::Vector2d undistortNormalized(const Eigen::Vector2d& xy_d) const {
    if (!hasDistortion()) return xy_d;
    const double rd = xy_d.norm();
    if (rd == 0.0) return xy_d;
    double r = rd;
    for (int i = 0; i < 20; ++i) {
      const double r2 = r * r;
      const double f = r * (1.0 + k1 * r2 + k2 * r2 * r2) - rd;
      const double df = 1.0 + 3.0 * k1 * r2 + 5.0 * k2 * r2 * r2;
      const double step = f / df;
      r -= step;
      if (std::abs(step) < 1e-15) break;
    }
    return xy_d * (r / rd);
  }

  /// Pixel (u, v) of a point in the camera frame (m); std::nullopt when the
  /// point is not in front of the camera (z <= 0). The pixel may lie outside
  /// the image: see contains().
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_c) const {
    if (!(p_c.z() > 0.0)) return std::nullopt;
    const Eigen::Vector2d xy = distortNormalized(Eigen::Vector2d(p_c.x() / p_c.z(), p_c.y() / p_c.z()));
    return Eigen::Vector2d(fx * xy.x() + cx, fy * xy.y() + cy);
  }

  /// Pixel without distortion (the ideal pinhole).
  Eigen::Vector2d projectPinhole(const Eigen::Vector3d& p_c) const {
    return {fx * p_c.x() / p_c.z() + cx, fy * p_c.y() / p_c.z() + cy};
  }

  /// Undistorted pixel of a distorted (measured) pixel.
  Eigen::Vector2d undistortPixel(const Eigen::Vector2d& uv_d) const {
    const Eigen::Vector2d xy = undistortNormalized({(uv_d.x() - cx) / fx, (uv_d.y() - cy) / fy});
    return {fx * xy.x() + cx, fy * xy.y() + cy};
  }

  /// Unit direction in the camera frame of a (distorted, measured) pixel.
  Eigen::Vector3d ray(const Eigen::Vector2d& uv_d) const {
    const Eigen::Vector2d xy = undistortNormalized({(uv_d.x() - cx) / fx, (uv_d.y() - cy) / fy});
    return Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
  }

  /// Whether a pixel position lies on the image (pixel-centre convention).
  bool contains(const Eigen::Vector2d& uv) const {
    return uv.x() >= -0.5 && uv.x() < width - 0.5 && uv.y() >= -0.5 && uv.y() < height - 0.5;
  }
};

/// Mount of the camera on the body: lever arm and boresight angles.
struct CameraMount {
  Eigen::Vector3d lever_arm_b = Eigen::Vector3d::Zero();  ///< camera centre from the body origin, body frame, m
  double roll_rad = 0.0;                                  ///< boresight angles of the s frame w.r.t. the body (z-y-x)
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;

  /// Camera to sensor-mount frame (fixed axis permutation): c x,y,z = s y,z,x.
  static Eigen::Matrix3d C_c2s() {
    Eigen::Matrix3d m;
    m << 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0;
    return m;
  }
  /// Camera to body DCM: v_b = C_c2b * v_c.
  Eigen::Matrix3d C_c2b() const { return eulerToDcmBodyToLevel(roll_rad, pitch_rad, yaw_rad) * C_c2s(); }

  void validate() const {
    auto fail = [](const std::string& field, double value, const std::string& accepted) {
      throw std::invalid_argument("camera mount: " + field + " = " + std::to_string(value) +
                                  " is invalid (accepted: " + accepted + ")");
    };
    for (int i = 0; i < 3; ++i)
      if (!(std::abs(lever_arm_b[i]) <= 100.0))
        fail("lever_arm_b[" + std::to_string(i) + "]", lever_arm_b[i], "|x| <= 100 m");
    if (!(std::abs(roll_rad) <= M_PI)) fail("roll", roll_rad * kRadToDeg, "[-180, 180] deg");
    if (!(std::abs(pitch_rad) <= 0.5 * M_PI)) fail("pitch", pitch_rad * kRadToDeg, "[-90, 90] deg");
    if (!(std::abs(yaw_rad) <= M_PI)) fail("yaw", yaw_rad * kRadToDeg, "[-180, 180] deg");
  }
};

/// A camera: intrinsics and mount.
struct Camera {
  std::string name;
  CameraIntrinsics intrinsics;
  CameraMount mount;
  void validate() const {
    intrinsics.validate();
    mount.validate();
  }
};

/// Pose of the camera in a local frame l (any right-handed frame, for example
/// NED at the landing threshold): position of the optical centre and C_c2l.
struct CameraPose {
  Eigen::Vector3d position_l = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C_c2l = Eigen::Matrix3d::Identity();

  /// Camera pose from the body pose in l and the mount.
  static CameraPose fromBody(const Eigen::Vector3d& body_position_l, const Eigen::Matrix3d& C_b2l,
                             const CameraMount& mount) {
    return {body_position_l + C_b2l * mount.lever_arm_b, C_b2l * mount.C_c2b()};
  }
  /// A point of l in the camera frame.
  Eigen::Vector3d toCamera(const Eigen::Vector3d& p_l) const { return C_c2l.transpose() * (p_l - position_l); }
};

}  // namespace hybridnav::geometry
