#pragma once
/// \file
/// Video angle measurements of known landmarks (runway corners) as filter
/// measurement models: the exact pinhole model through ECEF, and the
/// thesis' spherical-earth model (5.5.1.3, appendix D.3) for comparison.
///
/// Measurement (geometry/video_measurement.hpp): the camera angles
/// alpha = (atan(X_c / Z_c), atan(Y_c / Z_c)) of the landmark in the camera
/// frame c (x right, y down, z along the optical axis), undistorted, with
/// their covariance.
#include <Eigen/Core>
#include <string>

#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/ins.hpp"
#include "hybridnav/geometry/camera.hpp"

namespace hybridnav::fusion {

/// Block names of the video model's own states.
inline constexpr const char* kSurveyBlock = "video.survey";        ///< aerodrome data offset, NED m (3)
inline constexpr const char* kBoresightBlock = "video.boresight";  ///< camera misalignment, camera-frame rad (3)
/// Prefix of a landmark's measurement-error block ("video.bias.far_left"):
/// the slowly varying part of a detector's error, camera angles in rad (2).
inline constexpr const char* kMeasurementBiasPrefix = "video.bias.";

/// Position of a landmark in the camera frame (m) for a body state, exact
/// through ECEF: p_c = C_c2b^T (C_b2e^T (L_e - r_b_e) - l_b).
Eigen::Vector3d landmarkInCamera(const InsState& state, const geometry::CameraMount& mount,
                                 const Eigen::Vector3d& landmark_e);

/// The exact pinhole observation (thesis 4.1.8 without its simplifications):
///   h = (atan(p_x / p_z), atan(p_y / p_z)),
///   p_c = exp(-[b x]) C_c2b^T (C_b2e^T (L_e + C_n2e,ref s - r_b_e) - l_b)
/// at the estimate nav "-" x, with the survey offset s and the boresight b
/// when their blocks are in the layout. Jacobian through the error
/// definitions of error_state.hpp: with q_b = C_b2e^T (L_e - r_b_e) - l_b and
/// d_b = q_b + l_b, a change of the error state moves the estimated body by
///   dr_w = -[e_z x] D^-1 dtheta + e_z dh   (position angles and height)
/// and turns it by -(dtheta + dphi) in w (C_b2e,t = C_w2e,nav exp(-[dtheta x])
/// exp(-[dphi x]) C_b2w,nav), so
///   dq_b = -C_b2w^T dr_w - [d_b x] C_b2w^T (dtheta + dphi),
///   dp_c = C_c2b^T dq_b + C_c2b^T C_b2e^T C_n2e,ref ds + [p_c x] db.
/// The position angles thus enter twice: as a translation and as the tilt of
/// the local vertical the attitude is measured from. The thesis' D.17-D.22
/// keep the first only. With the landmark's measurement-error block b_m in
/// the layout, h + M b_m (d h / d b_m = M, `bias_map`): a detector's error
/// correlated from frame to frame, which a white R would average away.
struct VideoAngleModel {
  Eigen::Vector3d landmark_e = Eigen::Vector3d::Zero();  ///< landmark position of the aerodrome data, ECEF m
  geometry::CameraMount mount;                           ///< lever arm and boresight of the camera on the body
  Eigen::Vector2d alpha_rad = Eigen::Vector2d::Zero();   ///< measured camera angles
  Eigen::Matrix2d cov_rad2 = Eigen::Matrix2d::Identity();
  Eigen::Matrix3d survey_C_n2e = Eigen::Matrix3d::Identity();  ///< NED frame of the survey offset's components
  std::string bias_block;  ///< the measurement-error block of this landmark; empty or absent: none
  /// d alpha / d b_m: how the block's two states move the measured angles
  /// (the identity for states in angles; fusion::landmarkMeasurement puts
  /// them along and across the corner's runway edge, in units of their scale).
  Eigen::Matrix2d bias_map = Eigen::Matrix2d::Identity();

  Eigen::VectorXd predict(const InsState& nav, const Eigen::VectorXd& x, const StateLayout& layout) const;
  Linearization linearize(const InsState& nav, const Eigen::VectorXd& x, const StateLayout& layout) const;
};

/// The thesis' observation function (5.5.1.3, eqs. 5.47-5.98) as printed:
/// a spherical earth of radius R_E, the great-circle angle
/// GCA = acos(cos(dlat) cos(dlon)) (eq. 5.70), the bearing tan(alpha_N) =
/// sin(dlon / 2) / sin(dlat / 2) (eq. 5.82), pitch and heading taken as the
/// sensor's, then the roll as an image rotation (eq. 5.93). The measurement
/// is the pair (tan alpha_X, tan alpha_Y) of thesis 4.1.8.3: alpha_X down the
/// image, alpha_Y to the right, i.e. (Y_c / Z_c, X_c / Z_c) of camera.hpp.
///
/// Where it departs from the geometry (measured on lfbo_approach in the
/// report): eqs. 5.70 and 5.82 leave out the cos(lat) of a longitude
/// difference (at LFBO, 43.6 deg N, an east-west offset counts 1.38 times),
/// eq. 5.91 rotates the image the opposite way to a right-wing-down roll,
/// and the camera sits at the body's origin along its axes (here: the
/// camera's position and its sensor frame's Euler angles, which reduce to
/// the thesis' for a camera along the body axes).
///
/// Jacobian (ThesisJacobian): the partials of this function in (lat, lon, h,
/// roll, pitch, yaw) (thesis D.23-D.38, derived again from the function),
/// chained to the error state exactly (position as in thesis eq. 5.15;
/// attitude through the Euler-angle rates of a rotation in NED and the
/// meridian convergence of the position error); or with the attitude chained
/// as thesis D.40 assumes, d(roll, pitch, yaw) / d(phi_x, phi_y, phi_z) = I,
/// which holds only with the wander frame, the heading and the pitch all at
/// zero; or that and the partials of f_X as D.25 and D.26 print them, whose
/// signs are the opposite of the derivatives of eq. 5.51.
enum class ThesisJacobian { Exact, D40, Printed };

struct ThesisVideoModel {
  earth::Geodetic landmark;                         ///< rad, rad, m
  geometry::CameraMount mount;
  double earth_radius_m = 6371000.0;                ///< R_E of the sphere
  Eigen::Vector2d tan_alpha = Eigen::Vector2d::Zero();  ///< measured (tan alpha_X, tan alpha_Y)
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();    ///< of the tangents
  ThesisJacobian jacobian = ThesisJacobian::D40;

  /// The thesis' function of the sensor's position (lat, lon, h; rad, m) and
  /// Euler angles (roll, pitch, yaw of its x-forward frame w.r.t. NED, rad),
  /// and its partials (with D.25 and D.26's printed signs if `printed`).
  Eigen::Vector2d function(const earth::Geodetic& sensor, const Eigen::Vector3d& euler_rad,
                           Eigen::Matrix<double, 2, 6>* partials = nullptr, bool printed = false) const;
  Eigen::VectorXd predict(const InsState& nav, const Eigen::VectorXd& x, const StateLayout& layout) const;
  Linearization linearize(const InsState& nav, const Eigen::VectorXd& x, const StateLayout& layout) const;
};

/// Geodetic position and NED Euler angles of the camera's sensor frame
/// (x along the optical axis, y right, z down: camera.hpp's s frame).
struct SensorPose {
  earth::Geodetic position;
  Eigen::Vector3d euler_rad = Eigen::Vector3d::Zero();
};
SensorPose cameraSensorPose(const InsState& state, const geometry::CameraMount& mount);

}  // namespace hybridnav::fusion
