#pragma once
/// \file
/// The error-state EKF (thesis 5.2.2): one generic measurement update in
/// Joseph form with a chi-square innovation gate, and the Filter holding the
/// error state of error_state.hpp, its covariance, its time of validity and
/// the augmented state blocks that sensors add and remove at run time.
///
/// A measurement model is a value type (measurement.hpp) with
///   Eigen::VectorXd predict(const InsState& nav, const Eigen::VectorXd& x, const StateLayout& layout) const;
///   Linearization linearize(const InsState& nav, const Eigen::VectorXd& x, const StateLayout& layout) const;
/// linearize returns the residual z - h(estimate), the compact Jacobian H
/// (m x k) of h w.r.t. the error state (columns `columns` of the full state)
/// and R (m x m) (OpenVINS' EKFUpdate style: the update places the compact H
/// in the full state).
///
/// The residual is formed at the estimate nav "-" x (removeError), and H is
/// the derivative of the prediction w.r.t. the error state there, so the
/// update is x+ = x + K (z - h(x)) (thesis eqs. 5.9-5.12) for the open loop
/// as well as for the closed loop (where x's INS part is zero after feedback).
///
/// Augmented blocks. After the idx::kFixedSize fixed states come named
/// blocks (a satellite's pseudorange bias "sat.G05", a wheel's scale factor
/// "wss.3.scale", the aerodrome survey offset "video.survey"), each state an
/// independent first-order Gauss-Markov process (thesis eq. 3.31) or a
/// random constant, decoupled from every other state in F: they enter the
/// measurements only. One mechanism serves every sensor.
#include <Eigen/Core>
#include <functional>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hybridnav/fusion/error_dynamics.hpp"
#include "hybridnav/fusion/error_state.hpp"
#include "hybridnav/fusion/ins.hpp"

namespace hybridnav::fusion {

/// An augmented block to add: its states' initial value and one-sigma
/// (uncorrelated with the rest), and their process model.
struct BlockSpec {
  std::string name;
  Eigen::VectorXd x0;     ///< initial value of each state (unit of the state)
  Eigen::VectorXd sigma0; ///< initial one-sigma of each state
  /// Correlation time of every state of the block; +infinity: random constant.
  double tau_s = std::numeric_limits<double>::infinity();
  /// Stationary one-sigma of each state (Gauss-Markov only; ignored for a constant).
  Eigen::VectorXd stationary_sigma;
  /// Throws std::invalid_argument naming the block and what is wrong.
  void validate() const;
};

/// Where the fixed states end and the augmented blocks sit, in state order.
class StateLayout {
 public:
  struct Block {
    std::string name;
    Slice slice;
    double tau_s = std::numeric_limits<double>::infinity();
    Eigen::VectorXd stationary_sigma;
  };
  /// The block's slice, std::nullopt if it has none.
  std::optional<Slice> block(std::string_view name) const;
  const std::vector<Block>& blocks() const { return blocks_; }
  Eigen::Index size() const { return blocks_.empty() ? idx::kFixedSize : blocks_.back().slice.end(); }

