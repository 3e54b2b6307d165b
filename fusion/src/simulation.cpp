#include "hybridnav/fusion/simulation.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <chrono>
#include <deque>

#include "hybridnav/fusion/gnss_files.hpp"
#include "hybridnav/fusion/simulated_sources.hpp"
#include "hybridnav/fusion/validation.hpp"
#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::fusion {

void Scenario::validate() const {
  trajectory.validate();
  imu.validate();
  baro.validate();
  baro_loop.validate();
  gnss.simulator.validate();
  wss.validate();
  video.validate();
  if (!gnss.start.finite()) throw std::invalid_argument("key 'gnss.start': accepted a GPS date and time");
  requireRange("gnss.start_spread_s", gnss.start_spread_s, 0.0, 604800.0, "s");
  if (gnss.outage_start_s) requireRange("gnss.outage_start_s", *gnss.outage_start_s, 0.0, 1e7, "s");
  requireRange("gnss.outage_duration_s", gnss.outage_duration_s, 0.0, 1e7, "s");
  constexpr auto fail = failKey;
  if (!(output_rate_hz > 0.0 && output_rate_hz <= trajectory.imu_rate_hz))
    fail("output.rate_hz", output_rate_hz, "range (0, imu.rate_hz]");
  if (!(run_start_s >= 0.0)) fail("run.start_s", run_start_s, "a value >= 0 s");
  if (!std::isfinite(run_duration_s)) fail("run.duration_s", run_duration_s, "a finite value (negative: to the end)");
}

NavError navError(const NavSample& estimate, const NavSample& truth) {
  NavError e;
  e.t_s = estimate.t_s;
  e.position_n_m = earth::nedOffset(truth.position, estimate.position);
  e.velocity_n_mps = estimate.v_n - truth.v_n;
  e.euler_rad = estimate.euler_rad - truth.euler_rad;
  for (int i = 0; i < 3; ++i) e.euler_rad[i] = geometry::wrapPi(e.euler_rad[i]);
  return e;
}

namespace {

NavSample sampleOf(const TrajectoryState& s) { return {s.t_s, s.position, s.v_n, s.euler_rad}; }

NavSample sampleOf(const InsState& s) { return {s.t_s, s.position(), s.velocity_n(), s.euler_n()}; }

}  // namespace

std::vector<gnss::KeplerEphemeris> loadEphemerides(const GnssScenario& gnss) {
  namespace g = fusion::gnss;
  if (gnss.ephemeris == "nominal") {
    std::vector<g::KeplerEphemeris> all = g::gpsNominalConstellation();
    const std::vector<g::KeplerEphemeris> galileo = g::galileoNominalConstellation();
    all.insert(all.end(), galileo.begin(), galileo.end());
    return all;
  }
  const std::string& f = gnss.ephemeris;
  const bool yuma = f.size() > 4 && (f.ends_with(".alm") || f.ends_with(".yuma") || f.ends_with(".txt"));
  return yuma ? g::readYumaAlmanac(f, gnss.yuma_week) : g::readRinexNavigation(f);
}

Eigen::Vector3d initialAttitudeSigma(const Scenario& scenario, double lat_rad) {
  const InitialErrorSpec& init = scenario.init;
  if (!init.attitude_from_alignment) return init.attitude_sigma_rad;
  // Self-alignment residuals: levelling balances the horizontal accel bias
  // with tilt, gyrocompassing the east gyro bias with heading.
  const double g = earth::kStandardGravity_mps2;
  const double tilt = std::hypot(scenario.imu.accel.bias_repeatability, scenario.imu.accel.bias_instability) / g;
  const double heading = std::hypot(scenario.imu.gyro.bias_repeatability, scenario.imu.gyro.bias_instability) /
                         (earth::kEarthRate_radps * std::cos(lat_rad));
  return {tilt, tilt, std::min(heading, init.heading_sigma_cap_rad)};
}

