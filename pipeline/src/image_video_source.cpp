#include "hybridnav/pipeline/image_video_source.hpp"

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "hybridnav/fusion/validation.hpp"
#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::pipeline {

namespace fs = std::filesystem;

namespace {

constexpr double kGrossPx = 5.0;

/// The detector's parameters with the camera's focal length (DetectorParams::focal_px).
vision::DetectorParams withFocal(vision::DetectorParams p, double fx_px) {
  p.focal_px = fx_px;
  return p;
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// The prior the detector searches around: the filter's predicted pixel with
/// its covariance, floored.
vision::CornerPrior cornerPrior(geometry::RunwayCorner corner, const fusion::PixelPrediction& p, double floor_px) {
  vision::CornerPrior prior;
  prior.corner = corner;
  prior.uv = p.uv;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(0.5 * (p.cov_px2 + p.cov_px2.transpose()));
  const Eigen::Vector2d values = eig.eigenvalues().cwiseMax(floor_px * floor_px);
  prior.cov_px2 = eig.eigenvectors() * values.asDiagonal() * eig.eigenvectors().transpose();
  return prior;
}

double majorSigma(const Eigen::Matrix2d& cov) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(0.5 * (cov + cov.transpose()));
  return std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
}

void drawEllipse(cv::Mat& image, const Eigen::Vector2d& centre, const Eigen::Matrix2d& cov, double k,
                 const cv::Scalar& colour) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(0.5 * (cov + cov.transpose()));
  const Eigen::Vector2d axes = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt() * k;
  const Eigen::Vector2d major = eig.eigenvectors().col(1);
  const double angle = std::atan2(major.y(), major.x()) * geometry::kRadToDeg;
  const cv::Point c(static_cast<int>(std::lround(centre.x())), static_cast<int>(std::lround(centre.y())));
  cv::ellipse(image, c,
              cv::Size(std::max(1, static_cast<int>(std::lround(std::min(axes.y(), 2000.0)))),
                       std::max(1, static_cast<int>(std::lround(std::min(axes.x(), 2000.0))))),
              angle, 0.0, 360.0, colour, 1, cv::LINE_AA);
}

}  // namespace

void ImageSourceConfig::validate() const {
  render.validate();
  vision::validate(detector);
  if (!(track_max_sigma_px > 0.0)) fusion::failKey("video.track_max_sigma_px", track_max_sigma_px, "> 0 px");
  if (!(track_min_sigma_px > 0.0 && track_min_sigma_px <= track_max_sigma_px))
    fusion::failKey("video.track_min_sigma_px", track_min_sigma_px, "(0, video.track_max_sigma_px] px");
  if (queue_frames < 1 || queue_frames > 64)
    fusion::failKey("video.render_ahead_frames", static_cast<double>(queue_frames), "an integer in [1, 64]");
}

ImageVideoSource::ImageVideoSource(const fusion::RunContext& context, const ImageSourceConfig& config)
    : context_(context),
      spec_(context.scenario.video),
      config_(config),
      errors_(fusion::drawVideoErrors(spec_, context.scenario.seed, context.scenario.videoErrorsOn())),
      corners_e_(fusion::runwayCorners_e(spec_.runway)),
      survey_C_n2e_(fusion::thresholdFrame_n2e(spec_.runway)),
      frame_l_(spec_.runway),
      airport_(airportSpec(config.aerodrome, spec_.runway)),
      scene_(std::make_shared<const render::Scene>(render::buildAirportScene(airport_))),
      corners_l_(render::thresholdCorners(airport_.runways.front())),
      detector_(withFocal(config.detector, spec_.camera.intrinsics.fx)),
      clock_(context.t0_s, spec_.rate_hz, context.t_end_s),
      bias_sigma_px_(spec_.bias_sigma_px.value_or(kDetectorBiasSigmaPx)),
      keep_(context.source_files) {
  config_.validate();
  spec_.validate();
  if (config_.noise_seed_follows_run) config_.render.conditions.noise_seed = context.scenario.seed;
  if (context.scenario.trajectory.anchor == fusion::Anchor::Start)
    throw std::invalid_argument("video from images needs a scenario landing on a runway");
  if (keep_) log_ = fusion::videoLogHeader();
  if (keep_ && !config_.frames_dir.empty()) {
    fs::create_directories(fs::path(config_.frames_dir) / "frames");
    frames_csv_ = kFramesCsvHeader;
    groundtruth_csv_ = kGroundTruthCsvHeader;
  }
  if (!keep_) config_.movie_path.clear();
  thread_ = std::thread([this] { renderLoop(); });
}

