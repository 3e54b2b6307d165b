// The generic Joseph-form update with its chi-square gate, the Filter's
// augmented state blocks (satellite biases here), and pseudorange updates
// end to end. (The models' Jacobians: test_measurement_models.cpp.)
#include <Eigen/Cholesky>
#include <catch2/catch.hpp>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/error_state.hpp"
#include "hybridnav/fusion/imu.hpp"
#include "hybridnav/fusion/ins.hpp"
#include "hybridnav/fusion/pseudorange_model.hpp"
#include "hybridnav/geometry/rotation.hpp"

using namespace hybridnav::fusion;
using hybridnav::geometry::kDegToRad;

namespace {

bool symmetricPositiveDefinite(const Eigen::MatrixXd& P) {
  if ((P - P.transpose()).cwiseAbs().maxCoeff() != 0.0) return false;
  const Eigen::LLT<Eigen::MatrixXd> llt(P);
  return llt.info() == Eigen::Success;
}

Linearization scalarMeasurement(double residual, double h0, double h1, double r) {
  Linearization lin;
  lin.residual = Eigen::VectorXd::Constant(1, residual);
  lin.H = Eigen::MatrixXd(1, 2);
  lin.H << h0, h1;
  lin.columns = {0, 1};
  lin.R = Eigen::MatrixXd::Constant(1, 1, r);
  return lin;
}

InsState truthState() {
  return makeInsState(0.0, {43.6 * kDegToRad, 1.37 * kDegToRad, 800.0}, Eigen::Vector3d(60.0, -30.0, 3.0),
                      Eigen::Vector3d(0.1, 0.05, 2.0), 0.4);
}

gnss::GpsTime epoch() {
  return gnss::GpsTime::fromCalendar(2024, 3, 1, 12, 0, 0.0);
}

std::vector<gnss::SatelliteGeometry> visible(const InsState& s) {
  return gnss::visibleSatellites(gnss::gpsNominalConstellation(), epoch(), earth::geodeticToEcef(s.position()),
                                 5.0 * kDegToRad);
}

gnss::KeplerEphemeris ephemerisOf(const gnss::SatelliteId& id) {
  for (const auto& e : gnss::gpsNominalConstellation())
    if (e.id == id) return e;
  throw std::logic_error("no such satellite");
}

/// A satellite's pseudorange-bias block (the GNSS source's, simulated_sources.cpp).
void addSatellite(Filter& filter, const gnss::SatelliteId& id, double sigma_m, double bias_m = 0.0,
                  std::optional<double> stationary_sigma_m = std::nullopt) {
  BlockSpec spec;
  spec.name = satelliteBlockName(id);
  spec.x0 = Eigen::VectorXd::Constant(1, bias_m);
  spec.sigma0 = Eigen::VectorXd::Constant(1, sigma_m);
  spec.tau_s = 3600.0;
  spec.stationary_sigma = Eigen::VectorXd::Constant(1, stationary_sigma_m.value_or(2.0));
  filter.addBlock(spec);
}

Eigen::Index satelliteIndex(const Filter& filter, const gnss::SatelliteId& id) {
  const auto block = filter.layout().block(satelliteBlockName(id));
  if (!block) throw std::logic_error("no block of " + id.str());
  return block->start;
}

template <class Model>
UpdateResult update(Filter& filter, const Model& model, const InsState& nav) {
  return filter.update("gnss", filter.time_s(), model, nav);
}

UpdateResult update(Filter& filter, const Linearization& lin) { return filter.update("test", filter.time_s(), lin); }

Filter makeFilter() {
  Eigen::VectorXd sigma(idx::kFixedSize);
  seg(sigma, idx::kPosAngle).setConstant(1e-5);
  sigma[idx::kH] = 50.0;
  sigma[idx::kAB] = 1e-3;
  seg(sigma, idx::kVel).setConstant(1.0);
  seg(sigma, idx::kAtt).setConstant(1e-3);
  seg(sigma, idx::kGyroBias).setConstant(1e-5);
  seg(sigma, idx::kAccelBias).setConstant(1e-3);
  sigma[idx::kCb] = 300.0;
  sigma[idx::kCd] = 3.0;
  FilterConfig config;
  config.noise = ProcessNoiseConfig::fromImuSpec(ImuErrorSpec::forClass(ImuClass::A));
  return Filter(Eigen::VectorXd::Zero(idx::kFixedSize), sigma.cwiseAbs2().asDiagonal(), config);
}

}  // namespace

