// Every measurement model's analytic Jacobian against central differences
// through the error definition (one call of checkJacobian each), at an error
// state away from zero (as in the open loop) and with the models' own state
// blocks present; and the thesis' observation function against the exact
// geometry it approximates.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <limits>

#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/error_state.hpp"
#include "hybridnav/fusion/gnss.hpp"
#include "hybridnav/fusion/numerical_jacobian.hpp"
#include "hybridnav/fusion/pseudorange_model.hpp"
#include "hybridnav/fusion/video_model.hpp"
#include "hybridnav/fusion/video_source.hpp"
#include "hybridnav/fusion/wheel_speed.hpp"
#include "hybridnav/geometry/rotation.hpp"

using namespace hybridnav::fusion;
using hybridnav::geometry::kDegToRad;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// On final to LFBO 14R: 2 km out, 110 m up, heading 143 deg, a little roll,
/// with a wander angle (the w frame is not NED).
InsState approachState(double wander_rad = 0.6) {
  const earth::Geodetic p{43.6570 * kDegToRad, 1.3320 * kDegToRad, 700.0};
  return makeInsState(10.0, p, Eigen::Vector3d(-55.0, 41.0, 3.6), Eigen::Vector3d(0.04, 0.045, 143.0 * kDegToRad),
                      wander_rad);
}

/// An error state away from zero: INS errors of a few metres and
/// milliradians, clock and block values.
Eigen::VectorXd errorState(const StateLayout& layout) {
  Eigen::Matrix<double, idx::kFixedSize, 1> head = Eigen::Matrix<double, idx::kFixedSize, 1>::Zero();
  head[0] = 4e-7;
  head[1] = -3e-7;
  head[idx::kH] = 3.0;
  head.segment<3>(idx::kVel.start) = Eigen::Vector3d(0.3, -0.2, 0.1);
  head.segment<3>(idx::kAtt.start) = Eigen::Vector3d(1e-3, -2e-3, 3e-3);
  head[idx::kCb] = 120.0;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(layout.size());
  x.head(idx::kFixedSize) = head;
  for (const auto& b : layout.blocks())
    seg(x, b.slice) = Eigen::VectorXd::LinSpaced(b.slice.size, 0.01, 0.02 * static_cast<double>(b.slice.size));
  return x;
}

Filter filterWith(const std::vector<BlockSpec>& blocks) {
  Eigen::VectorXd sigma = Eigen::VectorXd::Ones(idx::kFixedSize);
  FilterConfig config;
  Filter f(Eigen::VectorXd::Zero(idx::kFixedSize), sigma.asDiagonal(), config);
  for (const auto& b : blocks) f.addBlock(b);
  return f;
}

BlockSpec constantBlock(const std::string& name, Eigen::Index size) {
  return {name, Eigen::VectorXd::Zero(size), Eigen::VectorXd::Ones(size), kInf, {}};
}

void report(const char* what, const JacobianCheck& c, double tolerance) {
  std::printf("%s: worst relative difference %.2e (row %ld, state %ld)\n", what, c.worst_relative,
              static_cast<long>(c.worst_row), static_cast<long>(c.worst_column));
  INFO(what << ": analytic\n" << c.analytic << "\nnumeric\n" << c.numeric);
  CHECK(c.worst_relative < tolerance);
}

hybridnav::geometry::Runway lfbo14R() {
  hybridnav::geometry::Runway r;
  r.name = "14R";
  r.threshold_lat_rad = 43.6434685 * kDegToRad;
  r.threshold_lon_rad = 1.3466033 * kDegToRad;
  r.threshold_h_m = 197.9;
  r.end_lat_rad = 43.6194121 * kDegToRad;
  r.end_lon_rad = 1.3716484 * kDegToRad;
  r.end_h_m = 200.3;
  r.width_m = 45.0;
  return r;
}

hybridnav::geometry::CameraMount noseCamera() {
  hybridnav::geometry::CameraMount m;
  m.lever_arm_b = {18.0, 0.5, -3.5};
  m.pitch_rad = -5.0 * kDegToRad;
  m.yaw_rad = 0.3 * kDegToRad;
  m.roll_rad = 0.2 * kDegToRad;
  return m;
}

}  // namespace

TEST_CASE("pseudorange H agrees with central differences through the error definition", "[models][jacobian]") {
  const InsState nav = approachState();
  const gnss::GpsTime t = gnss::GpsTime::fromCalendar(2024, 3, 1, 12, 0, 0.0);
  const auto sats =
      gnss::visibleSatellites(gnss::gpsNominalConstellation(), t, earth::geodeticToEcef(nav.position()), 5.0 * kDegToRad);
  REQUIRE(sats.size() >= 5);
  std::vector<BlockSpec> blocks;
  for (const auto& s : sats) blocks.push_back(constantBlock(satelliteBlockName(s.id), 1));
  const Filter f = filterWith(blocks);
  const Eigen::VectorXd x = errorState(f.layout());
  double worst = 0.0;
  for (const auto& s : sats) {
    gnss::KeplerEphemeris e;
    for (const auto& c : gnss::gpsNominalConstellation())
      if (c.id == s.id) e = c;
    const PseudorangeModel model{e, t, 2.2e7, 1.0};
    const JacobianCheck c = checkJacobian(model, nav, x, f.layout(), jacobianSteps(x.size(), 1e-2));
    worst = std::max(worst, c.worst_relative);
    CHECK(c.worst_relative < 1e-5);
  }
  std::printf("pseudorange H, %zu satellites: worst relative difference %.2e\n", sats.size(), worst);
}

