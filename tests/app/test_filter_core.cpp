// The sensor-agnostic run loop on its own: measurement sources processed in
// time order at any rate (between IMU samples too), each given the filter's
// prediction at its epoch; out-of-order, NaN and wild measurements refused
// and counted; latency fused at the capture time while the output stays
// current; and the filter's own handling of late updates.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/measurement.hpp"
#include "hybridnav/fusion/simulation.hpp"
#include "hybridnav/fusion/video_model.hpp"
#include "hybridnav/fusion/video_source.hpp"
#include "hybridnav/geometry/video_measurement.hpp"

using namespace hybridnav;

namespace {

const std::string kApproach = std::string(HYBRIDNAV_SOURCE_DIR) + "/assets/scenarios/lfbo_approach.yaml";

struct Call {
  std::string source;
  double epoch_s;      // what nextEpoch_s() said
  double prior_t_s;    // the prior's time
  double position_error_m;  // prior estimate against the truth at the epoch
};

/// A test source at any rate: at each epoch it records the call and (when
/// asked) measures the far-left corner from the truth, shifted by `offset_px`
/// or made NaN, or stamps its batch `stamp_shift_s` off its epoch.
class RecordingSource : public fusion::MeasurementSource {
 public:
  RecordingSource(const fusion::RunContext& context, std::string name, double rate_hz, std::vector<Call>* log)
      : truth_(context.truth),
        spec_(context.scenario.video),
        name_(std::move(name)),
        clock_(context.t0_s + 0.013, rate_hz, context.t_end_s),
        log_(log) {}
  std::string name() const override { return name_; }
  double nextEpoch_s() const override { return clock_.next_s(); }
  double latency_s() const override { return latency_s_; }
  fusion::MeasurementBatch measure(const fusion::FilterPrior& prior) override {
    const double t = clock_.next_s();
    clock_.advance();
    const fusion::TrajectoryState s = truth_.at(t);
    const double error = fusion::earth::nedOffset(s.position, prior.estimate.position()).norm();
    log_->push_back({name_, t, prior.t_s, error});
    fusion::MeasurementBatch batch;
    batch.t_s = t + stamp_shift_s_;
    if (!measure_) return batch;
    const fusion::PointE corner = spec_.landmarkPoints()[2];
    const fusion::InsState truth = fusion::makeInsState(t, s.position, s.v_n, s.euler_rad);
    const auto uv = spec_.camera.intrinsics.project(fusion::landmarkInCamera(truth, spec_.camera.mount, corner.position_e));
    if (!uv) return batch;
    Eigen::Vector2d measured = *uv + Eigen::Vector2d(offset_px_, 0.0);
    if (nan_) measured.x() = std::numeric_limits<double>::quiet_NaN();
    batch.measurements.push_back(
        {corner.name, fusion::videoMeasurementModel(spec_, corner, measured, Eigen::Matrix2d::Identity() * 0.25)});
    return batch;
  }
  bool measure_ = false, nan_ = false;
  double offset_px_ = 0.0, stamp_shift_s_ = 0.0, latency_s_ = 0.0;

 private:
  const fusion::TruthHistory& truth_;
  fusion::VideoSpec spec_;
  std::string name_;
  fusion::EpochClock clock_;
  std::vector<Call>* log_;
};

app::LoadedScenario approach(std::vector<std::string> sets = {}) {
  sets.push_back("run.start_s=300");  // on short final, the runway in view
  return app::loadScenario(kApproach, sets);
}

fusion::RunOptions gnssRun() {
  fusion::RunOptions o;
  o.sensors.gnss = true;
  o.sensors.baro = true;
  o.source_files = false;
  return o;
}

}  // namespace

