#include "hybridnav/fusion/video_model.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "hybridnav/fusion/error_state.hpp"
#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::fusion {

using geometry::skew;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void requireFixedSize(const Eigen::VectorXd& x, const char* who) {
  if (x.size() < idx::kFixedSize) throw std::invalid_argument(std::string(who) + ": error state too short");
}

/// The 3 x 2 map from the position angles to the estimated body's
/// displacement in w: dr_w = -[e_z x] D^-1 dtheta (error_state.hpp).
Eigen::Matrix<double, 3, 2> positionAngleDisplacement_w(const InsState& estimate) {
  const Eigen::Matrix2d Dinv = curvature_w(estimate.C_w2e, estimate.h_m).inverse();
  Eigen::Matrix<double, 3, 2> M = Eigen::Matrix<double, 3, 2>::Zero();
  M.row(0) = Dinv.row(1);
  M.row(1) = -Dinv.row(0);
  return M;
}

/// d(alpha_u, alpha_v) / d p_c of alpha = (atan(x/z), atan(y/z)).
Eigen::Matrix<double, 2, 3> anglesWrtCamera(const Eigen::Vector3d& p) {
  const double x = p.x() / p.z(), y = p.y() / p.z();
  Eigen::Matrix<double, 2, 3> J;
  J << 1.0 / p.z(), 0.0, -x / p.z(), 0.0, 1.0 / p.z(), -y / p.z();
  J.row(0) /= 1.0 + x * x;
  J.row(1) /= 1.0 + y * y;
  return J;
}

struct VideoGeometry {
  InsState estimate;
  Eigen::Vector3d d_b;     // body origin to landmark, body axes
  Eigen::Vector3d p_c;     // landmark in the (misaligned) camera frame
  Eigen::Matrix3d C_b2e;
  Eigen::Matrix3d R_bore;  // exp(-[b x])
  std::optional<Slice> survey, boresight, bias;
  Eigen::Vector2d bias_rad = Eigen::Vector2d::Zero();  // M b_m: the block's move of the angles
};

VideoGeometry videoGeometry(const VideoAngleModel& m, const InsState& nav, const Eigen::VectorXd& x,
                            const StateLayout& layout) {
  requireFixedSize(x, "VideoAngleModel");
  VideoGeometry g;
  g.estimate = removeError(nav, x);
  g.survey = layout.block(kSurveyBlock);
  g.boresight = layout.block(kBoresightBlock);
  if (!m.bias_block.empty()) g.bias = layout.block(m.bias_block);
  if (g.bias) g.bias_rad = m.bias_map * Eigen::Vector2d(seg(x, *g.bias));
  Eigen::Vector3d landmark_e = m.landmark_e;
  if (g.survey) landmark_e += m.survey_C_n2e * seg(x, *g.survey);
  g.C_b2e = g.estimate.C_w2e * g.estimate.q_b2w.toRotationMatrix();
  g.d_b = g.C_b2e.transpose() * (landmark_e - earth::geodeticToEcef(g.estimate.position()));
  g.R_bore = g.boresight ? geometry::rotationVectorToMatrix(-Eigen::Vector3d(seg(x, *g.boresight)))
                         : Eigen::Matrix3d::Identity();
  g.p_c = g.R_bore * m.mount.C_c2b().transpose() * (g.d_b - m.mount.lever_arm_b);
  return g;
}

Eigen::Vector2d anglesOf(const Eigen::Vector3d& p_c) {
  if (!(p_c.z() > 0.0)) return {kNaN, kNaN};
  return {std::atan(p_c.x() / p_c.z()), std::atan(p_c.y() / p_c.z())};
}

}  // namespace

Eigen::Vector3d landmarkInCamera(const InsState& state, const geometry::CameraMount& mount,
                                 const Eigen::Vector3d& landmark_e) {
  const Eigen::Matrix3d C_b2e = state.C_w2e * state.q_b2w.toRotationMatrix();
  const Eigen::Vector3d q_b = C_b2e.transpose() * (landmark_e - earth::geodeticToEcef(state.position())) -
                              mount.lever_arm_b;
  return mount.C_c2b().transpose() * q_b;
}