 private:
  friend class Filter;
  std::vector<Block> blocks_;  // in state order
};

/// What a measurement model hands to the update.
struct Linearization {
  Eigen::VectorXd residual;           ///< z - h(estimate), measurement units
  Eigen::MatrixXd H;                  ///< m x columns.size(), d h / d x (error state)
  std::vector<Eigen::Index> columns;  ///< full-state index of each column of H
  Eigen::MatrixXd R;                  ///< m x m measurement noise covariance
};

/// Appends the columns of a named slice to a Linearization's column list.
void appendColumns(std::vector<Eigen::Index>& columns, Slice slice);

/// Chi-square innovation gate.
struct GateConfig {
  bool enabled = true;
  /// Probability of the chi-square distribution below the threshold: an
  /// innovation with NIS above its quantile (dof = measurement size) is rejected.
  double probability = 0.9999;
  /// Throws std::invalid_argument unless 0.5 <= probability < 1.
  void validate() const;
};

enum class UpdateStatus {
  Accepted,
  RejectedByGate,    ///< NIS above the chi-square threshold
  RejectedInvalid,   ///< NaN/inf residual, H or R, wrong sizes or columns, R not symmetric positive definite
  RejectedSingular,  ///< innovation covariance not positive definite
  RejectedLate,      ///< time of validity before the filter's time (out of order)
};
/// The status as summary.json counts it (accepted, rejected_gate, ...).
const char* updateStatusName(UpdateStatus status);
/// The status as the sensor logs (wss.csv, video.csv) write it: accepted,
/// gated, late, or invalid (a bad or singular update).
const char* updateLogName(UpdateStatus status);

struct UpdateResult {
  UpdateStatus status = UpdateStatus::RejectedInvalid;
  bool accepted() const { return status == UpdateStatus::Accepted; }
  /// Normalised innovation squared y^T S^-1 y (NaN when it could not be formed).
  double nis = std::numeric_limits<double>::quiet_NaN();
  int dof = 0;
  double threshold = 0.0;    ///< chi-square quantile used (infinity when the gate is off)
  Eigen::VectorXd innovation;  ///< y = z - h (empty when the linearization was invalid)
  Eigen::MatrixXd S;           ///< innovation covariance H P H^T + R (empty when not formed)
};

/// Quantile of the chi-square distribution with `dof` degrees of freedom
/// (inverse of the regularised lower incomplete gamma P(dof/2, x/2), solved by
/// bisection to 1e-12 relative). Throws std::invalid_argument for dof < 1 or
/// probability outside (0, 1).
double chiSquareQuantile(double probability, int dof);
/// Regularised lower incomplete gamma P(a, x), a > 0, x >= 0.
double regularizedGammaP(double a, double x);

/// Generic update: places the compact H in the full state, gates, and on
/// acceptance applies x += K y and the Joseph form
///   P = (I - K H) P (I - K H)^T + K R K^T
/// (stable in rounding and valid for any gain, Bucy and Joseph 1968; thesis
/// eq. 5.12 is the short form). On rejection x and P are untouched.
UpdateResult ekfUpdate(Eigen::VectorXd& x, Eigen::MatrixXd& P, const Linearization& lin, const GateConfig& gate);

struct FilterConfig {
  ProcessNoiseConfig noise;
  GateConfig gate;  ///< default gate of sensors that do not set their own
  /// Linearisations of each measurement update: 1, the extended Kalman
  /// filter; more, the iterated EKF (Gauss-Newton on the posterior, Bell and
  /// Cathey 1993), for measurements whose error is small against their
  /// nonlinearity over the prior (a corner 70 m away placed to 0.02 px).
  int iterations = 1;
  void validate() const;
};

/// The iterated update (Bell and Cathey 1993): `linearize(x)` gives the
/// model's linearisation at the error state x. Gated and counted on the
/// prior's linearisation, as ekfUpdate; then up to `iterations` - 1 more
/// Gauss-Newton steps, each x = x0 + K_i (r_i + H_i (x_i - x0)) with K_i from
/// H_i and the prior P0, until the model at x_i departs from the last
/// linearisation's prediction by less than 1 % of the measurement sigma; P
/// from the last K_i and H_i (Joseph form). With iterations 1 it is ekfUpdate.
UpdateResult ekfIteratedUpdate(Eigen::VectorXd& x, Eigen::MatrixXd& P,
                               const std::function<Linearization(const Eigen::VectorXd&)>& linearize,
                               const GateConfig& gate, int iterations);

/// Outcomes and innovation statistics of one sensor's updates.
struct SensorStatistics {
  std::uint64_t accepted = 0;
  std::uint64_t rejected_gate = 0;
  std::uint64_t rejected_invalid = 0;
  std::uint64_t rejected_singular = 0;
  std::uint64_t rejected_late = 0;  ///< older than the filter's time, not processed
  double nis_sum = 0.0;             ///< over accepted updates
  std::uint64_t dof_sum = 0;        ///< over accepted updates
  /// Accepted updates whose NIS exceeds the 95 % chi-square quantile of
  /// their dof (about 5 % for a consistent filter).
  std::uint64_t nis_above_95 = 0;
  std::uint64_t total() const {
    return accepted + rejected_gate + rejected_invalid + rejected_singular + rejected_late;
  }
  /// Mean NIS per degree of freedom of the accepted updates (1 when consistent; NaN without any).
  double meanNisPerDof() const {
    return dof_sum ? nis_sum / static_cast<double>(dof_sum) : std::numeric_limits<double>::quiet_NaN();
  }
  void add(const UpdateResult& result);
  void merge(const SensorStatistics& other);
};
using UpdateStatistics = std::map<std::string, SensorStatistics>;

/// The error-state filter: x (error state of error_state.hpp, open loop: the
/// INS errors and the sensor/clock biases, then the augmented blocks), P, the
/// time of validity of both, and each sensor's update statistics. It does
/// not own the INS.
class Filter {
 public:
  /// x0 and P0 of the idx::kFixedSize fixed states (no blocks yet), valid at
  /// t0_s (seconds since scenario start). Throws std::invalid_argument on a
  /// wrong size, a non-finite value, P0 not symmetric positive semi-definite,
  /// or an invalid config.
  Filter(const Eigen::VectorXd& x0, const Eigen::MatrixXd& P0, const FilterConfig& config, double t0_s = 0.0);

