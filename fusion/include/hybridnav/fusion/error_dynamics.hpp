#pragma once
/// \file
/// Continuous-time error dynamics of the error state of error_state.hpp
/// (thesis 5.4 and appendix C), its process noise (thesis 5.4.2) and their
/// discretisation.
///
///   d(dx)/dt = F dx + G u,  E[u u^T] = Q_c delta(t)
///
/// derived from the definitions of error_state.hpp (nav minus truth, truth in
/// the aligned wander frame). With omega_ie, omega_ew (= D (v x e_z), no
/// vertical component), omega_iw = omega_ie + omega_ew, f_w = C_b2w f_b, all at
/// the INS state, A_v = d omega_ew / d v_w, a_h = d omega_ew / d h,
/// gamma_h = d gamma / d h and gamma_theta = d gamma / d dtheta (latitude):
///
///   dtheta'  = A_v dv + a_h dh                                       (thesis eqs. 5.17, C.25)
///   dh'      = -dv_z - K1 (dh - e_baro)                              (thesis eq. 5.18)
///   da_B'    = K3 (dh - e_baro)                                      (thesis eq. 5.18)
///   dv'      = C_b2w ba - [f_w x] dphi + (gamma_h dh + gamma_theta dtheta) e_z
///              + [v x] (2 [omega_ie x] + [omega_ew x]) dtheta + [v x] (A_v dv + a_h dh)
///              - [(2 omega_ie + omega_ew) x] dv
///              + e_z (K2 (dh - e_baro) + da_B) + C_b2w n_a           (thesis eqs. 5.20-5.23, C.53)
///   dphi'    = C_b2w bg - [omega_iw x] dphi - ([omega_iw x] dtheta + A_v dv + a_h dh)
///              + C_b2w n_g                                           (thesis eqs. 5.24, C.94)
///   bg'      = -bg / tau_g + u_g,  ba' = -ba / tau_a + u_a           (thesis eq. 5.28)
///   cb'      = cd + u_phi,  cd' = u_f                                (thesis eq. 5.29)
///
/// The augmented blocks after the fixed states (pseudorange biases, thesis
/// eq. 5.30, and the sensors' own states) are decoupled first-order
/// Gauss-Markov processes that the Filter discretises exactly (ekf.hpp); F
/// and Q here are those of the idx::kFixedSize fixed states.
///
/// Gyro scale factor and misalignment (thesis eqs. 3.2, 3.3, Table 5:
/// measured = (I + S + M) true, S diagonal and M off-diagonal, random
/// constants of a run) are not states; they enter as process noise that
/// follows the body rate (continuousProcessNoise). The rate error
/// e = (S + M) omega_ib_b has, on body axis i, the variance
/// sigma_S^2 omega_i^2 + sigma_M^2 (|omega|^2 - omega_i^2); being a random
/// constant times the rate, it leaves after a rotation through the angle
/// Theta about a fixed axis an attitude error of variance sigma^2 Theta^2,
/// whatever the rate. The white noise of density (rad^2/s)
///   q_i = Theta_m (sigma_S^2 omega_i^2 + sigma_M^2 (|omega|^2 - omega_i^2)) / |omega|
/// leaves sigma^2 Theta Theta_m: the same at Theta = Theta_m
/// (ProcessNoiseConfig::scale_misalignment_angle_rad), more below and less
/// above. It enters dphi' through C_b2w like n_g. A density in omega^2 (the
/// rate squared times a manoeuvre time) would weigh the short, fast roll-in
/// and roll-out of a turn far above the heading change; in the angle they
/// count as what they are.
/// The accelerometer scale factor and misalignment under the 1 g of flight
/// are constant biases carried by the accelerometer bias states (their P0,
/// hybrid_filter.cpp); what changes in a manoeuvre, (S + M)(f_b + g e_z), is
/// 0.1 g for some 20 s in a 25 deg banked turn (class A: 8 ug, a tenth of
/// the bias sigma) and is left out: the same white-noise model for it
/// changed no sigma/RMS ratio and the NEES by under 0.01 on lfbo_approach.
///
/// Departures from the thesis, and why:
/// - The frame-rate error is delta omega_ie = [omega_ie x] dtheta (exact for
///   the rotation dtheta), and the aligned truth frame adds [omega_ew x]
///   dtheta (error_state.hpp); the thesis writes the same omega_ie term through
///   lat/lon partials (C.63-C.66) and has no omega_ew one (it leaves the
///   vertical position angle undefined). A_v and a_h are the exact partials of
///   earth::transportRate_w (ellipsoid), the thesis' C.62 and C.65.
/// - Neglected, as in the thesis (C.61): the change of the curvature radii
///   with latitude under dtheta (relative size e^2: about 1e-7 1/s in
///   dtheta' / dtheta, i.e. 2e-7 of the position error after 2 s, visible in
///   the Jacobian test at that level), and the gravity model error (in the
///   velocity noise if wanted). Kept, unlike the thesis (C.55): the latitude
///   gradient of normal gravity (0.05 m/s^2 per rad, 5e-8 m/s^2 per 6 m).
/// - gamma_h is the derivative of the normal gravity series the INS uses
///   (earth::normalGravity), about -2 g / R (thesis C.56).
/// - The baro loop is driven by e_baro = h_baro - h_true (baro altimeter
///   error) as white noise of density sigma_baro^2 T_baro; the INS holds the
///   loop error between baro samples (Ins::setBaroAltitude), which the
///   continuous model ignores (a lag below one baro period in a loop of time
///   constant ~60 s).
/// - The clock states are in metres and m/s (c b_H, c d_H) for conditioning.
/// - Misprints of the thesis not followed: eq. 5.17's second row has the sign
///   of 1/(R_x + h) flipped w.r.t. C.25 (C.25 is right); eq. 5.19 puts -1
///   under dV_y and K3 under da_B, eq. 5.23 the accelerometer term under a
///   gyro column (w.r.t. the order of eq. 5.16); here dh' has -1 under dV_z,
///   da_B' has K3 under dh, and the accelerometer bias enters dv' through the
///   whole C_b2w (not only its vertical axis, as 5.23 reads).
#include <Eigen/Core>
#include <optional>

