#pragma once
/// \file
/// Video from images: the measurement source (fusion/measurement.hpp) that
/// closes the chain image -> measurement -> navigation. At each video epoch
/// the frame is rendered from the true camera pose at the capture time
/// (scenario conditions, the run's camera misalignment and aerodrome survey
/// error), the detector finds the runway's threshold corners in it, tracking
/// around the corners the filter predicts (their pixel and covariance through
/// the same pinhole model the update uses) or from a cold start when tracking
/// has nothing to go on, and each corner becomes an angle measurement with
/// the detector's own covariance; the filter's gate has the last word.
///
/// Rendering needs only the true pose, so it runs ahead on its own thread
/// (its own OpenGL context) with a bounded queue; the detector waits for the
/// filter's prior. Frames in which the camera sees no landmark are not
/// rendered (nothing to detect: a simulation shortcut, counted).
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "hybridnav/fusion/measurement.hpp"
#include "hybridnav/fusion/simulation.hpp"
#include "hybridnav/fusion/video_source.hpp"
#include "hybridnav/geometry/runway.hpp"
#include "hybridnav/pipeline/airport_scene.hpp"
#include "hybridnav/render/renderer.hpp"
#include "hybridnav/vision/detector.hpp"

namespace hybridnav::pipeline {

/// The default one-sigma (px) of the slowly varying part of the detector's
/// corner error that the filter models per corner (video.bias_sigma_px),
/// with video.bias_tau_s: measured on the 14L approach (docs/end_to_end.md).
inline constexpr double kDetectorBiasSigmaPx = 0.07;

/// The gate on a detected corner's innovation when the scenario sets none:
/// 99 % of the chi-square (9.21 for a corner's 2 dof) instead of the filter's
/// 99.99 % (18.4). A detector's errors have a heavier tail than its Gaussian
/// covariance: with the camera misaligned by 0.05 deg per axis, the far
/// corners of cold starts on the roll-out came 5 to 10 px off along their
/// edges with NIS 9 to 17 (6 in 10 runs, docs/end_to_end.md), which the
/// 99.99 % gate fused and this one does not.
inline constexpr double kDetectionGateProbability = 0.99;

struct ImageSourceConfig {
  geometry::Aerodrome aerodrome;
  render::RenderOptions render;   ///< backend, multisamples, image conditions
  vision::DetectorParams detector;
  /// Non-empty: every rendered frame is kept there as a render folder
  /// (frames/NNNNNN.png, groundtruth.csv, frames.csv, camera_used.yaml) that
  /// eval-detector reads.
  std::string frames_dir;
  /// Non-empty: the annotated movie of the approach (MP4; an MJPEG AVI beside
  /// it where no MP4 encoder is available).
  std::string movie_path;
  /// Predicted corners with a larger one-sigma (px) are no tracking prior:
  /// the detector searches the whole image (cold start).
  double track_max_sigma_px = 40.0;
  /// Floor of the prior's one-sigma handed to the detector (px).
  double track_min_sigma_px = 1.0;
  std::size_t queue_frames = 6;  ///< frames rendered ahead at most
  /// The image noise's seed is the run's seed (`RunContext::scenario.seed`),
  /// so that the runs of a campaign see independent noise; false keeps
  /// `render.conditions.noise_seed` for every run.
  bool noise_seed_follows_run = true;
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

class ImageVideoSource : public fusion::MeasurementSource {
 public:
  /// Builds the scene and starts the render thread. Throws
  /// std::invalid_argument on a bad configuration; a renderer that cannot
  /// start surfaces as render::RenderError from the first measure().
  ImageVideoSource(const fusion::RunContext& context, const ImageSourceConfig& config);
  ~ImageVideoSource() override;
  ImageVideoSource(const ImageVideoSource&) = delete;
  ImageVideoSource& operator=(const ImageVideoSource&) = delete;

  std::string name() const override { return "video"; }
  double nextEpoch_s() const override;
  double latency_s() const override;
  double truthLookback_s() const override { return spec_.stamp_at_capture ? 0.0 : spec_.latency_s; }
  /// video.gate_probability, else kDetectionGateProbability.
  std::optional<fusion::GateConfig> gate() const override;
  fusion::MeasurementBatch measure(const fusion::FilterPrior& prior) override;
  void onUpdates(const fusion::MeasurementBatch& batch, const std::vector<fusion::UpdateResult>& results) override;
  fusion::SourceOutputs outputs() const override;

 private:
  struct Frame {
    long index = 0;
    double t_s = 0.0;
    bool rendered = false;
    cv::Mat bgr;
    std::vector<render::LandmarkProjection> truth;  ///< the four corners, true pose
    geometry::CameraPose pose;
    double render_ms = 0.0;
    std::exception_ptr error;
  };
  struct Row {  // one corner of one frame in video.csv
    long frame;
    double t_s;
    std::string corner;
    fusion::PixelPrediction prediction;
    bool detected = false;
    Eigen::Vector2d uv = Eigen::Vector2d::Constant(std::nan(""));
    Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Constant(std::nan(""));
    Eigen::Vector2d truth_uv = Eigen::Vector2d::Constant(std::nan(""));
    bool truth_visible = false;
    double range_m = std::nan("");
    bool cold_start = false;
    int measurement = -1;  ///< index in the batch, -1: not measured
  };

  void renderLoop();
  Frame nextFrame();
  void writeMovieFrame(const Frame& frame, const std::vector<Row>& rows,
                       const std::vector<fusion::UpdateResult>& results);

  const fusion::RunContext context_;
  fusion::VideoSpec spec_;
  ImageSourceConfig config_;
  fusion::VideoRunErrors errors_;
  std::vector<fusion::PointE> corners_e_;  ///< near_left, near_right, far_left, far_right (database)
  Eigen::Matrix3d survey_C_n2e_;
  LocalFrame frame_l_;
  render::AirportSpec airport_;
  std::shared_ptr<const render::Scene> scene_;
  std::vector<render::Landmark> corners_l_;
  vision::RunwayDetector detector_;
  fusion::EpochClock clock_;
  double bias_sigma_px_;

  // Render thread and its queue.
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Frame> queue_;
  bool stop_ = false;
  bool blocks_added_ = false;

  // The frame being measured (kept for onUpdates).
  Frame current_;
  std::vector<Row> rows_;
  bool tracking_ok_ = false;

  // Outputs.
  bool keep_;
  std::string log_;
  std::string frames_csv_, groundtruth_csv_;
  std::optional<cv::VideoWriter> movie_;
  std::string movie_file_;
  struct Counts {
    std::uint64_t frames = 0, rendered = 0, not_in_view = 0, with_detection = 0, cold_starts = 0, tracked = 0;
    std::uint64_t corners_visible = 0, corners_detected = 0, corners_measured = 0;
    std::uint64_t accepted = 0, gated = 0, accepted_over_5px = 0, detected_over_5px = 0;
    double render_ms = 0.0, detect_ms = 0.0, wait_ms = 0.0;
    double first_detection_t_s = -1.0;
  } counts_;
};

/// The factory fusion::RunOptions::extra_sources takes: one source per run.
fusion::SourceFactory imageVideoSourceFactory(ImageSourceConfig config);

}  // namespace hybridnav::pipeline
