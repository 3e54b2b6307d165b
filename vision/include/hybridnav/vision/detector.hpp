#pragma once
/// \file
/// Runway threshold-corner detector.
///
/// The backbone is the thesis pipeline (section 4.3: binarisation, closing,
/// edges, straight lines, the threshold line, intersections), made robust and
/// measurable:
///  1. a contrast image: the vegetation index 2 max(G - B, 0), which makes
///     asphalt, concrete and paint uniformly "not grass" (default), or grey;
///     or either, chosen per frame (channel 2): the index where its two
///     classes separate; where they do not (dry or wet ground, soil, snow,
///     a colour cast, haze) the index's runway if its markings do not
///     contradict it, else the grey level, smoothed by the measured sensor
///     noise and trusted only where the painted markings confirm it;
///  2. straight pieces: with the vegetation index, the outlines of the
///     binarised pavement mask approximated by polygons (field boundaries and
///     grass texture never enter); with grey, Canny edges and probabilistic
///     Hough segments. Cold start: the whole image; tracking: a region around
///     the predicted corners;
///  3. the runway edges as a pair of pieces converging upwards to a vanishing
///     point, grass outside and pavement inside along their length; scored by
///     contrast, length and the lean of their bisector from the image vertical
///     (the runway being approached points at the camera, a parallel runway or
///     a taxiway does not), or by the distance to the predicted corners;
///  4. the near threshold and the far end where the pavement between the edges
///     starts and stops; a far end at a grazing angle, a town band on the
///     horizon (too shallow for a runway seen from a glide path) or an end line
///     that slid onto an edge are rejected;
///  5. sub-pixel refinement of each of the four lines from its edge points
///     (gradient maxima of perpendicular profiles, parabolic interpolation,
///     robust total least squares), corners as line intersections, and their
///     covariance from the fits: the residual scatter plus the pixel-grid
///     quantisation of an edge that runs along a row or a column (which no
///     scatter reveals: thesis 4.4 assumed a flat 3 px instead);
///  6. the lines checked against the runway's painted markings in the grey
///     level (markings.hpp): edges moved onto the side stripes (paved
///     shoulders), the near line onto the threshold the threshold stripes
///     give (a blast pad, a stopway), and the confidence lowered where a
///     marked runway would show them and none are found.
///
/// Pixel convention as camera.hpp: u right, v down, centre of the top-left
/// pixel at (0, 0).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "hybridnav/geometry/video_measurement.hpp"

namespace cv {
class Mat;
}