ImageVideoSource::~ImageVideoSource() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

double ImageVideoSource::nextEpoch_s() const {
  const double t = clock_.next_s();
  return spec_.stamp_at_capture ? t : t + spec_.latency_s;
}

std::optional<fusion::GateConfig> ImageVideoSource::gate() const {
  if (spec_.gate) return spec_.gate;
  fusion::GateConfig gate;
  gate.probability = kDetectionGateProbability;
  return gate;
}

double ImageVideoSource::latency_s() const { return spec_.stamp_at_capture ? spec_.latency_s : 0.0; }

void ImageVideoSource::renderLoop() {
  // Everything GL lives on this thread: the context is current here only.
  std::optional<render::SceneRenderer> renderer;
  std::exception_ptr failure;
  try {
    renderer.emplace(*scene_, spec_.camera.intrinsics, config_.render);
  } catch (...) {
    failure = std::current_exception();
  }
  fusion::TrajectoryGenerator generator(context_.trajectory);
  fusion::TrajectoryState before = generator.state();
  fusion::EpochClock clock(context_.t0_s, spec_.rate_hz, context_.t_end_s);
  const Eigen::Matrix3d R_bore = errors_.R_bore();
  // The world is the aerodrome data moved by the survey error: seen from a
  // camera moved the other way, the database scene is that world.
  const Eigen::Vector3d survey_l = frame_l_.C_e2l * survey_C_n2e_ * errors_.survey_offset_n_m;
  for (;;) {
    const double t = clock.next_s();
    Frame frame;
    frame.index = clock.index();
    frame.t_s = t;
    clock.advance();
    if (std::isinf(t)) break;
    try {
      if (failure) std::rethrow_exception(failure);
      while (generator.state().t_s < t - 1e-9) {
        before = generator.state();
        if (!generator.step()) break;
      }
      const fusion::TrajectoryState state =
          generator.state().t_s > t + 1e-9 ? fusion::interpolateTruth(before, generator.state(), t) : generator.state();
      frame.pose = cameraPose(state, frame_l_, spec_.camera.mount);
      frame.pose.position_l -= survey_l;
      frame.pose.C_c2l = frame.pose.C_c2l * R_bore.transpose();  // the real camera's axes
      frame.truth = render::projectLandmarks(spec_.camera.intrinsics, frame.pose, corners_l_, scene_.get(),
                                               config_.render.conditions.occluder);
      bool in_view = false;
      for (const auto& p : frame.truth) in_view = in_view || (p.visible && p.range_m <= spec_.max_range_m);
      if (in_view) {
        const auto t0 = std::chrono::steady_clock::now();
        render::RgbImage image;
        renderer->render(frame.pose, image, static_cast<std::uint64_t>(frame.index));
        const cv::Mat rgb(image.height, image.width, CV_8UC3, image.rgb.data());
        cv::cvtColor(rgb, frame.bgr, cv::COLOR_RGB2BGR);
        frame.rendered = true;
        frame.render_ms = msSince(t0);
      }
    } catch (...) {
      frame.error = std::current_exception();
    }
    const bool failed = static_cast<bool>(frame.error);
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return stop_ || queue_.size() < config_.queue_frames; });
    if (stop_) return;
    queue_.push_back(std::move(frame));
    changed_.notify_all();
    if (failed) return;  // the consumer rethrows
  }
}

