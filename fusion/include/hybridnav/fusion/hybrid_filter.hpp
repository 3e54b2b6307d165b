#pragma once
/// \file
/// The tightly coupled GNSS/baro-INS hybridization of thesis chapter 5 as a
/// run-time component: it owns the error-state Filter, predicts it along the
/// INS, updates it with the pseudoranges of each GNSS epoch, and feeds the
/// estimate back into the INS and the IMU compensation (closed loop) or only
/// corrects the output (open loop, as the thesis).
#include <Eigen/Core>
#include <map>
#include <optional>
#include <vector>

#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/gnss.hpp"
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

class HybridFilter {
 public:
  /// `initial` is the INS's initial state; P0 follows the scenario's initial
  /// error sigmas and the IMU class. Throws std::invalid_argument on a bad config.
  HybridFilter(const Scenario& scenario, const InsState& initial, bool baro_loop,
               std::vector<gnss::KeplerEphemeris> ephemerides);

  /// The increment with the estimated sensor biases removed (closed loop).
  ImuIncrement compensate(const ImuIncrement& measured) const;
  /// After each INS step with the compensated increment: predicts every
  /// `predict_period_s` with the mean specific force of the interval.
  void propagate(const InsState& nav, const ImuIncrement& used);
  /// Updates with one GNSS epoch (satellites added and removed as they rise
  /// and set) and feeds back into `ins` in closed loop.
  void update(Ins& ins, const gnss::GnssEpoch& epoch);

  /// The navigation estimate (the INS corrected by the error state).
  InsState estimate(const InsState& nav) const;
  NavSigma sigma(const InsState& nav) const;
  /// Normalised estimation error squared of position (dtheta, h), velocity
  /// and attitude (9 dof) against the truth state.
  double nees(const InsState& nav, const InsState& truth) const;
  /// The same NEES, split by block and by axis.
  NeesSample neesSample(const InsState& nav, const InsState& truth) const;
  const Filter& filter() const { return filter_; }
  bool closedLoop() const { return closed_loop_; }

 private:
  Scenario scenario_;
  bool closed_loop_;
  std::optional<BaroLoopConfig> baro_loop_;
  Filter filter_;
  gnss::PseudorangeErrorModel error_model_;
  double mp_a_;     // lag-one correlation of the multipath between epochs, e^{-T/tau}
  double noise_a_;  // same for the code tracking noise
  std::map<gnss::SatelliteId, std::vector<gnss::KeplerEphemeris>> ephemerides_;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();   // fed-back estimate, rad/s
  Eigen::Vector3d accel_bias_ = Eigen::Vector3d::Zero();  // fed-back estimate, m/s^2
  double predict_period_s_ = 0.1;
  double accumulated_s_ = 0.0;
  Eigen::Vector3d accumulated_dv_w_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d accumulated_dv_b_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d accumulated_dtheta_b_ = Eigen::Vector3d::Zero();
};

}  // namespace hybridnav::fusion