#include "hybridnav/fusion/error_state.hpp"
#include "hybridnav/fusion/gnss.hpp"
#include "hybridnav/fusion/imu.hpp"
#include "hybridnav/fusion/ins.hpp"

namespace hybridnav::fusion {

/// Process noise parameters, SI. A correlation time of +infinity makes a
/// random constant (F = 0, no driving noise).
struct ProcessNoiseConfig {
  double gyro_noise_density = 0.0;     ///< angle random walk, rad/sqrt(s)
  double accel_noise_density = 0.0;    ///< velocity random walk, m/s/sqrt(s)
  double gyro_bias_sigma_radps = 0.0;  ///< stationary 1 sigma of the Gauss-Markov gyro bias, rad/s
  double gyro_bias_tau_s = 3600.0;
  double accel_bias_sigma_mps2 = 0.0;  ///< stationary 1 sigma of the Gauss-Markov accel bias, m/s^2
  double accel_bias_tau_s = 3600.0;
  gnss::ReceiverClockSpec clock;              ///< two-state clock (h0, h_-2)
  double baro_noise_sigma_m = 0.0;            ///< baro altimeter white noise, 1 sigma, m
  double baro_period_s = 1.0;                 ///< baro sample period (white density = sigma^2 * period)
  double position_angle_noise_density = 0.0;  ///< rad/sqrt(s), thesis 5.4.2 ("implementation errors")
  double gyro_scale_factor = 0.0;             ///< 1 sigma, dimensionless (thesis Table 5)
  double gyro_misalignment_rad = 0.0;         ///< 1 sigma of each off-diagonal term, rad
  /// Theta_m of the scale-factor and misalignment noise (file comment), rad;
  /// 0 leaves it out.
  double scale_misalignment_angle_rad = 1.0;

  /// Densities, in-run bias sigmas, correlation times and gyro scale factor
  /// and misalignment of an IMU spec.
  static ProcessNoiseConfig fromImuSpec(const ImuErrorSpec& imu);
  /// Throws std::invalid_argument naming the key and the accepted range.
  void validate() const;
};

/// The linearisation point of F: the INS state and the specific force it
/// integrates (body, m/s^2; dv / dt of the IMU increment).
struct ErrorDynamicsInput {
  InsState nav;
  Eigen::Vector3d f_b_mps2 = Eigen::Vector3d::Zero();
  /// The baro loop in use (std::nullopt: free inertial vertical channel, or loop not yet closed).
  std::optional<BaroLoopConfig> baro_loop;
  /// If set, the specific force in w used instead of C_b2w f_b: for a
  /// prediction over many IMU steps pass the mean sum(C_b2w dv) / T, which a
  /// single attitude and f_b cannot represent in a turn.
  std::optional<Eigen::Vector3d> f_w_mps2;
  /// Body rate (rad/s; the mean dtheta / dt over the prediction interval):
  /// drives the gyro scale-factor and misalignment noise.
  Eigen::Vector3d omega_ib_b_radps = Eigen::Vector3d::Zero();
};

/// Continuous-time F of the fixed states (idx::kFixedSize square).
Eigen::MatrixXd errorDynamicsMatrix(const ErrorDynamicsInput& input, const ProcessNoiseConfig& noise);

/// Continuous-time G Q_c G^T of the fixed states, units of (state unit)^2 / s.
Eigen::MatrixXd continuousProcessNoise(const ErrorDynamicsInput& input, const ProcessNoiseConfig& noise);

struct DiscreteModel {
  Eigen::MatrixXd Phi;
  Eigen::MatrixXd Qd;
};
/// Series order of discretise().
inline constexpr int kDiscretisationOrder = 4;
/// Phi = e^{F dt} and the Van Loan integral Q_d = int_0^dt e^{F s} Q_c
/// e^{F^T s} ds (thesis eq. 5.8 needs both; the thesis does not say how it
/// discretises): the order-4 series over dt / 2^k, with k the smallest for
/// which max |F_ii| dt / 2^k <= 1/4, then k doublings Phi(2h) = Phi(h)^2,
/// Q_d(2h) = Phi(h) Q_d(h) Phi(h)^T + Q_d(h) (scaling and squaring, Moler and
/// Van Loan 2003). Usually k = 0 (the slowest modes here are the baro loop's,
/// 1/tau ~ 0.05 1/s); a sensor bias of correlation time 1 ms takes k = 9 at
/// dt = 0.1 s, where the plain series diverged. Q_d is symmetric to the last bit.
DiscreteModel discretise(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Qc, double dt_s);

}  // namespace hybridnav::fusion
