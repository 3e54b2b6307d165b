#include "hybridnav/fusion/video_source.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "hybridnav/fusion/corner_error_model.hpp"
#include "hybridnav/fusion/random.hpp"
#include "hybridnav/fusion/validation.hpp"
#include "hybridnav/geometry/rotation.hpp"
#include "hybridnav/geometry/video_measurement.hpp"

namespace hybridnav::fusion {

std::optional<LandmarkSet> parseLandmarkSet(const std::string& text) {
  if (text == "far") return LandmarkSet::Far;
  if (text == "corners") return LandmarkSet::Corners;
  if (text == "all") return LandmarkSet::All;
  return std::nullopt;
}

const char* landmarkSetName(LandmarkSet set) {
  switch (set) {
    case LandmarkSet::Far:
      return "far";
    case LandmarkSet::Corners:
      return "corners";
    case LandmarkSet::All:
      return "all";
  }
  return "unknown";
}

Eigen::Matrix3d thresholdFrame_n2e(const geometry::Runway& landing) {
  return earth::C_n2e(landing.threshold_lat_rad, landing.threshold_lon_rad);
}

std::vector<PointE> runwayCorners_e(const geometry::Runway& landing) {
  const earth::Geodetic origin{landing.threshold_lat_rad, landing.threshold_lon_rad, landing.threshold_h_m};
  const earth::Geodetic end{landing.end_lat_rad, landing.end_lon_rad, landing.end_h_m};
  const Eigen::Vector3d end_l = earth::nedOffset(origin, end);
  const Eigen::Vector3d right = Eigen::Vector3d::UnitZ().cross(end_l.normalized()).normalized();
  const Eigen::Vector3d half = 0.5 * landing.width_m * right;
  const Eigen::Vector3d r0 = earth::geodeticToEcef(origin);
  const Eigen::Matrix3d C = thresholdFrame_n2e(landing);
  auto toE = [&](const Eigen::Vector3d& p_l) -> Eigen::Vector3d { return r0 + C * p_l; };
  return {{"near_left", toE(-half)}, {"near_right", toE(half)}, {"far_left", toE(end_l - half)},
          {"far_right", toE(end_l + half)}};
}

std::optional<Eigen::Vector3d> edgeOtherEnd_e(const geometry::Runway& landing, const std::string& corner) {
  const auto line_side = cornerLineSide(corner);
  if (!line_side) return std::nullopt;
  const std::string other = std::string((*line_side)[0] == 0 ? "far_" : "near_") + ((*line_side)[1] == 0 ? "left" : "right");
  for (const PointE& c : runwayCorners_e(landing))
    if (c.name == other) return c.position_e;
  return std::nullopt;
}

void VideoSpec::validate() const {
  requireRange("video.rate_hz", rate_hz, 0.1, 1000.0, "Hz");
  requireRange("video.noise_px", noise_px, 0.0, 100.0, "px");
  requireRange("video.latency_s", latency_s, 0.0, 5.0, "s");
  requireRange("video.max_range_m", max_range_m, 10.0, 1e6, "m");
  requireRange("video.edge_margin_px", edge_margin_px, 0.0, 1000.0, "px");
  requireRange("video.landmark_sigma_m", landmark_sigma_m, 0.0, 1000.0, "m");
  requireRange("video.boresight_sigma_deg", boresight_sigma_rad * geometry::kRadToDeg, 0.0, 10.0, "deg");
  if (bias_sigma_px) requireRange("video.bias_sigma_px", *bias_sigma_px, 0.0, 100.0, "px");
  requireRange("video.bias_fraction", bias_fraction, 0.0, 0.95, "");
  requireRange("video.bias_tau_s", bias_tau_s, 0.01, 1e6, "s");
  if (gate) gate->validate();
  if (corner_errors) corner_errors->validate();
  camera.validate();
}

std::vector<PointE> VideoSpec::landmarkPoints() const {
  std::vector<PointE> corners = runwayCorners_e(runway);
  std::vector<PointE> out;
  for (auto& c : corners)
    if (landmarks != LandmarkSet::Far || c.name.rfind("far_", 0) == 0) out.push_back(c);
  if (landmarks == LandmarkSet::All)
    for (const auto& l : others) out.push_back({l.name, earth::geodeticToEcef({l.lat_rad, l.lon_rad, l.h_m})});
  return out;
}

Eigen::Matrix3d VideoRunErrors::R_bore() const { return geometry::rotationVectorToMatrix(-boresight_rad); }

VideoRunErrors drawVideoErrors(const VideoSpec& spec, std::uint64_t seed, bool errors_on) {
  RandomStream errors(seed, "video.errors");
  VideoRunErrors e;
  for (int i = 0; i < 3; ++i) e.survey_offset_n_m[i] = spec.landmark_sigma_m * errors.normal();
  for (int i = 0; i < 3; ++i) e.boresight_rad[i] = spec.boresight_sigma_rad * errors.normal();
  if (!errors_on) e = VideoRunErrors{};
  return e;
}

std::vector<BlockSpec> videoBlocks(const VideoSpec& spec) {
  std::vector<BlockSpec> blocks;
  if (spec.model != VideoModelKind::Pinhole) return blocks;  // the thesis model has neither
  const double inf = std::numeric_limits<double>::infinity();
  if (spec.landmark_sigma_m > 0.0)
    blocks.push_back({kSurveyBlock, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Constant(3, spec.landmark_sigma_m), inf, {}});
  if (spec.boresight_sigma_rad > 0.0)
    blocks.push_back(
        {kBoresightBlock, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Constant(3, spec.boresight_sigma_rad), inf, {}});
  return blocks;
}

PixelPrediction predictPixel(const FilterPrior& prior, const geometry::Camera& camera, const Eigen::Vector3d& landmark_e,
                             const Eigen::Matrix3d& survey_C_n2e) {
  PixelPrediction out;
  VideoAngleModel model;
  model.landmark_e = landmark_e;
  model.mount = camera.mount;
  model.survey_C_n2e = survey_C_n2e;
  // The model at the estimate itself: the INS part of the error is zero
  // there, the blocks (survey offset, boresight) keep their estimates.
  const StateLayout empty;
  const StateLayout& layout = prior.layout ? *prior.layout : empty;
  Eigen::VectorXd x = prior.x ? *prior.x : Eigen::VectorXd::Zero(idx::kFixedSize);
  seg(x, idx::kIns).setZero();
  const Linearization lin = model.linearize(prior.estimate, x, layout);
  const Eigen::Vector2d alpha = -lin.residual;  // residual = 0 - h
  if (!alpha.allFinite()) return out;
  out.in_front = true;
  out.uv = geometry::anglesToPixel(camera.intrinsics, alpha);
  if (prior.P) {
    Eigen::Matrix2d J_alpha_uv;
    geometry::pixelToAngles(camera.intrinsics, out.uv, &J_alpha_uv);
    const Eigen::Matrix2d J_uv_alpha = J_alpha_uv.inverse();
    Eigen::Matrix2d cov_alpha = Eigen::Matrix2d::Zero();
    const auto k = static_cast<Eigen::Index>(lin.columns.size());
    for (Eigen::Index i = 0; i < k; ++i)
      for (Eigen::Index j = 0; j < k; ++j)
        cov_alpha += lin.H.col(i) * (*prior.P)(lin.columns[static_cast<std::size_t>(i)],
                                                lin.columns[static_cast<std::size_t>(j)]) *
                     lin.H.col(j).transpose();
    out.cov_px2 = J_uv_alpha * cov_alpha * J_uv_alpha.transpose();
  }
  return out;
}

bool hasMeasurementBias(const VideoSpec& spec, double sigma_px) {
  return spec.model == VideoModelKind::Pinhole && (sigma_px > 0.0 || spec.bias_fraction > 0.0);
}

std::optional<BlockSpec> measurementBiasBlock(const VideoSpec& spec, const std::string& landmark, double sigma_px) {
  if (!hasMeasurementBias(spec, sigma_px)) return std::nullopt;
  // Unit states: measurementBiasScale gives them their size and directions.
  BlockSpec b;
  b.name = kMeasurementBiasPrefix + landmark;
  b.x0 = Eigen::VectorXd::Zero(2);
  b.sigma0 = Eigen::VectorXd::Ones(2);
  b.tau_s = spec.bias_tau_s;
  b.stationary_sigma = b.sigma0;
  return b;
}

Eigen::Matrix2d measurementBiasScale(const VideoSpec& spec, const FilterPrior& prior, const PointE& landmark,
                                     const Eigen::Matrix2d& cov_px2, double sigma_px) {
  // The corner's runway edge in the image, towards the far end, from the
  // filter's estimate: smooth from frame to frame (the reported ellipse's
  // axis is not, where it is nearly round), so each state keeps its meaning.
  Eigen::Vector2d along = Eigen::Vector2d::UnitX();
  if (const auto other_e = edgeOtherEnd_e(spec.runway, landmark.name)) {
    const bool near = (*cornerLineSide(landmark.name))[0] == 0;
    const Eigen::Vector3d step_e = landmark.position_e + (*other_e - landmark.position_e).normalized();
    const Eigen::Vector3d p = landmarkInCamera(prior.estimate, spec.camera.mount, landmark.position_e);
    const Eigen::Vector3d q = landmarkInCamera(prior.estimate, spec.camera.mount, step_e);
    if (p.z() > 0.0 && q.z() > 0.0) {
      const Eigen::Vector2d d = spec.camera.intrinsics.projectPinhole(q) - spec.camera.intrinsics.projectPinhole(p);
      if (d.allFinite() && d.norm() > 0.0) along = (near ? 1.0 : -1.0) * d.normalized();
    }
  }
  const Eigen::Vector2d across(-along.y(), along.x());
  const Eigen::Matrix2d C = 0.5 * (cov_px2 + cov_px2.transpose());
  const double k = spec.bias_fraction;
  // The reported variance along the edge, and across it given the along
  // position (1 / n' C^-1 n): the detector's ellipse lies 1 to 3 degrees off
  // the projected edge, and at an axis ratio of 75 the plain n' C n across
  // it would take 15 times the across variance from the along one.
  const double along2 = std::max(along.dot(C * along), 0.0);
  double across2 = std::max(across.dot(C * across), 0.0);
  if (const Eigen::LDLT<Eigen::Matrix2d> ldlt(C); ldlt.info() == Eigen::Success && ldlt.isPositive()) {
    const double info = across.dot(ldlt.solve(across));
    if (std::isfinite(info) && info > 0.0) across2 = 1.0 / info;
  }
  auto scale = [&](double reported2) { return std::sqrt(k * k * reported2 + sigma_px * sigma_px); };
  Eigen::Matrix2d S;
  S.col(0) = scale(along2) * along;
  S.col(1) = scale(across2) * across;
  return S;
}

Eigen::Matrix2d whitePart(const Eigen::Matrix2d& cov_px2, const Eigen::Matrix2d& scale_px) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(0.5 * (cov_px2 + cov_px2.transpose()));
  const Eigen::Matrix2d slow = scale_px * scale_px.transpose();
  Eigen::Vector2d values = eig.eigenvalues();
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector2d e = eig.eigenvectors().col(i);
    values[i] = std::max(values[i] - e.dot(slow * e), 0.25 * values[i]);
  }
  return eig.eigenvectors() * values.asDiagonal() * eig.eigenvectors().transpose();
}

