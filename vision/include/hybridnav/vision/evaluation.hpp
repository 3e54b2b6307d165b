#pragma once
/// \file
/// Detector evaluation against the renderer's ground truth (docs/detector.md).
///
/// A rendered sequence is the folder `hybridnav render` writes: frames/NNNNNN.png,
/// groundtruth.csv (frame,t_s,corner,u_px,v_px,visible,range_m), frames.csv
/// (frame,t_s,file,x_l_m,y_l_m,z_l_m,height_m,distance_to_threshold_m) and
/// config_used.yaml (render.visibility). The detector runs on every frame, cold
/// (no prior) or tracking (the prior of frame k is the detection of frame k-1),
/// and each reported corner is matched to the ground-truth corner of the same
/// name.
///
/// Statistics (summarize()):
///  - a ground-truth corner is *eligible* when it is visible and the runway is
///    at least StatsOptions::min_width_px wide in that frame (distance between
///    the near_left and near_right ground-truth pixels, the rule; past
///    the threshold, where the near corners have no pixel, no corner is); the
///    same figures over every visible corner are reported as `all_visible`;
///  - detection rate = reported eligible corners / eligible corners;
///  - errors are Euclidean pixel distances of reported corners to their
///    ground truth; rms_px, p95_px (linear interpolation between order
///    statistics) and max_px include every matched corner, gross ones too;
///  - gross rate = (matched corners with error > gross_px + false positives) /
///    (matched corners + false positives), a false positive being a corner
///    reported where its ground-truth corner is not visible;
///  - NEES = e^T cov^-1 e (2 dof, mean 2 when the covariance is consistent);
///    nees_per_dof = mean / 2 over the non-gross matched corners (gross errors
///    are counted by the gross rate and gated by the filter's chi-square test;
///    one would otherwise dominate the mean); nees_per_dof_all includes them;
///  - range bins by the ground-truth corner's range: 0-1km, 1-2km, 2-4km,
///    4-8km, >8km; `below_4km` pools the first three;
///  - frames without runway (no corner visible) with any detection are false
///    detection frames;
///  - four-corner rate: frames with the far end in view (all four corners
///    visible) and the runway at least min_width_px wide in which all four
///    corners were reported.
#include <Eigen/Core>
#include <array>
#include <functional>
#include <limits>
#include <map>
#include <opencv2/core/mat.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "hybridnav/vision/detector.hpp"

namespace hybridnav::vision {

/// One ground-truth corner of one frame (groundtruth.csv row).
struct TruthCorner {
  bool present = false;  ///< a row for this corner exists
  Eigen::Vector2d uv = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());  ///< px
  bool visible = false;
  double range_m = std::numeric_limits<double>::quiet_NaN();
};

struct SequenceFrame {
  long frame = 0;
  double t_s = 0.0;        ///< seconds since scenario start
  std::string image_path;  ///< absolute or relative to the working directory
  double height_m = 0.0;   ///< camera height above the threshold
  double distance_to_threshold_m = 0.0;
  std::array<TruthCorner, geometry::kRunwayCornerCount> truth{};  ///< indexed by RunwayCorner
};

struct Sequence {
  std::string dir;
  std::string visibility = "unknown";  ///< render.visibility of config_used.yaml (clear, cat1, ..., metres)
  std::vector<SequenceFrame> frames;   ///< in frames.csv order
};

/// Loads a rendered sequence folder. Throws std::runtime_error naming the
/// file (and line) on a missing, malformed or truncated file, a frame without
/// its four corners in groundtruth.csv, or a missing image.
Sequence loadSequence(const std::string& dir);

/// Detections of one frame (the detector's output and its wall time).
struct FrameResult {
  std::vector<CornerDetection> corners;
  bool tracking = false;
  double time_ms = 0.0;  ///< detect() wall time, image decoding excluded
  std::string reason;    ///< Detection::reason of the result kept: where the search stopped when nothing was reported
};

/// A frame with its ground truth and detections: what summarize() reads.
struct EvaluatedFrame {
  long frame = 0;
  double t_s = 0.0;
  std::array<TruthCorner, geometry::kRunwayCornerCount> truth{};
  FrameResult result;
};

/// Pairs the frames of a sequence with their results (same order and size).
std::vector<EvaluatedFrame> evaluatedFrames(const Sequence& sequence, const std::vector<FrameResult>& results);

enum class EvaluationMode { Cold, Track };

struct RunOptions {
  EvaluationMode mode = EvaluationMode::Cold;
  /// Tracking: the prior covariance is the previous detection's, its
  /// eigenvalues raised to at least track_sigma_px^2. A frame where tracking
  /// returns fewer corners than were predicted is re-acquired by a cold start
  /// (the result with more corners is kept; its time includes both).
  double track_sigma_px = 3.0;
  /// Worker threads over frames (cold mode only; tracking is sequential). 0: every core.
  int threads = 1;
  /// Called with the fraction of frames done (from the calling thread's view; may be empty).
  std::function<void(double)> progress;
};

/// A missing, incomplete, oversized or unreadable image file: the file's fault.
class ImageFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Largest image side accepted, px: the size is read from the file's header
/// and refused before any pixel is decoded (8192 x 8192 x 3 bytes is 200 MB;
/// the detector's working images take about ten times that).
inline constexpr int kMaxImageSide_px = 8192;

/// Reads an image (8-bit BGR). Throws ImageFileError naming the file when
/// it is missing or not a complete PNG or JPEG image within kMaxImageSide_px.
cv::Mat readImage(const std::string& path);
/// The same from the bytes of a PNG or JPEG file; `name` is used in messages.
/// A file whose data end early (a truncated download) is refused, not
/// decoded into a partly grey image.
cv::Mat decodeImage(const std::vector<unsigned char>& bytes, const std::string& name);