Eigen::VectorXd VideoAngleModel::predict(const InsState& nav, const Eigen::VectorXd& x,
                                         const StateLayout& layout) const {
  const VideoGeometry g = videoGeometry(*this, nav, x, layout);
  return anglesOf(g.p_c) + g.bias_rad;
}

Linearization VideoAngleModel::linearize(const InsState& nav, const Eigen::VectorXd& x,
                                         const StateLayout& layout) const {
  const VideoGeometry g = videoGeometry(*this, nav, x, layout);
  Linearization lin;
  lin.residual = alpha_rad - anglesOf(g.p_c) - g.bias_rad;
  lin.R = cov_rad2;
  lin.columns = {idx::kPosAngle.start, idx::kPosAngle.start + 1, idx::kH};
  appendColumns(lin.columns, idx::kAtt);
  if (g.survey) appendColumns(lin.columns, *g.survey);
  if (g.boresight) appendColumns(lin.columns, *g.boresight);
  if (g.bias) appendColumns(lin.columns, *g.bias);
  lin.H = Eigen::MatrixXd::Zero(2, static_cast<Eigen::Index>(lin.columns.size()));
  if (!(g.p_c.z() > 0.0)) {  // behind the camera: an invalid measurement, which the update refuses
    lin.residual.setConstant(kNaN);
    return lin;
  }
  const Eigen::Matrix3d C_b2w = g.estimate.q_b2w.toRotationMatrix();
  const Eigen::Matrix3d C_w2b = C_b2w.transpose();
  const Eigen::Matrix<double, 2, 3> J_alpha_q = anglesWrtCamera(g.p_c) * g.R_bore * mount.C_c2b().transpose();
  // dq_b / d(dtheta, dh, dphi): translation of the body, and its rotation by
  // -(J_l(theta) dtheta + J_l(-phi) dphi) in w (the left Jacobians make it
  // exact at any error size, for the open loop).
  const Eigen::Matrix3d turn = -skew(g.d_b) * C_w2b;
  const Eigen::Vector3d theta(x[idx::kPosAngle.start], x[idx::kPosAngle.start + 1], 0.0);
  Eigen::Matrix<double, 3, 6> J_q_x;
  J_q_x.leftCols<2>() = -C_w2b * positionAngleDisplacement_w(g.estimate) +
                        (turn * geometry::leftJacobian(theta)).leftCols<2>();
  J_q_x.col(2) = -C_w2b.col(2);
  J_q_x.rightCols<3>() = turn * geometry::leftJacobian(-Eigen::Vector3d(seg(x, idx::kAtt)));
  lin.H.leftCols<6>() = J_alpha_q * J_q_x;
  Eigen::Index column = 6;
  if (g.survey) {
    lin.H.block(0, column, 2, 3) = J_alpha_q * g.C_b2e.transpose() * survey_C_n2e;
    column += 3;
  }
  if (g.boresight) {
    lin.H.block(0, column, 2, 3) =
        anglesWrtCamera(g.p_c) * skew(g.p_c) * geometry::leftJacobian(-Eigen::Vector3d(seg(x, *g.boresight)));
    column += 3;
  }
  if (g.bias) lin.H.block(0, column, 2, 2) = bias_map;
  return lin;
}

SensorPose cameraSensorPose(const InsState& state, const geometry::CameraMount& mount) {
  const Eigen::Matrix3d C_b2e = state.C_w2e * state.q_b2w.toRotationMatrix();
  SensorPose pose;
  pose.position = earth::ecefToGeodetic(earth::geodeticToEcef(state.position()) + C_b2e * mount.lever_arm_b);
  const Eigen::Matrix3d C_s2b = geometry::eulerToDcmBodyToLevel(mount.roll_rad, mount.pitch_rad, mount.yaw_rad);
  pose.euler_rad = geometry::dcmBodyToLevelToEuler(state.C_b2n() * C_s2b);
  return pose;
}