bool requestMeasurementBias(const VideoSpec& spec, const FilterPrior& prior, const std::string& landmark,
                            double sigma_px, MeasurementBatch& batch) {
  const auto block = measurementBiasBlock(spec, landmark, sigma_px);
  if (!block || !prior.layout) return false;
  if (!prior.layout->block(block->name)) {
    bool requested = false;
    for (const auto& b : batch.add_blocks) requested = requested || b.name == block->name;
    if (!requested) batch.add_blocks.push_back(*block);
  }
  return true;
}

MeasurementModel landmarkMeasurement(const VideoSpec& spec, const FilterPrior& prior, const PointE& landmark,
                                     const Eigen::Vector2d& uv_px, const Eigen::Matrix2d& cov_px2, double sigma_px,
                                     MeasurementBatch& batch) {
  if (!requestMeasurementBias(spec, prior, landmark.name, sigma_px, batch))
    return videoMeasurementModel(spec, landmark, uv_px, cov_px2);
  const Eigen::Matrix2d S = measurementBiasScale(spec, prior, landmark, cov_px2, sigma_px);
  MeasurementModel m = videoMeasurementModel(spec, landmark, uv_px, whitePart(cov_px2, S), true);
  Eigen::Matrix2d J_alpha_uv;
  geometry::pixelToAngles(spec.camera.intrinsics, uv_px, &J_alpha_uv);
  std::get<VideoAngleModel>(m).bias_map = J_alpha_uv * S;
  return m;
}