TEST_CASE("chi-square quantiles", "[ekf]") {
  CHECK(chiSquareQuantile(0.95, 1) == Approx(3.841458820694124).epsilon(1e-10));
  CHECK(chiSquareQuantile(0.99, 1) == Approx(6.634896601021214).epsilon(1e-10));
  CHECK(chiSquareQuantile(0.95, 2) == Approx(5.991464547107979).epsilon(1e-10));
  CHECK(chiSquareQuantile(0.9999, 1) == Approx(15.136705226623599).epsilon(1e-10));
  CHECK(chiSquareQuantile(0.5, 10) == Approx(9.341817765591966).epsilon(1e-10));
  CHECK(chiSquareQuantile(0.999, 30) == Approx(59.70306430444916).epsilon(1e-10));
  CHECK_THROWS_AS(chiSquareQuantile(1.0, 1), std::invalid_argument);
  CHECK_THROWS_AS(chiSquareQuantile(0.9, 0), std::invalid_argument);
}

TEST_CASE("Joseph update equals the textbook Kalman update on a linear toy", "[ekf]") {
  Eigen::VectorXd x(2);
  x << 1.0, -2.0;
  Eigen::MatrixXd P(2, 2);
  P << 4.0, 1.2, 1.2, 9.0;
  const Eigen::RowVector2d H(1.0, 0.5);
  const double R = 2.0, z = 3.0;
  // Textbook (thesis eqs. 5.9-5.12).
  const double S = (H * P * H.transpose())(0, 0) + R;
  const Eigen::Vector2d K = P * H.transpose() / S;
  const Eigen::Vector2d x_expected = x + K * (z - H.dot(x));
  const Eigen::Matrix2d P_expected = (Eigen::Matrix2d::Identity() - K * H) * P;

  GateConfig gate;
  Eigen::VectorXd x1 = x;
  Eigen::MatrixXd P1 = P;
  const UpdateResult r = ekfUpdate(x1, P1, scalarMeasurement(z - H.dot(x), H[0], H[1], R), gate);
  REQUIRE(r.accepted());
  CHECK(r.dof == 1);
  CHECK(r.nis == Approx(std::pow(z - H.dot(x), 2) / S).epsilon(1e-14));
  CHECK((x1 - x_expected).cwiseAbs().maxCoeff() < 1e-14);
  CHECK((P1 - P_expected).cwiseAbs().maxCoeff() < 1e-13);
  CHECK(symmetricPositiveDefinite(P1));

  SECTION("scalar: the two-measurement average") {
    Eigen::VectorXd s = Eigen::VectorXd::Zero(1);
    Eigen::MatrixXd Ps = Eigen::MatrixXd::Constant(1, 1, 4.0);
    Linearization lin;
    lin.residual = Eigen::VectorXd::Constant(1, 2.0);
    lin.H = Eigen::MatrixXd::Ones(1, 1);
    lin.columns = {0};
    lin.R = Eigen::MatrixXd::Constant(1, 1, 4.0);
    REQUIRE(ekfUpdate(s, Ps, lin, gate).accepted());
    CHECK(s[0] == Approx(1.0));
    CHECK(Ps(0, 0) == Approx(2.0));
  }
  SECTION("compact columns are placed in the full state") {
    Eigen::VectorXd x3 = Eigen::VectorXd::Zero(3);
    Eigen::MatrixXd P3 = Eigen::MatrixXd::Zero(3, 3);
    P3(0, 0) = 1.0;
    P3.block<2, 2>(1, 1) = P;
    x3.tail<2>() = x;
    Linearization lin = scalarMeasurement(z - H.dot(x), H[0], H[1], R);
    lin.columns = {1, 2};
    REQUIRE(ekfUpdate(x3, P3, lin, gate).accepted());
    CHECK((x3.tail<2>() - x_expected).cwiseAbs().maxCoeff() < 1e-14);
    CHECK((P3.block<2, 2>(1, 1) - P_expected).cwiseAbs().maxCoeff() < 1e-13);
    CHECK(x3[0] == 0.0);
    CHECK(P3(0, 0) == 1.0);
  }
}