/// Runs each detector over every frame. Each image is decoded once and handed
/// to all detectors; in cold mode worker threads take frames in turn. Returns
/// results[detector][frame].
std::vector<std::vector<FrameResult>> runDetectors(const Sequence& sequence,
                                                   const std::vector<RunwayDetector>& detectors,
                                                   const RunOptions& options);
/// One detector (see runDetectors).
std::vector<FrameResult> runDetector(const Sequence& sequence, const RunwayDetector& detector,
                                     const RunOptions& options);

/// Tracking prior from a detection: same pixel, covariance eigenvalues raised
/// to at least min_sigma_px^2.
CornerPrior priorFromDetection(const CornerDetection& detection, double min_sigma_px);

struct StatsOptions {
  double min_width_px = 20.0;  ///< eligibility: runway width in the image (the wider of its two ends in view)
  double gross_px = 5.0;       ///< a larger error is gross
};

/// Range bins of the ground-truth corner range.
inline constexpr int kRangeBinCount = 5;
inline constexpr std::array<const char*, kRangeBinCount> kRangeBinNames = {"0-1km", "1-2km", "2-4km", "4-8km", ">8km"};
/// Bin index of a range (>8km for nan).
int rangeBin(double range_m);

/// The figures of one set of corners.
struct ErrorStats {
  long eligible = 0;         ///< ground-truth corners counted in the detection rate
  long detected = 0;         ///< of those, reported
  long matched = 0;          ///< reported corners with a visible ground truth (errors computed)
  long false_positives = 0;  ///< reported corners whose ground truth is not visible
  long gross = 0;            ///< matched corners with error > gross_px, plus false positives
  double detection_rate = std::numeric_limits<double>::quiet_NaN();
  double rms_px = std::numeric_limits<double>::quiet_NaN();
  double rms_inliers_px = std::numeric_limits<double>::quiet_NaN();  ///< non-gross matched corners
  double p95_px = std::numeric_limits<double>::quiet_NaN();
  double max_px = std::numeric_limits<double>::quiet_NaN();
  double gross_rate = std::numeric_limits<double>::quiet_NaN();
  double nees_mean = std::numeric_limits<double>::quiet_NaN();         ///< non-gross matched corners (2 dof)
  double nees_per_dof = std::numeric_limits<double>::quiet_NaN();      ///< nees_mean / 2
  double nees_per_dof_all = std::numeric_limits<double>::quiet_NaN();  ///< every matched corner
};

struct EvaluationSummary {
  long frames = 0;
  long corners_visible = 0;   ///< visible ground-truth corners (all frames)
  long corners_eligible = 0;  ///< visible, runway at least min_width_px wide
  StatsOptions options;
  ErrorStats overall;                                                ///< eligible corners (the issue's figures)
  ErrorStats all_visible;                                            ///< every visible corner
  ErrorStats below_4km;                                              ///< eligible corners closer than 4 km
  ErrorStats approach;        ///< eligible corners while the landing threshold is ahead (near corners in front)
  ErrorStats past_threshold;  ///< eligible corners once it is behind (flare end, roll-out: far corners only)
  std::array<ErrorStats, kRangeBinCount> by_range{};                 ///< eligible corners per range bin
  std::array<ErrorStats, geometry::kRunwayCornerCount> by_corner{};  ///< eligible corners per corner
  long frames_without_runway = 0;                                    ///< no corner visible
  long false_detection_frames = 0;                                   ///< of those, with any detection
  long four_corner_frames = 0;    ///< all four corners visible, runway at least min_width_px wide
  long four_corner_detected = 0;  ///< of those, all four reported
  double four_corner_rate = std::numeric_limits<double>::quiet_NaN();
  /// Frames with an eligible corner and no corner reported, by the
  /// detector's reason (Detection::reason; "no reason given" when empty):
  /// which stage a tuning should look at.
  std::map<std::string, long> missed_by_reason;
  long tracking_frames = 0;  ///< frames detected with a prior
  double time_ms_mean = std::numeric_limits<double>::quiet_NaN();
  double time_ms_p95 = std::numeric_limits<double>::quiet_NaN();
  double time_ms_max = std::numeric_limits<double>::quiet_NaN();
};

EvaluationSummary summarize(const std::vector<EvaluatedFrame>& frames, const StatsOptions& options = {});

/// One reported corner matched to its ground truth (detections.csv rows).
struct MatchedCorner {
  long frame = 0;
  double t_s = 0.0;
  CornerDetection detection;
  TruthCorner truth;
  double error_px = std::numeric_limits<double>::quiet_NaN();  ///< nan when the truth is not visible
  double nees = std::numeric_limits<double>::quiet_NaN();
  bool eligible = false;
};
std::vector<MatchedCorner> matchedCorners(const std::vector<EvaluatedFrame>& frames, const StatsOptions& options = {});

/// Value of q-quantile (0..1) by linear interpolation between order statistics; nan when empty.
double quantile(std::vector<double> values, double q);

/// Width of the runway in the image (px): the larger of the distances between
/// the near_left/near_right and the far_left/far_right ground-truth pixels
/// that are defined (in front of the camera); nan when neither is.
double runwayWidth_px(const std::array<TruthCorner, geometry::kRunwayCornerCount>& truth);
/// Whether the landing threshold is behind the camera (near corners undefined).
bool pastThreshold(const std::array<TruthCorner, geometry::kRunwayCornerCount>& truth);

}  // namespace hybridnav::vision