MeasurementModel videoMeasurementModel(const VideoSpec& spec, const PointE& landmark, const Eigen::Vector2d& uv_px,
                                       const Eigen::Matrix2d& cov_px2, bool bias) {
  const geometry::CameraIntrinsics& k = spec.camera.intrinsics;
  Eigen::Matrix2d J;
  const Eigen::Vector2d alpha = geometry::pixelToAngles(k, uv_px, &J);
  const Eigen::Matrix2d cov_alpha = J * cov_px2 * J.transpose();
  if (spec.model == VideoModelKind::Pinhole) {
    VideoAngleModel m;
    m.landmark_e = landmark.position_e;
    m.mount = spec.camera.mount;
    m.alpha_rad = alpha;
    m.cov_rad2 = cov_alpha;
    m.survey_C_n2e = thresholdFrame_n2e(spec.runway);
    if (bias) m.bias_block = kMeasurementBiasPrefix + landmark.name;
    return m;
  }
  // The thesis measures (tan alpha_X, tan alpha_Y) = (y, x) of the normalised
  // image point (4.1.8.3): d tan(a) / d a = 1 + tan(a)^2.
  ThesisVideoModel m = thesisVideoModel(spec, landmark.position_e);
  const Eigen::Vector2d tangent(std::tan(alpha.y()), std::tan(alpha.x()));
  Eigen::Matrix2d J_t;  // d(tan alpha_X, tan alpha_Y) / d(alpha_u, alpha_v)
  J_t << 0.0, 1.0 + tangent.x() * tangent.x(), 1.0 + tangent.y() * tangent.y(), 0.0;
  m.tan_alpha = tangent;
  m.cov = J_t * cov_alpha * J_t.transpose();
  return m;
}