TEST_CASE("sources at any rate are processed in time order, each at its own epoch", "[app][filter_core]") {
  const auto loaded = approach({"sim.errors=off"});
  std::vector<Call> log;
  fusion::RunOptions o = gnssRun();
  // 7.3 Hz and 3.1 Hz from t0 + 13 ms: almost every epoch falls between two IMU samples.
  for (const auto& [name, rate] : {std::pair{"a", 7.3}, std::pair{"b", 3.1}})
    o.extra_sources.push_back([&log, name = std::string(name), rate = rate](const fusion::RunContext& c) {
      return std::make_unique<RecordingSource>(c, name, rate, &log);
    });
  const fusion::RunResult r = fusion::runScenario(loaded.scenario, o);
  REQUIRE(log.size() > 300);
  std::size_t a = 0, b = 0, off_grid = 0;
  double worst_time = 0.0, worst_position = 0.0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    (log[i].source == "a" ? a : b)++;
    if (i > 0) CHECK(log[i].epoch_s >= log[i - 1].epoch_s - 1e-12);
    worst_time = std::max(worst_time, std::abs(log[i].prior_t_s - log[i].epoch_s));
    worst_position = std::max(worst_position, log[i].position_error_m);
    const double phase = std::fmod(log[i].epoch_s * 100.0, 1.0);
    off_grid += phase > 1e-6 && phase < 1.0 - 1e-6;
  }
  std::printf("run loop: %zu and %zu epochs (%zu between IMU samples), prior time within %.1e s of the epoch, "
              "prior position within %.2e m of the truth (errors off)\n",
              a, b, off_grid, worst_time, worst_position);
  CHECK(a == Approx(90.0 * 7.3).margin(2.0));
  CHECK(b == Approx(90.0 * 3.1).margin(2.0));
  CHECK(off_grid > log.size() / 2);
  CHECK(worst_time < 1e-9);
  // With errors off the estimate is the truth, interpolated between IMU samples.
  CHECK(worst_position < 2e-3);
  CHECK(r.statistics.at("gnss").accepted > 0);
}

TEST_CASE("out-of-order, NaN and wild measurements are refused and counted, never fed in", "[app][filter_core]") {
  const auto loaded = approach();
  const fusion::RunResult reference = fusion::runScenario(loaded.scenario, gnssRun());
  std::vector<Call> log;
  auto withSource = [&](auto configure) {
    fusion::RunOptions o = gnssRun();
    o.extra_sources.push_back([&, configure](const fusion::RunContext& c) {
      auto s = std::make_unique<RecordingSource>(c, "bad", 10.0, &log);
      s->measure_ = true;
      configure(*s);
      return s;
    });
    return fusion::runScenario(loaded.scenario, o);
  };
  // The refused epochs still make the filter predict at their times (another
  // cadence of linearisation points): the navigation agrees to micrometres.
  auto sameNavigation = [&](const fusion::RunResult& r) {
    REQUIRE(r.nav.size() == reference.nav.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < r.nav.size(); ++i)
      worst = std::max(worst, fusion::earth::nedOffset(r.nav[i].position, reference.nav[i].position).norm());
    return worst;
  };
  SECTION("older than the filter's time") {
    const fusion::RunResult r = withSource([](RecordingSource& s) { s.stamp_shift_s_ = -0.5; });
    const auto& stats = r.statistics.at("bad");
    CHECK(stats.rejected_late > 800);
    CHECK(stats.accepted == 0);
    CHECK(sameNavigation(r) < 1e-4);
  }
  SECTION("NaN angles") {
    const fusion::RunResult r = withSource([](RecordingSource& s) { s.nan_ = true; });
    CHECK(r.statistics.at("bad").rejected_invalid > 800);
    CHECK(r.statistics.at("bad").accepted == 0);
    CHECK(sameNavigation(r) < 1e-4);
  }
  SECTION("40 px from the truth with a claimed 0.5 px") {
    const fusion::RunResult r = withSource([](RecordingSource& s) { s.offset_px_ = 40.0; });
    const auto& stats = r.statistics.at("bad");
    CHECK(stats.rejected_gate > 800);
    // The first few may pass while the prediction is wide; none after.
    CHECK(stats.accepted < 5);
    CHECK(sameNavigation(r) < 0.5);
  }
}