namespace hybridnav::vision {

using geometry::RunwayCorner;

/// Every tunable of the detector, with its meaning, default and range in
/// parameterTable(). Lengths in pixels of the full-resolution image. The
/// defaults of blur_sigma_px, min_contrast, max_pavement_level and
/// profile_half_px are the values `hybridnav tune` chose on the 14L approach
/// (scripts/detector_campaign.sh); the 14R sequence it is scored on was never
/// used to choose them.
struct DetectorParams {
  double channel = 1;                   ///< 0: grey (luma), 1: vegetation index max(G - B, 0) x 2, 2: per frame (detectEitherChannel)
  double blur_sigma_px = 1.2;           ///< Gaussian pre-smoothing of the contrast image
  double binarize = 1;                  ///< vegetation channel: Hough on the edges of the binarised pavement mask
  double polygon_epsilon_px = 1.0;      ///< tolerance of the polygon approximation of the mask outlines
  double closing_px = 0;                ///< morphological closing radius of the mask (0: none)
  double canny_low = 10;                ///< Canny hysteresis thresholds on the Sobel magnitude (8-bit units)
  double canny_high = 30;
  double hough_threshold = 10;          ///< Hough accumulator votes for a segment
  double hough_min_length_px = 10;      ///< shortest Hough segment kept
  double hough_max_gap_px = 4;          ///< largest gap bridged inside a segment
  double min_edge_angle_deg = 3;        ///< runway edges make at least this angle with the image horizontal
  double tilt_scale_deg = 10;           ///< cold start: pair score factor exp(-(bisector tilt / this)^2)
  double min_width_px = 5;              ///< narrowest runway (near threshold width) reported
  double min_contrast = 8;             ///< grass-pavement step along an edge (contrast-image units)
  double max_pavement_level = 20;       ///< vegetation channel: pavement is below this level (grey pavement is ~0)
  double profile_half_px = 3;           ///< half length of the perpendicular profiles that refine a line
  double profile_step_px = 1.5;         ///< spacing of the profiles along a line
  double corner_exclusion_px = 2.5;     ///< profiles stop this far from a corner (the corner blurs both lines)
  double max_residual_px = 1.5;         ///< edge points farther than this from the fitted line are outliers
  double min_line_points = 6;           ///< fewest edge points for a refined line
  double track_sigma_scale = 4;         ///< tracking: search region = prediction +- this many sigma ...
  double track_margin_px = 10;          ///< ... plus this margin
  double track_min_region_px = 160;     ///< tracking: smallest width and height of the search region
  double track_far_band_px = 0;         ///< tracking the far end alone: rows searched below the lowest predicted far corner (0: to the image bottom)
  double refine_blur_sigma_px = -1;     ///< smoothing where ends and edge points are located (negative: blur_sigma_px)
  double sigma_floor_px = 0.08;         ///< lower bound of the reported corner sigma
  double far_end_by_grey = 0;           ///< 1: the grey level too finds and locates a far end seen from the runway
  double area_edges = 0;                ///< 1: runway edges located by the partial-area effect (vegetation channel)
  double error_correlation_px = 1.0;    ///< edge points closer than this along a line share their errors
  double edge_quantisation_px = 1.0;    ///< step in which the pixel grid resolves an edge along a row (1: no anti-aliasing)
  double line_model_sigma_px = 0.0;     ///< error of a fitted line at its span's ends that no number of points averages away
  double covariance_scale = 1.0;        ///< factor on the fitted covariance (consistency tuning)
  double max_end_lean_deg = 12;         ///< end lines lean at most this from the perpendicular of the bisector
  double min_aspect = 0.3;              ///< image depth / near width of a runway seen at both ends, at least
  double max_length_widths = 150;       ///< runway length in widths the two ends' widths may imply, at most
  double min_corner_angle_deg = 3;      ///< edges and end lines crossing at a smaller angle give no corner
  double max_sigma_px = 1.0;            ///< corners with a larger fitted sigma (major axis, before covariance_scale) are not reported
  double min_confidence = 0.3;          ///< detections below this confidence are not reported
  double markings = 1;                  ///< 1: verify (and correct) each runway against its painted markings (markings.hpp)
  double marking_contrast = 20;         ///< a white marking exceeds the pavement beside it by this (8-bit grey)
  double stripes_min_width_px = 40;     ///< near-end width from which the threshold stripes are sought
  double photometric_adapt = 1;         ///< 1: an under-exposed frame's vegetation index scaled to a normal exposure's
  double unmarked_confidence = 0.5;     ///< confidence factor of a runway whose markings were sought and not found (MarkingEvidence::unmarked)
  double min_vegetation_split = 35;     ///< channel 2: the vegetation index is read when its Otsu split is at least this
  double grey_line_model_sigma_px = 0.25; ///< grey level: line_model_sigma_px at least this (the markings' placement of the lines)
  double noise_blur_per_dn = 0;         ///< smoothing raised to at least this times the frame's measured noise sigma (8-bit DN; 0: off)
  double canny_median_factor = 0;       ///< Canny's thresholds raised so that the high one is at least this times the median gradient (0: off)
  /// The camera's focal length fx (px) when known: not a parameter (a
  /// property of the camera, no file key), set by the commands that have a
  /// camera (detect --camera, eval-detector on a rendered folder, run). 0:
  /// unknown, the shortest a runway-viewing camera has assumed (120 deg
  /// horizontal field of view), which only weakens max_length_widths.
  double focal_px = 0;
};

struct ParameterInfo {
  const char* name;
  double DetectorParams::*member;
  double min, max;
  bool integer;
  const char* meaning;
};
/// The documented parameter table (name, range, meaning), in declaration order.
const std::vector<ParameterInfo>& parameterTable();
/// Throws std::invalid_argument naming the parameter, its value and the range.
void validate(const DetectorParams& p);
/// Sets a parameter by name; throws std::invalid_argument for an unknown name
/// (listing the accepted names) or a value out of range.
void setParameter(DetectorParams& p, const std::string& name, double value);
/// A parameter's value by name; throws std::invalid_argument for an unknown
/// name (listing the accepted names).
double getParameter(const DetectorParams& p, const std::string& name);

/// A predicted corner (tracking mode): pixel and covariance (px^2).
struct CornerPrior {
  RunwayCorner corner = RunwayCorner::NearLeft;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Identity();
};

struct CornerDetection {
  RunwayCorner corner = RunwayCorner::NearLeft;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();    ///< pixels
  Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Identity();
  double confidence = 0.0;                          ///< in [0, 1]
};

/// A refined image line through `centroid` along `direction` (unit), fitted by
/// total least squares to `points` edge points. Its uncertainty is that of the
/// fit: the perpendicular offset at the centroid has variance var_offset_px2
/// (sigma^2 / N) and the direction var_theta_rad2 (sigma^2 / sum t_i^2, t_i the
/// along-line positions about the centroid), independent of each other.
struct ImageLine {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();
  double var_offset_px2 = 0.0;
  double var_theta_rad2 = 0.0;
  int points = 0;
  double rms_px = 0.0;   ///< residual RMS of the inliers
  double span_px = 0.0;  ///< extent of the inliers along the line
  Eigen::Vector2d normal() const { return {-direction.y(), direction.x()}; }
  /// Signed perpendicular distance of p (positive along normal()).
  double distance(const Eigen::Vector2d& p) const { return normal().dot(p - centroid); }
  /// Variance of the line's perpendicular position at the point of it nearest p.
  double perpendicularVariance(const Eigen::Vector2d& p) const {
    const double t = direction.dot(p - centroid);
    return var_offset_px2 + t * t * var_theta_rad2;
  }
  /// Variance at the point of the line nearest p of a model error of sigma_px
  /// at either end of its span (two independent end-point errors: sigma^2 / 2
  /// at the centroid, growing as the point leaves the span).
  double modelVariance(const Eigen::Vector2d& p, double sigma_px) const {
    const double t = direction.dot(p - centroid);
    return sigma_px * sigma_px * (0.5 + 2.0 * t * t / std::max(1.0, span_px * span_px));
  }
};

/// What the painted markings said about a runway hypothesis (markings.hpp).
struct MarkingEvidence {
  /// Side stripes: scan lines tried and with a stripe found, per edge (0 left, 1 right).
  int edge_scans[2] = {0, 0};
  int edge_found[2] = {0, 0};
  /// Median distance of the stripes' outer boundary inside the hypothesised
  /// edge, at the near line (px; NaN when not measured).
  double edge_inset_px[2] = {0.0, 0.0};
  bool edge_moved[2] = {false, false};
  /// A moved edge's side stripe mostly clipped by the sensor's saturation:
  /// the bound (px) of the outward bias of its outer boundary (0: not clipped).
  double edge_clip_bias_px[2] = {0.0, 0.0};
  /// A moved edge's side stripe finer than the blur on a quarter or more of
  /// its scan lines: the sigma (px) of the stripe's blurred profile there
  /// (0: resolved, or not moved), which puts the steepest rise the edge is
  /// placed on outside the stripe's outer boundary (blurBiasBound).
  double edge_blur_sigma_px[2] = {0.0, 0.0};
  /// The bound (px) of that outward bias on a runway `width_px` wide at the
  /// corner: a stripe at most 0.03 of the width (0.9 m of 30 m, Annex 14,
  /// 5.2.7) under two sigmas is unresolved, its rise about a sigma outside
  /// its centre and its outer boundary at least 0.0075 of the width (0.9 m
  /// of 60 m) outside it; 0 for a resolved stripe.
  double blurBiasBound(int e, double width_px) const {
    const double sigma = edge_blur_sigma_px[e];
    return sigma > 0.0 && 0.03 * width_px < 2.0 * sigma ? std::max(0.0, sigma - 0.0075 * width_px) : 0.0;
  }
  /// Threshold stripes.
  bool stripes_searched = false;  ///< the near end was wide enough for them to be resolved
  bool stripes_found = false;
  int stripe_count = 0;           ///< bright runs on the band's middle scan line
  double stripes_start_px = 0.0;  ///< band start and end, px up the axis from the near line
  double stripes_end_px = 0.0;
  double threshold_shift_px = 0.0;  ///< threshold from the stripes minus the near line, px up the axis
  double threshold_sigma_px = 0.0;  ///< its standard deviation
  bool stripes_rotated = false;     ///< the stripes' two halves turned the threshold line
  /// Middle of the outermost threshold stripes as a fraction of the width
  /// between the edges (0.5 when the edges are the runway's or shoulders
  /// alike; NaN when the stripes were not found).
  double stripes_centre_fraction = std::numeric_limits<double>::quiet_NaN();
  /// Centres of the outermost threshold stripes, fractions of that width
  /// (NaN when not found). Annex 14 (5.2.4) paints them from 3 m inside
  /// each edge: the outermost centre 3.9 m in, 0.065 to 0.13 of a runway 60
  /// to 30 m wide; an outline that takes in paved shoulders (7.5 m a side of
  /// 45 m) puts it at 0.19.
  double stripes_extent[2] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  /// Whether the threshold stripes lie farther inside an edge than a
  /// runway's own (an outermost centre beyond 0.16 of the width in): the
  /// edges are a wider surface's, a paved shoulder's.
  bool stripesInsideShoulders() const {
    return stripes_found && (stripes_extent[0] > 0.16 || stripes_extent[1] < 0.84);
  }
  bool near_moved = false;
  /// Where each edge's side stripe begins, px up the axis from the near line,
  /// and its standard deviation (NaN when not measured on both edges).
  double sides_begin_px[2] = {0.0, 0.0};
  double sides_begin_sigma_px[2] = {0.0, 0.0};
  /// Each edge's side stripe found on at least 4 of the 5 scan lines next to
  /// the near line (and on the stripe's line): no blast pad or stopway there.
  bool sides_from_near[2] = {false, false};
  /// A step in the grey level inside each edge, parallel to it, at the same
  /// fraction of the width on a quarter or more of the scan lines tried: a paved
  /// shoulder's boundary with the runway (a surface of another shade), which
  /// puts the edge found on the shoulder's outer edge unless its side stripe
  /// says otherwise; its median distance inside the edge at the near line
  /// (px; NaN when not found).
  bool inner_step[2] = {false, false};
  double inner_step_px[2] = {0.0, 0.0};
  /// The near line was moved half-way up to where the side stripes begin,
  /// its variance that of the interval (the threshold stripes not found).
  bool near_moved_to_sides = false;
  /// Both side stripes and the threshold stripes' band found in profiles
  /// averaged along the runway (markings.hpp, step 4), where no scan line
  /// resolves them: the edges and the near line placed by them, and the band's
  /// half-level depth along the axis (px).
  bool averaged = false;
  double band_depth_px = 0.0;
  /// Whether markings were sought where a marked runway shows them and not
  /// found: the threshold stripes on a wide enough near end, or the side
  /// stripes on at least 12 scan lines per edge, found on under a quarter
  /// of them on both edges (on the LFBO frames a runway shows them on half
  /// or more from 8 km in).
  bool unmarked() const {
    const bool no_sides = edge_scans[0] >= 12 && edge_scans[1] >= 12 && 4 * edge_found[0] < edge_scans[0] &&
                          4 * edge_found[1] < edge_scans[1];
    return !averaged && ((stripes_searched && !stripes_found) || no_sides);
  }
  /// Whether the markings say where the threshold is: the threshold stripes
  /// found (on scan lines or averaged), the near line moved to where the
  /// side stripes begin, or both edges' side stripes beginning at the near
  /// line (found right above it, or beginning within 4 px or three of their
  /// sigmas: no blast pad or stopway between).
  bool thresholdConfirmed() const {
    if (stripes_found || near_moved_to_sides || averaged) return true;
    for (int e = 0; e < 2; ++e)
      if (!sides_from_near[e] && !(sides_begin_px[e] <= std::max(4.0, 3.0 * sides_begin_sigma_px[e]))) return false;
    return true;
  }
  /// Whether the markings confirm a runway: its threshold stripes found, or
  /// its side stripes along both edges on half or more of at least 12 scan
  /// lines each, or both found averaged along the runway.
  bool marked() const {
    const bool sides = edge_scans[0] >= 12 && edge_scans[1] >= 12 && 2 * edge_found[0] >= edge_scans[0] &&
                       2 * edge_found[1] >= edge_scans[1];
    return stripes_found || sides || averaged;
  }
  /// One line for reports and logs.
  std::string summary() const;
};

struct Detection {
  std::vector<CornerDetection> corners;  ///< found corners, each separately (possibly none)
  bool tracking = false;                 ///< whether a prior restricted the search
  double time_ms = 0.0;
  std::string reason;                    ///< why nothing (or not all) was found
  std::string contrast;                  ///< the contrast image searched: "vegetation" or "grey" (channel 2: the one reported)
  std::optional<ImageLine> left, right, near_line, far_line;
  /// What the painted markings said (DetectorParams::markings; markings.hpp).
  std::optional<MarkingEvidence> markings;
  const CornerDetection* find(RunwayCorner c) const;
};

class RunwayDetector {
 public:
  explicit RunwayDetector(DetectorParams params = {});
  const DetectorParams& params() const { return params_; }
  /// Detects in an 8-bit BGR (or grey) image; a BGR image whose channels are
  /// all equal (a grey photograph read as colour) is treated as grey. Any
  /// other decoded image is converted first: 16-bit scaled to 8 bits, BGRA
  /// without its alpha, other channel counts by their first channel; only an
  /// empty image throws (std::invalid_argument). With priors, tracking mode:
  /// the search is limited to a region around them and the runway whose
  /// corners are nearest to them is chosen.
  Detection detect(const cv::Mat& image, const std::vector<CornerPrior>& priors = {}) const;

