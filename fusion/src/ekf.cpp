#include "hybridnav/fusion/ekf.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "hybridnav/fusion/validation.hpp"

namespace hybridnav::fusion {

std::optional<Slice> StateLayout::block(std::string_view name) const {
  for (const Block& b : blocks_)
    if (b.name == name) return b.slice;
  return std::nullopt;
}

void appendColumns(std::vector<Eigen::Index>& columns, Slice slice) {
  for (Eigen::Index i = slice.start; i < slice.end(); ++i) columns.push_back(i);
}

void BlockSpec::validate() const {
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument("state block '" + name + "': " + what);
  };
  if (name.empty()) throw std::invalid_argument("state block: empty name");
  const Eigen::Index n = x0.size();
  if (n < 1 || sigma0.size() != n) fail("x0 and sigma0 must have the same size >= 1");
  if (!x0.allFinite()) fail("non-finite initial value");
  if (!(sigma0.array() > 0.0).all() || !sigma0.allFinite()) fail("initial sigmas must be finite and > 0");
  if (!(tau_s > 0.0)) fail("correlation time must be > 0 s (infinity: random constant)");
  if (std::isfinite(tau_s) &&
      (stationary_sigma.size() != n || !stationary_sigma.allFinite() || (stationary_sigma.array() < 0.0).any()))
    fail("a Gauss-Markov block needs a finite stationary sigma >= 0 per state");
}

const char* updateStatusName(UpdateStatus status) {
  switch (status) {
    case UpdateStatus::Accepted:
      return "accepted";
    case UpdateStatus::RejectedByGate:
      return "rejected_gate";
    case UpdateStatus::RejectedInvalid:
      return "rejected_invalid";
    case UpdateStatus::RejectedSingular:
      return "rejected_singular";
    case UpdateStatus::RejectedLate:
      return "rejected_late";
  }
  return "unknown";
}

const char* updateLogName(UpdateStatus status) {
  switch (status) {
    case UpdateStatus::Accepted:
      return "accepted";
    case UpdateStatus::RejectedByGate:
      return "gated";
    case UpdateStatus::RejectedLate:
      return "late";
    case UpdateStatus::RejectedInvalid:
    case UpdateStatus::RejectedSingular:
      return "invalid";
  }
  return "invalid";
}

void GateConfig::validate() const {
  if (!(probability >= 0.5 && probability < 1.0)) failKey("filter.gate_probability", probability, "[0.5, 1)");
}

void FilterConfig::validate() const {
  noise.validate();
  gate.validate();
  requireRange("filter.iterations", iterations, 1, 20, "");
}

double regularizedGammaP(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0)) throw std::invalid_argument("regularizedGammaP: need a > 0 and x >= 0");
  if (x == 0.0) return 0.0;
  if (std::isinf(x)) return 1.0;
  const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
  constexpr double kEps = 1e-16;
  if (x < a + 1.0) {
    // P(a, x) = x^a e^-x / Gamma(a) * sum_n x^n / (a (a+1) ... (a+n)).
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * kEps) break;
    }
    return std::min(1.0, sum * std::exp(log_prefactor));
  }
  // Q(a, x) = x^a e^-x / Gamma(a) * 1 / (x+1-a - 1(1-a) / (x+3-a - 2(2-a) / (x+5-a - ...))),
  // evaluated by the modified Lentz method.
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kEps) break;
  }
  return std::max(0.0, 1.0 - std::exp(log_prefactor) * h);
}

double chiSquareQuantile(double probability, int dof) {
  if (dof < 1) throw std::invalid_argument("chiSquareQuantile: dof must be >= 1");
  if (!(probability > 0.0 && probability < 1.0))
    throw std::invalid_argument("chiSquareQuantile: probability in (0, 1)");
  // The gate asks for the same few (probability, dof) pairs at every epoch:
  // remember them per thread (Monte Carlo runs filters in parallel).
  struct Entry {
    double probability;
    int dof;
    double quantile;
  };
  thread_local std::vector<Entry> cache;
  for (const Entry& e : cache)
    if (e.probability == probability && e.dof == dof) return e.quantile;
  const double a = 0.5 * dof;
  double lo = 0.0;
  double hi = std::max(1.0, static_cast<double>(dof));
  while (regularizedGammaP(a, 0.5 * hi) < probability) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (regularizedGammaP(a, 0.5 * mid) < probability)
      lo = mid;
    else
      hi = mid;
  }
  const double quantile = 0.5 * (lo + hi);
  if (cache.size() < 64) cache.push_back({probability, dof, quantile});
  return quantile;
}