TEST_CASE("latency: stamped at capture it is fused at its time, and the output stays current", "[app][filter_core]") {
  const auto loaded = approach({"sim.errors=off"});
  std::vector<Call> log;
  fusion::RunOptions o = gnssRun();
  o.extra_sources.push_back([&](const fusion::RunContext& c) {
    auto s = std::make_unique<RecordingSource>(c, "late", 10.0, &log);
    s->latency_s_ = 0.05;
    return s;
  });
  const fusion::RunResult r = fusion::runScenario(loaded.scenario, o);
  CHECK(r.fusion_delay_s == 0.05);
  REQUIRE(!log.empty());
  for (const Call& c : log) CHECK(std::abs(c.prior_t_s - c.epoch_s) < 1e-9);
  // Output samples are at the current time, propagated from the delayed horizon.
  const fusion::RunResult undelayed = fusion::runScenario(loaded.scenario, gnssRun());
  REQUIRE(r.nav.size() == undelayed.nav.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < r.nav.size(); ++i) {
    CHECK(r.nav[i].t_s == undelayed.nav[i].t_s);
    worst = std::max(worst, fusion::earth::nedOffset(r.truth[i].position, r.nav[i].position).norm());
  }
  std::printf("latency 0.05 s, errors off: output within %.2e m of the truth\n", worst);
  CHECK(worst < 0.01);
}

TEST_CASE("the filter refuses an update older than its time, untouched", "[filter_core]") {
  fusion::FilterConfig config;
  fusion::Filter filter(Eigen::VectorXd::Zero(fusion::idx::kFixedSize),
                        Eigen::MatrixXd::Identity(fusion::idx::kFixedSize, fusion::idx::kFixedSize), config, 10.0);
  fusion::ErrorDynamicsInput in;
  in.nav = fusion::makeInsState(10.0, {0.76, 0.02, 500.0}, Eigen::Vector3d(50, 0, 0), Eigen::Vector3d(0, 0, 1));
  filter.predict(0.25, in);
  CHECK(filter.time_s() == Approx(10.25));
  fusion::Linearization lin;
  lin.residual = Eigen::VectorXd::Constant(1, 1.0);
  lin.H = Eigen::MatrixXd::Ones(1, 1);
  lin.columns = {fusion::idx::kCb};
  lin.R = Eigen::MatrixXd::Ones(1, 1);
  const Eigen::MatrixXd P = filter.P();
  CHECK(filter.update("s", 10.2, lin).status == fusion::UpdateStatus::RejectedLate);
  CHECK(filter.update("s", std::nan(""), lin).status == fusion::UpdateStatus::RejectedLate);
  CHECK(filter.P() == P);
  CHECK(filter.x().isZero());
  CHECK(filter.update("s", 10.25, lin).accepted());
  CHECK(filter.statistics().at("s").rejected_late == 2);
  CHECK(filter.statistics().at("s").accepted == 1);
}

