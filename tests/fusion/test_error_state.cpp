// Error state of the filter (thesis eq. 5.16): applyError / errorBetween are
// inverses, and the analytic error dynamics F (thesis 5.4, appendix C) agree
// with a central-difference Jacobian of the real nonlinear INS (Ins::step):
// both a perturbed and the unperturbed state are propagated with the same
// increments and the errors between them differenced at the end (the
// Basalt / manif way of testing a Jacobian through the error definition).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/fusion/error_dynamics.hpp"
#include "hybridnav/fusion/error_state.hpp"
#include "hybridnav/fusion/ins.hpp"
#include "hybridnav/geometry/rotation.hpp"

using namespace hybridnav::fusion;
using hybridnav::geometry::kDegToRad;

namespace {

// A turning, accelerating, climbing aircraft at Toulouse, with a wander angle.
InsState manoeuvringState(double wander_rad = 0.7) {
  const earth::Geodetic p{43.6 * kDegToRad, 1.37 * kDegToRad, 1500.0};
  return makeInsState(0.0, p, Eigen::Vector3d(70.0, 40.0, -5.0), Eigen::Vector3d(0.35, 0.06, 0.5), wander_rad);
}

// Body rate (turn and roll rate) and specific force (longitudinal
// acceleration, load factor above one) held over the interval.
const Eigen::Vector3d kOmega_ib_b(0.02, 0.03, 0.08);
const Eigen::Vector3d kF_b(1.5, 0.8, -10.9);
constexpr double kDt = 0.01;

ImuIncrement increment(int k, const Eigen::Vector3d& gyro_bias = Eigen::Vector3d::Zero(),
                       const Eigen::Vector3d& accel_bias = Eigen::Vector3d::Zero()) {
  ImuIncrement inc;
  inc.dt_s = kDt;
  inc.t_s = (k + 1) * kDt;
  inc.dtheta_b = (kOmega_ib_b + gyro_bias) * kDt;
  inc.dv_b = (kF_b + accel_bias) * kDt;
  return inc;
}

// Baro altitude sequence shared by every run of one Jacobian (the loop error
// then differs between runs by the height error only, as in the model).
double baroAltitude(const InsState& start, int k) {
  return start.h_m + 2.0 + 5.0 * k * kDt;
}

InsState propagate(const InsState& start, int steps, const std::optional<BaroLoopConfig>& baro,
                   const InsState& baro_reference, const Eigen::Vector3d& gyro_bias = Eigen::Vector3d::Zero(),
                   const Eigen::Vector3d& accel_bias = Eigen::Vector3d::Zero(),
                   std::vector<InsState>* trace = nullptr) {
  Ins ins(start, baro);
  for (int k = 0; k < steps; ++k) {
    if (baro) ins.setBaroAltitude(baroAltitude(baro_reference, k));
    if (trace) trace->push_back(ins.state());
    ins.step(increment(k, gyro_bias, accel_bias));
  }
  if (trace) trace->push_back(ins.state());
  return ins.state();
}

// Perturbation (and comparison scale) of each state: about the size of
// the errors the filter meets.
Eigen::VectorXd perturbationScales() {
  Eigen::VectorXd s(idx::kFixedSize);
  seg(s, idx::kPosAngle).setConstant(2e-7);  // ~1.3 m
  s[idx::kH] = 1.0;
  s[idx::kAB] = 1e-3;
  seg(s, idx::kVel).setConstant(0.1);
  seg(s, idx::kAtt).setConstant(1e-4);
  seg(s, idx::kGyroBias).setConstant(1e-5);   // 2 deg/h
  seg(s, idx::kAccelBias).setConstant(1e-3);  // 100 micro-g
  s[idx::kCb] = 1.0;
  s[idx::kCd] = 0.1;
  return s;
}

ProcessNoiseConfig constantBiases() {
  ProcessNoiseConfig noise;
  noise.gyro_bias_tau_s = std::numeric_limits<double>::infinity();
  noise.accel_bias_tau_s = std::numeric_limits<double>::infinity();
  return noise;
}

struct JacobianComparison {
  Eigen::MatrixXd numeric;   // columns 0..kAccelBias.end(), INS rows, scaled
  Eigen::MatrixXd analytic;  // same
  double max_abs_diff = 0.0;
  double max_entry = 0.0;
};

// Phi over `steps` IMU steps: numeric (central differences through
// applyError/errorBetween and the bias-perturbed increments) against the
// product of the discretised analytic F along the reference trajectory.
JacobianComparison compareTransition(const InsState& start, int steps, const std::optional<BaroLoopConfig>& baro) {
  const Eigen::VectorXd scale = perturbationScales();
  const Eigen::Index n_cols = idx::kAccelBias.end();
  const Eigen::Index n_rows = idx::kIns.size;
  const ProcessNoiseConfig noise = constantBiases();

  std::vector<InsState> trace;
  const InsState reference =
      propagate(start, steps, baro, start, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), &trace);