InsState initialInsState(const Scenario& scenario, const TrajectoryState& truth) {
  const InitialErrorSpec& init = scenario.init;
  Eigen::Vector3d dp = init.position_offset_m, dv = init.velocity_offset_mps, datt = init.attitude_offset_rad;
  if (scenario.initErrorsOn()) {
    RandomStream rng(scenario.seed, "init");
    const Eigen::Vector3d att_sigma = initialAttitudeSigma(scenario, truth.position.lat_rad);
    for (int i = 0; i < 3; ++i) {
      dp[i] += init.position_sigma_m[i] * rng.normal();
      dv[i] += init.velocity_sigma_mps[i] * rng.normal();
      datt[i] += att_sigma[i] * rng.normal();
    }
  }
  const earth::Geodetic p = earth::addNedOffset(truth.position, dp);
  return makeInsState(truth.t_s, p, truth.v_n + dv, truth.euler_rad + datt, scenario.wander_angle_rad);
}

RunResult runScenario(const Scenario& scenario, const RunOptions& options) {
  scenario.validate();
  return runScenario(scenario, Trajectory(scenario.trajectory), options);
}

namespace {

/// The truth of the generator's last samples, interpolated for epochs between
/// them (interpolateTruth).
class TruthBuffer : public TruthHistory {
 public:
  void push(const TrajectoryState& s) { states_.push_back(s); }
  /// Drops the samples no epoch at or after t_s needs (keeps the one before).
  void dropBefore(double t_s) {
    while (states_.size() > 2 && states_[1].t_s <= t_s) states_.pop_front();
  }
  const TrajectoryState& back() const { return states_.back(); }

  TrajectoryState at(double t_s) const override {
    if (states_.empty() || t_s < states_.front().t_s - 1e-9 || t_s > states_.back().t_s + 1e-9)
      throw std::out_of_range("truth requested at t = " + std::to_string(t_s) + " s, outside the buffered window");
    std::size_t i = states_.size() - 1;
    while (i > 0 && states_[i].t_s > t_s + 1e-9) --i;
    const TrajectoryState& a = states_[i];
    if (i + 1 == states_.size()) return a;
    return interpolateTruth(a, states_[i + 1], t_s);
  }

 private:
  std::deque<TrajectoryState> states_;
};

/// The INS state a fraction f of the way between two successive INS states.
InsState interpolate(const InsState& a, const InsState& b, double f) {
  if (f <= 0.0) return a;
  if (f >= 1.0) return b;
  InsState s = a;
  s.t_s = a.t_s + f * (b.t_s - a.t_s);
  const Eigen::Vector3d turn = geometry::quaternionToRotationVector(Eigen::Quaterniond(a.C_w2e.transpose() * b.C_w2e));
  s.C_w2e = a.C_w2e * geometry::rotationVectorToMatrix(f * turn);
  s.h_m = a.h_m + f * (b.h_m - a.h_m);
  s.v_w = a.v_w + f * (b.v_w - a.v_w);
  s.q_b2w = a.q_b2w.slerp(f, b.q_b2w);
  s.baro_compensator_mps2 = a.baro_compensator_mps2 + f * (b.baro_compensator_mps2 - a.baro_compensator_mps2);
  return s;
}

ImuIncrement part(const ImuIncrement& full, double t_from, double t_to) {
  const double f = (t_to - t_from) / full.dt_s;
  return {t_to, t_to - t_from, full.dtheta_b * f, full.dv_b * f};
}

struct Buffered {
  TrajectoryState truth;   // at the end of the step
  ImuIncrement measured;   // over the step
};

}  // namespace

