#pragma once
/// \file
/// The simulated sensors as measurement sources (measurement.hpp): GNSS
/// pseudoranges (thesis 3.2, 5.5.1.1), wheel speeds (thesis 3.5.2, B) and
/// video angles from the geometry (thesis 4.1.8, 6.2.1.4). Each simulates
/// its output from the truth at its epochs and turns it into filter
/// measurements, with the state blocks it needs.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hybridnav/fusion/gnss.hpp"
#include "hybridnav/fusion/measurement.hpp"
#include "hybridnav/fusion/random.hpp"
#include "hybridnav/fusion/scenario.hpp"
#include "hybridnav/fusion/video_source.hpp"
#include "hybridnav/fusion/wheel_speed.hpp"

namespace hybridnav::fusion {

/// Tightly coupled GNSS: the scenario's pseudorange simulator, epochs at
/// gnss.rate_hz, every satellite's correlated error a state block added when
/// it is first tracked (with its own stationary sigma) and removed when it
/// sets. The GPS time of scenario time t is gnss_start + t.
class GnssSource : public MeasurementSource {
 public:
  GnssSource(const Scenario& scenario, const std::vector<gnss::KeplerEphemeris>& ephemerides,
             const gnss::GpsTime& gnss_start, const TruthHistory& truth, double t0_s, double t_end_s,
             bool keep_epochs);
  std::string name() const override { return "gnss"; }
  double nextEpoch_s() const override { return clock_.next_s(); }
  MeasurementBatch measure(const FilterPrior& prior) override;
  /// Every simulated epoch (when kept), in order.
  std::vector<gnss::GnssEpoch>& epochs() { return epochs_; }

 private:
  const Scenario& scenario_;
  const TruthHistory& truth_;
  gnss::GpsTime start_;
  EpochClock clock_;
  gnss::PseudorangeSimulator simulator_;
  gnss::PseudorangeErrorModel error_model_;
  std::map<gnss::SatelliteId, std::vector<gnss::KeplerEphemeris>> ephemerides_;
  double white_factor_mp_, white_factor_noise_;
  bool keep_;
  std::vector<gnss::GnssEpoch> epochs_;
};

/// Wheel speed sensors: epochs at wss.rate_hz; no output in the air or below
/// the dead zone (counted in the metrics).
class WheelSpeedSource : public MeasurementSource {
 public:
  WheelSpeedSource(const Scenario& scenario, const TruthHistory& truth, double t0_s, double t_end_s, bool keep_log);
  std::string name() const override { return "wss"; }
  double nextEpoch_s() const override { return clock_.next_s(); }
  MeasurementBatch measure(const FilterPrior& prior) override;
  void onUpdates(const MeasurementBatch& batch, const std::vector<UpdateResult>& results) override;
  SourceOutputs outputs() const override;

 private:
  const TruthHistory& truth_;
  EpochClock clock_;
  WheelSpeedSimulator simulator_;
  bool blocks_added_ = false;
  bool keep_;
  std::uint64_t epochs_in_air_ = 0, outputs_ = 0, dead_zone_ = 0;
  std::vector<std::string> pending_;  // log rows of the last batch, completed by onUpdates
  std::string log_;
};

/// Video angles of the scenario's landmarks from the true geometry, with
/// white pixel noise (thesis 4.1.8.4), the aerodrome survey error and the
/// camera misalignment of the run when they are on.
class VideoGeometrySource : public MeasurementSource {
 public:
  VideoGeometrySource(const Scenario& scenario, const TruthHistory& truth, double t0_s, double t_end_s, bool keep_log);
  std::string name() const override { return "video"; }
  double nextEpoch_s() const override;
  double latency_s() const override;
  double truthLookback_s() const override { return spec_.stamp_at_capture ? 0.0 : spec_.latency_s; }
  std::optional<GateConfig> gate() const override { return spec_.gate; }
  MeasurementBatch measure(const FilterPrior& prior) override;
  void onUpdates(const MeasurementBatch& batch, const std::vector<UpdateResult>& results) override;
  SourceOutputs outputs() const override;

 private:
  const TruthHistory& truth_;
  VideoSpec spec_;
  EpochClock clock_;
  std::vector<PointE> landmarks_;
  Eigen::Matrix3d survey_C_n2e_;
  VideoRunErrors errors_;
  RandomStream noise_;
  std::optional<CornerErrorProcess> corner_errors_;  // spec_.corner_errors, with the errors on
  std::map<std::string, Eigen::Vector3d> edge_ends_;  // a corner's edge's other end (ECEF), with corner_errors
  bool errors_on_;
  bool blocks_added_ = false;
  bool keep_;
  double first_visible_s_ = -1.0;
  std::uint64_t frames_ = 0, frames_with_landmarks_ = 0, measurements_ = 0;
  std::vector<VideoLogRow> pending_;  // log rows of the last batch, completed by onUpdates
  std::string log_;
};

}  // namespace hybridnav::fusion