TEST_CASE("wheel speed H: longitudinal speed, lever arm, scale state", "[models][jacobian]") {
  // On the runway at 50 m/s, turning a little (the lever arm term).
  InsState nav = approachState(0.3);
  nav.v_w = nav.q_b2w.toRotationMatrix() * Eigen::Vector3d(50.0, 0.4, 0.1);
  const Filter f = filterWith({constantBlock(wheelScaleBlockName(3), 1)});
  const Eigen::VectorXd x = errorState(f.layout());
  WheelSpeedModel model;
  model.speed_mps = 49.0;
  model.sigma_mps = 0.05;
  model.lever_arm_b = {-1.5, 3.8, 2.5};
  model.omega_eb_b_radps = {0.0, 0.01, 0.05};
  model.radius_variation_per_mps = 2e-5;
  model.scale_block = wheelScaleBlockName(3);
  report("wheel speed H", checkJacobian(model, nav, x, f.layout(), jacobianSteps(x.size(), 1e-5)), 1e-5);
  // The prediction is the hub's longitudinal speed scaled as the simulator does.
  WheelSpeedSpec spec;
  spec.radius_variation_per_mps = model.radius_variation_per_mps;
  spec.radius_bias_sigma = 0.0;
  spec.scale_factor_sigma = 0.0;
  WheelSpeedSimulator sim(spec, false, 1);
  const InsState estimate = removeError(nav, x);
  const double v_x = longitudinalSpeed(estimate.q_b2w.toRotationMatrix().transpose() * estimate.v_w,
                                       model.omega_eb_b_radps, model.lever_arm_b);
  const double scale = x[f.layout().block(wheelScaleBlockName(3))->start];
  CHECK(model.predict(nav, x, f.layout())[0] == Approx(sim.measure(3, v_x) * (1.0 + scale)).epsilon(1e-12));
}

TEST_CASE("pinhole video H: position angles twice, attitude, survey offset, boresight", "[models][jacobian]") {
  const InsState nav = approachState();
  const hybridnav::geometry::Runway runway = lfbo14R();
  std::vector<BlockSpec> blocks{constantBlock(kSurveyBlock, 3), constantBlock(kBoresightBlock, 3)};
  for (const PointE& corner : runwayCorners_e(runway))
    blocks.push_back(constantBlock(kMeasurementBiasPrefix + corner.name, 2));
  const Filter f = filterWith(blocks);
  const Eigen::VectorXd x = errorState(f.layout());
  double worst = 0.0;
  for (const PointE& corner : runwayCorners_e(runway)) {
    VideoAngleModel model;
    model.landmark_e = corner.position_e;
    model.mount = noseCamera();
    model.survey_C_n2e = thresholdFrame_n2e(runway);
    // The corner's measurement-error block, along and across a slanted edge.
    model.bias_block = kMeasurementBiasPrefix + corner.name;
    model.bias_map << 3e-4, -1e-5, 1e-4, 2e-5;
    const Eigen::Vector2d alpha = model.predict(nav, x, f.layout());
    REQUIRE(alpha.allFinite());
    model.alpha_rad = alpha + Eigen::Vector2d(1e-4, -2e-4);
    Eigen::VectorXd steps = jacobianSteps(x.size(), 1e-5);
    seg(steps, *f.layout().block(kSurveyBlock)).setConstant(1e-2);  // metres: the model is linear in them
    const JacobianCheck c = checkJacobian(model, nav, x, f.layout(), steps);
    INFO(corner.name);
    report("pinhole video H", c, 1e-5);
    worst = std::max(worst, c.worst_relative);
    // The residual is the measurement minus the prediction.
    CHECK((model.linearize(nav, x, f.layout()).residual - Eigen::Vector2d(1e-4, -2e-4)).norm() < 1e-15);
  }
  std::printf("pinhole video H, four corners 2 km out: worst relative difference %.2e\n", worst);

  SECTION("without its blocks the model uses the aerodrome data and the nominal mount") {
    const Filter bare = filterWith({});
    const Eigen::VectorXd xb = errorState(bare.layout());
    VideoAngleModel model;
    model.landmark_e = runwayCorners_e(runway)[2].position_e;
    model.mount = noseCamera();
    report("pinhole video H without blocks",
           checkJacobian(model, nav, xb, bare.layout(), jacobianSteps(xb.size(), 1e-5)), 1e-5);
    CHECK(model.linearize(nav, xb, bare.layout()).columns.size() == 6);
  }
  SECTION("a landmark behind the camera is invalid, never a number") {
    VideoAngleModel model;
    model.mount = noseCamera();
    const InsState estimate = removeError(nav, x);
    // 500 m behind the aircraft.
    model.landmark_e = earth::geodeticToEcef(estimate.position()) -
                       500.0 * estimate.C_w2e * estimate.q_b2w.toRotationMatrix().col(0);
    const Linearization lin = model.linearize(nav, x, f.layout());
    CHECK_FALSE(lin.residual.allFinite());
    Eigen::VectorXd xs = x;
    Eigen::MatrixXd P = Eigen::MatrixXd::Identity(x.size(), x.size());
    CHECK(ekfUpdate(xs, P, lin, GateConfig{}).status == UpdateStatus::RejectedInvalid);
  }
}