TEST_CASE("the iterated update reaches the posterior's minimum where one linearisation does not", "[ekf]") {
  // Two bearings of landmarks 70 m ahead, 22 m either side, placed to 1.3e-5
  // rad (0.02 px of a 1545 px focal length), from a position known to 2 m:
  // the video's close-in corners. The measurement error is nil, so the
  // posterior's minimum is within micrometres of the truth.
  const Eigen::Vector2d truth(1.5, -1.0);
  const std::array<Eigen::Vector2d, 2> landmarks = {Eigen::Vector2d(70.0, -22.0), Eigen::Vector2d(70.0, 22.0)};
  const double sigma = 1.3e-5;
  auto bearing = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& l) {
    return std::atan2(l.y() - p.y(), l.x() - p.x());
  };
  int evaluations = 0;
  auto linearize = [&](const Eigen::VectorXd& x) {
    ++evaluations;
    Linearization lin;
    lin.residual.resize(2);
    lin.H.resize(2, 2);
    lin.columns = {0, 1};
    lin.R = Eigen::Matrix2d::Identity() * sigma * sigma;
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d d = landmarks[static_cast<std::size_t>(i)] - Eigen::Vector2d(x[0], x[1]);
      lin.residual[i] = bearing(truth, landmarks[static_cast<std::size_t>(i)]) - bearing(x.head<2>(), landmarks[static_cast<std::size_t>(i)]);
      lin.H.row(i) << d.y() / d.squaredNorm(), -d.x() / d.squaredNorm();  // d bearing / d position
    }
    return lin;
  };
  const GateConfig no_gate{false};
  const Eigen::MatrixXd P0 = Eigen::Matrix2d::Identity() * 4.0;
  Eigen::VectorXd x_ekf = Eigen::VectorXd::Zero(2), x_iekf = x_ekf;
  Eigen::MatrixXd P_ekf = P0, P_iekf = P0;
  REQUIRE(ekfIteratedUpdate(x_ekf, P_ekf, linearize, no_gate, 1).accepted());
  CHECK(evaluations == 1);
  evaluations = 0;
  const UpdateResult r = ekfIteratedUpdate(x_iekf, P_iekf, linearize, no_gate, 5);
  REQUIRE(r.accepted());
  const double ekf_error = (x_ekf - truth).norm(), iekf_error = (x_iekf - truth).norm();
  std::printf("iterated update: EKF %.2e m, iterated %.2e m from the truth, %d evaluations\n", ekf_error, iekf_error,
              evaluations);
  CHECK(ekf_error > 0.01);      // the linearisation error of one step: centimetres
  CHECK(iekf_error < 1e-4);     // Gauss-Newton to the minimum
  CHECK(evaluations <= 5);
  CHECK(symmetricPositiveDefinite(P_iekf));
  // The gate and the NIS are the prior's (as the EKF's).
  Eigen::VectorXd x_first = Eigen::VectorXd::Zero(2);
  Eigen::MatrixXd P_first = P0;
  CHECK(r.nis == Approx(ekfUpdate(x_first, P_first, linearize(Eigen::VectorXd::Zero(2)), no_gate).nis));

  SECTION("a linear measurement stops after one evaluation more, with the EKF's result") {
    auto linear = [&](const Eigen::VectorXd& x) {
      ++evaluations;
      return scalarMeasurement(3.0 - (x[0] + 0.5 * x[1]), 1.0, 0.5, 2.0);
    };
    evaluations = 0;
    Eigen::VectorXd a = Eigen::VectorXd::Zero(2), b = a;
    Eigen::MatrixXd Pa = P0, Pb = P0;
    ekfIteratedUpdate(a, Pa, linear, no_gate, 5);
    CHECK(evaluations == 2);
    ekfUpdate(b, Pb, linear(b), no_gate);
    CHECK(a == b);
    CHECK(Pa == Pb);
  }
}