Eigen::Vector2d ThesisVideoModel::function(const earth::Geodetic& sensor, const Eigen::Vector3d& euler_rad,
                                           Eigen::Matrix<double, 2, 6>* partials, bool printed) const {
  // Thesis eqs. 5.52-5.98, with its symbols: lambda latitude, phi longitude,
  // h_B the sensor's height, (varphi, theta, psi) roll, pitch, yaw.
  const double d_lat = sensor.lat_rad - landmark.lat_rad;
  const double d_lon = sensor.lon_rad - landmark.lon_rad;
  const double R_T = earth_radius_m + landmark.h_m;  // eq. 5.53
  const double R_A = earth_radius_m + sensor.h_m;    // eq. 5.52
  const double c = std::cos(d_lat) * std::cos(d_lon);  // cos(GCA), eq. 5.68
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));  // sin(GCA), eq. 5.69
  const double den = R_A - R_T * c;
  const double g_x = R_T * s / den;  // tan(alpha_D), eqs. 5.58, 5.60
  const double t_theta = std::tan(euler_rad[1]);
  const double f_x = (1.0 + g_x * t_theta) / (g_x - t_theta);  // tan(alpha'_X), eqs. 5.49, 5.51
  const double half_lat = 0.5 * d_lat, half_lon = 0.5 * d_lon;
  const double g_y = std::sin(half_lon) / std::sin(half_lat);  // tan(alpha_N), eqs. 5.82, 5.84
  const double t_psi = std::tan(euler_rad[2]);
  const double f_y = (g_y - t_psi) / (1.0 + g_y * t_psi);  // tan(alpha'_Y), eqs. 5.77, 5.79
  const double cr = std::cos(euler_rad[0]), sr = std::sin(euler_rad[0]);
  const Eigen::Vector2d out(f_x * cr + f_y * sr, -f_x * sr + f_y * cr);  // eqs. 5.93-5.95
  if (partials) {
    // Partials of the function above (the thesis' D.23-D.38, derived again:
    // D.25 and D.26 print the opposite signs of the derivatives of eq. 5.51).
    const double ds_dc = s > 0.0 ? -c / s : 0.0;
    const double dgx_dc = R_T * (ds_dc * den + s * R_T) / (den * den);
    const double dgx_dh = -R_T * s / (den * den);
    const Eigen::RowVector2d dc_dll(-std::sin(d_lat) * std::cos(d_lon), -std::cos(d_lat) * std::sin(d_lon));
    const double q = g_x - t_theta;
    const double sign = printed ? -1.0 : 1.0;  // D.25 and D.26 as printed
    const double dfx_dgx = -sign * (1.0 + t_theta * t_theta) / (q * q);
    const double dfx_dtheta = sign * (1.0 + g_x * g_x) / (q * q) * (1.0 + t_theta * t_theta);
    const double r = 1.0 + g_y * t_psi;
    const double dfy_dgy = (1.0 + t_psi * t_psi) / (r * r);
    const double dfy_dpsi = -(1.0 + g_y * g_y) / (r * r) * (1.0 + t_psi * t_psi);
    const double sin_half_lat = std::sin(half_lat);
    const Eigen::RowVector2d dgy_dll(-std::sin(half_lon) * std::cos(half_lat) / (2.0 * sin_half_lat * sin_half_lat),
                                     std::cos(half_lon) / (2.0 * sin_half_lat));
    Eigen::Matrix<double, 2, 6> J_f = Eigen::Matrix<double, 2, 6>::Zero();  // rows f_x, f_y
    J_f.block<1, 2>(0, 0) = dfx_dgx * dgx_dc * dc_dll;
    J_f(0, 2) = dfx_dgx * dgx_dh;
    J_f(0, 4) = dfx_dtheta;
    J_f.block<1, 2>(1, 0) = dfy_dgy * dgy_dll;
    J_f(1, 5) = dfy_dpsi;
    Eigen::Matrix2d R_roll;
    R_roll << cr, sr, -sr, cr;
    *partials = R_roll * J_f;
    partials->col(3) << -f_x * sr + f_y * cr, -f_x * cr - f_y * sr;  // eq. D.24
  }
  return out;
}