std::optional<Eigen::Vector2d> visiblePixel(const VideoSpec& spec, const Eigen::Vector3d& p_c) {
  if (!(p_c.z() > 0.0) || p_c.norm() > spec.max_range_m) return std::nullopt;
  const auto uv = spec.camera.intrinsics.project(p_c);
  const double m = spec.edge_margin_px;
  const auto& k = spec.camera.intrinsics;
  if (!uv || !(uv->x() >= m - 0.5 && uv->x() <= k.width - 0.5 - m && uv->y() >= m - 0.5 && uv->y() <= k.height - 0.5 - m))
    return std::nullopt;
  return uv;
}

double firstVisibleTime_s(const VideoSpec& spec, const std::vector<InsState>& truth) {
  const std::vector<PointE> landmarks = spec.landmarkPoints();
  for (const InsState& s : truth)
    for (const PointE& l : landmarks)
      if (visiblePixel(spec, landmarkInCamera(s, spec.camera.mount, l.position_e))) return s.t_s;
  return -1.0;
}

const std::string& videoLogHeader() {
  static const std::string header =
      "frame,t_s,corner,pred_u_px,pred_v_px,pred_sigma_u_px,pred_sigma_v_px,det_u_px,det_v_px,det_cov_uu_px2,"
      "det_cov_uv_px2,det_cov_vv_px2,truth_u_px,truth_v_px,innov_u_px,innov_v_px,nis,status,cold_start,range_m\n";
  return header;
}

std::string videoLogLine(const VideoLogRow& r) {
  const auto& p = r.prediction;
  return std::to_string(r.frame) + "," + csvNumber(r.t_s, 4) + "," + r.landmark + "," + csvNumber(p.uv.x(), 4) + "," +
         csvNumber(p.uv.y(), 4) + "," + csvNumber(std::sqrt(p.cov_px2(0, 0)), 4) + "," + csvNumber(std::sqrt(p.cov_px2(1, 1)), 4) +
         "," + csvNumber(r.uv.x(), 4) + "," + csvNumber(r.uv.y(), 4) + "," + csvNumber(r.cov_px2(0, 0), 5) + "," +
         csvNumber(r.cov_px2(0, 1), 5) + "," + csvNumber(r.cov_px2(1, 1), 5) + "," + csvNumber(r.truth_uv.x(), 4) + "," +
         csvNumber(r.truth_uv.y(), 4) + "," + csvNumber(r.innovation_px.x(), 4) + "," + csvNumber(r.innovation_px.y(), 4) + "," +
         csvNumber(r.nis, 3) + "," + r.status + "," + (r.cold_start ? "1" : "0") + "," + csvNumber(r.range_m, 1) + "\n";
}

Eigen::Vector2d innovationPixels(const geometry::CameraIntrinsics& intrinsics, const Eigen::Vector2d& uv,
                                 const UpdateResult& result) {
  if (result.innovation.size() != 2 || !uv.allFinite()) return Eigen::Vector2d::Constant(std::nan(""));
  Eigen::Matrix2d J;
  geometry::pixelToAngles(intrinsics, uv, &J);
  return J.inverse() * result.innovation;
}

void addVideoErrorMetrics(const VideoRunErrors& errors, std::map<std::string, double>& metrics) {
  for (int i = 0; i < 3; ++i) metrics[std::string("survey_offset_") + "ned"[i] + "_m"] = errors.survey_offset_n_m[i];
  for (int i = 0; i < 3; ++i)
    metrics[std::string("boresight_") + "xyz"[i] + "_deg"] = errors.boresight_rad[i] * geometry::kRadToDeg;
}

ThesisVideoModel thesisVideoModel(const VideoSpec& spec, const Eigen::Vector3d& landmark_e) {
  ThesisVideoModel m;
  m.landmark = earth::ecefToGeodetic(landmark_e);
  m.mount = spec.camera.mount;
  // The sphere of the thesis: the Gaussian mean radius at the aerodrome.
  m.earth_radius_m = std::sqrt(earth::meridianRadius(spec.runway.threshold_lat_rad) *
                               earth::transverseRadius(spec.runway.threshold_lat_rad));
  m.jacobian = spec.thesis_jacobian;
  return m;
}

}  // namespace hybridnav::fusion
