#pragma once
/// \file
/// The check every analytic measurement Jacobian gets: central differences
/// of the model's prediction through the same error-state perturbation the
/// analytic H assumes (Basalt's test_jacobian, Ceres' GradientChecker): x is
/// moved state by state and the model re-evaluated at nav "-" x.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "hybridnav/fusion/ekf.hpp"
#include "hybridnav/fusion/error_state.hpp"
#include "hybridnav/fusion/ins.hpp"

namespace hybridnav::fusion {

/// Steps of the central differences per state: 1e-7 rad of position angle
/// (0.6 m), 0.1 m of height, 1e-3 m/s, 1e-6 rad of attitude, and 1e-6 of
/// the other states' units unless given.
inline Eigen::VectorXd jacobianSteps(Eigen::Index n, double other = 1e-6) {
  Eigen::VectorXd step = Eigen::VectorXd::Constant(n, other);
  seg(step, idx::kPosAngle).setConstant(1e-7);
  step[idx::kH] = 0.1;
  seg(step, idx::kVel).setConstant(1e-3);
  seg(step, idx::kAtt).setConstant(1e-6);
  step[idx::kCb] = 0.1;
  step[idx::kCd] = 0.01;
  return step;
}

/// The analytic H of a linearization in the full state's columns.
inline Eigen::MatrixXd fullJacobian(const Linearization& lin, Eigen::Index n) {
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(lin.H.rows(), n);
  for (std::size_t c = 0; c < lin.columns.size(); ++c) H.col(lin.columns[c]) += lin.H.col(static_cast<Eigen::Index>(c));
  return H;
}

struct JacobianCheck {
  Eigen::MatrixXd analytic, numeric;
  /// Largest |numeric - analytic| / max(|numeric|, |analytic|, floor) over
  /// the elements, with floor the size at which an element would change the
  /// prediction by 1e-6 of the row's largest change over one step: every
  /// element that matters is compared relatively.
  double worst_relative = 0.0;
  Eigen::Index worst_row = 0, worst_column = 0;
};

/// Compares model.linearize(nav, x, layout).H with central differences of
/// model.predict(nav, x +- step_j e_j, layout) for every state j.
template <class Model>
JacobianCheck checkJacobian(const Model& model, const InsState& nav, const Eigen::VectorXd& x,
                            const StateLayout& layout, const Eigen::VectorXd& step) {
  JacobianCheck c;
  const Linearization lin = model.linearize(nav, x, layout);
  const Eigen::Index n = x.size();
  c.analytic = fullJacobian(lin, n);
  const Eigen::VectorXd h0 = model.predict(nav, x, layout);
  c.numeric = Eigen::MatrixXd::Zero(h0.size(), n);
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += step[j];
    xm[j] -= step[j];
    c.numeric.col(j) = (model.predict(nav, xp, layout) - model.predict(nav, xm, layout)) / (2.0 * step[j]);
  }
  for (Eigen::Index i = 0; i < h0.size(); ++i) {
    const double scale = std::max((c.analytic.row(i).transpose().cwiseProduct(step)).cwiseAbs().maxCoeff(), 1e-300);
    for (Eigen::Index j = 0; j < n; ++j) {
      const double floor = 1e-6 * scale / step[j];
      const double e = std::abs(c.numeric(i, j) - c.analytic(i, j)) /
                       std::max({std::abs(c.numeric(i, j)), std::abs(c.analytic(i, j)), floor});
      if (e > c.worst_relative) {
        c.worst_relative = e;
        c.worst_row = i;
        c.worst_column = j;
      }
    }
  }
  return c;
}

}  // namespace hybridnav::fusion
