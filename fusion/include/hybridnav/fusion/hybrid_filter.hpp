#pragma once
/// \file
/// The hybridization filter of thesis chapter 5 as a run-time component,
/// for any set of sensors: it owns the error-state Filter, predicts it along
/// the INS to each measurement's time, applies the measurement batches of
/// the sources (measurement.hpp), and feeds the estimate back into the INS
/// and the IMU compensation (closed loop) or only corrects the output (open
/// loop, as the thesis).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/measurement.hpp"
#include "hybridnav/fusion/scenario.hpp"

namespace hybridnav::fusion {

/// One-sigma of the navigation output, NED m, m/s and roll/pitch/yaw rad.
struct NavSigma {
  Eigen::Vector3d position_n_m = Eigen::Vector3d::Constant(std::nan(""));
  Eigen::Vector3d velocity_n_mps = Eigen::Vector3d::Constant(std::nan(""));
  Eigen::Vector3d euler_rad = Eigen::Vector3d::Constant(std::nan(""));
};

/// Normalised estimation errors squared at one epoch (thesis 6.3 asks for the
/// filter's confidence against the empirical error): the 9-dof NEES of
/// position (dtheta_x, dtheta_y, h), velocity and attitude (error state of
/// error_state.hpp), the 3-dof NEES of each of the three blocks, and each
/// component's e_i^2 / P_ii (1 dof, axes of the w frame).
struct NeesSample {
  double total = 0.0;
  Eigen::Vector3d block = Eigen::Vector3d::Zero();  ///< position, velocity, attitude
  Eigen::Matrix<double, 9, 1> axis = Eigen::Matrix<double, 9, 1>::Zero();
};

/// The filter of a scenario: its configuration, P0 and loop.
struct FilterSetup {
  FilterConfig config;
  Eigen::MatrixXd P0;
  bool closed_loop = true;
  std::optional<BaroLoopConfig> baro_loop;  ///< the loop the INS runs (its error dynamics enter F)
};
/// P0 follows the scenario's initial error sigmas and the IMU class; the
/// process noise the IMU class (with the run-to-run bias in the bias sigma).
FilterSetup filterSetup(const Scenario& scenario, const InsState& initial, bool baro_loop);

class HybridFilter {
 public:
  /// Starts at the time of `initial` with zero error state. Throws
  /// std::invalid_argument on a bad setup.
  HybridFilter(const FilterSetup& setup, const InsState& initial);

  /// The increment with the estimated sensor biases removed (closed loop).
  ImuIncrement compensate(const ImuIncrement& measured) const;
  /// Accumulates the compensated increment `used` (a whole IMU step or a
  /// part of one) that brought the INS to `nav`, for the next prediction.
  void accumulate(const InsState& nav, const ImuIncrement& used);
  /// Whether a prediction period (0.1 s) has accumulated.
  bool predictionDue() const { return accumulated_s_ + 1e-9 >= predict_period_s_; }
  /// Predicts the filter to t_s (>= its time) with the mean specific force and
  /// rate of what was accumulated, linearised at `nav` (the INS at t_s).
  void predictTo(double t_s, const InsState& nav);
  /// The prior a source is given at the filter's time, the INS being `nav` there.
  FilterPrior prior(const InsState& nav) const;
  /// Applies one batch at the filter's time (predictTo(batch.t_s) first):
  /// its block changes, then each measurement with the gate; the result of
  /// each measurement in order (late batches are refused and counted).
  std::vector<UpdateResult> apply(const std::string& sensor, const MeasurementBatch& batch, const InsState& nav,
                                  const std::optional<GateConfig>& gate);
  /// Closed loop: puts the INS part of the error state into `ins` and the
  /// sensor biases into the compensation, if any update happened since the
  /// last feedback (the filter must be at the INS's time). Open loop: nothing.
  void feedback(Ins& ins);

  /// The navigation estimate (the INS corrected by the error state).
  InsState estimate(const InsState& nav) const;
  NavSigma sigma(const InsState& nav) const;
  /// Normalised estimation error squared of position (dtheta, h), velocity
  /// and attitude (9 dof) against the truth state, split by block and axis.
  NeesSample neesSample(const InsState& nav, const InsState& truth) const;
  const Filter& filter() const { return filter_; }
  bool closedLoop() const { return closed_loop_; }

 private:
  bool closed_loop_;
  std::optional<BaroLoopConfig> baro_loop_;
  Filter filter_;
  bool pending_feedback_ = false;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();   // fed-back estimate, rad/s
  Eigen::Vector3d accel_bias_ = Eigen::Vector3d::Zero();  // fed-back estimate, m/s^2
  double predict_period_s_ = 0.1;
  double accumulated_s_ = 0.0;
  Eigen::Vector3d accumulated_dv_w_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d accumulated_dv_b_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d accumulated_dtheta_b_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_rate_b_ = Eigen::Vector3d::Zero();  // compensated body rate of the last increment
};

}  // namespace hybridnav::fusion
