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
  Eigen::VectorXd sigma(idx::kFixedSize);
  seg(sigma, idx::kPosAngle).setConstant(1e-6);
  sigma[idx::kH] = 3.0;
  sigma[idx::kAB] = 1e-4;
  seg(sigma, idx::kVel).setConstant(0.05);
  seg(sigma, idx::kAtt).setConstant(1e-4);
  seg(sigma, idx::kGyroBias).setConstant(5e-8);
  seg(sigma, idx::kAccelBias).setConstant(5e-4);
  sigma[idx::kCb] = 300.0;
  sigma[idx::kCd] = 3.0;
  FilterConfig config;
  config.noise = ProcessNoiseConfig::fromImuSpec(ImuErrorSpec::forClass(ImuClass::A));
  config.noise.baro_noise_sigma_m = 5.0;
  config.gate.enabled = false;  // every update costs the same
  const Filter initial(Eigen::VectorXd::Zero(idx::kFixedSize), sigma.cwiseAbs2().asDiagonal(), config);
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

}  // namespace

BENCHMARK_MAIN();
