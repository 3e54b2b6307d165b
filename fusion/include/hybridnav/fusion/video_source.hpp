#pragma once
/// \file
/// What a video sensor of a scenario looks at and how its angles are turned
/// into filter measurements, shared by the geometry simulator
/// (simulated_sources.hpp) and the image-based source of pipeline/: the
/// landmarks in ECEF (the landing runway's threshold corners exactly as the
/// renderer draws them, and the aerodrome asset's other points), the camera,
/// the noise and timing settings (thesis 4.1.8, 6.2.1.4), and the filter's
/// prediction of a landmark's pixel with its covariance (a tracker's prior).
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hybridnav/fusion/corner_error_model.hpp"
#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/measurement.hpp"
#include "hybridnav/fusion/video_model.hpp"
#include "hybridnav/geometry/camera.hpp"
#include "hybridnav/geometry/runway.hpp"

namespace hybridnav::fusion {

/// Which landmarks the video sensor measures.
enum class LandmarkSet {
  Far,      ///< the far-end corners (the runway's "horizon" corners of thesis 6.4.3)
  Corners,  ///< the four threshold corners
  All,      ///< the corners and the aerodrome asset's other landmarks
};
std::optional<LandmarkSet> parseLandmarkSet(const std::string& text);
const char* landmarkSetName(LandmarkSet set);

enum class VideoModelKind { Pinhole, Thesis };

/// A named point, ECEF m.
struct PointE {
  std::string name;
  Eigen::Vector3d position_e = Eigen::Vector3d::Zero();
};

/// The landing runway's threshold corners near_left, near_right, far_left,
/// far_right (left and right as seen on approach): in the NED frame of the
/// landing threshold, threshold and opposite threshold on the centreline at
/// their own heights, half the width along down x (threshold -> end), as
/// render::thresholdCorners draws them; then exactly to ECEF.
std::vector<PointE> runwayCorners_e(const geometry::Runway& landing);

/// The corner at the other end of a threshold corner's runway edge (near_left
/// and far_left, near_right and far_right), ECEF m; nothing for another landmark.
std::optional<Eigen::Vector3d> edgeOtherEnd_e(const geometry::Runway& landing, const std::string& corner);

/// The NED frame (to ECEF) at the landing threshold, the frame of the survey offset.
Eigen::Matrix3d thresholdFrame_n2e(const geometry::Runway& landing);

struct VideoSpec {
  double rate_hz = 10.0;    ///< thesis 6.2.1.4
  double noise_px = 3.0;    ///< white pixel noise, one sigma per axis (thesis 4.1.8.4)
  /// The geometry simulator only: a detector's measured error model for the
  /// threshold corners instead of noise_px (other landmarks keep noise_px).
  std::optional<CornerErrorModel> corner_errors;
  /// The seed of corner_errors' draws; unset: the run's. Set, every run of a
  /// campaign sees the same detector errors, as image runs through the same
  /// frames do.
  std::optional<std::uint64_t> corner_errors_seed;
  double latency_s = 0.0;   ///< delivery delay after the capture
  /// true: stamped with the capture time (the filter fuses it at its time of
  /// validity); false: treated as if current (stamped at delivery).
  bool stamp_at_capture = true;
  LandmarkSet landmarks = LandmarkSet::Corners;
  VideoModelKind model = VideoModelKind::Pinhole;
  /// The thesis model's Jacobian (video_model.hpp).
  ThesisJacobian thesis_jacobian = ThesisJacobian::D40;
  /// The simulator's geometry: exact (false), or the thesis' own function
  /// (true; thesis 6.2.1.4 generated its angles with its filter's function).
  bool simulate_with_thesis_model = false;
  double max_range_m = 10000.0;   ///< landmarks farther than this are not measured
  double edge_margin_px = 2.0;    ///< nor those closer than this to the image border
  /// Per-run survey error of the aerodrome data: one offset of all its points,
  /// one sigma per NED axis (m); > 0 adds the filter block "video.survey".
  double landmark_sigma_m = 0.0;
  /// Per-run camera misalignment, one sigma per axis (rad); > 0 adds "video.boresight".
  double boresight_sigma_rad = 0.0;
  /// The slowly varying part of the measurement error the filter models per
  /// landmark (a Gauss-Markov block "video.bias.<name>" of this stationary
  /// one-sigma, px, along and across the corner's runway edge in the image,
  /// with bias_fraction below, and correlation time): none when unset
  /// or zero. The geometry simulator's noise is white; a detector's is not
  /// (its error follows the scene's sub-pixel phase from frame to frame), so
  /// the image source sets its measured default when unset.
  std::optional<double> bias_sigma_px;
  double bias_tau_s = 5.0;
  /// The share of the reported sigma, along and across each corner's runway
  /// edge in the image, that the block carries as well: its one-sigma per
  /// axis is sqrt((bias_fraction sigma_reported)^2 + bias_sigma_px^2). A
  /// detector places a corner 10 to 100 times less well along the edge than
  /// across it on the roll-out, and its slow error follows (docs/end_to_end.md);
  /// a block of one size for both axes either misses the one or frees the other.
  /// Measured on 14L it trades approach accuracy for roll-out accuracy, so 0
  /// (the round block of bias_sigma_px) is the default.
  double bias_fraction = 0.0;
  std::optional<GateConfig> gate;  ///< std::nullopt: the filter's default
  bool errors = true;              ///< noise and per-run errors (with sim.errors)
  geometry::Camera camera;
  geometry::Runway runway;                      ///< the landing runway (set by the scenario)
  std::vector<geometry::GeoLandmark> others;    ///< the aerodrome asset's other landmarks
  /// Throws std::invalid_argument naming the key and the accepted values.
  void validate() const;
  /// The landmarks of `landmarks` (aerodrome data, no survey error).
  std::vector<PointE> landmarkPoints() const;
};

/// The per-run errors of the video geometry: the survey offset of the
/// aerodrome data (true minus database, NED at the landing threshold, m) and
/// the camera misalignment (rotation vector of the real camera frame from
/// the nominal, rad). Stream "video.errors"; zero with the errors off. The
/// geometry and the image sources draw the same ones for a seed.
struct VideoRunErrors {
  Eigen::Vector3d survey_offset_n_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d boresight_rad = Eigen::Vector3d::Zero();
  /// exp(-[b x]): a point of the nominal camera frame in the real one.
  Eigen::Matrix3d R_bore() const;
};
VideoRunErrors drawVideoErrors(const VideoSpec& spec, std::uint64_t seed, bool errors_on);

/// The state blocks of the video model's own states the spec asks for (the
/// survey offset and the boresight, random constants), for the first batch.
std::vector<BlockSpec> videoBlocks(const VideoSpec& spec);

/// The filter's prediction of a landmark's (distorted) pixel and its
/// covariance H P H^T through the pinhole model, before the measurement
/// noise: what a tracker searches around.
struct PixelPrediction {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Zero();
  bool in_front = false;
};
/// From a prior with a covariance (prior.P non-null); without one the
/// covariance is zero.
PixelPrediction predictPixel(const FilterPrior& prior, const geometry::Camera& camera, const Eigen::Vector3d& landmark_e,
                             const Eigen::Matrix3d& survey_C_n2e);

/// The measurement-error block of a landmark (bias_sigma_px or
/// bias_fraction > 0, pinhole model): two unit Gauss-Markov states, which
/// measurementBiasScale sizes and points along and across the corner's edge.
std::optional<BlockSpec> measurementBiasBlock(const VideoSpec& spec, const std::string& landmark, double sigma_px);

/// The block's states in pixels at this measurement: column 0 along the
/// corner's runway edge (towards the far end; in the image of the filter's
/// estimate), column 1 across it, each of length sqrt((bias_fraction
/// sigma_reported)^2 + sigma_px^2) where sigma_reported is cov_px2's sigma
/// along the edge, and across it given the position along it (so that an
/// elongated ellipse a few degrees off the edge lends the across axis none
/// of its along variance); u and v for a landmark that is not a runway corner.
Eigen::Matrix2d measurementBiasScale(const VideoSpec& spec, const FilterPrior& prior, const PointE& landmark,
                                     const Eigen::Matrix2d& cov_px2, double sigma_px);

/// The white part of a measured pixel covariance once its slowly varying
/// part (scale_px scale_px^T, a state) is taken out: each eigenvalue less
/// that part's variance along its eigenvector, at least a quarter of itself.
Eigen::Matrix2d whitePart(const Eigen::Matrix2d& cov_px2, const Eigen::Matrix2d& scale_px);

/// Appends to `batch` the landmark's measurement-error block when the filter
/// has none yet; true when the landmark's measurements should use it.
bool requestMeasurementBias(const VideoSpec& spec, const FilterPrior& prior, const std::string& landmark,
                            double sigma_px, MeasurementBatch& batch);

/// The filter model of a landmark's measured (distorted) pixel with pixel
/// covariance cov_px2: the pinhole angles, or the thesis' tangents; with
/// `bias` the landmark's measurement-error block.
MeasurementModel videoMeasurementModel(const VideoSpec& spec, const PointE& landmark, const Eigen::Vector2d& uv_px,
                                       const Eigen::Matrix2d& cov_px2, bool bias = false);

/// The filter model of one measured landmark pixel whose whole error has
/// covariance cov_px2 (the detector's, or the simulation's): with a
/// measurement-error state of sigma_px (requested in `batch` when the filter
/// has none yet) the model takes the white part of the covariance and the
/// state the rest; without one, all of it. Every video source builds its
/// measurements with this.
MeasurementModel landmarkMeasurement(const VideoSpec& spec, const FilterPrior& prior, const PointE& landmark,
                                     const Eigen::Vector2d& uv_px, const Eigen::Matrix2d& cov_px2, double sigma_px,
                                     MeasurementBatch& batch);

/// Whether the camera sees a landmark at p_c (camera frame, m): in front,
/// within the maximum range, inside the image by the edge margin; its
/// (distorted) pixel if so.
std::optional<Eigen::Vector2d> visiblePixel(const VideoSpec& spec, const Eigen::Vector3d& p_c);

/// The first time (s) at which the camera sees one of the spec's landmarks
/// along the truth samples (t_s, body state); negative if never. The `video`
/// window of a run is defined by this geometry, whichever sensors it used.
double firstVisibleTime_s(const VideoSpec& spec, const std::vector<InsState>& truth);

/// One row of video.csv: a landmark of a frame, what the filter predicted,
/// what was measured, the truth, and the update's outcome (nan: none).
struct VideoLogRow {
  long frame = 0;
  double t_s = 0.0;  ///< capture time
  std::string landmark;
  PixelPrediction prediction;
  Eigen::Vector2d uv = Eigen::Vector2d::Constant(std::nan(""));  ///< measured pixel
  Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Constant(std::nan(""));
  Eigen::Vector2d truth_uv = Eigen::Vector2d::Constant(std::nan(""));
  double range_m = std::nan("");  ///< true distance from the camera to the landmark
  Eigen::Vector2d innovation_px = Eigen::Vector2d::Constant(std::nan(""));
  double nis = std::nan("");
  std::string status;  ///< accepted, gated, invalid, late, missed, not_used, simulated
  bool cold_start = false;
};
/// The header line of video.csv (with its newline).
const std::string& videoLogHeader();
/// A row of video.csv (with its newline).
std::string videoLogLine(const VideoLogRow& row);
/// The innovation of a pinhole video update (camera angles, rad) in pixels
/// at the measured pixel; nan unless it has two components.
Eigen::Vector2d innovationPixels(const geometry::CameraIntrinsics& intrinsics, const Eigen::Vector2d& uv,
                                 const UpdateResult& result);
/// The run's survey offset (m) and camera misalignment (deg) as source metrics.
void addVideoErrorMetrics(const VideoRunErrors& errors, std::map<std::string, double>& metrics);

/// The thesis model of a landmark (no measurement yet): its position, the
/// camera mount, the sphere's radius and the Jacobian variant of the spec.
ThesisVideoModel thesisVideoModel(const VideoSpec& spec, const Eigen::Vector3d& landmark_e);

}  // namespace hybridnav::fusion