TEST_CASE("thesis video function: its partials, and its distance from the geometry", "[models][jacobian][thesis]") {
  const InsState nav = approachState();
  const hybridnav::geometry::Runway runway = lfbo14R();
  ThesisVideoModel model;
  model.landmark = earth::ecefToGeodetic(runwayCorners_e(runway)[2].position_e);
  model.earth_radius_m = std::sqrt(earth::meridianRadius(runway.threshold_lat_rad) *
                                   earth::transverseRadius(runway.threshold_lat_rad));
  const SensorPose pose = cameraSensorPose(nav, model.mount);
  Eigen::Matrix<double, 2, 6> J;
  model.function(pose.position, pose.euler_rad, &J);
  // Central differences of the function in (lat, lon, h, roll, pitch, yaw).
  const double steps[6] = {1e-8, 1e-8, 0.01, 1e-7, 1e-7, 1e-7};
  for (int j = 0; j < 6; ++j) {
    earth::Geodetic pp = pose.position, pm = pose.position;
    Eigen::Vector3d ep = pose.euler_rad, em = pose.euler_rad;
    if (j == 0) pp.lat_rad += steps[j], pm.lat_rad -= steps[j];
    if (j == 1) pp.lon_rad += steps[j], pm.lon_rad -= steps[j];
    if (j == 2) pp.h_m += steps[j], pm.h_m -= steps[j];
    if (j >= 3) ep[j - 3] += steps[j], em[j - 3] -= steps[j];
    const Eigen::Vector2d numeric = (model.function(pp, ep) - model.function(pm, em)) / (2.0 * steps[j]);
    INFO("input " << j << " analytic " << J.col(j).transpose() << " numeric " << numeric.transpose());
    CHECK((numeric - J.col(j)).norm() < 1e-6 * std::max(1.0, J.col(j).norm()));
  }

  SECTION("as printed it is not the camera's geometry at LFBO") {
    // The thesis' simulator used the same function (6.2.1.4), so its
    // simplifications never showed; against a pinhole camera along the body
    // axes they do: the longitude difference counted without cos(lat)
    // (eqs. 5.70, 5.82) moves a corner 2 km out by tens of pixels.
    ThesisVideoModel at_body = model;
    double worst_px = 0.0;
    for (const PointE& corner : runwayCorners_e(runway)) {
      at_body.landmark = earth::ecefToGeodetic(corner.position_e);
      const Eigen::Vector2d thesis = at_body.function(pose.position, pose.euler_rad);
      const Eigen::Vector3d p_c = landmarkInCamera(nav, at_body.mount, corner.position_e);
      const Eigen::Vector2d exact(p_c.y() / p_c.z(), p_c.x() / p_c.z());  // (tan alpha_X, tan alpha_Y)
      worst_px = std::max(worst_px, 1545.0 * (thesis - exact).cwiseAbs().maxCoeff());
    }
    std::printf("thesis observation function vs the pinhole geometry, corners 2 km out: up to %.0f px\n", worst_px);
    CHECK(worst_px > 20.0);
  }
  SECTION("chained exactly to the error state, it passes the shared check") {
    model.jacobian = ThesisJacobian::Exact;
    const Filter f = filterWith({});
    const Eigen::VectorXd x = errorState(f.layout());
    model.tan_alpha = model.predict(nav, x, f.layout());
    report("thesis video H (exact chain)", checkJacobian(model, nav, x, f.layout(), jacobianSteps(x.size())), 2e-4);
  }
  SECTION("thesis D.40 is not the derivative of its function away from zero heading") {
    model.jacobian = ThesisJacobian::D40;
    const Filter f = filterWith({});
    const Eigen::VectorXd x = errorState(f.layout());
    const JacobianCheck c = checkJacobian(model, nav, x, f.layout(), jacobianSteps(x.size()));
    std::printf("thesis video H (D.40): worst relative difference %.2f (state %ld)\n", c.worst_relative,
                static_cast<long>(c.worst_column));
    CHECK(c.worst_relative > 0.1);
    CHECK(c.worst_column >= idx::kAtt.start);
  }
}
