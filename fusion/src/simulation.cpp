#include "hybridnav/fusion/simulation.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "hybridnav/fusion/gnss_files.hpp"
#include "hybridnav/fusion/validation.hpp"
#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::fusion {

void Scenario::validate() const {
  trajectory.validate();
  imu.validate();
  baro.validate();
  baro_loop.validate();
  gnss.simulator.validate();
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

RunResult runScenario(const Scenario& scenario, const Trajectory& trajectory, const RunOptions& options) {
  scenario.validate();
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

  const ImuErrorSpec imu_spec = scenario.imuErrorsOn() ? scenario.imu : ImuErrorSpec::perfect();
  ImuSimulator imu(imu_spec, dt, scenario.seed);
  BaroSimulator baro(scenario.baro, scenario.baroErrorsOn(), scenario.seed);
  const double h_field = scenario.trajectory.anchor == Anchor::Touchdown ? scenario.trajectory.runway.threshold_h_m
                                                                        : scenario.trajectory.start.h_m;

  RunResult result;
  if (auto td = trajectory.touchdownTime_s()) result.touchdown_t_s = *td;
  std::optional<gnss::PseudorangeSimulator> gnss;
  long gnss_every = 0;
  std::vector<gnss::KeplerEphemeris> ephemerides;
  if (options.simulate_gnss || options.sensors.gnss) {
    gnss::GnssSimulatorConfig config = scenario.gnss.simulator;
    config.errors_on = scenario.gnssErrorsOn();
    ephemerides = loadEphemerides(scenario.gnss);
    gnss.emplace(config, ephemerides, scenario.seed);
    gnss_every = std::max(1L, std::lround(scenario.trajectory.imu_rate_hz / config.rate_hz));
  }
  RandomStream epoch_rng(scenario.seed, "gnss.epoch");
  const gnss::GpsTime gnss_start = scenario.gnss.start.plus(scenario.gnss.start_spread_s * epoch_rng.uniform());
  result.gnss_start = gnss_start;
  Ins ins(initialInsState(scenario, generator.state()),
          options.sensors.baro ? std::optional<BaroLoopConfig>(scenario.baro_loop) : std::nullopt);
  std::optional<HybridFilter> filter;
  if (options.sensors.gnss) filter.emplace(scenario, ins.state(), options.sensors.baro, ephemerides);
  auto gnssEpoch = [&]() {
    const TrajectoryState& s = generator.state();
    gnss::GnssEpoch epoch = gnss->measure(gnss_start.plus(s.t_s), earth::geodeticToEcef(s.position));
    if (scenario.gnss.inOutage(s.t_s)) epoch.measurements.clear();  // all satellites masked
    if (filter) {
      filter->update(ins, epoch);
      result.nees_t_s.push_back(s.t_s);
      const NeesSample nees = filter->neesSample(ins.state(), makeInsState(s.t_s, s.position, s.v_n, s.euler_rad));
      result.nees.push_back(nees.total);
      result.nees_parts.push_back(nees);
    }
    if (options.simulate_gnss) result.gnss.push_back(std::move(epoch));
  };
  if (gnss) gnssEpoch();

  const long output_every = std::max(1L, std::lround(scenario.trajectory.imu_rate_hz / scenario.output_rate_hz));
  const long baro_every = std::max(1L, std::lround(scenario.trajectory.imu_rate_hz / scenario.baro.rate_hz));
  const long total = std::lround((t_end - scenario.run_start_s) / dt);
  const long progress_every = std::max(1L, total / 100);
  auto record = [&]() {
    result.truth.push_back(sampleOf(generator.state()));
    if (filter) {
      result.nav.push_back(sampleOf(filter->estimate(ins.state())));
      result.sigma.push_back(filter->sigma(ins.state()));
    } else {
      result.nav.push_back(sampleOf(ins.state()));
    }
  };
  record();
  for (long k = 1; k <= total; ++k) {
    if ((k - 1) % baro_every == 0) {
      // Sampled at the start of the interval; drives the loop until the next one.
      const double h = baro.measure(generator.state().position.h_m, h_field);
      result.baro_t_s.push_back(generator.state().t_s);
      result.baro_h_m.push_back(h);
      if (options.sensors.baro) ins.setBaroAltitude(h);
    }
    if (!generator.step()) break;
    const ImuIncrement measured = imu.measure(generator.increment());
    if (options.keep_imu) result.imu.push_back(measured);
    if (filter) {
      const ImuIncrement used = filter->compensate(measured);
      ins.step(used);
      filter->propagate(ins.state(), used);
    } else {
      ins.step(measured);
    }
    if (gnss && k % gnss_every == 0) gnssEpoch();
    if (k % output_every == 0) record();
    if (options.progress && k % progress_every == 0) options.progress(static_cast<double>(k) / static_cast<double>(total));
  }
  if (filter) result.updates = filter->filter().counts();
  return result;
}

}  // namespace hybridnav::fusion