 private:
  /// Channel 2: the vegetation index where it splits the frame
  /// (vegetationSplit at least min_vegetation_split); else the index's
  /// runway if its markings do not contradict it, and where that reports
  /// nothing, the grey level. A grey image: the grey level.
  Detection detectEitherChannel(const cv::Mat& image8, const std::vector<CornerPrior>& priors) const;
  DetectorParams params_;
};

/// Otsu's threshold of the vegetation index 2 max(G - B, 0) over an 8-bit
/// BGR frame (every second row and column): 42 to 53 on the LFBO frames
/// (grass at 80 to 120, pavement at 0 to 5), under 30 where the ground is not
/// green or a colour cast, haze or a dark exposure takes the green out. 0 for
/// a grey image.
double vegetationSplit(const cv::Mat& image8);

/// Standard deviation (8-bit DN) of an 8-bit image's sensor noise in its
/// grey level, by Immerkaer's estimator (texture adds to it).
double noiseSigma(const cv::Mat& image8);

/// Lines and intersections (exposed for the tests).
/// Weighted total-least-squares line through points, its variances from the
/// residual scatter (weights are relative: the scatter sets the scale). Needs
/// at least 2 distinct points; `sigma_floor_px` bounds the residual sigma from
/// below (a perfect fit to a rasterised edge is not a perfect line).
ImageLine fitLine(const std::vector<Eigen::Vector2d>& points, const std::vector<double>& weights,
                  double sigma_floor_px = 0.0);
/// Intersection of two lines and its covariance from the lines' covariances;
/// std::nullopt when they are (nearly) parallel.
std::optional<Eigen::Vector2d> intersect(const ImageLine& a, const ImageLine& b, Eigen::Matrix2d* cov = nullptr);
/// Covariance (px^2) of the crossing x of lines a and b whose perpendicular
/// positions at x have independent errors of variance var_a, var_b.
Eigen::Matrix2d crossingCovariance(const ImageLine& a, const ImageLine& b, double var_a, double var_b);

}  // namespace hybridnav::vision
