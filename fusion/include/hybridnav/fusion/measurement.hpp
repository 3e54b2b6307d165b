#pragma once
/// \file
/// What every sensor hands to the filter, and the interface through which
/// the run loop asks a sensor for it.
///
/// A measurement is a model value (prediction, Jacobian by named state
/// block, noise: ekf.hpp) stamped with its time of validity. A source
/// delivers its measurements in batches, one per epoch; the run loop
/// processes the epochs of all sources in time order, predicting the filter
/// to each epoch's time (between IMU samples too), and gives the source the
/// filter's prediction at that time (a tracker's prior) when it asks for the
/// batch. A source built outside fusion/ (the renderer and detector of
/// pipeline/) plugs in through the same interface; fusion/ never sees OpenCV
/// or VTK.
///
/// Latency. A source may deliver an epoch `latency_s()` after its time of
/// validity. The run loop fuses on a horizon delayed by the largest latency
/// of its sources, so every epoch is processed at its own time and in order,
/// and propagates the output to the current time with the IMU (as PX4's
/// EKF2 does with its delayed fusion horizon and output predictor).
#include <Eigen/Core>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/ins.hpp"
#include "hybridnav/fusion/pseudorange_model.hpp"
#include "hybridnav/fusion/trajectory.hpp"
#include "hybridnav/fusion/video_model.hpp"
#include "hybridnav/fusion/wheel_speed.hpp"

namespace hybridnav::fusion {

/// The measurement models of the sensor set (Basalt-style variant: a fixed
/// set of value types, one generic update).
using MeasurementModel = std::variant<PseudorangeModel, WheelSpeedModel, VideoAngleModel, ThesisVideoModel>;

/// Prediction and linearization of any model (std::visit).
Eigen::VectorXd predictMeasurement(const MeasurementModel& model, const InsState& nav, const Eigen::VectorXd& x,
                                   const StateLayout& layout);
Linearization linearizeMeasurement(const MeasurementModel& model, const InsState& nav, const Eigen::VectorXd& x,
                                   const StateLayout& layout);

struct Measurement {
  std::string label;  ///< what was measured, for logs ("G05", "wheel 3", "far_left")
  MeasurementModel model;
};

/// One epoch of a source: its time of validity, the state blocks to add or
/// remove before its updates (a satellite rising or set, a wheel's scale
/// factor the first time it touches), and its measurements (each updated
/// separately, in order, with its own gate).
struct MeasurementBatch {
  double t_s = 0.0;  ///< seconds since scenario start
  std::vector<std::string> remove_blocks;
  std::vector<BlockSpec> add_blocks;
  std::vector<Measurement> measurements;
};

/// The filter's prediction at a source's epoch, before its updates.
struct FilterPrior {
  double t_s = 0.0;
  InsState estimate;  ///< the filter's estimate of the true state at t_s (INS corrected by x)
  /// Error-state covariance and its layout; nullptr when no filter runs
  /// (`simulate`, free inertial): the source then only simulates.
  const Eigen::MatrixXd* P = nullptr;
  const StateLayout* layout = nullptr;
  const Eigen::VectorXd* x = nullptr;  ///< the error state (the blocks' estimates)
  Eigen::Vector3d omega_ib_b_radps = Eigen::Vector3d::Zero();  ///< compensated body rate (IMU)
};

/// The truth at any time within the run loop's buffered window (simulated
/// sources only: a real sensor has no truth).
class TruthHistory {
 public:
  virtual ~TruthHistory() = default;
  /// Truth at t_s (interpolated between IMU samples). Throws std::out_of_range
  /// outside the buffered window.
  virtual TrajectoryState at(double t_s) const = 0;
};

/// What a source adds to a run's results: files (name -> contents, e.g.
/// "video.csv") and scalar metrics for summary.json (name -> value).
struct SourceOutputs {
  std::map<std::string, std::string> files;
  std::map<std::string, double> metrics;
};

/// A number as the sources' CSV files write it: fixed with `decimals`
/// digits, "nan" for a value that does not exist (or is not finite).
std::string csvNumber(double v, int decimals = 4);

/// Epoch times t0 + k / rate up to t_end (seconds since scenario start).
class EpochClock {
 public:
  EpochClock(double t0_s, double rate_hz, double t_end_s) : t0_(t0_s), period_(1.0 / rate_hz), end_(t_end_s) {}
  double next_s() const;
  void advance() { ++k_; }
  long index() const { return k_; }

 private:
  double t0_, period_, end_;
  long k_ = 0;
};

class MeasurementSource {
 public:
  virtual ~MeasurementSource() = default;
  /// The sensor's name in the statistics ("gnss", "wss", "video").
  virtual std::string name() const = 0;
  /// Time of validity of the next epoch (seconds since scenario start);
  /// +infinity when the source has no more.
  virtual double nextEpoch_s() const = 0;
  /// Delivery delay of an epoch after its time of validity (s, >= 0).
  virtual double latency_s() const { return 0.0; }
  /// How far before its epoch times a simulated source reads the truth (s,
  /// >= 0): a measurement stamped at its delivery still shows its capture.
  virtual double truthLookback_s() const { return 0.0; }
  /// The gate of this sensor's updates (std::nullopt: the filter's default).
  virtual std::optional<GateConfig> gate() const { return std::nullopt; }
  /// The batch of the epoch at nextEpoch_s(), given the prior at that time;
  /// advances to the next epoch.
  virtual MeasurementBatch measure(const FilterPrior& prior) = 0;
  /// The outcome of each measurement of the last batch, in order (not called
  /// without a filter).
  virtual void onUpdates(const MeasurementBatch& /*batch*/, const std::vector<UpdateResult>& /*results*/) {}
  /// Files and metrics for the run's results, called once at its end.
  virtual SourceOutputs outputs() const { return {}; }
};

}  // namespace hybridnav::fusion