ImageVideoSource::Frame ImageVideoSource::nextFrame() {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !queue_.empty(); });
  Frame frame = std::move(queue_.front());
  queue_.pop_front();
  changed_.notify_all();
  lock.unlock();
  counts_.wait_ms += msSince(t0);
  if (frame.error) std::rethrow_exception(frame.error);
  return frame;
}

fusion::MeasurementBatch ImageVideoSource::measure(const fusion::FilterPrior& prior) {
  const double t_capture = clock_.next_s();
  clock_.advance();
  current_ = nextFrame();
  rows_.clear();
  fusion::MeasurementBatch batch;
  batch.t_s = spec_.stamp_at_capture ? t_capture : t_capture + spec_.latency_s;
  ++counts_.frames;
  if (!current_.rendered) {
    ++counts_.not_in_view;
    tracking_ok_ = false;
    return batch;
  }
  ++counts_.rendered;
  counts_.render_ms += current_.render_ms;
  const geometry::CameraIntrinsics& k = spec_.camera.intrinsics;
  // The filter's prediction of each corner, as the tracker's prior.
  std::vector<vision::CornerPrior> priors;
  for (int c = 0; c < geometry::kRunwayCornerCount; ++c) {
    Row row;
    row.frame = current_.index;
    row.t_s = t_capture;
    row.corner = corners_e_[static_cast<std::size_t>(c)].name;
    row.prediction = fusion::predictPixel(prior, spec_.camera, corners_e_[static_cast<std::size_t>(c)].position_e,
                                          survey_C_n2e_);
    const auto& truth = current_.truth[static_cast<std::size_t>(c)];
    row.truth_uv = truth.uv;
    row.truth_visible = truth.visible;
    row.range_m = truth.range_m;
    counts_.corners_visible += truth.visible ? 1 : 0;
    if (row.prediction.in_front && k.contains(row.prediction.uv) &&
        majorSigma(row.prediction.cov_px2) <= config_.track_max_sigma_px)
      priors.push_back(cornerPrior(static_cast<geometry::RunwayCorner>(c), row.prediction, config_.track_min_sigma_px));
    rows_.push_back(row);
  }
  // Track around the prediction; a cold start when there is nothing to track
  // or tracking loses corners it was given (the result with more corners is kept).
  const auto t0 = std::chrono::steady_clock::now();
  const bool track = tracking_ok_ && priors.size() >= 2;
  vision::Detection detection = detector_.detect(current_.bgr, track ? priors : std::vector<vision::CornerPrior>{});
  bool cold = !track;
  if (track && detection.corners.size() < priors.size()) {
    vision::Detection again = detector_.detect(current_.bgr, {});
    if (again.corners.size() > detection.corners.size()) {
      detection = std::move(again);
      cold = true;
    }
  }
  counts_.detect_ms += msSince(t0);
  counts_.cold_starts += cold ? 1 : 0;
  counts_.tracked += cold ? 0 : 1;
  tracking_ok_ = detection.corners.size() >= 2;
  if (!detection.corners.empty()) ++counts_.with_detection;
  for (const vision::CornerDetection& d : detection.corners) {
    Row& row = rows_[static_cast<std::size_t>(d.corner)];
    row.detected = true;
    row.uv = d.uv;
    row.cov_px2 = d.cov_px2;
    row.cold_start = cold;
    ++counts_.corners_detected;
    if (row.truth_uv.allFinite() && (d.uv - row.truth_uv).norm() > kGrossPx) ++counts_.detected_over_5px;
    const fusion::PointE& landmark = corners_e_[static_cast<std::size_t>(d.corner)];
    if (spec_.landmarks == fusion::LandmarkSet::Far && landmark.name.rfind("far_", 0) != 0) continue;
    row.measurement = static_cast<int>(batch.measurements.size());
    // The detector's covariance is its whole error; with the slowly varying
    // part a state, R is what is left of it.
    batch.measurements.push_back(
        {landmark.name, fusion::landmarkMeasurement(spec_, prior, landmark, d.uv, d.cov_px2, bias_sigma_px_, batch)});
    ++counts_.corners_measured;
  }
  if (!batch.measurements.empty() && counts_.first_detection_t_s < 0.0) counts_.first_detection_t_s = t_capture;
  if (!blocks_added_ && prior.layout && !batch.measurements.empty()) {
    blocks_added_ = true;
    for (const fusion::BlockSpec& b : fusion::videoBlocks(spec_)) batch.add_blocks.push_back(b);
  }
  if (!prior.P) onUpdates(batch, {});
  return batch;
}

