#include "hybridnav/fusion/simulated_sources.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/fusion/pseudorange_model.hpp"
#include "hybridnav/geometry/rotation.hpp"
#include "hybridnav/geometry/video_measurement.hpp"

namespace hybridnav::fusion {

namespace {

/// Variance factor (1 + a) / (1 - a) of the white sequence with the zero-frequency
/// power of a sampled first-order Gauss-Markov process of lag-one correlation a.
double correlatedNoiseFactor(double a) { return (1.0 + a) / (1.0 - a); }

InsState insStateOf(const TrajectoryState& s) { return makeInsState(s.t_s, s.position, s.v_n, s.euler_rad); }

/// Body rate w.r.t. the earth (rad/s): the inertial rate less the earth and
/// transport rates of the NED frame, in body axes.
Eigen::Vector3d bodyRateOverEarth(const Eigen::Vector3d& omega_ib_b, const Eigen::Matrix3d& C_b2n,
                                  const earth::Geodetic& p, const Eigen::Vector3d& v_n) {
  return omega_ib_b - C_b2n.transpose() * (earth::earthRate_n(p.lat_rad) + earth::transportRate_n(p.lat_rad, p.h_m, v_n));
}

}  // namespace

// ---------------------------------------------------------------------------
// GNSS

GnssSource::GnssSource(const Scenario& scenario, const std::vector<gnss::KeplerEphemeris>& ephemerides,
                       const gnss::GpsTime& gnss_start, const TruthHistory& truth, double t0_s, double t_end_s,
                       bool keep_epochs)
    : scenario_(scenario),
      truth_(truth),
      start_(gnss_start),
      clock_(t0_s, scenario.gnss.simulator.rate_hz, t_end_s),
      simulator_(
          [&] {
            gnss::GnssSimulatorConfig c = scenario.gnss.simulator;
            c.errors_on = scenario.gnssErrorsOn();
            return c;
          }(),
          ephemerides, scenario.seed),
      error_model_(scenario.gnss.simulator.mode, scenario.gnss.simulator.errors),
      keep_(keep_epochs) {
  for (const auto& e : ephemerides) ephemerides_[e.id].push_back(e);
  // Multipath and thermal noise are first-order Gauss-Markov with tau = 1 s
  // (thesis 3.2.2.5-6), sampled at the epoch period T: successive errors
  // correlate by a = e^{-T/tau} (0.37 at 1 Hz), which a white R ignores.
  // The filter's bandwidth is far below 1/T, so the noise is replaced by the
  // white sequence of the same low-frequency power: the sum of n samples has
  // variance n sigma^2 sum_k a^|k| = n sigma^2 (1 + a) / (1 - a), x2.16 at
  // 1 Hz. (Treated as white with sigma^2, the mean 9-dof NEES was 12.0 over
  // 50 runs of lfbo_approach, every axis 1.3-1.6 times its 1 dof; this
  // brings it to 9.1, tests/app/long_consistency.cpp.)
  const auto& sim = scenario.gnss.simulator;
  white_factor_mp_ = correlatedNoiseFactor(std::exp(-1.0 / (sim.rate_hz * sim.errors.multipath_tau_s)));
  white_factor_noise_ = correlatedNoiseFactor(std::exp(-1.0 / (sim.rate_hz * sim.errors.noise_tau_s)));
}

MeasurementBatch GnssSource::measure(const FilterPrior& prior) {
  const double t = clock_.next_s();
  clock_.advance();
  const TrajectoryState s = truth_.at(t);
  gnss::GnssEpoch epoch = simulator_.measure(start_.plus(t), earth::geodeticToEcef(s.position));
  if (scenario_.gnss.inOutage(t)) epoch.measurements.clear();  // all satellites masked
  MeasurementBatch batch;
  batch.t_s = t;
  if (prior.layout) {
    // Satellites set or lost: drop their states; new ones: add them.
    for (const auto& block : prior.layout->blocks()) {
      if (block.name.rfind("sat.", 0) != 0) continue;
      bool seen = false;
      for (const auto& m : epoch.measurements) seen = seen || block.name == satelliteBlockName(m.id);
      if (!seen) batch.remove_blocks.push_back(block.name);
    }
  }
  const double lat = prior.estimate.position().lat_rad;
  for (const auto& m : epoch.measurements) {
    const gnss::ErrorSigmas sig = error_model_.sigmas(m.id.system, m.geometry.elevation_rad, lat);
    const std::string block = satelliteBlockName(m.id);
    if (prior.layout && !prior.layout->block(block)) {
      // The satellite's own stationary sigma: a constant 1 m for all would
      // let P of a low satellite (1.6 m iono-free at 5 deg, and 6-13 m of
      // single-frequency ionosphere) decay below what its bias is.
      const double sigma = std::max(std::sqrt(sig.sigma.sat_eph_m * sig.sigma.sat_eph_m +
                                              sig.sigma.iono_m * sig.sigma.iono_m +
                                              sig.sigma.tropo_m * sig.sigma.tropo_m),
                                    0.05);
      BlockSpec spec;
      spec.name = block;
      spec.x0 = Eigen::VectorXd::Zero(1);
      spec.sigma0 = Eigen::VectorXd::Constant(1, sigma);
      // Ephemeris/clock, ionosphere and troposphere (thesis 3.2.2: 3600, 1800
      // and 1800 s) as one Gauss-Markov process of the tropospheric time.
      spec.tau_s = scenario_.gnss.simulator.errors.tropo_tau_s;
      spec.stationary_sigma = spec.sigma0;
      batch.add_blocks.push_back(spec);
    }
    const auto found = ephemerides_.find(m.id);
    if (found == ephemerides_.end()) continue;
    const auto ephemeris = gnss::selectEphemeris(found->second, m.id, epoch.time);
    if (!ephemeris) continue;
    PseudorangeModel model;
    model.ephemeris = *ephemeris;
    model.receive_time = epoch.time;
    model.pseudorange_m = m.pseudorange_m;
    model.sigma_m = std::max(std::sqrt(sig.sigma.multipath_m * sig.sigma.multipath_m * white_factor_mp_ +
                                       sig.sigma.noise_m * sig.sigma.noise_m * white_factor_noise_),
                             0.1);
    batch.measurements.push_back({m.id.str(), model});
  }
  if (keep_) epochs_.push_back(std::move(epoch));
  return batch;
}

// ---------------------------------------------------------------------------
// Wheel speed sensors

WheelSpeedSource::WheelSpeedSource(const Scenario& scenario, const TruthHistory& truth, double t0_s, double t_end_s,
                                   bool keep_log)
    : truth_(truth),
      clock_(t0_s, scenario.wss.rate_hz, t_end_s),
      simulator_(scenario.wss, scenario.wssErrorsOn(), scenario.seed),
      keep_(keep_log) {
  if (keep_) log_ = "t_s,wheel,speed_mps,truth_mps,innovation_mps,nis,status\n";
}

MeasurementBatch WheelSpeedSource::measure(const FilterPrior& prior) {
  const double t = clock_.next_s();
  clock_.advance();
  MeasurementBatch batch;
  batch.t_s = t;
  const TrajectoryState s = truth_.at(t);
  if (!s.on_ground) {  // no weight on the wheels
    ++epochs_in_air_;
    return batch;
  }
  const WheelSpeedSpec& spec = simulator_.spec();
  const Eigen::Vector3d v_b = s.C_b2n.transpose() * s.v_n;
  const Eigen::Vector3d omega_eb_b = bodyRateOverEarth(s.omega_ib_b, s.C_b2n, s.position, s.v_n);
  // The filter's body rate over the earth, from the compensated gyro.
  const Eigen::Matrix3d C_b2n_est = prior.estimate.C_b2n();
  const Eigen::Vector3d omega_eb_b_est = bodyRateOverEarth(prior.omega_ib_b_radps, C_b2n_est,
                                                           prior.estimate.position(), prior.estimate.velocity_n());
  for (int i = 0; i < spec.count; ++i) {
    const Eigen::Vector3d lever = spec.lever_arms_b.empty() ? Eigen::Vector3d::Zero()
                                                            : spec.lever_arms_b[static_cast<std::size_t>(i)];
    const double v_x = longitudinalSpeed(v_b, omega_eb_b, lever);
    if (v_x < spec.dead_zone_mps) {
      ++dead_zone_;
      continue;
    }
    WheelSpeedModel model;
    model.speed_mps = simulator_.measure(i, v_x);
    model.sigma_mps = std::max(spec.noise_sigma_mps, 1e-3);
    model.lever_arm_b = lever;
    model.omega_eb_b_radps = omega_eb_b_est;
    model.radius_variation_per_mps = spec.radius_variation_per_mps;
    model.scale_block = wheelScaleBlockName(i);
    batch.measurements.push_back({std::to_string(i), model});
    if (keep_) pending_.push_back(csvNumber(t) + "," + std::to_string(i) + "," + csvNumber(model.speed_mps) + "," + csvNumber(v_x));
  }
  if (!batch.measurements.empty() && !blocks_added_ && prior.layout) {
    blocks_added_ = true;
    for (int i = 0; i < spec.count; ++i) {
      BlockSpec b;
      b.name = wheelScaleBlockName(i);
      b.x0 = Eigen::VectorXd::Zero(1);
      b.sigma0 = Eigen::VectorXd::Constant(1, simulator_.scaleSigma());
      batch.add_blocks.push_back(b);  // a random constant of the run
    }
  }
  outputs_ += batch.measurements.size();
  if (keep_ && !prior.P) onUpdates(batch, {});
  return batch;
}

void WheelSpeedSource::onUpdates(const MeasurementBatch& /*batch*/, const std::vector<UpdateResult>& results) {
  if (!keep_) return;
  for (std::size_t i = 0; i < pending_.size(); ++i) {
    if (i < results.size()) {
      const UpdateResult& r = results[i];
      log_ += pending_[i] + "," + csvNumber(r.innovation.size() ? r.innovation[0] : std::nan("")) + "," +
              csvNumber(r.nis, 3) + "," + updateLogName(r.status) + "\n";
    } else {
      log_ += pending_[i] + ",nan,nan,simulated\n";
    }
  }
  pending_.clear();
}

SourceOutputs WheelSpeedSource::outputs() const {
  SourceOutputs out;
  if (keep_) out.files["wss.csv"] = log_;
  out.metrics["epochs_in_air"] = static_cast<double>(epochs_in_air_);
  out.metrics["outputs"] = static_cast<double>(outputs_);
  out.metrics["below_dead_zone"] = static_cast<double>(dead_zone_);
  return out;
}

// ---------------------------------------------------------------------------
// Video from the geometry

VideoGeometrySource::VideoGeometrySource(const Scenario& scenario, const TruthHistory& truth, double t0_s,
                                         double t_end_s, bool keep_log)
    : truth_(truth),
      spec_(scenario.video),
      clock_(t0_s, scenario.video.rate_hz, t_end_s),
      landmarks_(scenario.video.landmarkPoints()),
      survey_C_n2e_(thresholdFrame_n2e(scenario.video.runway)),
      errors_(drawVideoErrors(scenario.video, scenario.seed, scenario.videoErrorsOn())),
      noise_(scenario.seed, "video.noise"),
      errors_on_(scenario.videoErrorsOn()),
      keep_(keep_log) {
  spec_.validate();
  if (spec_.corner_errors && errors_on_) corner_errors_.emplace(*spec_.corner_errors, spec_.corner_errors_seed.value_or(scenario.seed));
  if (spec_.corner_errors)
    for (const PointE& c : runwayCorners_e(spec_.runway)) edge_ends_[c.name] = *edgeOtherEnd_e(spec_.runway, c.name);
  if (keep_) log_ = videoLogHeader();
}

double VideoGeometrySource::nextEpoch_s() const {
  const double t = clock_.next_s();
  return spec_.stamp_at_capture ? t : t + spec_.latency_s;
}

double VideoGeometrySource::latency_s() const { return spec_.stamp_at_capture ? spec_.latency_s : 0.0; }

MeasurementBatch VideoGeometrySource::measure(const FilterPrior& prior) {
  const double t_capture = clock_.next_s();
  const long frame = clock_.index();
  clock_.advance();
  MeasurementBatch batch;
  batch.t_s = spec_.stamp_at_capture ? t_capture : t_capture + spec_.latency_s;
  ++frames_;
  const TrajectoryState s = truth_.at(t_capture);
  const InsState truth = insStateOf(s);
  const geometry::CameraIntrinsics& k = spec_.camera.intrinsics;
  const Eigen::Matrix3d R_bore = errors_.R_bore();
  pending_.clear();
  if (corner_errors_) corner_errors_->advance(t_capture);
  for (const PointE& landmark : landmarks_) {
    // The world is where the aerodrome data say, plus the run's survey error.
    const Eigen::Vector3d true_e = landmark.position_e + survey_C_n2e_ * errors_.survey_offset_n_m;
    // Seen by the real (misaligned) camera.
    const Eigen::Vector3d p_c = R_bore * landmarkInCamera(truth, spec_.camera.mount, true_e);
    const auto visible = visiblePixel(spec_, p_c);
    if (!visible) continue;
    Eigen::Vector2d truth_uv = *visible;
    if (spec_.simulate_with_thesis_model) {
      // Thesis 6.2.1.4: the angles from its own observation function.
      const ThesisVideoModel thesis = thesisVideoModel(spec_, true_e);
      const SensorPose pose = cameraSensorPose(truth, spec_.camera.mount);
      const Eigen::Vector2d tangent = thesis.function(pose.position, pose.euler_rad);
      truth_uv = geometry::anglesToPixel(k, {std::atan(tangent.y()), std::atan(tangent.x())});
    }
    const double n_u = noise_.normal(), n_v = noise_.normal();
    Eigen::Vector2d uv = errors_on_ ? truth_uv + spec_.noise_px * Eigen::Vector2d(n_u, n_v) : truth_uv;
    const double sigma = std::max(spec_.noise_px, 0.01);
    Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * sigma * sigma;
    const auto line_side = spec_.corner_errors ? cornerLineSide(landmark.name) : std::nullopt;
    if (line_side) {
      // A detector's error model, in the corner's edge frame: the direction
      // in the image of the runway edge through it, from a point 1 m along it.
      const Eigen::Vector3d other_e = edge_ends_.at(landmark.name) + survey_C_n2e_ * errors_.survey_offset_n_m;
      const Eigen::Vector3d step_e = true_e + (other_e - true_e).normalized();
      const Eigen::Vector3d q_c = R_bore * landmarkInCamera(truth, spec_.camera.mount, step_e);
      const Eigen::Vector2d along = k.projectPinhole(q_c) - k.projectPinhole(p_c);
      const double range_m = p_c.norm();
      uv = truth_uv;
      if (corner_errors_) uv += corner_errors_->error(s.on_ground, (*line_side)[0], (*line_side)[1], range_m, along);
      cov = spec_.corner_errors->reported(s.on_ground, (*line_side)[0], range_m, along);
    }
    VideoLogRow p;
    p.frame = frame;
    p.t_s = t_capture;
    p.landmark = landmark.name;
    p.uv = uv;
    p.truth_uv = truth_uv;
    p.range_m = p_c.norm();
    p.cov_px2 = cov;
    if (keep_) p.prediction = predictPixel(prior, spec_.camera, landmark.position_e, survey_C_n2e_);
    batch.measurements.push_back(
        {landmark.name, landmarkMeasurement(spec_, prior, landmark, uv, cov, spec_.bias_sigma_px.value_or(0.0), batch)});
    pending_.push_back(p);
  }
  if (batch.measurements.empty()) return batch;
  ++frames_with_landmarks_;
  measurements_ += batch.measurements.size();
  if (first_visible_s_ < 0.0) first_visible_s_ = t_capture;
  if (!blocks_added_ && prior.layout) {
    blocks_added_ = true;
    for (const BlockSpec& b : videoBlocks(spec_)) batch.add_blocks.push_back(b);
  }
  if (keep_ && !prior.P) onUpdates(batch, std::vector<UpdateResult>(batch.measurements.size()));
  return batch;
}

void VideoGeometrySource::onUpdates(const MeasurementBatch& /*batch*/, const std::vector<UpdateResult>& results) {
  if (!keep_) return;
  for (std::size_t i = 0; i < pending_.size() && i < results.size(); ++i) {
    VideoLogRow& row = pending_[i];
    const UpdateResult& r = results[i];
    if (spec_.model == VideoModelKind::Pinhole) row.innovation_px = innovationPixels(spec_.camera.intrinsics, row.uv, r);
    row.nis = r.nis;
    const bool processed = r.status != UpdateStatus::RejectedInvalid || r.innovation.size() != 0;
    row.status = processed ? updateLogName(r.status) : "simulated";
    log_ += videoLogLine(row);
  }
  pending_.clear();
}

SourceOutputs VideoGeometrySource::outputs() const {
  SourceOutputs out;
  if (keep_) out.files["video.csv"] = log_;
  out.metrics["frames"] = static_cast<double>(frames_);
  out.metrics["frames_with_landmarks"] = static_cast<double>(frames_with_landmarks_);
  out.metrics["measurements"] = static_cast<double>(measurements_);
  out.metrics["first_visible_t_s"] = first_visible_s_;
  addVideoErrorMetrics(errors_, out.metrics);
  return out;
}

}  // namespace hybridnav::fusion
