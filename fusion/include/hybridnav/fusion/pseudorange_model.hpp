#pragma once
/// \file
/// GNSS code pseudorange as a filter measurement model (thesis 5.5.1.1,
/// eqs. 5.36-5.39, and appendix D.1):
///
///   P = rho(r_rx) + c b_H + b_GNSS,i + n,   n white, sigma_m
///
/// rho comes from gnss::receiveGeometry, the one function the simulator uses
/// too (travel time and earth rotation included). It is evaluated at the
/// filter's estimate of the truth, nav "-" x (removeError). The Jacobian w.r.t.
/// the error state (nav minus truth, error_state.hpp), with u_w = C_w2e^T los_e
/// the line of sight in the w frame and D the curvature matrix (curvature_w):
///
///   d P / d dtheta = (u_y, -u_x) D^-1     (the truth is at -[e_z x] D^-1 dtheta from the INS)
///   d P / d dh     = -u_z                 (a higher INS means a lower, farther truth)
///   d P / d (c b_H) = 1,  d P / d b_i = 1
///
/// The thesis (D.5-D.8) chains d rho / d(x,y,z), d(x,y,z) / d(lat,lon,h) and
/// d(lat,lon,h) / d theta; the result above is the same chain written in the
/// w frame, without the division by cos(lat). Its sign is opposite to the
/// thesis' because its error is truth minus estimate (D.1). d rho / d r_rx is
/// taken as -los^T, which ignores the change of the travel time with the
/// receiver position (relative 1e-5, receiveGeometry's comment).
#include <Eigen/Core>
#include <string>

#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/gnss_ephemeris.hpp"

namespace hybridnav::fusion {

/// Name of the state block of a satellite's correlated pseudorange error b_GNSS,i ("sat.G05").
std::string satelliteBlockName(const gnss::SatelliteId& id);

struct PseudorangeModel {
  gnss::KeplerEphemeris ephemeris;
  /// The filter's estimate of the true receive time. The simulator stamps
  /// epochs with the true time; a receiver-time stamp should be corrected by
  /// the estimated clock bias (x[idx::kCb] / c) by the caller.
  gnss::GpsTime receive_time;
  double pseudorange_m = 0.0;
  /// One sigma of the white part of the error (the correlated part is the
  /// bias state), m.
  double sigma_m = 1.0;

  /// Predicted pseudorange (m, size 1) for INS state `nav` and error state `x`:
  /// rho(removeError(nav, x)) + x[c b_H] + x[b_i] (b_i = 0 if the satellite has no state).
  Eigen::VectorXd predict(const InsState& nav, const Eigen::VectorXd& x, const StateLayout& layout) const;
  /// Residual, compact H (columns dtheta_x, dtheta_y, dh, c b_H and b_i when
  /// it exists) and R = sigma^2. Throws std::invalid_argument if x is shorter
  /// than idx::kFixedSize (a caller bug); a NaN pseudorange gives a NaN
  /// residual, which the update rejects and counts.
  Linearization linearize(const InsState& nav, const Eigen::VectorXd& x, const StateLayout& layout) const;
};

}  // namespace hybridnav::fusion