  const Eigen::VectorXd& x() const { return x_; }
  const Eigen::MatrixXd& P() const { return P_; }
  double time_s() const { return t_s_; }
  const StateLayout& layout() const { return layout_; }
  const FilterConfig& config() const { return config_; }
  const UpdateStatistics& statistics() const { return statistics_; }

  /// Appends a block (state order: after the last one). Throws
  /// std::invalid_argument if a block of that name exists or the spec is invalid.
  void addBlock(const BlockSpec& spec);
  /// Removes the block's states and their rows and columns of P (marginalising
  /// a Gaussian is dropping its rows). Returns false if there is no such block.
  bool removeBlock(std::string_view name);

  /// x = Phi x, P = Phi P Phi^T + Q_d over dt, F linearised at `input`
  /// (thesis eqs. 5.7, 5.8), and the time advances by dt. The blocks are
  /// decoupled in F, so only the 18 fixed states are discretised
  /// (discretise()) and the blocks exactly: about 25 us at 20 satellites
  /// (Release, one core), so call it at 1-10 Hz with f_w_mps2 the mean
  /// specific force rather than at the IMU rate. Throws
  /// std::invalid_argument for dt < 0 or non-finite.
  void predict(double dt_s, const ErrorDynamicsInput& input);

  /// One measurement update of the sensor `sensor`, valid at `t_s`, with the
  /// sensor's gate (default: config().gate); counted in statistics()[sensor].
  /// A time of validity before time_s() (beyond 1 us) is refused
  /// (RejectedLate) without touching x and P.
  UpdateResult update(const std::string& sensor, double t_s, const Linearization& lin,
                      const std::optional<GateConfig>& gate = std::nullopt);
  /// The same for a model (see the file comment).
  template <class Model>
  UpdateResult update(const std::string& sensor, double t_s, const Model& model, const InsState& nav,
                      const std::optional<GateConfig>& gate = std::nullopt) {
    if (late(t_s)) return refuseLate(sensor);
    if (config_.iterations <= 1) return update(sensor, t_s, model.linearize(nav, x_, layout_), gate);
    return updateIterated(sensor, [&](const Eigen::VectorXd& x) { return model.linearize(nav, x, layout_); }, gate);
  }

  /// Closed-loop feedback (the thesis runs open loop, 5.1.2). Call after the
  /// caller has put the estimate into the INS (Ins::setState(removeError(nav,
  /// x()))): the INS errors (idx::kIns) are zeroed. With `sensor_biases` the
  /// gyro and accelerometer bias states are zeroed too, the caller having
  /// added them to its IMU compensation (increments minus b dt); the states
  /// are then the residual biases. P is unchanged: the reset Jacobian is I to
  /// first order (the attitude and position parts are I - [dx/2 x],
  /// negligible at filter error sizes). The clock biases and the blocks are
  /// not INS quantities and stay.
  void resetErrors(bool sensor_biases);

  static constexpr double kTimeTolerance_s = 1e-6;
  /// Whether a time of validity lies before the filter's time.
  bool late(double t_s) const { return !(t_s >= t_s_ - kTimeTolerance_s); }

 private:
  UpdateResult refuseLate(const std::string& sensor);
  UpdateResult updateIterated(const std::string& sensor,
                              const std::function<Linearization(const Eigen::VectorXd&)>& linearize,
                              const std::optional<GateConfig>& gate);

  FilterConfig config_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
  double t_s_ = 0.0;
  StateLayout layout_;
  UpdateStatistics statistics_;
};

}  // namespace hybridnav::fusion