namespace {

bool validLinearization(const Linearization& lin, Eigen::Index n) {
  const Eigen::Index m = lin.residual.size();
  const Eigen::Index k = static_cast<Eigen::Index>(lin.columns.size());
  if (m < 1 || lin.H.rows() != m || lin.H.cols() != k || lin.R.rows() != m || lin.R.cols() != m) return false;
  if (!lin.residual.allFinite() || !lin.H.allFinite() || !lin.R.allFinite()) return false;
  std::vector<Eigen::Index> sorted = lin.columns;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) return false;
  if (!sorted.empty() && (sorted.front() < 0 || sorted.back() >= n)) return false;
  const double scale = lin.R.cwiseAbs().maxCoeff();
  if (!((lin.R - lin.R.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * scale)) return false;
  const Eigen::LLT<Eigen::MatrixXd> llt(lin.R);
  return llt.info() == Eigen::Success;
}

}  // namespace

UpdateResult ekfUpdate(Eigen::VectorXd& x, Eigen::MatrixXd& P, const Linearization& lin, const GateConfig& gate) {
  const Eigen::Index n = x.size();
  UpdateResult result;
  result.dof = static_cast<int>(lin.residual.size());
  result.nis = std::numeric_limits<double>::quiet_NaN();
  result.threshold = gate.enabled && result.dof >= 1 ? chiSquareQuantile(gate.probability, result.dof)
                                                     : std::numeric_limits<double>::infinity();
  if (!validLinearization(lin, n)) {
    result.status = UpdateStatus::RejectedInvalid;
    return result;
  }
  const Eigen::Index m = lin.residual.size();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, n);
  for (std::size_t c = 0; c < lin.columns.size(); ++c) H.col(lin.columns[c]) = lin.H.col(static_cast<Eigen::Index>(c));

  const Eigen::MatrixXd HP = H * P;
  Eigen::MatrixXd S = HP * H.transpose() + lin.R;
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success) {
    result.status = UpdateStatus::RejectedSingular;
    return result;
  }
  result.innovation = lin.residual;
  result.S = S;
  result.nis = lin.residual.dot(llt.solve(lin.residual));
  if (!std::isfinite(result.nis)) {
    result.status = UpdateStatus::RejectedInvalid;
    return result;
  }
  if (result.nis > result.threshold) {
    result.status = UpdateStatus::RejectedByGate;
    return result;
  }
  const Eigen::MatrixXd K = llt.solve(HP).transpose();  // P H^T S^-1 (S, P symmetric)
  x += K * lin.residual;
  // Joseph form without forming I - K H: with A = (I - K H) P = P - K (H P),
  // (I - K H) P (I - K H)^T = A - (A H^T) K^T, so the update costs O(n^2 m).
  const Eigen::MatrixXd A = P - K * HP;
  P = A - (A * H.transpose()) * K.transpose() + K * lin.R * K.transpose();
  P = 0.5 * (P + P.transpose()).eval();
  result.status = UpdateStatus::Accepted;
  return result;
}

namespace {

/// H (compact) times the full-state vector d.
Eigen::VectorXd compactTimes(const Linearization& lin, const Eigen::VectorXd& d) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(lin.residual.size());
  for (std::size_t c = 0; c < lin.columns.size(); ++c)
    out += lin.H.col(static_cast<Eigen::Index>(c)) * d[lin.columns[c]];
  return out;
}

}  // namespace