  Eigen::MatrixXd numeric(n_rows, n_cols);
  for (Eigen::Index j = 0; j < n_cols; ++j) {
    Eigen::VectorXd e_plus, e_minus;
    if (j < idx::kIns.end()) {
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(idx::kFixedSize);
      dx[j] = scale[j];
      e_plus = errorBetween(propagate(applyError(start, dx), steps, baro, start), reference);
      e_minus = errorBetween(propagate(applyError(start, -dx), steps, baro, start), reference);
    } else {
      Eigen::Vector3d bg = Eigen::Vector3d::Zero(), ba = Eigen::Vector3d::Zero();
      if (j < idx::kGyroBias.end())
        bg[j - idx::kGyroBias.start] = scale[j];
      else
        ba[j - idx::kAccelBias.start] = scale[j];
      e_plus = errorBetween(propagate(start, steps, baro, start, bg, ba), reference);
      e_minus = errorBetween(propagate(start, steps, baro, start, -bg, -ba), reference);
    }
    numeric.col(j) = (e_plus - e_minus) / (2.0 * scale[j]);
  }

  Eigen::MatrixXd phi = Eigen::MatrixXd::Identity(idx::kFixedSize, idx::kFixedSize);
  for (int k = 0; k < steps; ++k) {
    const ErrorDynamicsInput a{trace[static_cast<std::size_t>(k)], kF_b, baro, std::nullopt};
    const ErrorDynamicsInput b{trace[static_cast<std::size_t>(k + 1)], kF_b, baro, std::nullopt};
    const Eigen::MatrixXd F =
        0.5 * (errorDynamicsMatrix(a, noise) + errorDynamicsMatrix(b, noise));
    phi = discretise(F, Eigen::MatrixXd::Zero(idx::kFixedSize, idx::kFixedSize), kDt).Phi * phi;
  }

  JacobianComparison c;
  const Eigen::VectorXd row_scale = scale.head(n_rows).cwiseInverse();
  c.numeric = row_scale.asDiagonal() * numeric * scale.head(n_cols).asDiagonal();
  c.analytic = row_scale.asDiagonal() * phi.topLeftCorner(n_rows, n_cols) * scale.head(n_cols).asDiagonal();
  c.max_abs_diff = (c.numeric - c.analytic).cwiseAbs().maxCoeff();
  c.max_entry = c.analytic.cwiseAbs().maxCoeff();
  return c;
}

struct NamedSlice {
  const char* name;
  Slice slice;
};
const NamedSlice kBlocks[] = {{"theta", idx::kPosAngle}, {"h", idx::kHeight}, {"a_B", idx::kBaroComp},
                              {"v", idx::kVel},          {"phi", idx::kAtt},  {"b_g", idx::kGyroBias},
                              {"b_a", idx::kAccelBias}};