void ImageVideoSource::onUpdates(const fusion::MeasurementBatch& /*batch*/,
                                 const std::vector<fusion::UpdateResult>& results) {
  for (const Row& row : rows_) {
    if (row.measurement < 0 || static_cast<std::size_t>(row.measurement) >= results.size()) continue;
    const fusion::UpdateResult& r = results[static_cast<std::size_t>(row.measurement)];
    const bool gross = row.truth_uv.allFinite() && (row.uv - row.truth_uv).norm() > kGrossPx;
    if (r.accepted()) {
      ++counts_.accepted;
      counts_.accepted_over_5px += gross ? 1 : 0;
    } else if (r.status == fusion::UpdateStatus::RejectedByGate) {
      ++counts_.gated;
    }
  }
  if (keep_) {
    for (const Row& row : rows_) {
      if (!row.detected && !row.truth_visible) continue;  // neither seen nor there to be seen
      const fusion::UpdateResult* r =
          row.measurement >= 0 && static_cast<std::size_t>(row.measurement) < results.size()
              ? &results[static_cast<std::size_t>(row.measurement)]
              : nullptr;
      fusion::VideoLogRow line;
      line.frame = row.frame;
      line.t_s = row.t_s;
      line.landmark = row.corner;
      line.prediction = row.prediction;
      line.uv = row.uv;
      line.cov_px2 = row.cov_px2;
      line.truth_uv = row.truth_uv;
      line.range_m = row.range_m;
      if (r && spec_.model == fusion::VideoModelKind::Pinhole)
        line.innovation_px = fusion::innovationPixels(spec_.camera.intrinsics, row.uv, *r);
      line.nis = r ? r->nis : std::nan("");
      line.status = r ? fusion::updateLogName(r->status) : row.detected ? "not_used" : "missed";
      line.cold_start = row.cold_start;
      log_ += fusion::videoLogLine(line);
    }
    if (!config_.frames_dir.empty() && current_.rendered) {
      char name[32];
      std::snprintf(name, sizeof name, "%06ld.png", current_.index);
      const std::string file = (fs::path(config_.frames_dir) / "frames" / name).string();
      if (!cv::imwrite(file, current_.bgr, {cv::IMWRITE_PNG_COMPRESSION, 3}))
        throw std::runtime_error(file + ": cannot write");
      const geometry::CameraPose& pose = current_.pose;
      const double height = cameraHeightAbove(context_.truth.at(current_.t_s), spec_.camera.mount, spec_.runway.threshold_h_m);
      frames_csv_ += framesCsvRow(current_.index, current_.t_s, std::string("frames/") + name, pose, height);
      groundtruth_csv_ += groundTruthCsvRows(current_.index, current_.t_s, current_.truth);
    }
    if (!config_.movie_path.empty() && current_.rendered) writeMovieFrame(current_, rows_, results);
  }
  rows_.clear();
}