UpdateResult ekfIteratedUpdate(Eigen::VectorXd& x, Eigen::MatrixXd& P,
                               const std::function<Linearization(const Eigen::VectorXd&)>& linearize,
                               const GateConfig& gate, int iterations) {
  const Eigen::VectorXd x0 = x;
  const Eigen::MatrixXd P0 = P;
  Linearization last = linearize(x0);
  Eigen::VectorXd x_last = x0;
  const UpdateResult result = ekfUpdate(x, P, last, gate);
  if (!result.accepted()) return result;
  GateConfig no_gate = gate;
  no_gate.enabled = false;
  for (int i = 1; i < iterations; ++i) {
    Linearization lin = linearize(x);
    if (!validLinearization(lin, x.size()) || lin.residual.size() != last.residual.size()) break;
    // Stop once the model at x is what the last linearisation predicted, to
    // 1 % of the measurement's sigma: near-linear measurements (pseudoranges)
    // then cost one evaluation more, not another update.
    const Eigen::VectorXd mismatch = lin.residual - (last.residual - compactTimes(last, x - x_last));
    const Eigen::LLT<Eigen::MatrixXd> R_llt(lin.R);
    if (R_llt.info() != Eigen::Success || R_llt.matrixL().solve(mismatch).norm() < 1e-2) break;
    last = lin;
    x_last = x;
    // The residual about the prior: z - h(x0) ~ r_i + H_i (x_i - x0).
    lin.residual += compactTimes(lin, x - x0);
    Eigen::VectorXd x_next = x0;
    Eigen::MatrixXd P_next = P0;
    if (!ekfUpdate(x_next, P_next, lin, no_gate).accepted()) break;
    x = std::move(x_next);
    P = std::move(P_next);
  }
  return result;
}

void SensorStatistics::add(const UpdateResult& result) {
  switch (result.status) {
    case UpdateStatus::Accepted:
      ++accepted;
      nis_sum += result.nis;
      dof_sum += static_cast<std::uint64_t>(result.dof);
      if (result.nis > chiSquareQuantile(0.95, result.dof)) ++nis_above_95;
      break;
    case UpdateStatus::RejectedByGate:
      ++rejected_gate;
      break;
    case UpdateStatus::RejectedInvalid:
      ++rejected_invalid;
      break;
    case UpdateStatus::RejectedSingular:
      ++rejected_singular;
      break;
    case UpdateStatus::RejectedLate:
      ++rejected_late;
      break;
  }
}

void SensorStatistics::merge(const SensorStatistics& other) {
  accepted += other.accepted;
  rejected_gate += other.rejected_gate;
  rejected_invalid += other.rejected_invalid;
  rejected_singular += other.rejected_singular;
  rejected_late += other.rejected_late;
  nis_sum += other.nis_sum;
  dof_sum += other.dof_sum;
  nis_above_95 += other.nis_above_95;
}