TEST_CASE("a corner's error block lies along and across its edge, sized by the reported covariance",
          "[app][filter_core][video]") {
  fusion::VideoSpec spec = approach().scenario.video;
  const auto& rw = spec.runway;
  // 2 km before the threshold on the 3 deg glide, on the runway's axis, heading down it.
  const fusion::earth::Geodetic threshold{rw.threshold_lat_rad, rw.threshold_lon_rad, rw.threshold_h_m};
  const Eigen::Vector3d axis_n =
      fusion::earth::nedOffset(threshold, {rw.end_lat_rad, rw.end_lon_rad, rw.end_h_m}).normalized();
  const fusion::earth::Geodetic at =
      fusion::earth::addNedOffset(threshold, -2000.0 * axis_n + Eigen::Vector3d(0.0, 0.0, -105.0));
  fusion::FilterPrior prior;
  prior.estimate = fusion::makeInsState(0.0, at, 70.0 * axis_n,
                                        Eigen::Vector3d(0.0, -0.05, std::atan2(axis_n.y(), axis_n.x())));
  const fusion::PointE far_left = spec.landmarkPoints()[2], near_left = spec.landmarkPoints()[0];
  REQUIRE(far_left.name == "far_left");
  REQUIRE(near_left.name == "near_left");
  const auto pixel = [&](const Eigen::Vector3d& p_e) {
    return spec.camera.intrinsics.projectPinhole(fusion::landmarkInCamera(prior.estimate, spec.camera.mount, p_e));
  };
  // The far-left corner's edge towards the far end points away from the near corner.
  const Eigen::Vector2d to_far = (pixel(far_left.position_e) - pixel(near_left.position_e)).normalized();
  const Eigen::Vector2d across(-to_far.y(), to_far.x());
  // A detector's ellipse 1.5 px along that edge, 0.02 px across it.
  const Eigen::Matrix2d cov = 2.25 * to_far * to_far.transpose() + 4e-4 * across * across.transpose();
  spec.bias_fraction = 0.6;
  const Eigen::Matrix2d S = fusion::measurementBiasScale(spec, prior, far_left, cov, 0.07);
  CHECK(S.col(0).normalized().dot(to_far) == Approx(1.0).epsilon(1e-6));  // the edge at 1 m and at 1 km agree
  CHECK(S.col(0).norm() == Approx(std::hypot(0.6 * 1.5, 0.07)).epsilon(1e-4));
  CHECK(S.col(1).norm() == Approx(std::hypot(0.6 * 0.02, 0.07)).epsilon(1e-3));
  CHECK(S.col(0).dot(S.col(1)) == Approx(0.0).margin(1e-12));
  // The ellipse 3 degrees off the edge, as the detector's are: the across
  // state takes the across sigma given the along position (0.020 px), not
  // the 0.081 px the elongated ellipse spans across the edge.
  const Eigen::Rotation2Dd tilt(3.0 * M_PI / 180.0);
  const Eigen::Matrix2d tilted = tilt.toRotationMatrix() * cov * tilt.toRotationMatrix().transpose();
  REQUIRE(std::sqrt(across.dot(tilted * across)) > 0.08);
  const Eigen::Matrix2d S_tilted = fusion::measurementBiasScale(spec, prior, far_left, tilted, 0.07);
  CHECK(S_tilted.col(1).norm() == Approx(std::hypot(0.6 * 0.02, 0.07)).epsilon(1e-3));
  CHECK(S_tilted.col(0).norm() == Approx(std::hypot(0.6 * 1.5, 0.07)).epsilon(2e-3));
  // The white part keeps what the block does not carry, at least a quarter of each axis.
  const Eigen::Matrix2d W = fusion::whitePart(cov, S);
  CHECK(to_far.dot(W * to_far) == Approx(2.25 - S.col(0).squaredNorm()).epsilon(1e-3));
  CHECK(across.dot(W * across) == Approx(0.25 * 4e-4).epsilon(1e-3));
  // Without the fraction the block is round: the same in any frame.
  spec.bias_fraction = 0.0;
  const Eigen::Matrix2d round = fusion::measurementBiasScale(spec, prior, far_left, cov, 0.07);
  CHECK((round * round.transpose() - 0.0049 * Eigen::Matrix2d::Identity()).norm() < 1e-12);
  // The measurement model maps the block's unit states through the pixel-to-angle Jacobian.
  spec.bias_fraction = 0.6;
  const fusion::StateLayout layout;  // no block yet: the model asks for its own
  fusion::MeasurementBatch batch;
  prior.layout = &layout;
  const Eigen::Vector2d uv = pixel(far_left.position_e);
  const auto model = fusion::landmarkMeasurement(spec, prior, far_left, uv, cov, 0.07, batch);
  REQUIRE(batch.add_blocks.size() == 1);
  CHECK(batch.add_blocks[0].name == "video.bias.far_left");
  CHECK(batch.add_blocks[0].sigma0 == Eigen::Vector2d::Ones());
  Eigen::Matrix2d J;
  geometry::pixelToAngles(spec.camera.intrinsics, uv, &J);
  CHECK((std::get<fusion::VideoAngleModel>(model).bias_map - J * S).norm() < 1e-15);
}
