#pragma once
/// \file
/// Wheel speed sensors (thesis 3.5.2, 6.2.1.3 and appendix B): the
/// simulator's error model and the filter's observation of the longitudinal
/// ground speed (thesis eqs. 5.40-5.42, appendix D.2), with an optional lever
/// arm per wheel, which the thesis leaves out (3.5.2).
///
/// Simulated output of wheel i (thesis eq. B.3 with B.4-B.6):
///   v_i = (R + eps_R,i) (1 + SF_i) Omega_i + n,   Omega_i = v_x,i / (R + Delta R(v)),
///   Delta R / R = k v_x,i   (the speed-dependent tyre radius of B.1.3, linear in the speed),
/// i.e. v_i = v_x,i (1 + eps_i)(1 + SF_i) / (1 + k v_x,i) + n with eps_i =
/// eps_R,i / R: per-run random constants eps_i and SF_i per wheel, white n,
/// no output below the dead-zone speed (B.2: about 7 m/s in the thesis' real
/// data) and none without weight on the wheels. v_x,i is the ground speed of
/// the wheel's hub along the body x axis, v_b + omega_eb_b x l_i.
///
/// The filter carries one random-constant state per wheel, its scale error
/// s_i = (1 + eps_i)(1 + SF_i) - 1 (block "wss.<i>.scale"), and knows the
/// nominal radius law k (a calibration the thesis fits to real data, B.1.3).
/// The thesis gives no values for the noise and the per-run errors; the
/// defaults below are stated assumptions for an airliner's tone-wheel
/// sensors (a tyre's rolling radius varies by a few tenths of a percent with
/// pressure and wear).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/ins.hpp"
#include "hybridnav/fusion/random.hpp"

namespace hybridnav::fusion {

struct WheelSpeedSpec {
  int count = 16;                          ///< sensors (the thesis uses 16, 6.4.2)
  double rate_hz = 10.0;                   ///< thesis 6.2.1.3
  double radius_m = 0.585;                 ///< nominal rolling radius R (an A320 main wheel), m
  double radius_bias_sigma = 0.003;        ///< eps_R / R, one sigma per wheel and run
  double scale_factor_sigma = 0.001;       ///< SF_WSS, one sigma per wheel and run
  double radius_variation_per_mps = 2e-5;  ///< k of Delta R / R = k v (B.1.3), 1/(m/s)
  double noise_sigma_mps = 0.05;           ///< white noise, one sigma, m/s
  double dead_zone_mps = 7.0;              ///< no output below this wheel speed (B.2)
  /// Lever arm of each wheel's hub from the body origin (body frame, m);
  /// empty: none, as the thesis (3.5.2); else one per sensor.
  std::vector<Eigen::Vector3d> lever_arms_b;
  bool errors = true;  ///< per-run errors and noise (with sim.errors)
  /// Throws std::invalid_argument naming the key and the accepted range.
  void validate() const;
};

/// Name of wheel i's scale-error block ("wss.3.scale").
std::string wheelScaleBlockName(int wheel);

/// The filter's observation of one wheel speed (thesis eq. 5.42):
///   h = (1 + s_i) v_x,i / (1 + k v_x,i),  v_x,i = e_x . (C_b2w^T v_w + omega_eb_b x l_i)
/// at the estimate nav "-" x. Jacobian (error state of error_state.hpp,
/// v_w,t = v_w,nav - dv and C_b2w,t = exp(-[dphi x]) C_b2w,nav):
///   d v_x / d dv   = -e_x^T C_b2w^T,   d v_x / d dphi = -e_x^T C_b2w^T [v_w x],
///   d h / d v_x = (1 + s) / (1 + k v_x)^2,   d h / d s = v_x / (1 + k v_x).
/// (Thesis D.10-D.15 has the same structure with its opposite error sign.)
struct WheelSpeedModel {
  double speed_mps = 0.0;  ///< measured
  double sigma_mps = 0.05;
  Eigen::Vector3d lever_arm_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_eb_b_radps = Eigen::Vector3d::Zero();  ///< body rate w.r.t. the earth (IMU less earth rate)
  double radius_variation_per_mps = 0.0;
  std::string scale_block;  ///< the wheel's scale-error block; empty or absent from the layout: no such state

  Eigen::VectorXd predict(const InsState& nav, const Eigen::VectorXd& x, const StateLayout& layout) const;
  Linearization linearize(const InsState& nav, const Eigen::VectorXd& x, const StateLayout& layout) const;
};

/// Ground speed along the body x axis (m/s) of a point at lever arm l_b,
/// from the body's earth-relative velocity v_b and rate omega_eb_b.
inline double longitudinalSpeed(const Eigen::Vector3d& v_b, const Eigen::Vector3d& omega_eb_b,
                                const Eigen::Vector3d& lever_arm_b) {
  return v_b.x() + omega_eb_b.cross(lever_arm_b).x();
}

/// The wheels' per-run errors and noise (streams "wss.errors" and "wss.noise").
class WheelSpeedSimulator {
 public:
  WheelSpeedSimulator(const WheelSpeedSpec& spec, bool errors_on, std::uint64_t seed);
  const WheelSpeedSpec& spec() const { return spec_; }
  /// The filter's initial one-sigma of a wheel's scale error.
  double scaleSigma() const;
  /// Output of wheel i for its true longitudinal hub speed v_x (m/s); draws noise.
  double measure(int wheel, double v_x_mps);
  /// The per-run scale error s_i = (1 + eps_i)(1 + SF_i) - 1 of wheel i.
  double scaleError(int wheel) const;

 private:
  WheelSpeedSpec spec_;
  bool errors_on_;
  std::vector<double> radius_error_, scale_factor_;
  RandomStream noise_;
};

}  // namespace hybridnav::fusion