// Per block of Phi - I (rows: INS states, columns: INS states and biases):
// the largest difference relative to the largest entry of the block, for
// the blocks whose analytic entries are above `floor` (scaled units; the
// central differences' own error is about 1e-10). Returns the worst
// relative difference.
double blockReport(const char* name, const JacobianComparison& c, double floor) {
  const Eigen::MatrixXd id = Eigen::MatrixXd::Identity(c.analytic.rows(), c.analytic.cols());
  const Eigen::MatrixXd ana = c.analytic - id;
  const Eigen::MatrixXd num = c.numeric - id;
  double worst = 0.0;
  std::printf("%s: max |Phi_num - Phi_F| = %.2e (scaled)\n", name, c.max_abs_diff);
  for (const auto& r : kBlocks) {
    if (r.slice.start >= idx::kIns.end()) continue;
    for (const auto& col : kBlocks) {
      const double size = sub(ana, r.slice, col.slice).cwiseAbs().maxCoeff();
      if (size < floor) continue;
      // Phi_theta,theta - I is the one block F neglects (e^2 curvature
      // gradient, error_dynamics.hpp): its difference is in max_abs_diff.
      if (r.slice.start == idx::kPosAngle.start && col.slice.start == idx::kPosAngle.start) continue;
      const double diff = (sub(num, r.slice, col.slice) - sub(ana, r.slice, col.slice)).cwiseAbs().maxCoeff();
      worst = std::max(worst, diff / size);
      std::printf("  d%-5s/d%-5s |Phi-I| %.2e  relative difference %.2e\n", r.name, col.name, size, diff / size);
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("applyError and errorBetween are inverses", "[error_state]") {
  const InsState truth = manoeuvringState();
  Eigen::VectorXd dx(idx::kIns.size);
  dx << 3e-6, -2e-6, 12.0, 1e-3, 0.4, -0.3, 0.2, 2e-3, -1e-3, 5e-3;
  const InsState nav = applyError(truth, dx);
  CHECK((errorBetween(nav, truth) - dx).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((seg(errorBetween(nav, truth), idx::kPosAngle) - seg(dx, idx::kPosAngle)).cwiseAbs().maxCoeff() < 1e-15);

  const InsState back = removeError(nav, dx);
  CHECK((back.C_w2e - truth.C_w2e).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(back.h_m == Approx(truth.h_m).margin(1e-9));
  CHECK((back.v_w - truth.v_w).norm() < 1e-12);
  CHECK(back.q_b2w.angularDistance(truth.q_b2w) < 1e-14);
  CHECK(back.baro_compensator_mps2 == Approx(truth.baro_compensator_mps2).margin(1e-15));

  SECTION("a truth in another wander frame is aligned first") {
    // Same physical truth with wander angle 0 instead of 0.7.
    const InsState truth0 = manoeuvringState(0.0);
    const Eigen::VectorXd e = errorBetween(nav, truth0);
    CHECK((e - dx).cwiseAbs().maxCoeff() < 1e-9);
    const InsState aligned = alignWanderFrame(truth0, nav.C_w2e);
    const InsState rebuilt = applyError(aligned, e);
    CHECK((rebuilt.C_w2e - nav.C_w2e).cwiseAbs().maxCoeff() < 1e-14);
    CHECK((rebuilt.v_w - nav.v_w).norm() < 1e-12);
    CHECK(rebuilt.q_b2w.angularDistance(nav.q_b2w) < 1e-13);
    // Alignment changes the frame only.
    const earth::Geodetic p0 = truth0.position(), p1 = aligned.position();
    CHECK(p1.lat_rad == Approx(p0.lat_rad).margin(1e-15));
    CHECK(p1.lon_rad == Approx(p0.lon_rad).margin(1e-15));
    CHECK((aligned.velocity_n() - truth0.velocity_n()).norm() < 1e-12);
    CHECK((aligned.C_b2n() - truth0.C_b2n()).cwiseAbs().maxCoeff() < 1e-14);
  }

  SECTION("position angles are thesis eq. 5.15 in metres") {
    // A pure 10 m north error: dtheta_E = -dlat, dtheta_N = 0.
    const earth::Geodetic p = truth.position();
    const earth::Geodetic north = earth::addNedOffset(p, Eigen::Vector3d(10.0, 0.0, 0.0));
    InsState moved = truth;
    moved.C_w2e = earth::C_w2e(north.lat_rad, north.lon_rad, 0.7);
    const Eigen::VectorXd e = errorBetween(moved, truth);
    const double w = 0.7;
    const double dtheta_e = -(north.lat_rad - p.lat_rad);
    // eq. 5.13 with dtheta_N = 0
    CHECK(e[0] == Approx(dtheta_e * std::sin(w)).epsilon(1e-6));
    CHECK(e[1] == Approx(dtheta_e * std::cos(w)).epsilon(1e-6));
    const Eigen::Vector2d dr_w = positionAnglesToMetres_w(moved, seg(e, idx::kPosAngle));
    const Eigen::Vector2d dr_n = hybridnav::geometry::rotationZ(w).topLeftCorner<2, 2>() * dr_w;
    CHECK(dr_n.x() == Approx(10.0).epsilon(1e-5));
    CHECK(std::abs(dr_n.y()) < 1e-4);
  }
}

TEST_CASE("F agrees with a central-difference Jacobian of Ins::step", "[error_state][jacobian]") {
  const InsState start = manoeuvringState();
  const int steps = 200;  // 2 s at 100 Hz

  SECTION("free inertial vertical channel") {
    const JacobianComparison c = compareTransition(start, steps, std::nullopt);
    // Worst block: dphi/dtheta (2e-7 scaled) at 2e-3, the e^2 curvature
    // gradient F neglects; the large blocks agree to 1e-4 and better.
    CHECK(blockReport("free inertial, 2 s", c, 1e-10) < 5e-3);
    CHECK(c.max_abs_diff < 1e-6);
  }
  SECTION("third-order baro-inertial loop") {
    BaroLoopConfig baro;
    baro.time_constant_s = 20.0;  // faster than the default to make the loop terms visible in 2 s
    const JacobianComparison c = compareTransition(start, steps, baro);
    // The baro-loop blocks differ by up to 2e-2 of their size (the a_B row,
    // and dphi/da_B at 2e-10 scaled), from the INS' Euler integration of the
    // loop (below): with a 500 Hz INS the differences are five times smaller.
    CHECK(blockReport("baro loop, 2 s", c, 1e-10) < 3e-2);
    // The INS integrates the loop gains with Euler steps (a factor 1 - K1 dt
    // per step where e^{-K1 dt} is exact): K1^2 dt^2 / 2 per step, 2.2e-4 over
    // 200 steps at K1 = 0.15 1/s. That is the mechanization's discretisation,
    // not a modelling error of F (it vanishes with dt).
    CHECK(c.max_abs_diff < 3e-4);
  }
  SECTION("level, unaccelerated, wander angle zero") {
    const InsState level = makeInsState(0.0, {10.0 * kDegToRad, -60.0 * kDegToRad, 300.0},
                                        Eigen::Vector3d(0.0, 90.0, 0.0), Eigen::Vector3d::Zero(), 0.0);
    const JacobianComparison c = compareTransition(level, steps, std::nullopt);
    CHECK(blockReport("second state, 2 s", c, 1e-10) < 5e-3);
    CHECK(c.max_abs_diff < 1e-6);
  }
}

TEST_CASE("bias and clock blocks of Phi", "[error_state]") {
  ProcessNoiseConfig noise;
  noise.gyro_bias_tau_s = 600.0;
  noise.accel_bias_tau_s = 300.0;
  const ErrorDynamicsInput in{manoeuvringState(), kF_b, std::nullopt, std::nullopt};
  const double dt = 1.0;
  const DiscreteModel d = discretise(errorDynamicsMatrix(in, noise), continuousProcessNoise(in, noise), dt);
  CHECK(d.Phi(idx::kGyroBias.start, idx::kGyroBias.start) == Approx(std::exp(-dt / 600.0)).epsilon(1e-8));
  CHECK(d.Phi(idx::kAccelBias.start, idx::kAccelBias.start) == Approx(std::exp(-dt / 300.0)).epsilon(1e-8));
  CHECK(d.Phi(idx::kCb, idx::kCd) == Approx(dt));
  CHECK(d.Phi(idx::kCb, idx::kCb) == Approx(1.0));

  // The specific force may be given in w (mean over a long prediction interval).
  ErrorDynamicsInput in_w = in;
  in_w.f_w_mps2 = in.nav.q_b2w.toRotationMatrix() * kF_b;
  in_w.f_b_mps2.setZero();
  CHECK((errorDynamicsMatrix(in_w, noise) - errorDynamicsMatrix(in, noise)).cwiseAbs().maxCoeff() < 1e-15);
}

TEST_CASE("a correlation time far below the prediction period discretises exactly", "[error_state]") {
  // The order-4 series alone diverges for |F| dt >> 1 (a sensor bias of 1 ms
  // correlation time predicted over 0.1 s); scaling and squaring keeps
  // Phi = e^{-dt/tau} and Q_d = sigma^2 (1 - e^{-2 dt / tau}) of the Gauss-Markov process.
  ProcessNoiseConfig noise = ProcessNoiseConfig::fromImuSpec(ImuErrorSpec::forClass(ImuClass::A));
  for (const double tau : {1e-3, 5e-3, 0.05}) {
    noise.gyro_bias_tau_s = tau;
    noise.accel_bias_tau_s = 2.0 * tau;
    noise.gyro_bias_sigma_radps = 1e-6;
    noise.accel_bias_sigma_mps2 = 1e-3;
    const ErrorDynamicsInput in{manoeuvringState(), kF_b, std::nullopt, std::nullopt};
    const double dt = 0.1;
    const DiscreteModel d = discretise(errorDynamicsMatrix(in, noise), continuousProcessNoise(in, noise), dt);
    INFO("tau " << tau);
    REQUIRE(d.Phi.allFinite());
    REQUIRE(d.Qd.allFinite());
    const Eigen::Index g = idx::kGyroBias.start, a = idx::kAccelBias.start;
    CHECK(d.Phi(g, g) == Approx(std::exp(-dt / tau)).margin(1e-12));
    CHECK(d.Qd(g, g) == Approx(1e-12 * (1.0 - std::exp(-2.0 * dt / tau))).epsilon(1e-6));
    CHECK(d.Qd(a, a) == Approx(1e-6 * (1.0 - std::exp(-dt / tau))).epsilon(1e-6));
  }
}

TEST_CASE("discrete process noise matches the Van Loan integral", "[error_state]") {
  ProcessNoiseConfig noise = ProcessNoiseConfig::fromImuSpec(ImuErrorSpec::forClass(ImuClass::BMinus));
  noise.baro_noise_sigma_m = 5.0;
  BaroLoopConfig baro;
  const ErrorDynamicsInput in{manoeuvringState(), kF_b, baro, std::nullopt};
  const Eigen::Index n = idx::kFixedSize;
  const Eigen::MatrixXd F = errorDynamicsMatrix(in, noise);
  const Eigen::MatrixXd Qc = continuousProcessNoise(in, noise);
  noise.validate();
  const double dt = 1.0;
  // Reference: P' = F P + P F^T + Qc integrated with 2000 small discrete steps.
  const int substeps = 2000;
  const double h = dt / substeps;
  const DiscreteModel fine = discretise(F, Qc, h);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < substeps; ++i) Q = fine.Phi * Q * fine.Phi.transpose() + fine.Qd;
  const DiscreteModel coarse = discretise(F, Qc, dt);
  // Compare with correlation-like scaling (each entry by its diagonal).
  const Eigen::VectorXd d = Q.diagonal().cwiseSqrt();
  double worst = 0.0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      if (d[i] > 0.0 && d[j] > 0.0) worst = std::max(worst, std::abs(coarse.Qd(i, j) - Q(i, j)) / (d[i] * d[j]));
  std::printf("Q_d series vs 2000-step integral over 1 s: max scaled difference %.2e\n", worst);
  CHECK(worst < 1e-3);
  CHECK((coarse.Qd - coarse.Qd.transpose()).cwiseAbs().maxCoeff() == 0.0);
}