void ImageVideoSource::writeMovieFrame(const Frame& frame, const std::vector<Row>& rows,
                                       const std::vector<fusion::UpdateResult>& results) {
  if (!movie_) {
    const cv::Size size(frame.bgr.cols, frame.bgr.rows);
    movie_.emplace();
    movie_file_ = config_.movie_path;
    if (!movie_->open(movie_file_, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), spec_.rate_hz, size)) {
      movie_file_ = fs::path(config_.movie_path).replace_extension(".avi").string();
      if (!movie_->open(movie_file_, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), spec_.rate_hz, size))
        throw std::runtime_error(config_.movie_path + ": no video encoder (mp4v or MJPG) in this OpenCV");
    }
  }
  cv::Mat image = frame.bgr.clone();
  for (const Row& row : rows) {
    if (row.prediction.in_front) drawEllipse(image, row.prediction.uv, row.prediction.cov_px2, 3.0, {255, 255, 0});
    if (!row.detected) continue;
    const fusion::UpdateResult* r =
        row.measurement >= 0 && static_cast<std::size_t>(row.measurement) < results.size()
            ? &results[static_cast<std::size_t>(row.measurement)]
            : nullptr;
    const cv::Scalar colour = r && r->accepted() ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 0, 255);
    const cv::Point c(static_cast<int>(std::lround(row.uv.x())), static_cast<int>(std::lround(row.uv.y())));
    cv::drawMarker(image, c, colour, cv::MARKER_CROSS, 14, 1, cv::LINE_AA);
  }
  char caption[160];
  std::snprintf(caption, sizeof caption, "t %.1f s  frame %ld   cyan: predicted 3-sigma   green: fused   red: gated",
                frame.t_s, frame.index);
  cv::putText(image, caption, {16, 36}, cv::FONT_HERSHEY_SIMPLEX, 0.8, {255, 255, 255}, 2, cv::LINE_AA);
  movie_->write(image);
}

fusion::SourceOutputs ImageVideoSource::outputs() const {
  fusion::SourceOutputs out;
  if (keep_) {
    out.files["video.csv"] = log_;
    if (!config_.frames_dir.empty()) {
      const std::string folder = fs::path(config_.frames_dir).filename().string();
      out.files[folder + "/frames.csv"] = frames_csv_;
      out.files[folder + "/groundtruth.csv"] = groundtruth_csv_;
    }
  }
  out.metrics["frames"] = static_cast<double>(counts_.frames);
  out.metrics["frames_rendered"] = static_cast<double>(counts_.rendered);
  out.metrics["frames_not_in_view"] = static_cast<double>(counts_.not_in_view);
  out.metrics["frames_with_detection"] = static_cast<double>(counts_.with_detection);
  out.metrics["cold_starts"] = static_cast<double>(counts_.cold_starts);
  out.metrics["tracked_frames"] = static_cast<double>(counts_.tracked);
  out.metrics["corners_visible"] = static_cast<double>(counts_.corners_visible);
  out.metrics["corners_detected"] = static_cast<double>(counts_.corners_detected);
  out.metrics["measurements"] = static_cast<double>(counts_.corners_measured);
  out.metrics["accepted"] = static_cast<double>(counts_.accepted);
  out.metrics["gated"] = static_cast<double>(counts_.gated);
  out.metrics["detected_over_5px"] = static_cast<double>(counts_.detected_over_5px);
  out.metrics["accepted_over_5px"] = static_cast<double>(counts_.accepted_over_5px);
  out.metrics["render_ms_total"] = counts_.render_ms;
  out.metrics["detect_ms_total"] = counts_.detect_ms;
  out.metrics["wait_ms_total"] = counts_.wait_ms;
  out.metrics["first_detection_t_s"] = counts_.first_detection_t_s;
  fusion::addVideoErrorMetrics(errors_, out.metrics);
  return out;
}

fusion::SourceFactory imageVideoSourceFactory(ImageSourceConfig config) {
  config.validate();
  return [config](const fusion::RunContext& context) -> std::unique_ptr<fusion::MeasurementSource> {
    return std::make_unique<ImageVideoSource>(context, config);
  };
}

}  // namespace hybridnav::pipeline