TEST_CASE("the gate rejects a 10-sigma outlier, NaN and inf, and counts them", "[ekf]") {
  Filter filter = makeFilter();
  const Eigen::VectorXd x0 = filter.x();
  const Eigen::MatrixXd P0 = filter.P();
  const double sigma_innovation = std::sqrt(P0(idx::kCb, idx::kCb) + 1.0);
  Linearization lin;
  lin.columns = {idx::kCb};
  lin.H = Eigen::MatrixXd::Ones(1, 1);
  lin.R = Eigen::MatrixXd::Ones(1, 1);

  lin.residual = Eigen::VectorXd::Constant(1, 10.0 * sigma_innovation);
  UpdateResult r = update(filter, lin);
  CHECK(r.status == UpdateStatus::RejectedByGate);
  CHECK(r.nis == Approx(100.0));
  CHECK(r.threshold == Approx(chiSquareQuantile(0.9999, 1)));

  lin.residual[0] = std::numeric_limits<double>::quiet_NaN();
  CHECK(update(filter, lin).status == UpdateStatus::RejectedInvalid);
  lin.residual[0] = std::numeric_limits<double>::infinity();
  CHECK(update(filter, lin).status == UpdateStatus::RejectedInvalid);
  lin.residual[0] = 1.0;
  lin.R(0, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK(update(filter, lin).status == UpdateStatus::RejectedInvalid);
  lin.R(0, 0) = -1.0;
  CHECK(update(filter, lin).status == UpdateStatus::RejectedInvalid);
  lin.R(0, 0) = 1.0;
  lin.columns = {filter.x().size()};  // out of range
  CHECK(update(filter, lin).status == UpdateStatus::RejectedInvalid);
  CHECK(filter.x() == x0);
  CHECK(filter.P() == P0);

  lin.columns = {idx::kCb};
  lin.residual[0] = 3.0 * sigma_innovation;  // inside the 0.9999 gate (15.1)
  CHECK(update(filter, lin).accepted());
  CHECK(filter.statistics().at("test").accepted == 1);
  CHECK(filter.statistics().at("test").rejected_gate == 1);
  CHECK(filter.statistics().at("test").rejected_invalid == 5);

  SECTION("a NaN pseudorange from the model is rejected too") {
    const InsState nav = truthState();
    const auto sats = visible(nav);
    REQUIRE(!sats.empty());
    PseudorangeModel m{ephemerisOf(sats.front().id), epoch(), std::numeric_limits<double>::quiet_NaN(), 1.0};
    CHECK(update(filter, m, nav).status == UpdateStatus::RejectedInvalid);
  }
}

TEST_CASE("adding and removing satellite states keeps P symmetric positive definite", "[ekf]") {
  Filter filter = makeFilter();
  const InsState truth = truthState();
  const auto sats = visible(truth);
  REQUIRE(sats.size() >= 6);
  for (const auto& s : sats) addSatellite(filter, s.id, 3.0);
  CHECK(filter.x().size() == idx::kFixedSize + static_cast<Eigen::Index>(sats.size()));
  CHECK_THROWS_AS(addSatellite(filter, sats.front().id, 3.0), std::invalid_argument);
  CHECK_THROWS_AS(addSatellite(filter, {gnss::System::Gps, 99}, 0.0), std::invalid_argument);

  // Correlate everything: predict, then pseudorange updates.
  filter.predict(1.0, {truth, Eigen::Vector3d(0.0, 0.0, -9.8), BaroLoopConfig{}, std::nullopt});
  const Eigen::Vector3d r_e = earth::geodeticToEcef(truth.position());
  for (const auto& s : sats) {
    const gnss::KeplerEphemeris e = ephemerisOf(s.id);
    const double P = gnss::receiveGeometry(e, epoch(), r_e).range_m + 2.0;
    REQUIRE(update(filter, PseudorangeModel{e, epoch(), P, 1.5}, truth).accepted());
  }
  REQUIRE(symmetricPositiveDefinite(filter.P()));

  const Eigen::MatrixXd before = filter.P();
  const Eigen::VectorXd x_before = filter.x();
  const gnss::SatelliteId removed = sats[2].id;
  const Eigen::Index i = satelliteIndex(filter, removed);
  REQUIRE(filter.removeBlock(satelliteBlockName(removed)));
  CHECK_FALSE(filter.removeBlock(satelliteBlockName(removed)));
  CHECK_FALSE(filter.layout().block(satelliteBlockName(removed)).has_value());
  CHECK(symmetricPositiveDefinite(filter.P()));
  // Marginalisation: the kept rows and columns are unchanged.
  const Eigen::Index n = before.rows();
  std::vector<Eigen::Index> kept;
  for (Eigen::Index k = 0; k < n; ++k)
    if (k != i) kept.push_back(k);
  for (std::size_t a = 0; a < kept.size(); ++a) {
    CHECK(filter.x()[static_cast<Eigen::Index>(a)] == x_before[kept[a]]);
    for (std::size_t b = 0; b < kept.size(); ++b)
      REQUIRE(filter.P()(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) == before(kept[a], kept[b]));
  }
  // The satellites after the removed one moved up by one.
  CHECK(satelliteIndex(filter, sats[3].id) == i);

  // Remove the last, re-add one: still SPD, and the new state is uncorrelated.
  REQUIRE(filter.removeBlock(satelliteBlockName(sats.back().id)));
  addSatellite(filter, sats.back().id, 4.0, 0.5);
  const Eigen::Index j = satelliteIndex(filter, sats.back().id);
  CHECK(j == filter.x().size() - 1);
  CHECK(filter.P()(j, j) == 16.0);
  CHECK(filter.P().row(j).head(j).cwiseAbs().maxCoeff() == 0.0);
  CHECK(symmetricPositiveDefinite(filter.P()));
  filter.predict(1.0, {truth, Eigen::Vector3d(0.0, 0.0, -9.8), std::nullopt, std::nullopt});
  CHECK(symmetricPositiveDefinite(filter.P()));
}

TEST_CASE("pseudorange updates recover a known INS position and clock error", "[ekf]") {
  // Signs end to end: nav = truth + dx, ranges simulated from the truth.
  const InsState truth = truthState();
  Eigen::VectorXd dx_true = Eigen::VectorXd::Zero(idx::kIns.size);
  dx_true[0] = 2e-6;
  dx_true[1] = -1.5e-6;
  dx_true[idx::kH] = 12.0;
  const double clock_m = 40.0;
  const InsState nav = applyError(truth, dx_true);
  const auto sats = visible(truth);
  Filter filter = makeFilter();
  const Eigen::Vector3d r_e = earth::geodeticToEcef(truth.position());
  for (int pass = 0; pass < 3; ++pass) {  // noise-free ranges, repeated: converges to the truth
    for (const auto& s : sats) {
      const gnss::KeplerEphemeris e = ephemerisOf(s.id);
      const double P = gnss::receiveGeometry(e, epoch(), r_e).range_m + clock_m;
      REQUIRE(update(filter, PseudorangeModel{e, epoch(), P, 0.5}, nav).accepted());
    }
  }
  CHECK(filter.x()[0] == Approx(dx_true[0]).epsilon(0.02));
  CHECK(filter.x()[1] == Approx(dx_true[1]).epsilon(0.02));
  CHECK(filter.x()[idx::kH] == Approx(dx_true[idx::kH]).epsilon(0.02));
  CHECK(filter.x()[idx::kCb] == Approx(clock_m).epsilon(0.02));
  const InsState estimate = removeError(nav, filter.x());
  CHECK(earth::nedOffset(truth.position(), estimate.position()).norm() < 0.5);

  SECTION("closed-loop reset") {
    // Feedback: the INS takes the estimate, the filter's INS errors go to
    // zero, and the next residuals are those of the corrected INS.
    filter.resetErrors(true);
    CHECK(seg(filter.x(), idx::kIns).cwiseAbs().maxCoeff() == 0.0);
    CHECK(filter.x()[idx::kCb] == Approx(clock_m).epsilon(0.02));
    const Eigen::VectorXd remaining = errorBetween(estimate, truth);
    CHECK(std::abs(remaining[idx::kH]) < 0.3);
    const auto& s = sats.front();
    const gnss::KeplerEphemeris e = ephemerisOf(s.id);
    const double P = gnss::receiveGeometry(e, epoch(), r_e).range_m + clock_m;
    const Linearization lin = PseudorangeModel{e, epoch(), P, 0.5}.linearize(estimate, filter.x(), filter.layout());
    CHECK(std::abs(lin.residual[0]) < 0.5);
  }
}

TEST_CASE("predicted covariance matches Monte Carlo INS errors from IMU white noise", "[ekf][statistics]") {
  // Statistical check of Q (thesis 5.4.2): white gyro and accelerometer
  // noise of class B- pushed through the real INS, against Filter::predict
  // from P0 = 0 along the same trajectory. 300 runs: the sample variance has
  // a relative sigma of sqrt(2/300) = 8 % (with 2000 runs every ratio printed
  // below lies within 0.97-1.03).
  ImuErrorSpec spec;
  spec.gyro.random_walk = ImuErrorSpec::forClass(ImuClass::BMinus).gyro.random_walk;
  spec.accel.random_walk = ImuErrorSpec::forClass(ImuClass::BMinus).accel.random_walk;
  const double dt = 0.01;
  const int steps = 1000;  // 10 s
  const InsState start = truthState();
  const Eigen::Vector3d f_b(0.5, 0.3, -9.9), omega_b(0.0, 0.01, 0.03);
  auto truthIncrement = [&](int k) {
    ImuIncrement inc;
    inc.dt_s = dt;
    inc.t_s = (k + 1) * dt;
    inc.dtheta_b = omega_b * dt;
    inc.dv_b = f_b * dt;
    return inc;
  };
  std::vector<InsState> reference;
  {
    Ins ins(start, std::nullopt);
    for (int k = 0; k < steps; ++k) {
      reference.push_back(ins.state());
      ins.step(truthIncrement(k));
    }
    reference.push_back(ins.state());
  }
  FilterConfig config;
  config.noise.gyro_noise_density = spec.gyro.random_walk;
  config.noise.accel_noise_density = spec.accel.random_walk;
  Filter filter(Eigen::VectorXd::Zero(idx::kFixedSize), Eigen::MatrixXd::Zero(idx::kFixedSize, idx::kFixedSize),
                config);
  for (int k = 0; k < steps; ++k)
    filter.predict(dt, {reference[static_cast<std::size_t>(k)], f_b, std::nullopt, std::nullopt});

  const int runs = 300;
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(idx::kIns.size, idx::kIns.size);
  for (int run = 0; run < runs; ++run) {
    ImuSimulator imu(spec, dt, 1000 + static_cast<std::uint64_t>(run));
    Ins ins(start, std::nullopt);
    for (int k = 0; k < steps; ++k) ins.step(imu.measure(truthIncrement(k)));
    const Eigen::VectorXd e = errorBetween(ins.state(), reference.back());
    sum += e * e.transpose();
  }
  const Eigen::MatrixXd empirical = sum / runs;
  const Eigen::MatrixXd modelled = filter.P().topLeftCorner(idx::kIns.size, idx::kIns.size);
  for (const Slice s : {idx::kPosAngle, idx::kHeight, idx::kVel, idx::kAtt}) {
    for (Eigen::Index i = s.start; i < s.end(); ++i) {
      INFO("state " << i << " empirical " << empirical(i, i) << " modelled " << modelled(i, i));
      CHECK(empirical(i, i) / modelled(i, i) == Approx(1.0).margin(0.3));
    }
  }
  std::printf(
      "MC/modelled variance after 10 s: vx %.2f vy %.2f vz %.2f phi_x %.2f phi_y %.2f phi_z %.2f theta_x %.2f\n",
      empirical(4, 4) / modelled(4, 4), empirical(5, 5) / modelled(5, 5), empirical(6, 6) / modelled(6, 6),
      empirical(7, 7) / modelled(7, 7), empirical(8, 8) / modelled(8, 8), empirical(9, 9) / modelled(9, 9),
      empirical(0, 0) / modelled(0, 0));
}

TEST_CASE("the block-structured predict equals the dense discretisation", "[ekf]") {
  Filter filter = makeFilter();
  const InsState truth = truthState();
  const auto sats = visible(truth);
  for (const auto& s : sats) addSatellite(filter, s.id, 3.0);
  BlockSpec constant{"test.constant", Eigen::Vector2d(0.1, -0.2), Eigen::Vector2d(0.5, 0.7),
                     std::numeric_limits<double>::infinity(), {}};
  filter.addBlock(constant);
  const Eigen::Vector3d r_e = earth::geodeticToEcef(truth.position());
  for (const auto& s : sats) {  // correlate the satellite biases with the rest
    const gnss::KeplerEphemeris e = ephemerisOf(s.id);
    REQUIRE(update(filter, PseudorangeModel{e, epoch(), gnss::receiveGeometry(e, epoch(), r_e).range_m, 1.5}, truth)
                .accepted());
  }
  const ErrorDynamicsInput in{truth, Eigen::Vector3d(0.3, 0.0, -9.8), BaroLoopConfig{}, std::nullopt};
  // The dense model: the fixed states' F and Q, then each block's
  // Gauss-Markov rate -1/tau and density 2 sigma^2 / tau (zero for a constant).
  const Eigen::Index n = filter.x().size(), nf = idx::kFixedSize;
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(n, n), Q = Eigen::MatrixXd::Zero(n, n);
  F.topLeftCorner(nf, nf) = errorDynamicsMatrix(in, filter.config().noise);
  Q.topLeftCorner(nf, nf) = continuousProcessNoise(in, filter.config().noise);
  for (const auto& b : filter.layout().blocks())
    for (Eigen::Index i = b.slice.start; i < b.slice.end(); ++i)
      if (std::isfinite(b.tau_s)) {
        F(i, i) = -1.0 / b.tau_s;
        Q(i, i) = 2.0 * std::pow(b.stationary_sigma[i - b.slice.start], 2) / b.tau_s;
      }
  const DiscreteModel d = discretise(F, Q, 1.0);
  const Eigen::MatrixXd P_dense = d.Phi * filter.P() * d.Phi.transpose() + d.Qd;
  const Eigen::VectorXd x_dense = d.Phi * filter.x();
  const Slice c = *filter.layout().block("test.constant");
  const Eigen::Vector2d constant_before = seg(filter.x(), c);
  const double constant_variance = filter.P()(c.start, c.start);
  const double t_before = filter.time_s();
  filter.predict(1.0, in);
  CHECK(filter.time_s() == Approx(t_before + 1.0));
  const Eigen::VectorXd s = P_dense.diagonal().cwiseSqrt();
  const Eigen::MatrixXd scaled = s.cwiseInverse().asDiagonal() * (filter.P() - P_dense) * s.cwiseInverse().asDiagonal();
  CHECK(scaled.cwiseAbs().maxCoeff() < 1e-9);
  CHECK((filter.x() - x_dense).cwiseAbs().maxCoeff() < 1e-9 * (1.0 + x_dense.cwiseAbs().maxCoeff()));
  // The random constant keeps its value and variance.
  CHECK(seg(filter.x(), c) == constant_before);
  CHECK(filter.P()(c.start, c.start) == constant_variance);
}

TEST_CASE("each satellite bias relaxes to its own stationary sigma", "[ekf]") {
  Filter filter = makeFilter();  // default stationary sigma 2 m, tau 3600 s
  const gnss::SatelliteId low{gnss::System::Gps, 3}, high{gnss::System::Gps, 4};
  addSatellite(filter, low, 0.5, 0.0, 6.0);
  addSatellite(filter, high, 0.5);
  CHECK_THROWS_AS(addSatellite(filter, {gnss::System::Gps, 5}, 1.0, 0.0, -1.0), std::invalid_argument);
  const ErrorDynamicsInput in{truthState(), Eigen::Vector3d(0.0, 0.0, -9.8), BaroLoopConfig{}, std::nullopt};
  const double tau = 3600.0;  // addSatellite
  const double dt = 10.0;
  const int steps = 360;
  for (int k = 0; k < steps; ++k) filter.predict(dt, in);
  // P(t) = s^2 + (P0 - s^2) e^{-2 t / tau} for a first-order Gauss-Markov process.
  const double decay = std::exp(-2.0 * steps * dt / tau);
  const auto expected = [&](double s) { return s * s + (0.25 - s * s) * decay; };
  CHECK(filter.P()(satelliteIndex(filter, low), satelliteIndex(filter, low)) ==
        Approx(expected(6.0)).epsilon(1e-9));
  CHECK(filter.P()(satelliteIndex(filter, high), satelliteIndex(filter, high)) ==
        Approx(expected(2.0)).epsilon(1e-9));
  // Removing one keeps the other's model.
  REQUIRE(filter.removeBlock(satelliteBlockName(low)));
  const double before = filter.P()(satelliteIndex(filter, high), satelliteIndex(filter, high));
  filter.predict(dt, in);
  const double a = std::exp(-dt / tau);
  CHECK(filter.P()(satelliteIndex(filter, high), satelliteIndex(filter, high)) ==
        Approx(before * a * a + 4.0 * (1.0 - a * a)).epsilon(1e-9));
}