RunResult runScenario(const Scenario& scenario, const Trajectory& trajectory, const RunOptions& options) {
  scenario.validate();
  const auto started = std::chrono::steady_clock::now();
  TrajectoryGenerator generator(trajectory);
  const double dt = trajectory.imuPeriod_s();
  const double t_end = scenario.run_duration_s < 0.0
                           ? trajectory.duration_s()
                           : std::min(trajectory.duration_s(), scenario.run_start_s + scenario.run_duration_s);
  if (scenario.run_start_s >= t_end) {
    std::ostringstream out;
    out << "key 'run.start_s' = " << scenario.run_start_s << ": accepted range [0, " << t_end
        << ") s (the trajectory lasts " << trajectory.duration_s() << " s)";
    throw std::invalid_argument(out.str());
  }
  const long start_step = std::lround(scenario.run_start_s / dt);
  for (long k = 0; k < start_step; ++k) generator.step();
  const double t0 = generator.state().t_s;

  const ImuErrorSpec imu_spec = scenario.imuErrorsOn() ? scenario.imu : ImuErrorSpec::perfect();
  ImuSimulator imu(imu_spec, dt, scenario.seed);
  BaroSimulator baro(scenario.baro, scenario.baroErrorsOn(), scenario.seed);
  const double h_field = scenario.trajectory.anchor == Anchor::Touchdown ? scenario.trajectory.runway.threshold_h_m
                                                                        : scenario.trajectory.start.h_m;

  RunResult result;
  if (auto td = trajectory.touchdownTime_s()) result.touchdown_t_s = *td;
  RandomStream epoch_rng(scenario.seed, "gnss.epoch");
  result.gnss_start = scenario.gnss.start.plus(scenario.gnss.start_spread_s * epoch_rng.uniform());

  TruthBuffer truth;
  truth.push(generator.state());
  const bool simulate = options.simulate_sensors;
  const bool keep_files = options.source_files || simulate;
  std::vector<std::unique_ptr<MeasurementSource>> sources;
  GnssSource* gnss_source = nullptr;
  if (options.sensors.gnss || simulate) {
    auto g = std::make_unique<GnssSource>(scenario, loadEphemerides(scenario.gnss), result.gnss_start, truth, t0,
                                          t_end, simulate || options.keep_gnss_epochs);
    gnss_source = g.get();
    sources.push_back(std::move(g));
  }
  if (options.sensors.wss || simulate)
    sources.push_back(std::make_unique<WheelSpeedSource>(scenario, truth, t0, t_end, keep_files));
  const bool landing = scenario.trajectory.anchor != Anchor::Start;
  if (options.sensors.video && !landing)
    throw std::invalid_argument("video needs a scenario landing on a runway (trajectory.anchor: touchdown or runways)");
  if (options.sensors.video || (simulate && landing))
    sources.push_back(std::make_unique<VideoGeometrySource>(scenario, truth, t0, t_end, keep_files));
  const RunContext context{scenario, trajectory, truth, result.gnss_start, t0, t_end, options.source_files};
  for (const SourceFactory& make : options.extra_sources) sources.push_back(make(context));
  double delay = 0.0, lookback = 0.0;
  for (const auto& source : sources) {
    delay = std::max(delay, source->latency_s());
    lookback = std::max(lookback, source->truthLookback_s());
  }
  result.fusion_delay_s = delay;
  const long delay_steps = std::lround(std::ceil(delay / dt - 1e-9));

  Ins ins(initialInsState(scenario, generator.state()),
          options.sensors.baro ? std::optional<BaroLoopConfig>(scenario.baro_loop) : std::nullopt);
  std::optional<HybridFilter> filter;
  const bool with_filter = !simulate && (options.sensors.anyFilter() || !options.extra_sources.empty());
  if (with_filter) filter.emplace(filterSetup(scenario, ins.state(), options.sensors.baro), ins.state());

  auto freePrior = [&](const InsState& nav) {
    FilterPrior p;
    p.t_s = nav.t_s;
    p.estimate = nav;
    return p;
  };
  // Every epoch of every source up to t_to, in time order, with the INS
  // interpolated between `before` (at t_from) and the current INS state.
  struct Processed {
    double t_done;
    int epochs;
  };
  auto processEpochs = [&](const InsState& before, double t_from, double t_to, const ImuIncrement* used) {
    Processed done{t_from, 0};
    double& t_done = done.t_done;
    for (;;) {
      MeasurementSource* next = nullptr;
      for (const auto& source : sources)
        if (!next || source->nextEpoch_s() < next->nextEpoch_s()) next = source.get();
      if (!next || next->nextEpoch_s() > t_to + 1e-9) break;
      const double t_epoch = std::max(next->nextEpoch_s(), t_done);
      const double f = t_to > t_from ? (t_epoch - t_from) / (t_to - t_from) : 1.0;
      const InsState nav = interpolate(before, ins.state(), f);
      if (filter) {
        if (used && t_epoch > t_done) filter->accumulate(nav, part(*used, t_done, t_epoch));
        filter->predictTo(t_epoch, nav);
        const MeasurementBatch batch = next->measure(filter->prior(nav));
        next->onUpdates(batch, filter->apply(next->name(), batch, nav, next->gate()));
      } else {
        next->measure(freePrior(nav));
      }
      t_done = t_epoch;
      ++done.epochs;
    }
    return done;
  };
  auto recordNees = [&](const TrajectoryState& s) {
    result.nees_t_s.push_back(s.t_s);
    const NeesSample nees = filter->neesSample(ins.state(), makeInsState(s.t_s, s.position, s.v_n, s.euler_rad));
    result.nees.push_back(nees.total);
    result.nees_parts.push_back(nees);
  };
  processEpochs(ins.state(), t0, t0, nullptr);  // epochs at the start time
  if (filter) {
    filter->feedback(ins);
    recordNees(generator.state());
  }

  const long output_every = std::max(1L, std::lround(scenario.trajectory.imu_rate_hz / scenario.output_rate_hz));
  const long baro_every = std::max(1L, std::lround(scenario.trajectory.imu_rate_hz / scenario.baro.rate_hz));
  const long nees_every = std::max(1L, std::lround(scenario.trajectory.imu_rate_hz));
  const long total = std::lround((t_end - scenario.run_start_s) / dt);
  const long progress_every = std::max(1L, total / 100);
  std::deque<Buffered> pending;  // generated, not yet fused (the fusion delay)
  long fused = 0;                // fusion steps done
  // One IMU step of the fusion horizon: baro, INS, the epochs in it, prediction, feedback.
  auto fuseStep = [&](const Buffered& step) {
    ++fused;
    if ((fused - 1) % baro_every == 0) {
      // Sampled at the start of the interval; drives the loop until the next one.
      const double h = baro.measure(truth.at(ins.state().t_s).position.h_m, h_field);
      result.baro_t_s.push_back(ins.state().t_s);
      result.baro_h_m.push_back(h);
      if (options.sensors.baro) ins.setBaroAltitude(h);
    }
    const InsState before = ins.state();
    const ImuIncrement used = filter ? filter->compensate(step.measured) : step.measured;
    ins.step(used);
    const Processed done = processEpochs(before, before.t_s, ins.state().t_s, &used);
    if (filter) {
      filter->accumulate(ins.state(), part(used, done.t_done, ins.state().t_s));
      // To the INS time every 0.1 s, and after updates for their feedback.
      if (filter->predictionDue() || done.epochs > 0) filter->predictTo(ins.state().t_s, ins.state());
      if (std::abs(filter->filter().time_s() - ins.state().t_s) < 1e-9) filter->feedback(ins);
      if (fused % nees_every == 0) recordNees(step.truth);
    }
    truth.dropBefore(ins.state().t_s - lookback - 1e-9);
  };
  auto record = [&]() {
    result.truth.push_back(sampleOf(generator.state()));
    // The fused state, propagated to now with the IMU increments not yet fused.
    InsState now = ins.state();
    if (!pending.empty()) {
      Ins ahead(ins);
      for (const Buffered& b : pending) ahead.step(filter ? filter->compensate(b.measured) : b.measured);
      now = ahead.state();
    }
    if (filter) {
      result.nav.push_back(sampleOf(filter->estimate(now)));
      result.sigma.push_back(filter->sigma(now));
    } else {
      result.nav.push_back(sampleOf(now));
    }
  };
  record();
  for (long k = 1; k <= total; ++k) {
    if (!generator.step()) break;
    const ImuIncrement measured = imu.measure(generator.increment());
    if (options.keep_imu) result.imu.push_back(measured);
    truth.push(generator.state());
    pending.push_back({generator.state(), measured});
    while (static_cast<long>(pending.size()) > delay_steps) {
      fuseStep(pending.front());
      pending.pop_front();
    }
    if (k % output_every == 0) record();
    if (options.progress && k % progress_every == 0) options.progress(static_cast<double>(k) / static_cast<double>(total));
  }
  while (!pending.empty()) {  // the last `delay` seconds, fused after the last output
    fuseStep(pending.front());
    pending.pop_front();
  }
  if (filter) result.statistics = filter->filter().statistics();
  for (const auto& source : sources) result.source_outputs[source->name()] = source->outputs();
  if (gnss_source) result.gnss = std::move(gnss_source->epochs());
  result.filter_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace hybridnav::fusion
