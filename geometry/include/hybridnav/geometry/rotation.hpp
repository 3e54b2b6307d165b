#pragma once
/// \file
/// Rotation helpers shared by every area.
///
/// Frame letters (defined once for the whole project):
///   i inertial, e ECEF (WGS84), n local NED, w wander azimuth (z down, x at the
///   wander angle from north towards east), b body (x forward, y right, z down),
///   c camera, r runway.
/// A direction cosine matrix `C_a2b` maps coordinates in frame a to frame b:
///   v_b = C_a2b * v_a.
/// Euler angles are the aerospace z-y-x sequence (yaw, pitch, roll) of the body
/// with respect to the local level frame, in radians.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace hybridnav::geometry {

/// Skew-symmetric matrix with skew(a) * b == a.cross(b).
inline Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

/// Rotation matrix of the rotation vector `phi` (rad): exp(skew(phi)).
/// Uses series expansions below 1e-4 rad so that it is exact to double
/// precision for the tiny increments of an INS step.
inline Eigen::Matrix3d rotationVectorToMatrix(const Eigen::Vector3d& phi) {
  const double angle2 = phi.squaredNorm();
  double a = 0.0;
  double b = 0.0;
  if (angle2 < 1e-8) {
    a = 1.0 - angle2 / 6.0 + angle2 * angle2 / 120.0;
    b = 0.5 - angle2 / 24.0 + angle2 * angle2 / 720.0;
  } else {
    const double angle = std::sqrt(angle2);
    a = std::sin(angle) / angle;
    b = (1.0 - std::cos(angle)) / angle2;
  }
  const Eigen::Matrix3d k = skew(phi);
  return Eigen::Matrix3d::Identity() + a * k + b * k * k;
}

/// Left Jacobian of SO(3) at the rotation vector `phi` (rad): exp([(phi + d) x])
/// = exp([(J_l(phi) d) x]) exp([phi x]) to first order in d (Barfoot 2017,
/// State Estimation for Robotics, 7.1.5). Series below 1e-4 rad.
inline Eigen::Matrix3d leftJacobian(const Eigen::Vector3d& phi) {
  const double angle2 = phi.squaredNorm();
  double a = 0.0;
  double b = 0.0;
  if (angle2 < 1e-8) {
    a = 0.5 - angle2 / 24.0;
    b = 1.0 / 6.0 - angle2 / 120.0;
  } else {
    const double angle = std::sqrt(angle2);
    a = (1.0 - std::cos(angle)) / angle2;
    b = (angle - std::sin(angle)) / (angle2 * angle);
  }
  const Eigen::Matrix3d k = skew(phi);
  return Eigen::Matrix3d::Identity() + a * k + b * k * k;
}

/// Unit quaternion of the rotation vector `phi` (rad).
inline Eigen::Quaterniond rotationVectorToQuaternion(const Eigen::Vector3d& phi) {
  const double angle2 = phi.squaredNorm();
  double s = 0.0;
  double c = 0.0;
  if (angle2 < 1e-8) {
    s = 0.5 - angle2 / 48.0 + angle2 * angle2 / 3840.0;
    c = 1.0 - angle2 / 8.0 + angle2 * angle2 / 384.0;
  } else {
    const double angle = std::sqrt(angle2);
    s = std::sin(0.5 * angle) / angle;
    c = std::cos(0.5 * angle);
  }
  return Eigen::Quaterniond(c, s * phi.x(), s * phi.y(), s * phi.z());
}

/// Rotation vector (rad) of a unit quaternion, angle in [0, pi].
inline Eigen::Vector3d quaternionToRotationVector(Eigen::Quaterniond q) {
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double sin_half = v.norm();
  if (sin_half < 1e-12) return 2.0 * v;
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return v * (angle / sin_half);
}

/// Local level (n or w) to body DCM transpose: C_b2l from roll, pitch, yaw (rad).
inline Eigen::Matrix3d eulerToDcmBodyToLevel(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d c;
  c << cp * cy, -cr * sy + sr * sp * cy, sr * sy + cr * sp * cy,
       cp * sy, cr * cy + sr * sp * sy, -sr * cy + cr * sp * sy,
       -sp, sr * cp, cr * cp;
  return c;
}

/// Roll, pitch, yaw (rad) of a body-to-level DCM; yaw in (-pi, pi].
inline Eigen::Vector3d dcmBodyToLevelToEuler(const Eigen::Matrix3d& C_b2l) {
  const double pitch = std::asin(std::clamp(-C_b2l(2, 0), -1.0, 1.0));
  const double roll = std::atan2(C_b2l(2, 1), C_b2l(2, 2));
  const double yaw = std::atan2(C_b2l(1, 0), C_b2l(0, 0));
  return {roll, pitch, yaw};
}

/// Rotation about the z axis (down for n and w) by `angle` (rad):
/// Rz(a) = C_w2n for a wander frame whose x axis is `a` from north towards east.
inline Eigen::Matrix3d rotationZ(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Eigen::Matrix3d m;
  m << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return m;
}

/// Wraps an angle (rad) into (-pi, pi].
inline double wrapPi(double angle) {
  angle = std::remainder(angle, 2.0 * M_PI);
  return angle <= -M_PI ? angle + 2.0 * M_PI : angle;
}

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kRadToDeg = 180.0 / M_PI;

}  // namespace hybridnav::geometry
