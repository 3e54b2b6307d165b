// Fusion benchmarks: one INS mechanization step, trajectory generation, the
// IMU simulator and one epoch of the GNSS/baro-INS filter.
//   build/bin/bench_fusion --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/error_dynamics.hpp"
#include "hybridnav/fusion/error_state.hpp"
#include "hybridnav/fusion/gnss_ephemeris.hpp"
#include "hybridnav/fusion/imu.hpp"
#include "hybridnav/fusion/ins.hpp"
#include "hybridnav/fusion/pseudorange_model.hpp"
#include "hybridnav/fusion/trajectory.hpp"
#include "hybridnav/fusion/video_model.hpp"

namespace {

using namespace hybridnav::fusion;

TrajectorySpec cruiseSpec() {
  TrajectorySpec spec;
  spec.anchor = Anchor::Start;
  spec.start = {0.7616, 0.0239, 3000.0};
  spec.initial_speed_mps = 150.0;
  SegmentSpec turn;
  turn.kind = SegmentKind::Turn;
  turn.duration_s = 60.0;
  turn.bank_rad = 0.4;
  spec.segments = {turn};
  return spec;
}

void BM_InsStep(benchmark::State& state) {
  const Trajectory trajectory(cruiseSpec());
  TrajectoryGenerator generator(trajectory);
  std::vector<ImuIncrement> increments;
  while (generator.step()) increments.push_back(generator.increment());
  TrajectoryGenerator start(trajectory);
  const TrajectoryState& s0 = start.state();
  Ins ins(makeInsState(0.0, s0.position, s0.v_n, s0.euler_rad), BaroLoopConfig{});
  ins.setBaroAltitude(s0.position.h_m);
  std::size_t k = 0;
  for (auto _ : state) {
    ins.step(increments[k]);
    if (++k == increments.size()) k = 0;
    benchmark::DoNotOptimize(ins.state());
  }
}
BENCHMARK(BM_InsStep);

void BM_TrajectoryStep(benchmark::State& state) {
  const Trajectory trajectory(cruiseSpec());
  auto generator = std::make_unique<TrajectoryGenerator>(trajectory);
  for (auto _ : state) {
    if (!generator->step()) {
      state.PauseTiming();
      generator = std::make_unique<TrajectoryGenerator>(trajectory);
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(generator->increment());
  }
}
BENCHMARK(BM_TrajectoryStep);

void BM_ImuSimulatorStep(benchmark::State& state) {
  ImuSimulator imu(ImuErrorSpec::forClass(ImuClass::A), 0.01, 1);
  ImuIncrement truth;
  truth.dt_s = 0.01;
  truth.dv_b = {0.0, 0.0, -0.098};
  for (auto _ : state) benchmark::DoNotOptimize(imu.measure(truth));
}
BENCHMARK(BM_ImuSimulatorStep);

// The 18 fixed states of a class A filter with the given position angle
// (rad), height (m), clock bias (m) and drift (m/s) sigmas, no gate (every
// update costs the same).
Filter classAFilter(double position_angle_sigma, double height_sigma, double clock_sigma, double drift_sigma) {
  Eigen::VectorXd sigma(idx::kFixedSize);
  seg(sigma, idx::kPosAngle).setConstant(position_angle_sigma);
  sigma[idx::kH] = height_sigma;
  sigma[idx::kAB] = 1e-4;
  seg(sigma, idx::kVel).setConstant(0.05);
  seg(sigma, idx::kAtt).setConstant(1e-4);
  seg(sigma, idx::kGyroBias).setConstant(5e-8);
  seg(sigma, idx::kAccelBias).setConstant(5e-4);
  sigma[idx::kCb] = clock_sigma;
  sigma[idx::kCd] = drift_sigma;
  FilterConfig config;
  config.noise = ProcessNoiseConfig::fromImuSpec(ImuErrorSpec::forClass(ImuClass::A));
  config.noise.baro_noise_sigma_m = 5.0;
  config.gate.enabled = false;
  return Filter(Eigen::VectorXd::Zero(idx::kFixedSize), sigma.cwiseAbs2().asDiagonal(), config);
}

// One 1 Hz epoch of the GNSS/baro-INS filter as HybridFilter runs it: 10
// predictions of 0.1 s (its predict period) and one pseudorange update per
// tracked satellite, the state holding the 18 fixed states plus one bias per
// satellite. Arguments: satellites (18 is typical for gps+gal-dual over
// Toulouse with a 5 deg mask), predictions per epoch.
void BM_FilterEpoch(benchmark::State& state) {
  const auto satellites = static_cast<std::size_t>(state.range(0));
  const auto predictions = static_cast<int>(state.range(1));
  const gnss::GpsTime t = gnss::GpsTime::fromCalendar(2026, 6, 1, 8, 0, 0.0);
  const InsState nav = makeInsState(0.0, {43.6 * M_PI / 180.0, 1.37 * M_PI / 180.0, 800.0},
                                    Eigen::Vector3d(60.0, -30.0, 3.0), Eigen::Vector3d(0.02, 0.05, 2.4), 0.0);
  std::vector<gnss::KeplerEphemeris> orbits = gnss::gpsNominalConstellation();
  for (const auto& e : gnss::galileoNominalConstellation()) orbits.push_back(e);
  // The satellites in view, repeated if the sky holds fewer than asked for
  // (a bias state per entry; the cost depends on the count only).
  const Eigen::Vector3d r_e = earth::geodeticToEcef(nav.position());
  std::vector<PseudorangeModel> models;
  for (std::size_t pass = 0; models.size() < satellites && pass < 4; ++pass) {
    for (const auto& e : orbits) {
      if (models.size() == satellites) break;
      const gnss::SatelliteGeometry g = gnss::receiveGeometry(e, t, r_e);
      if (g.elevation_rad < 5.0 * M_PI / 180.0) continue;
      models.push_back(PseudorangeModel{e, t, g.range_m + 3.0, 3.0});
    }
  }
  const Filter initial = classAFilter(1e-6, 3.0, 300.0, 3.0);
  ErrorDynamicsInput input;
  input.nav = nav;
  input.f_b_mps2 = {0.0, 0.0, -9.81};
  input.baro_loop = BaroLoopConfig{};
  Filter filter = initial;
  // Bias states are keyed by satellite id: give repeated entries distinct ids.
  std::vector<gnss::SatelliteId> ids;
  for (std::size_t i = 0; i < models.size(); ++i) {
    gnss::SatelliteId id = models[i].ephemeris.id;
    id.prn = static_cast<int>(100 + i);
    ids.push_back(id);
    models[i].ephemeris.id = id;
    filter.addBlock({satelliteBlockName(id), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1), 1800.0,
                     Eigen::VectorXd::Ones(1)});
  }
  const Filter start = filter;
  long epochs = 0;
  for (auto _ : state) {
    for (int k = 0; k < predictions; ++k) filter.predict(1.0 / predictions, input);
    for (const auto& m : models) benchmark::DoNotOptimize(filter.update("gnss", filter.time_s(), m, nav));
    if (++epochs % 600 == 0) {  // keep P from collapsing over long runs
      state.PauseTiming();
      filter = start;
      state.ResumeTiming();
    }
  }
  state.counters["states"] = static_cast<double>(filter.x().size());
}
BENCHMARK(BM_FilterEpoch)->Args({18, 10})->Args({18, 1})->Args({8, 10})->Unit(benchmark::kMicrosecond);

// One 10 Hz video epoch as the run loop processes it: a prediction of 0.1 s
// and the four threshold corners' camera angles (four 2-D pinhole updates,
// each with its corner's 2-state measurement-error block), the state holding
// the 18 fixed states, 12 satellite biases and the 8 corner states (38).
void BM_FilterVideoEpoch(benchmark::State& state) {
  const InsState nav = makeInsState(0.0, {43.6 * M_PI / 180.0, 1.37 * M_PI / 180.0, 300.0},
                                    Eigen::Vector3d(-50.0, 45.0, 3.5), Eigen::Vector3d(0.0, -0.05, 2.4), 0.0);
  Filter filter = classAFilter(3e-7, 2.0, 3.0, 0.3);
  for (int i = 0; i < 12; ++i)
    filter.addBlock({"sat.B" + std::to_string(i), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1), 1800.0,
                     Eigen::VectorXd::Ones(1)});
  // The four corners of a 45 m wide runway threshold 3 km ahead, 300 m below.
  const earth::Geodetic& p = nav.position();
  const double heading = 2.4;
  const Eigen::Vector2d along(std::cos(heading), std::sin(heading)), across(-along.y(), along.x());
  std::vector<VideoAngleModel> corners;
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector2d d = (3000.0 + (c / 2) * 3000.0) * along + ((c % 2) ? 22.5 : -22.5) * across;
    VideoAngleModel m;
    m.landmark_e = earth::geodeticToEcef(earth::addNedOffset(p, {d.x(), d.y(), 300.0}));
    m.cov_rad2 = Eigen::Matrix2d::Identity() * 1e-8;  // 0.1 mrad: half a pixel of a 50 deg, 1280 px camera
    m.bias_block = "video.bias.corner" + std::to_string(c);
    filter.addBlock({m.bias_block, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Constant(2, 1e-4), 5.0,
                     Eigen::VectorXd::Constant(2, 1e-4)});
    corners.push_back(m);
  }
  for (auto& m : corners) m.alpha_rad = m.predict(nav, filter.x(), filter.layout()) + Eigen::Vector2d(1e-4, -1e-4);
  ErrorDynamicsInput input;
  input.nav = nav;
  input.f_b_mps2 = {0.0, 0.0, -9.81};
  input.baro_loop = BaroLoopConfig{};
  {
    Filter check = filter;
    for (const auto& m : corners)
      if (!check.update("video", check.time_s(), m, nav).accepted()) {
        state.SkipWithError("a corner's update was not accepted: the benchmark would time a refusal");
        return;
      }
  }
  const Filter start = filter;
  long epochs = 0;
  for (auto _ : state) {
    filter.predict(0.1, input);
    for (const auto& m : corners) benchmark::DoNotOptimize(filter.update("video", filter.time_s(), m, nav));
    if (++epochs % 600 == 0) {  // keep P from collapsing over long runs
      state.PauseTiming();
      filter = start;
      state.ResumeTiming();
    }
  }
  state.counters["states"] = static_cast<double>(filter.x().size());
}
BENCHMARK(BM_FilterVideoEpoch)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