Filter::Filter(const Eigen::VectorXd& x0, const Eigen::MatrixXd& P0, const FilterConfig& config, double t0_s)
    : config_(config), x_(x0), P_(P0), t_s_(t0_s) {
  config_.validate();
  if (!std::isfinite(t0_s)) throw std::invalid_argument("Filter: non-finite start time");
  if (x0.size() != idx::kFixedSize || P0.rows() != idx::kFixedSize || P0.cols() != idx::kFixedSize) {
    throw std::invalid_argument("Filter: x0 and P0 must have the " + std::to_string(idx::kFixedSize) + " fixed states");
  }
  if (!x0.allFinite() || !P0.allFinite()) throw std::invalid_argument("Filter: non-finite x0 or P0");
  if ((P0 - P0.transpose()).cwiseAbs().maxCoeff() > 1e-12 * P0.cwiseAbs().maxCoeff()) {
    throw std::invalid_argument("Filter: P0 is not symmetric");
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(P0);
  if (ldlt.info() != Eigen::Success || (ldlt.vectorD().array() < 0.0).any()) {
    throw std::invalid_argument("Filter: P0 is not positive semi-definite");
  }
}

void Filter::addBlock(const BlockSpec& spec) {
  spec.validate();
  if (layout_.block(spec.name)) throw std::invalid_argument("Filter: state block '" + spec.name + "' already exists");
  const Eigen::Index n = x_.size();
  const Eigen::Index m = spec.x0.size();
  x_.conservativeResize(n + m);
  x_.tail(m) = spec.x0;
  P_.conservativeResize(n + m, n + m);
  P_.bottomRows(m).setZero();
  P_.rightCols(m).setZero();
  P_.bottomRightCorner(m, m).diagonal() = spec.sigma0.cwiseAbs2();
  StateLayout::Block block;
  block.name = spec.name;
  block.slice = {n, m};
  block.tau_s = spec.tau_s;
  block.stationary_sigma = std::isfinite(spec.tau_s) ? spec.stationary_sigma : Eigen::VectorXd::Zero(m);
  layout_.blocks_.push_back(std::move(block));
}

bool Filter::removeBlock(std::string_view name) {
  auto it = std::find_if(layout_.blocks_.begin(), layout_.blocks_.end(),
                         [&](const StateLayout::Block& b) { return b.name == name; });
  if (it == layout_.blocks_.end()) return false;
  const Eigen::Index i = it->slice.start;
  const Eigen::Index m = it->slice.size;
  const Eigen::Index n = x_.size();
  const Eigen::Index tail = n - i - m;
  // Shift the trailing rows/columns up and left over the removed ones.
  x_.segment(i, tail) = x_.tail(tail).eval();
  P_.block(i, 0, tail, n) = P_.bottomRows(tail).eval();
  P_.block(0, i, n, tail) = P_.rightCols(tail).eval();
  x_.conservativeResize(n - m);
  P_.conservativeResize(n - m, n - m);
  for (auto later = layout_.blocks_.erase(it); later != layout_.blocks_.end(); ++later) later->slice.start -= m;
  return true;
}

void Filter::predict(double dt_s, const ErrorDynamicsInput& input) {
  if (!(dt_s >= 0.0 && std::isfinite(dt_s))) throw std::invalid_argument("Filter::predict: dt must be finite and >= 0");
  if (dt_s == 0.0) return;
  // The blocks are decoupled from every other state in F (they enter the
  // measurements only), so Phi = blockdiag(Phi_f, diag(a)) and Q_d =
  // blockdiag(Q_f, diag(q)): the fixed block is discretised (18 x 18) and
  // each Gauss-Markov state exactly, a = e^{-dt/tau}, q = sigma^2 (1 - a^2).
  const Eigen::Index nf = idx::kFixedSize;
  const Eigen::Index ns = x_.size() - nf;
  const DiscreteModel d = discretise(errorDynamicsMatrix(input, config_.noise), continuousProcessNoise(input, config_.noise), dt_s);
  Eigen::VectorXd a = Eigen::VectorXd::Ones(ns);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(ns);
  for (const StateLayout::Block& b : layout_.blocks()) {
    if (std::isinf(b.tau_s)) continue;
    const double decay = std::exp(-dt_s / b.tau_s);
    a.segment(b.slice.start - nf, b.slice.size).setConstant(decay);
    q.segment(b.slice.start - nf, b.slice.size) = b.stationary_sigma.cwiseAbs2() * (1.0 - decay * decay);
  }
  x_.head(nf) = (d.Phi * x_.head(nf)).eval();
  x_.tail(ns) = x_.tail(ns).cwiseProduct(a);
  P_.topLeftCorner(nf, nf) = d.Phi * P_.topLeftCorner(nf, nf) * d.Phi.transpose() + d.Qd;
  P_.topRightCorner(nf, ns) = (d.Phi * P_.topRightCorner(nf, ns) * a.asDiagonal()).eval();
  P_.bottomLeftCorner(ns, nf) = P_.topRightCorner(nf, ns).transpose();
  P_.bottomRightCorner(ns, ns) = (a.asDiagonal() * P_.bottomRightCorner(ns, ns) * a.asDiagonal()).eval();
  P_.bottomRightCorner(ns, ns).diagonal() += q;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  t_s_ += dt_s;
}

UpdateResult Filter::refuseLate(const std::string& sensor) {
  UpdateResult r;
  r.status = UpdateStatus::RejectedLate;
  statistics_[sensor].add(r);
  return r;
}

UpdateResult Filter::update(const std::string& sensor, double t_s, const Linearization& lin,
                            const std::optional<GateConfig>& gate) {
  if (late(t_s)) return refuseLate(sensor);
  const UpdateResult r = ekfUpdate(x_, P_, lin, gate.value_or(config_.gate));
  statistics_[sensor].add(r);
  return r;
}

UpdateResult Filter::updateIterated(const std::string& sensor,
                                    const std::function<Linearization(const Eigen::VectorXd&)>& linearize,
                                    const std::optional<GateConfig>& gate) {
  const UpdateResult r = ekfIteratedUpdate(x_, P_, linearize, gate.value_or(config_.gate), config_.iterations);
  statistics_[sensor].add(r);
  return r;
}

void Filter::resetErrors(bool sensor_biases) {
  seg(x_, idx::kIns).setZero();
  if (sensor_biases) {
    seg(x_, idx::kGyroBias).setZero();
    seg(x_, idx::kAccelBias).setZero();
  }
}

}  // namespace hybridnav::fusion