Eigen::VectorXd ThesisVideoModel::predict(const InsState& nav, const Eigen::VectorXd& x,
                                          const StateLayout& /*layout*/) const {
  requireFixedSize(x, "ThesisVideoModel");
  const SensorPose pose = cameraSensorPose(removeError(nav, x), mount);
  return function(pose.position, pose.euler_rad);
}

Linearization ThesisVideoModel::linearize(const InsState& nav, const Eigen::VectorXd& x,
                                          const StateLayout& /*layout*/) const {
  requireFixedSize(x, "ThesisVideoModel");
  const InsState estimate = removeError(nav, x);
  const SensorPose pose = cameraSensorPose(estimate, mount);
  Eigen::Matrix<double, 2, 6> J_pose;
  const Eigen::Vector2d h = function(pose.position, pose.euler_rad, &J_pose, jacobian == ThesisJacobian::Printed);
  Linearization lin;
  lin.residual = tan_alpha - h;
  lin.R = cov;
  lin.columns = {idx::kPosAngle.start, idx::kPosAngle.start + 1, idx::kH};
  appendColumns(lin.columns, idx::kAtt);
  // d(lat, lon, h) / d(dtheta, dh): the displacement of the estimate in w,
  // to NED, over the radii of curvature (thesis eq. 5.15 in metres).
  const double lat = pose.position.lat_rad;
  const double rm = earth::meridianRadius(lat) + pose.position.h_m;
  const double rn = earth::transverseRadius(lat) + pose.position.h_m;
  const Eigen::Matrix3d C_w2n = geometry::rotationZ(estimate.wanderAngle_rad());
  Eigen::Matrix3d dr_n;  // columns: dtheta_x, dtheta_y, dh
  dr_n.leftCols<2>() = C_w2n * positionAngleDisplacement_w(estimate);
  dr_n.col(2) = C_w2n.col(2);
  Eigen::Matrix3d J_geo;
  J_geo.row(0) = dr_n.row(0) / rm;
  J_geo.row(1) = dr_n.row(1) / (rn * std::cos(lat));
  J_geo.row(2) = -dr_n.row(2);
  Eigen::Matrix3d J_euler;  // d(roll, pitch, yaw) / d(dphi)
  Eigen::Matrix<double, 3, 2> J_euler_theta = Eigen::Matrix<double, 3, 2>::Zero();
  if (jacobian != ThesisJacobian::Exact) {
    J_euler = -Eigen::Matrix3d::Identity();  // thesis D.40, with this state's sign
  } else {
    // A small rotation eps of C_s2n in NED (left) changes the z-y-x Euler
    // angles by N eps; the estimate's C_b2n = Rz(wander_t) exp(-[dphi x]) C_b2w,nav,
    // so eps = -C_w2n dphi, plus the change of the truth frame's wander
    // angle with the position angles (the meridian convergence,
    // error_state.hpp), a rotation about down.
    const double roll = pose.euler_rad[0], pitch = pose.euler_rad[1], yaw = pose.euler_rad[2];
    const double cp = std::cos(pitch), tp = std::tan(pitch), cy = std::cos(yaw), sy = std::sin(yaw);
    (void)roll;
    Eigen::Matrix3d N;
    N << cy / cp, sy / cp, 0.0, -sy, cy, 0.0, cy * tp, sy * tp, 1.0;
    J_euler = -N * C_w2n * geometry::leftJacobian(-Eigen::Vector3d(seg(x, idx::kAtt)));
    // d(wander) / d(dtheta): the wander angle of C_w2e exp(-[dtheta x]) turns
    // with the east displacement as the meridians converge, by tan(lat) per
    // radian of position angle about north.
    const Eigen::RowVector2d d_wander = -std::tan(lat) * C_w2n.block<1, 2>(0, 0);
    J_euler_theta = N.col(2) * d_wander;
  }
  lin.H = Eigen::MatrixXd::Zero(2, 6);
  lin.H.leftCols<3>() = J_pose.leftCols<3>() * J_geo;
  lin.H.leftCols<2>() += J_pose.rightCols<3>() * J_euler_theta;
  lin.H.rightCols<3>() = J_pose.rightCols<3>() * J_euler;
  return lin;
}

}  // namespace hybridnav::fusion
