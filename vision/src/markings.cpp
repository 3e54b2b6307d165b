#include "hybridnav/vision/markings.hpp"

#include "bilinear_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <opencv2/core.hpp>
#include <vector>

namespace hybridnav::vision {
namespace {

using Eigen::Vector2d;

using GreySampler = BilinearSampler;

/// Crossing of line l with the line through p along d.
std::optional<Vector2d> cross(const ImageLine& l, const Vector2d& p, const Vector2d& d) {
  const Vector2d n = l.normal();
  const double den = n.dot(d);
  if (std::abs(den) < 1e-9) return std::nullopt;
  return p + d * (n.dot(l.centroid - p) / den);
}

double percentile(std::vector<double> x, double q) {
  if (x.empty()) return 0.0;
  const auto k = static_cast<std::ptrdiff_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(x.size() - 1));
  std::nth_element(x.begin(), x.begin() + k, x.end());
  return x[static_cast<std::size_t>(k)];
}

/// The median of x, each value's distance from it, and the limit of three
/// robust standard deviations (1.4826 times the median distance; 0.01 at
/// least, for fractions of a width) beyond which a value is an outlier.
struct RobustSpread {
  double median = 0.0, limit = 0.0;
  std::vector<double> deviation;
};
RobustSpread robustSpread(const std::vector<double>& x) {
  RobustSpread r;
  r.median = percentile(x, 0.5);
  for (double v : x) r.deviation.push_back(std::abs(v - r.median));
  r.limit = std::max(3.0 * 1.4826 * percentile(r.deviation, 0.5), 0.01);
  return r;
}

/// Sub-sample position of the largest rise of g over [lo, hi] (indices),
/// parabolic interpolation of the central differences; -1 when flat.
double steepestRise(const std::vector<double>& g, int lo, int hi) {
  int best = -1;
  double best_d = 0.0;
  for (int k = std::max(lo, 1); k <= std::min(hi, static_cast<int>(g.size()) - 2); ++k) {
    const double d = g[k + 1] - g[k - 1];
    if (d > best_d) {
      best_d = d;
      best = k;
    }
  }
  if (best < 2 || best > static_cast<int>(g.size()) - 3) return best;
  const double dm = g[best] - g[best - 2], dp = g[best + 2] - g[best];
  const double den = dm - 2.0 * best_d + dp;
  return best + (den < 0.0 ? std::clamp(0.5 * (dm - dp) / den, -0.5, 0.5) : 0.0);
}

/// The runway frame of a hypothesis: the axis from the near line's middle to
/// the edges' vanishing point, and the scan lines parallel to the near line.
struct Frame {
  Vector2d vp, mid, axis, across;  // across: unit, from the left edge to the right
  double d_near = 0.0;             // |vp - mid|
  double width = 0.0;              // near-line width
  bool valid = false;

  Frame(const ImageLine& left, const ImageLine& right, const ImageLine& near_line) {
    const auto v = intersect(left, right);
    const auto nl = intersect(left, near_line), nr = intersect(right, near_line);
    if (!v || !nl || !nr) return;
    vp = *v;
    mid = 0.5 * (*nl + *nr);
    width = (*nr - *nl).norm();
    d_near = (vp - mid).norm();
    if (!(width > 1.0) || !(d_near > 1.0)) return;
    axis = (vp - mid) / d_near;
    across = (*nr - *nl) / width;
    valid = true;
  }
  /// The scan line tau px up the axis: its crossings with both edges.
  bool scan(const ImageLine& left, const ImageLine& right, double tau, Vector2d* pl, Vector2d* pr) const {
    const Vector2d c = mid + tau * axis;
    const auto a = cross(left, c, across), b = cross(right, c, across);
    if (!a || !b) return false;
    *pl = *a;
    *pr = *b;
    return (*pr - *pl).dot(across) > 1.0;
  }
};

/// The scan lines every px from tau_from to tau_to (px up the axis, either
/// way) whose both ends are in the image and at least 8 px apart, at most 60
/// of them evenly chosen.
std::vector<double> scanLines(const GreySampler& s, const Frame& f, const ImageLine& left, const ImageLine& right,
                              double tau_from, double tau_to) {
  std::vector<double> taus;
  const double dir = tau_to >= tau_from ? 1.0 : -1.0;
  for (double tau = tau_from; dir * (tau_to - tau) >= 0.0; tau += dir) {
    Vector2d pl, pr;
    if (f.scan(left, right, tau, &pl, &pr) && (pr - pl).norm() >= 8.0 && s.inside(pl) && s.inside(pr))
      taus.push_back(tau);
  }
  if (taus.size() > 60) {
    std::vector<double> kept;
    for (int i = 0; i < 60; ++i) kept.push_back(taus[static_cast<std::size_t>(i * (taus.size() - 1) / 59)]);
    taus = std::move(kept);
  }
  return taus;
}

/// Grey levels from a to b, every 0.25 px (or 400 samples: a stripe of 3 %
/// of the runway's width keeps a dozen), or `samples` of them.
std::vector<double> profile(const GreySampler& s, const Vector2d& a, const Vector2d& b, int samples = 0) {
  const double len = (b - a).norm();
  const int n = std::clamp(samples > 0 ? samples : static_cast<int>(len / 0.25) + 1, 2, 400);
  std::vector<double> g(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) g[static_cast<std::size_t>(k)] = s(a + (b - a) * (static_cast<double>(k) / (n - 1)));
  return g;
}

/// How far outside a hypothesised edge (px) the side stripe is sought on a
/// runway `width` px wide: 2 px, or on the grey level's outline a stripe's width (a
/// 50th of a 45 m runway's: 0.9 m) plus 1.5 px.
double stripeSearchOutside(double width, const MarkingOptions& o) {
  return o.grey ? std::max(2.0, width / 50.0 + 1.5) : 2.0;
}

/// Grey level (8-bit) from which a marking's profile is taken as clipped by
/// the sensor's saturation.
constexpr double kClippedDn = 254.0;

/// Where g, going from index k in direction dir (+1 or -1), first falls
/// under `level` (index, interpolated); NaN when it does not.
double levelCrossing(const std::vector<double>& g, int k, double level, int dir) {
  const int n = static_cast<int>(g.size());
  for (int i = k; i + dir >= 0 && i + dir < n; i += dir)
    if (g[i + dir] < level) return i + dir * (g[i] - level) / std::max(1e-9, g[i] - g[i + dir]);
  return std::nan("");
}

/// The half-level extent (px) of the ridge of g at `peak` (rising from `low`
/// before it; samples `step_px` apart) when it is at most `limit_px`; NaN
/// otherwise.
double narrowRidgeExtent(const std::vector<double>& g, int peak, double low, double limit_px, double step_px) {
  const int n = static_cast<int>(g.size());
  if (peak < 1 || peak + 1 >= n) return std::nan("");
  const int reach = static_cast<int>(std::ceil(limit_px / step_px)) + 1;
  double after = g[static_cast<std::size_t>(peak)];
  for (int i = peak + 1; i < std::min(n, peak + reach + 1); ++i)
    after = std::min(after, g[static_cast<std::size_t>(i)]);
  const double top = g[static_cast<std::size_t>(peak)];
  const double extent =
      (levelCrossing(g, peak, 0.5 * (top + after), 1) - levelCrossing(g, peak, 0.5 * (top + low), -1)) * step_px;
  return std::isfinite(extent) && extent <= limit_px ? extent : std::nan("");
}

/// The side stripe of one edge on one scan line: the outer boundary of the
/// first bright ridge inward from the hypothesised edge point `pe` (inward
/// unit direction `in`), as a distance inward (px); NaN when none. Where the
/// ridge's top is clipped (white paint over-exposed), `*clipped_rise_px`
/// receives the length of its rise from the foot to the clip level (NaN
/// otherwise); where the ridge is a stripe finer than the blur,
/// `*blur_sigma_px` the sigma of its blurred profile (NaN otherwise).
double sideStripeInset(const GreySampler& s, const Vector2d& pe, const Vector2d& in, double width, double pavement,
                       const MarkingOptions& o, double* clipped_rise_px, double* blur_sigma_px) {
  *clipped_rise_px = std::nan("");
  *blur_sigma_px = std::nan("");
  const double outside = stripeSearchOutside(width, o);
  const Vector2d a = pe - outside * in, b = pe + (o.max_shoulder * width + 1.0) * in;
  if (!s.inside(a) || !s.inside(b)) return std::nan("");
  const std::vector<double> g = profile(s, a, b);
  const double step = (b - a).norm() / static_cast<double>(g.size() - 1);
  double low = g[0];
  int low_at = 0;
  for (int k = 1; k < static_cast<int>(g.size()); ++k) {
    if (g[k] < low) {
      low = g[k];
      low_at = k;
    }
    if (g[k] - pavement >= o.contrast_dn && g[k] - low >= o.contrast_dn) {
      int peak = k;
      while (peak + 1 < static_cast<int>(g.size()) && g[peak + 1] >= g[peak]) ++peak;
      const double at = steepestRise(g, low_at, peak);
      if (at < 0.0) return std::nan("");
      // A ridge no wider than a stripe blurred (half-level extent within a
      // 33rd of the width and 2 px, as the averaged side stripes'), of a
      // stripe finer than two sigmas of its blurred profile (the extent /
      // 2.355 of a Gaussian) even at its widest (0.03 of the width: 0.9 m of
      // 30 m, Annex 14, 5.2.7): its steepest rise lies about that sigma
      // outside its centre, its outer boundary half a stripe (at least
      // 0.0075 of the width, 0.9 m of 60 m) outside it, and the rise up to
      // the difference outside the boundary (seed 130 of the randomized worlds,
      // 2 to 3.4 km, stripes 0.3 to 0.5 px wide: edges 0.6 to 0.8 px outward
      // at sigma 0.2 px). Not on the grey level's outline: the edges moved
      // there showed a mean outward offset of -0.15 to 0.47 px on the
      // stored draws (the vegetation index's 0.56 to 1.39), and the term
      // made their NEES per dof 0.15 to 0.5.
      if (!o.grey && g[peak] < kClippedDn) {
        const double extent = narrowRidgeExtent(g, peak, low, width / 33.0 + 2.0, step);
        const double sigma = extent / 2.355;
        if (std::isfinite(extent) && 0.03 * width < 2.0 * sigma) *blur_sigma_px = sigma;
      }
      if (g[peak] >= kClippedDn) {
        // From the ramp's foot (a tenth of the way up) to the clip.
        int top = low_at;
        while (top < peak && g[top] < kClippedDn) ++top;
        int foot = top;
        while (foot > low_at && g[foot - 1] > low + 0.1 * (kClippedDn - low)) --foot;
        *clipped_rise_px = (top - foot) * step;
      }
      return at * step - outside;
    }
  }
  return std::nan("");
}

/// The strongest step in the grey level inside an edge on one scan line,
/// between 1.5 px and max_shoulder of the width in: the distance (px) at which
/// the medians of the windows either side (0.03 of the width, 1.5 px at least:
/// a side stripe narrower than half a window leaves them) differ the most, and
/// that difference (inner minus outer, DN); NaN where the profile has no room
/// for two windows.
std::pair<double, double> innerStep(const GreySampler& s, const Vector2d& pe, const Vector2d& in, double width,
                                    const MarkingOptions& o) {
  const double from = 1.5, to = o.max_shoulder * width, half = std::max(1.5, 0.03 * width);
  if (!(to - from >= 2.0 * half + 1.0)) return {std::nan(""), 0.0};
  const Vector2d a = pe + from * in, b = pe + to * in;
  if (!s.inside(a) || !s.inside(b)) return {std::nan(""), 0.0};
  // Sampled every half pixel, 120 samples at most: the step is sought to a
  // fraction of the window, not to the side stripe's precision.
  const std::vector<double> g = profile(s, a, b, std::min(120, static_cast<int>((to - from) / 0.5) + 1));
  const double step = (b - a).norm() / static_cast<double>(g.size() - 1);
  const int m = std::max(1, static_cast<int>(std::lround(half / step)));
  double best = 0.0, at = std::nan("");
  for (int k = m; k + m < static_cast<int>(g.size()); ++k) {
    const double outer = percentile(std::vector<double>(g.begin() + (k - m), g.begin() + k), 0.5);
    const double inner = percentile(std::vector<double>(g.begin() + (k + 1), g.begin() + (k + 1 + m)), 0.5);
    if (std::abs(inner - outer) > std::abs(best)) {
      best = inner - outer;
      at = from + k * step;
    }
  }
  return {at, best};
}

/// Robust total-least-squares line through points (two rejection passes).
std::optional<ImageLine> robustLine(std::vector<Vector2d> pts) {
  if (pts.size() < 4) return std::nullopt;
  ImageLine line = fitLine(pts, std::vector<double>(pts.size(), 1.0), 0.05);
  for (int pass = 0; pass < 2; ++pass) {
    const double limit = std::max(3.0 * line.rms_px, 0.5);
    std::vector<Vector2d> keep;
    for (const auto& p : pts)
      if (std::abs(line.distance(p)) <= limit) keep.push_back(p);
    if (keep.size() < 4) return std::nullopt;
    if (keep.size() == pts.size()) break;
    pts = std::move(keep);
    line = fitLine(pts, std::vector<double>(pts.size(), 1.0), 0.05);
  }
  // The inliers' extent along the line, which the line model error grows
  // away from (ImageLine::modelVariance).
  double t_min = 0.0, t_max = 0.0;
  for (const auto& p : pts) {
    t_min = std::min(t_min, line.direction.dot(p - line.centroid));
    t_max = std::max(t_max, line.direction.dot(p - line.centroid));
  }
  line.span_px = t_max - t_min;
  return line;
}

/// Bright runs on a scan line between the edges (lateral fractions 0.04 to
/// 0.96): their centres and widths in px from the left end.
struct Runs {
  std::vector<double> centre, width;
  double scanned = 0.0;
};

Runs brightRuns(const GreySampler& s, const Vector2d& pl, const Vector2d& pr, double contrast_dn) {
  Runs r;
  const Vector2d a = pl + 0.04 * (pr - pl), b = pl + 0.96 * (pr - pl);
  if (!s.inside(a) || !s.inside(b)) return r;
  const std::vector<double> g = profile(s, a, b);
  const double step = (b - a).norm() / static_cast<double>(g.size() - 1);
  r.scanned = (b - a).norm();
  // Both percentiles from one sorted copy (as percentile() takes them).
  std::vector<double> sorted(g);
  std::sort(sorted.begin(), sorted.end());
  auto quantile = [&](double q) {
    return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))];
  };
  const double pave = quantile(0.3);
  const double thr = pave + std::max(contrast_dn, 0.5 * (quantile(0.97) - pave));
  int start = -1;
  for (int k = 0; k <= static_cast<int>(g.size()); ++k) {
    const bool bright = k < static_cast<int>(g.size()) && g[k] > thr;
    if (bright && start < 0) start = k;
    if (!bright && start >= 0) {
      r.centre.push_back(0.5 * (start + k - 1) * step);
      r.width.push_back((k - start) * step);
      start = -1;
    }
  }
  return r;
}

/// Whether runs look like threshold stripes: 4 to 20 of similar width,
/// evenly spaced (one double space, the centre's, allowed) and spread over
/// most of the width.
bool stripeLike(const Runs& r) {
  const std::size_t n = r.centre.size();
  if (n < 4 || n > 20) return false;
  const auto [wmin, wmax] = std::minmax_element(r.width.begin(), r.width.end());
  if (*wmin < 0.5 || *wmax > 3.0 * *wmin + 0.5) return false;
  std::vector<double> gaps;
  for (std::size_t i = 1; i < n; ++i) gaps.push_back(r.centre[i] - r.centre[i - 1]);
  const double g = percentile(gaps, 0.5);
  int wide = 0;
  for (double x : gaps) {
    if (x >= 0.6 * g && x <= 1.6 * g) continue;
    if (x > 1.6 * g && x <= 3.2 * g && ++wide <= 1) continue;
    return false;
  }
  double bright = 0.0;
  for (double w : r.width) bright += w;
  if (bright < 0.15 * r.scanned || bright > 0.75 * r.scanned) return false;
  return r.centre.back() - r.centre.front() >= 0.6 * r.scanned;
}

/// The threshold stripes on the scan lines parallel to the near line, from
/// 2 px below it up to 70 % of the way to the vanishing point (a blast pad or
/// a displaced threshold up to 2.3 times as long as the range to the near line): the band's ends, the threshold by the cross-ratio,
/// its offset from the near line (ev's stripe fields) and the threshold line
/// itself. False when the runway is too narrow or no band is found.
bool thresholdStripes(const GreySampler& s, const ImageLine& left, const ImageLine& right,
                      const ImageLine& near_line, double tau_limit, const MarkingOptions& o, MarkingEvidence& ev,
                      ImageLine* threshold_line) {
  const Frame f(left, right, near_line);
  if (!f.valid || f.width < o.stripes_min_width_px) return false;
  ev.stripes_searched = true;
  ev.stripes_found = false;
  const double tau_max = std::min(tau_limit, f.d_near * 0.7);
  // The band spans some 0.1 to 0.3 near widths up the axis from 0.5 km in;
  // a 160th of the width keeps three scan lines in the shortest.
  const double dtau = std::max(0.5, f.width / 160.0);
  // The first band of at least three consecutive stripe-like scan lines.
  double tau_a = std::nan(""), tau_b = std::nan("");
  int run = 0;
  for (double tau = -2.0; tau <= tau_max; tau += dtau) {
    Vector2d pl, pr;
    const bool stripes = f.scan(left, right, tau, &pl, &pr) && stripeLike(brightRuns(s, pl, pr, o.contrast_dn));
    if (stripes) {
      if (run == 0) tau_a = tau;
      tau_b = tau;
      ++run;
    } else if (run >= 3) {
      break;
    } else {
      run = 0;
    }
  }
  if (run < 3) return false;
  // The stripes' lateral fractions (on every scan line the same: each is on
  // a line through the vanishing point), from the band's middle scan line;
  // a run still bright just below the band (a side stripe, paint along the
  // runway) is not a threshold stripe.
  std::vector<double> on_fraction;
  {
    Vector2d pl = Vector2d::Zero(), pr = Vector2d::Zero(), ql = Vector2d::Zero(), qr = Vector2d::Zero();
    f.scan(left, right, 0.5 * (tau_a + tau_b), &pl, &pr);
    const Runs middle = brightRuns(s, pl, pr, o.contrast_dn);
    const double probe = tau_a - 0.15 * (tau_b - tau_a) - 0.5;
    if (!f.scan(left, right, probe, &ql, &qr)) return false;
    std::vector<double> a(middle.centre.size());
    for (std::size_t i = 0; i < a.size(); ++i) a[i] = 0.04 + 0.92 * middle.centre[i] / middle.scanned;
    auto probe_at = [&](double fraction) { return s(ql + fraction * (qr - ql)); };
    for (std::size_t i = 0; i < a.size(); ++i) {
      // Against the probe line's own level in the gaps beside the run.
      double gap = 0.0;
      int gaps = 0;
      if (i > 0) gap += probe_at(0.5 * (a[i - 1] + a[i])), ++gaps;
      if (i + 1 < a.size()) gap += probe_at(0.5 * (a[i] + a[i + 1])), ++gaps;
      if (gaps == 0 || probe_at(a[i]) - gap / gaps < o.contrast_dn) on_fraction.push_back(a[i]);
    }
  }
  if (on_fraction.size() < 4) return false;
  ev.stripe_count = static_cast<int>(on_fraction.size());
  ev.stripes_extent[0] = *std::min_element(on_fraction.begin(), on_fraction.end());
  ev.stripes_extent[1] = *std::max_element(on_fraction.begin(), on_fraction.end());
  ev.stripes_centre_fraction = 0.5 * (ev.stripes_extent[0] + ev.stripes_extent[1]);
  // The threshold at lateral fractions [from, to) of the stripes: their mean
  // brightness above that of the gaps between them crosses half its value
  // at the band's ends (sub-pixel); the cross-ratio of the ends and the
  // vanishing point gives the threshold (tau), with its sigma.
  struct Crossing {
    double tau6, tau36, tau0, sigma, fraction;
  };
  auto locate = [&](std::size_t from, std::size_t to) -> std::optional<Crossing> {
    auto energy = [&](double tau) {
      Vector2d pl, pr;
      if (!f.scan(left, right, tau, &pl, &pr)) return 0.0;
      double on = 0.0, off = 0.0;
      for (std::size_t i = from; i < to; ++i) {
        on += s(pl + on_fraction[i] * (pr - pl));
        if (i + 1 < to) off += s(pl + 0.5 * (on_fraction[i] + on_fraction[i + 1]) * (pr - pl));
      }
      return on / static_cast<double>(to - from) - off / static_cast<double>(to - from - 1);
    };
    const double mid_tau = 0.5 * (tau_a + tau_b);
    const double e_mid = energy(mid_tau);
    if (!(e_mid > o.contrast_dn)) return std::nullopt;
    const double walk = std::max(3.0, tau_b - tau_a);
    auto halfCrossing = [&](double dir) {
      double prev_t = mid_tau, prev_e = e_mid;
      for (double t = mid_tau + 0.1 * dir; std::abs(t - mid_tau) <= walk; t += 0.1 * dir) {
        const double e = energy(t);
        if (e < 0.5 * e_mid) return prev_t + (t - prev_t) * (prev_e - 0.5 * e_mid) / std::max(1e-9, prev_e - e);
        prev_t = t;
        prev_e = e;
      }
      return std::nan("");
    };
    Crossing c;
    c.tau6 = halfCrossing(-1.0);
    c.tau36 = halfCrossing(1.0);
    if (!std::isfinite(c.tau6) || !std::isfinite(c.tau36) || !(c.tau36 - c.tau6 > 1.0)) return std::nullopt;
    // Cross-ratio: d(s) = C / (A + s) from the vanishing point; s = 6 m and
    // 36 m at the band's ends give C and A, and the threshold d(0) = C / A.
    auto threshold = [&](double t6, double t36) {
      const double d6 = f.d_near - t6, d36 = f.d_near - t36;
      const double cc = 30.0 / (1.0 / d36 - 1.0 / d6);
      const double aa = cc / d6 - 6.0;
      return aa > 0.0 ? f.d_near - cc / aa : std::nan("");
    };
    c.tau0 = threshold(c.tau6, c.tau36);
    if (!std::isfinite(c.tau0)) return std::nullopt;
    // Each band end located to about 0.2 px (a half-level crossing of a
    // blurred step, walked in 0.1 px and interpolated), more stripes better.
    const double end_sigma = 0.2 * std::sqrt(6.0 / static_cast<double>(to - from));
    const double h = 0.05;
    const double g6 = (threshold(c.tau6 + h, c.tau36) - c.tau0) / h;
    const double g36 = (threshold(c.tau6, c.tau36 + h) - c.tau0) / h;
    c.sigma = end_sigma * std::hypot(g6, g36);
    c.fraction = 0.0;
    for (std::size_t i = from; i < to; ++i) c.fraction += on_fraction[i] / static_cast<double>(to - from);
    return c;
  };
  const std::size_t n = on_fraction.size(), half = n / 2;
  const auto all = locate(0, n), l = locate(0, half), r = locate(n - half, n);
  if (!all || !l || !r) return false;
  ev.stripes_found = true;
  ev.stripes_start_px = all->tau6;
  ev.stripes_end_px = all->tau36;
  ev.threshold_shift_px = all->tau0;
  ev.threshold_sigma_px = all->sigma;
  // The threshold line: parallel to the near line (transverse lines a few
  // tens of metres apart are parallel in the image to a few 1e-4 rad on
  // approach: their vanishing point is off the image by the cotangent of the
  // yaw) through the stripes' threshold at the axis, unless the two halves'
  // thresholds disagree beyond their errors: then through both.
  ImageLine line = near_line;
  line.centroid = f.mid + all->tau0 * f.axis;
  const double cos_n = std::abs(near_line.normal().dot(f.axis));
  line.var_offset_px2 = std::pow(all->sigma * cos_n, 2);
  if (std::abs(l->tau0 - r->tau0) > 3.0 * std::hypot(l->sigma, r->sigma)) {
    Vector2d pl, pr, ql, qr;
    if (!f.scan(left, right, l->tau0, &pl, &pr) || !f.scan(left, right, r->tau0, &ql, &qr)) return false;
    const Vector2d a = pl + l->fraction * (pr - pl), b = ql + r->fraction * (qr - ql);
    const double length = (b - a).norm();
    if (!(length > 2.0)) return false;
    line.centroid = 0.5 * (a + b);
    line.direction = (b - a) / length;
    const double var_l = std::pow(l->sigma * cos_n, 2), var_r = std::pow(r->sigma * cos_n, 2);
    line.var_offset_px2 = 0.25 * (var_l + var_r);
    line.var_theta_rad2 = (var_l + var_r) / (length * length);
    ev.stripes_rotated = true;
  }
  *threshold_line = line;
  return true;
}

/// Moves the near line onto the threshold line the stripes give when the two
/// disagree, at the runway's axis, by more than their uncertainties allow.
bool moveToStripes(const ImageLine& left, const ImageLine& right, ImageLine& near_line, const ImageLine& stripes,
                   const MarkingEvidence& ev) {
  const Frame f(left, right, near_line);
  if (!f.valid || !ev.stripes_found) return false;
  const double cos_n = std::abs(near_line.normal().dot(f.axis));
  const double near_sigma = std::sqrt(near_line.perpendicularVariance(f.mid)) / std::max(0.05, cos_n);
  const double tolerance = 3.0 * std::hypot(ev.threshold_sigma_px, near_sigma) + 0.5;
  if (!(std::abs(ev.threshold_shift_px) > tolerance)) return false;
  near_line = stripes;
  return true;
}

/// Where an edge's side stripe begins, from the scan lines tried in order up
/// the axis: tau, and the index of the stripe point found there (-1: no
/// bright ridge at all, -2: a ridge off the stripe's line, other paint, which
/// says nothing either way). The start is the first line of a run in which
/// the stripe is found on at least 4 lines of 5 and on 70 % of the next 15,
/// after at least 4 lines with no ridge and under a fifth of the lines that
/// tell with a stripe. tau half-way between that line and the one before,
/// sigma half their spacing; std::nullopt where the stripes do not say.
struct StripesStart {
  double tau = 0.0, sigma = 0.0;
};
std::optional<StripesStart> stripesStart(const std::vector<std::pair<double, int>>& tried) {
  const std::size_t n = tried.size();
  auto found = [&](std::size_t i) { return tried[i].second >= 0; };
  for (std::size_t i = 0; i + 5 <= n; ++i) {
    int in_window = 0;
    for (std::size_t k = i; k < i + 5; ++k) in_window += found(k);
    if (in_window < 4) continue;
    std::size_t j = i;
    while (!found(j)) ++j;
    int before_found = 0, before_empty = 0;
    for (std::size_t k = 0; k < j; ++k) {
      before_found += found(k);
      before_empty += tried[k].second == -1;
    }
    if (before_empty < 4 || 5 * before_found >= before_found + before_empty) return std::nullopt;
    const std::size_t end = std::min(n, j + 15);
    int after = 0;
    for (std::size_t k = j; k < end; ++k) after += found(k);
    if (end - j < 8 || 10 * after < 7 * static_cast<int>(end - j)) return std::nullopt;
    return StripesStart{0.5 * (tried[j - 1].first + tried[j].first), 0.5 * (tried[j].first - tried[j - 1].first)};
  }
  return std::nullopt;
}

/// Smallest inset (px, across the edge) of the side stripe that moves an edge.
constexpr double kMinInsetPx = 0.3;
/// Smallest gap (px up the axis) between the near line and the side stripes'
/// start that moves the near line, and the start's own uncertainty there.
constexpr double kMinSidesGapPx = 4.0;
constexpr double kSidesBeginSigmaPx = 0.7;

/// The side stripes on scan lines parallel to `reference` at tau in
/// [tau_from, tau_to] (px up the axis from it); edges moved onto them where
/// they lie inside by more than the lines' uncertainties allow.
void sideStripes(const GreySampler& s, ImageLine& left, ImageLine& right, const ImageLine& reference,
                 double tau_from, double tau_to, const MarkingOptions& o, MarkingEvidence& ev) {
  const Frame f(left, right, reference);
  if (!f.valid) return;
  const double dir = tau_to >= tau_from ? 1.0 : -1.0;
  const std::vector<double> taus = scanLines(s, f, left, right, tau_from, tau_to);
  std::vector<Vector2d> pts[2];
  std::vector<double> inset_fraction[2], clipped_rise[2], blur_sigma[2];
  // Per edge, the inner steps strong enough (half a marking's contrast):
  // their distance in as a fraction of the width, and their sign.
  std::vector<double> step_fraction[2], step_sign[2];
  int step_tried[2] = {0, 0};
  // Per edge, every scan line tried: its tau and, if a stripe was found, the
  // index of its point (-1 otherwise; -2 once the point is found off the
  // stripe's line).
  std::vector<std::pair<double, int>> tried[2];
  Vector2d inward[2] = {left.normal(), right.normal()};
  if (inward[0].dot(f.across) < 0.0) inward[0] = -inward[0];
  if (inward[1].dot(f.across) > 0.0) inward[1] = -inward[1];
  for (const double tau : taus) {
    Vector2d pl = Vector2d::Zero(), pr = Vector2d::Zero();
    f.scan(left, right, tau, &pl, &pr);
    const double w = (pr - pl).norm();
    const double pavement = percentile(profile(s, pl + 0.05 * (pr - pl), pl + 0.95 * (pr - pl)), 0.3);
    for (int e = 0; e < 2; ++e) {
      const Vector2d& pe = e == 0 ? pl : pr;
      // Across the edge, inwards (an edge seen from the runway is nearly
      // along the scan lines); w_n: the runway's width in that direction.
      const Vector2d in = inward[e];
      const double w_n = w * std::abs(in.dot(f.across));
      // Only scan lines whose profile is in the image count as tried.
      if (w_n < std::max(4.0, o.sides_min_width_px) || !s.inside(pe - stripeSearchOutside(w_n, o) * in) ||
          !s.inside(pe + (o.max_shoulder * w_n + 1.0) * in))
        continue;
      ++ev.edge_scans[e];
      const auto [step_at, step_dn] = innerStep(s, pe, in, w_n, o);
      step_tried[e] += std::isfinite(step_at);
      if (std::isfinite(step_at) && std::abs(step_dn) >= 0.5 * o.contrast_dn) {
        step_fraction[e].push_back(step_at / w_n);
        step_sign[e].push_back(step_dn > 0.0 ? 1.0 : -1.0);
      }
      double rise = 0.0, sigma = 0.0;
      const double inset = sideStripeInset(s, pe, in, w_n, pavement, o, &rise, &sigma);
      tried[e].emplace_back(tau, std::isfinite(inset) ? static_cast<int>(pts[e].size()) : -1);
      if (!std::isfinite(inset)) continue;
      ++ev.edge_found[e];
      pts[e].push_back(pe + inset * in);
      inset_fraction[e].push_back(inset / w_n);
      clipped_rise[e].push_back(rise);
      blur_sigma[e].push_back(sigma);
    }
  }
  for (int e = 0; e < 2; ++e) {
    // One sign, one fraction of the width (both lines run to the vanishing
    // point) within three robust deviations, on a quarter of at least 12
    // scan lines wide enough to tell (as the side stripes: haze and
    // resolution take the far ones).
    const int needed = std::max(6, step_tried[e] / 4);
    if (step_tried[e] < 12 || static_cast<int>(step_fraction[e].size()) < needed) continue;
    const double sign = percentile(step_sign[e], 0.5) >= 0.0 ? 1.0 : -1.0;
    std::vector<double> same;
    for (std::size_t i = 0; i < step_fraction[e].size(); ++i)
      if (step_sign[e][i] == sign) same.push_back(step_fraction[e][i]);
    const RobustSpread spread = robustSpread(same);
    const auto consistent = std::count_if(spread.deviation.begin(), spread.deviation.end(),
                                          [&](double d) { return d <= spread.limit; });
    if (consistent < needed) continue;
    ev.inner_step[e] = true;
    ev.inner_step_px[e] = spread.median * f.width * std::abs(inward[e].dot(f.across));
  }
  std::optional<StripesStart> start[2];
  for (int e = 0; e < 2; ++e) {
    ImageLine& edge = e == 0 ? left : right;
    // A quarter of the scan lines at least: those over a blast pad or
    // past the side stripes' resolution find none.
    if (ev.edge_found[e] < std::max(6, ev.edge_scans[e] / 4)) continue;
    // A shoulder's inset is the same fraction of the width on every scan
    // line (both lines run to the vanishing point): points far from the
    // median fraction are other paint (a blast pad's chevrons, a taxiway's
    // lines) and do not enter the fit.
    const RobustSpread spread = robustSpread(inset_fraction[e]);
    const double median = spread.median, limit = spread.limit;
    const std::vector<double>& deviation = spread.deviation;
    std::vector<Vector2d> kept;
    std::vector<double> kept_rise, kept_sigma;
    for (std::size_t i = 0; i < pts[e].size(); ++i)
      if (deviation[i] <= limit) {
        kept.push_back(pts[e][i]);
        if (std::isfinite(clipped_rise[e][i])) kept_rise.push_back(clipped_rise[e][i]);
        if (std::isfinite(blur_sigma[e][i])) kept_sigma.push_back(blur_sigma[e][i]);
      }
    if (static_cast<int>(kept.size()) < std::max(6, ev.edge_scans[e] / 4)) continue;
    for (auto& [tau, index] : tried[e])
      if (index >= 0 && !(deviation[static_cast<std::size_t>(index)] <= limit)) index = -2;
    start[e] = stripesStart(tried[e]);
    if (dir > 0.0 && tried[e].size() >= 5 && tried[e].front().first <= tau_from + 2.0) {
      int first = 0;
      for (std::size_t k = 0; k < 5; ++k) first += tried[e][k].second >= 0;
      ev.sides_from_near[e] = first >= 4;
    }
    ev.edge_inset_px[e] = median * f.width * std::abs(inward[e].dot(f.across));
    const auto fitted = robustLine(std::move(kept));
    if (!fitted) continue;
    // Compare where the corner is: the marking line's inset against both
    // lines' uncertainties there.
    const auto old_corner = intersect(edge, reference), new_corner = intersect(*fitted, reference);
    if (!old_corner || !new_corner) continue;
    const double inset = (*new_corner - *old_corner).dot(inward[e]);
    const double sigma =
        std::sqrt(edge.perpendicularVariance(*old_corner) + fitted->perpendicularVariance(*new_corner));
    // The floor: on an unshouldered runway the stripe's outer boundary lies
    // within about half a pixel outside the pavement's outline (measured on
    // the LFBO frames: -0.2 to -0.7 px on approach, 0 on the runway).
    const bool moves_in = inset > std::max(kMinInsetPx, 3.0 * sigma) && ev.edge_inset_px[e] > kMinInsetPx;
    const bool moves_out =
        o.grey && inset < -std::max(kMinInsetPx, 3.0 * sigma) && ev.edge_inset_px[e] < -kMinInsetPx;
    if (moves_in || moves_out) {
      ImageLine moved = *fitted;
      if (moved.direction.dot(edge.direction) < 0.0) moved.direction = -moved.direction;
      // Over-exposed paint clipped at the sensor's top: the blurred stripe
      // reads wider than it is, its outer boundary (the steepest rise of
      // the clipped profile) moved outwards by up to about half its rise
      // from the foot to the clip level (seed 206 of the randomized worlds,
      // +0.73 EV, 228 m: 1.0 to 1.2 px outward, a rise of 2 to 3 px): the
      // bound, where most of the stripe's points are clipped.
      ev.edge_clip_bias_px[e] = 2 * kept_rise.size() >= kept.size() ? 0.5 * percentile(kept_rise, 0.5) : 0.0;
      // And the blur of the stripe, where finer than it on a quarter of them.
      ev.edge_blur_sigma_px[e] = 4 * kept_sigma.size() >= kept.size() ? percentile(kept_sigma, 0.5) : 0.0;
      edge = moved;
      ev.edge_moved[e] = true;
    }
  }
  if (dir > 0.0 && start[0] && start[1]) {
    for (int e = 0; e < 2; ++e) {
      ev.sides_begin_px[e] = start[e]->tau;
      ev.sides_begin_sigma_px[e] = start[e]->sigma;
    }
  }
}

/// When both edges' side stripes begin above the near line, at the same
/// place within their uncertainties, by more than 4 px, the pavement's start
/// may not be the runway's: a stopway or a blast pad carries no side stripes
/// (Annex 14, 5.2.7: they run between the thresholds). Nothing else there
/// says where the threshold is when the threshold stripes are not resolved,
/// and the stripes' start is only a bound: painting and resolution differ
/// (in FlightGear's PHNL 08L they are first found 60 to 170 m past the
/// threshold), and the threshold is at or below the first stripe and at or
/// above the pavement's start. The near line is moved to the middle of that interval with the
/// standard deviation of a uniform distribution over it, so that a corner
/// anywhere in it is covered (at most sqrt(3) sigmas off).
bool moveToSideStripesStart(const ImageLine& left, const ImageLine& right, ImageLine& near_line,
                            MarkingEvidence& ev) {
  const double tl = ev.sides_begin_px[0], tr = ev.sides_begin_px[1];
  const double sl = ev.sides_begin_sigma_px[0], sr = ev.sides_begin_sigma_px[1];
  if (!std::isfinite(tl) || !std::isfinite(tr)) return false;
  const double tau = 0.5 * (tl + tr);
  if (!(std::min(tl, tr) > std::max(kMinSidesGapPx, 3.0 * std::max(sl, sr)))) return false;
  if (std::abs(tl - tr) > 3.0 * std::hypot(sl, sr) + 1.0 + 0.15 * tau) return false;
  const Frame f(left, right, near_line);
  if (!f.valid) return false;
  // The interval's spread, the scan lines' spacing and the stripe's start
  // itself, resolved to about a pixel along the axis.
  const double sigma = std::hypot(tau / std::sqrt(12.0), 0.5 * std::hypot(sl, sr), kSidesBeginSigmaPx);
  const double cos_n = std::abs(near_line.normal().dot(f.axis));
  near_line.centroid = f.mid + 0.5 * tau * f.axis;
  // Replaced, not added to: the moved line's offset is the interval's middle,
  // not the pavement fit's (whose own offset error, a fraction of a pixel, is
  // inside the interval's spread); its direction and that variance stay.
  near_line.var_offset_px2 = std::pow(sigma * cos_n, 2);
  ev.near_moved_to_sides = true;
  ev.near_moved = true;
  return true;
}


/// The first ridge of g met going up from index `from` to `to`: a local
/// maximum that clears the lowest sample within `reach` before it by
/// `before_contrast` and after it by `after_contrast`; its sub-sample index
/// (parabolic), the two minima, and the half-level crossings either side
/// (indices, interpolated). at < 0: none.
struct Ridge {
  double at = -1.0, before_min = 0.0, after_min = 0.0, lo = 0.0, hi = 0.0;
};
Ridge firstRidge(const std::vector<double>& g, int from, int to, int reach, double before_contrast,
                 double after_contrast) {
  Ridge r;
  const int n = static_cast<int>(g.size());
  for (int k = std::max(from, 1); k <= std::min(to, n - 2); ++k) {
    if (!(g[k] >= g[k - 1] && g[k] > g[k + 1])) continue;
    const double before = *std::min_element(g.begin() + std::max(0, k - reach), g.begin() + k + 1);
    const double after = *std::min_element(g.begin() + k, g.begin() + std::min(n, k + reach + 1));
    if (g[k] - before < before_contrast || g[k] - after < after_contrast) continue;
    const double den = g[k - 1] - 2.0 * g[k] + g[k + 1];
    r.at = k + (den < 0.0 ? std::clamp(0.5 * (g[k - 1] - g[k + 1]) / den, -0.5, 0.5) : 0.0);
    r.before_min = before;
    r.after_min = after;
    r.lo = levelCrossing(g, k, 0.5 * (g[k] + before), -1);
    r.hi = levelCrossing(g, k, 0.5 * (g[k] + after), 1);
    return r;
  }
  return r;
}

/// Markings too fine for one scan line, averaged along the runway (step 4 of
/// markings.hpp). From a few kilometres out the side stripes (0.9 m) are a
/// fraction of a pixel wide and the threshold stripes' band (30 m along the
/// axis) a pixel or two deep: blurred, neither clears the contrast on a scan
/// line. Each lies at one place in the runway's projective frame, though: a
/// side stripe at one fraction of the width on every scan line (it and the
/// edges run to one vanishing point), the band at one distance up the axis
/// across the whole width. Averaged there, the noise and texture fall with
/// the number of samples and the marking stands out (seed 116 of the
/// randomized worlds, 2.3 km, a runway 30 px wide: the side stripes 10 to 14
/// DN above the pavement either side, the band 12 DN).
///
/// Side stripes: the mean grey level against the fraction of the width, over
/// the scan lines from the near line to where the runway is 8 px wide, per
/// edge; its first ridge inward within max_shoulder of the width, found in
/// the near and the far half of the scan lines alike (a stripe along the
/// runway, not a patch), at insets alike on both edges within a tenth of the
/// width (shoulders are paved alike, Annex 14, 3.2). The runway's edge: the
/// stripe's outer boundary, or where the ridge is wider than a stripe
/// blurred (a lighter strip's inner side, perhaps), anywhere over its
/// half-level extent.
/// Threshold band: the mean grey level over the middle 60 % of the width
/// against the distance up the axis; its first ridge above the near line,
/// brighter than the pavement beyond it over both outer quarters and the
/// middle fifth of the width. The band's ends (6 m and 36 m past the
/// threshold) are not resolved, and a lighter blast pad is a ridge too: the
/// threshold is taken anywhere over the ridge's half-level extent and a
/// fifth of it below, the middle with a uniform spread.
/// Both found: the runway is confirmed (MarkingEvidence::averaged), the edges
/// moved onto the stripes and the near line onto the threshold, with the
/// spreads above as their variances.
bool averagedMarkings(const GreySampler& s, ImageLine& left, ImageLine& right, ImageLine& near_line, double tau_top,
                      const MarkingOptions& o, MarkingEvidence& ev) {
  const Frame f(left, right, near_line);
  if (!f.valid || f.width < 8.0) return false;
  const double contrast = 0.25 * o.contrast_dn;
  Vector2d nl = Vector2d::Zero(), nr = Vector2d::Zero();
  if (!f.scan(left, right, 0.0, &nl, &nr)) return false;
  // The side stripes' scan lines, from 1 px above the near line.
  const std::vector<double> taus = scanLines(s, f, left, right, 1.0, tau_top);
  if (taus.size() < 8) return false;
  // Fractions from 0.1 of the width outside an edge to max_shoulder + 0.05
  // inside, every 0.25 px at the near line; index 0 outermost.
  const double df = 0.25 / f.width, out_f = 0.1, in_f = o.max_shoulder + 0.05;
  const int samples = static_cast<int>((out_f + in_f) / df) + 1;
  const int edge_index = static_cast<int>(std::lround(out_f / df));
  // Per edge, the ridge's peak and half-level extent (fractions from the
  // edge inward).
  double ridge_at[2] = {0.0, 0.0}, ridge_lo[2] = {0.0, 0.0}, ridge_hi[2] = {0.0, 0.0};
  for (int e = 0; e < 2; ++e) {
    std::vector<double> half_sum[2] = {std::vector<double>(samples, 0.0), std::vector<double>(samples, 0.0)};
    int half_lines[2] = {0, 0};
    for (std::size_t i = 0; i < taus.size(); ++i) {
      Vector2d pl, pr;
      if (!f.scan(left, right, taus[i], &pl, &pr)) continue;
      // Fraction x of the width measured from edge e inward.
      auto at = [&](double x) -> Vector2d { return e == 0 ? Vector2d(pl + x * (pr - pl)) : Vector2d(pr - x * (pr - pl)); };
      if (!s.inside(at(-out_f)) || !s.inside(at(in_f))) continue;
      const int h = 2 * i < taus.size() ? 0 : 1;
      for (int k = 0; k < samples; ++k) half_sum[h][k] += s(at(-out_f + k * df));
      ++half_lines[h];
    }
    if (half_lines[0] < 4 || half_lines[1] < 4) return false;
    std::vector<double> whole(samples), half[2] = {std::vector<double>(samples), std::vector<double>(samples)};
    for (int k = 0; k < samples; ++k) {
      for (int h = 0; h < 2; ++h) half[h][k] = half_sum[h][k] / half_lines[h];
      whole[k] = (half_sum[0][k] + half_sum[1][k]) / (half_lines[0] + half_lines[1]);
    }
    // Searched from just outside the edge (a stripe the outline cut into)
    // to max_shoulder inside; a ridge's flanks reach a stripe's width plus
    // 1.5 px either side.
    const int from = std::max(1, edge_index - static_cast<int>(1.5 / 0.25));
    const int to = edge_index + static_cast<int>(o.max_shoulder / df);
    const int reach = static_cast<int>((f.width / 50.0 + 1.5) / 0.25);
    // Brighter than the pavement inside it by the contrast; outside it a
    // shoulder may be nearly as bright (a lighter surface): half of it.
    const Ridge r = firstRidge(whole, from, to, reach, 0.5 * contrast, contrast);
    if (r.at < 0.0 || !std::isfinite(r.lo) || !std::isfinite(r.hi)) return false;
    for (int h = 0; h < 2; ++h) {
      const Ridge rh = firstRidge(half[h], from, to, reach, 0.25 * contrast, 0.5 * contrast);
      if (rh.at < 0.0 || std::abs(rh.at - r.at) * 0.25 > std::max(1.0, 0.02 * f.width)) return false;
    }
    ridge_at[e] = -out_f + r.at * df;
    ridge_lo[e] = -out_f + r.lo * df;
    ridge_hi[e] = -out_f + r.hi * df;
  }
  // Alike within a tenth of the width (one edge may have been moved onto
  // its stripe already, scan line by scan line, and the other not).
  if (std::abs(ridge_lo[0] + ridge_hi[0] - ridge_lo[1] - ridge_hi[1]) > 0.2) return false;

  // The band: mean over fractions 0.2 to 0.8, every 0.1 px up the axis from
  // 2 px below the near line to 70 % of the way to the vanishing point.
  const double dtau = 0.1, tau0 = -2.0, tau_max = std::min(tau_top, 0.7 * f.d_near);
  auto across = [&](double tau, double a, double b, int n) {
    Vector2d pl, pr;
    if (!f.scan(left, right, tau, &pl, &pr) || !s.inside(pl + a * (pr - pl)) || !s.inside(pl + b * (pr - pl)))
      return std::nan("");
    const std::vector<double> g_ab = profile(s, pl + a * (pr - pl), pl + b * (pr - pl), n);
    return std::accumulate(g_ab.begin(), g_ab.end(), 0.0) / static_cast<double>(g_ab.size());
  };
  std::vector<double> g;
  for (double tau = tau0; tau <= tau_max; tau += dtau) {
    const double v = across(tau, 0.2, 0.8, 25);
    if (!std::isfinite(v)) break;
    g.push_back(v);
  }
  const int reach = static_cast<int>(2.0 / dtau);
  // Brighter than the pavement beyond it; before it a blast pad may be
  // nearly as bright (a lighter surface): a local maximum there will do.
  const Ridge band = firstRidge(g, static_cast<int>(-tau0 / dtau), static_cast<int>(g.size()) - 1, reach,
                                0.25 * contrast, contrast);
  if (band.at < 0.0 || !std::isfinite(band.lo) || !std::isfinite(band.hi)) return false;
  const double lo = tau0 + band.lo * dtau, hi = tau0 + band.hi * dtau, width_f = hi - lo;
  const double mid = 0.5 * (lo + hi);
  // Across the whole width: both outer quarters and the middle fifth
  // brighter at the band than a band's width beyond it (three scan lines
  // each). The markings that follow are narrower: the designation in the
  // middle, the touchdown zone's and the aiming point's in pairs off it
  // (Annex 14, 5.2.2, 5.2.5, 5.2.6).
  const double beyond = hi + std::max(1.0, width_f);
  for (const auto& [a, b] : {std::pair{0.05, 0.25}, std::pair{0.4, 0.6}, std::pair{0.75, 0.95}}) {
    double on = 0.0, off = 0.0;
    for (int k = -1; k <= 1; ++k) {
      on += across(mid + 0.2 * k, a, b, 9);
      off += across(beyond + 0.2 * k, a, b, 9);
    }
    if (!(on - off >= 1.5 * contrast)) return false;
  }

  // Confirmed: the edges onto the stripes.
  const auto vp = intersect(left, right);
  if (!vp) return false;
  for (int e = 0; e < 2; ++e) {
    ImageLine& edge = e == 0 ? left : right;
    // A ridge no wider than a stripe blurred (a 33rd of the width and 2 px):
    // the stripe's outer boundary half a stripe (0.0075 to 0.015 of the
    // width) outside its peak, to 0.15 px. A wider one may be a strip of
    // lighter paving (its inner side the runway's edge), which the average
    // cannot tell from a stripe: anywhere over its half-level extent, the
    // middle with the extent's uniform spread, and 0.1 px for the crossings.
    const double extent_px = (ridge_hi[e] - ridge_lo[e]) * f.width;
    const bool narrow = extent_px <= f.width / 33.0 + 2.0;
    const double x = narrow ? ridge_at[e] - 0.01125 : 0.5 * (ridge_lo[e] + ridge_hi[e]);
    const Vector2d p = e == 0 ? Vector2d(nl + x * (nr - nl)) : Vector2d(nr - x * (nr - nl));
    ImageLine moved;
    moved.centroid = p;
    moved.direction = (*vp - p).normalized();
    if (moved.direction.dot(edge.direction) < 0.0) moved.direction = -moved.direction;
    // The direction from the vanishing point, which the outline's edges
    // give (a shoulder's edges meet there too).
    const double sigma_p = narrow ? std::hypot(0.15, 0.0075 * f.width / std::sqrt(12.0))
                                  : std::hypot(0.1, extent_px / std::sqrt(12.0));
    const double cos_e = std::abs(moved.normal().dot(f.across));
    moved.var_offset_px2 = std::pow(sigma_p * cos_e, 2);
    const double dist = (*vp - p).norm();
    moved.var_theta_rad2 = (edge.perpendicularVariance(*vp) + sigma_p * sigma_p) / (dist * dist);
    moved.points = static_cast<int>(taus.size());
    moved.span_px = dist;
    moved.rms_px = edge.rms_px;
    const double inset = x * f.width * cos_e;
    // From the hypothesised edge: an edge moved scan line by scan line
    // already adds that inset.
    ev.edge_inset_px[e] = (ev.edge_moved[e] && std::isfinite(ev.edge_inset_px[e]) ? ev.edge_inset_px[e] : 0.0) + inset;
    // The stripe, not the outline, is the runway's edge (the grey level's
    // outline may be a shoulder's): moved wherever it is found.
    edge = moved;
    ev.edge_moved[e] = true;
  }
  // And the near line onto the threshold (up the axis the band was found on).
  // The ridge's half-level depth F is no shallower than the band's (blur
  // deepens it): the band alone puts the threshold, 6 m below the band's
  // start, up to 0.2 F below the ridge's extent. A blast pad of a lighter
  // surface is a ridge too, alone or merged with the band above it, and
  // puts the threshold at its top: the threshold is taken anywhere from
  // 0.2 F below the extent to its top, the middle with that uniform spread
  // (the band alone, resolved, puts it at the low end: 0.6 F, 1.7 sigma,
  // below the middle).
  const double shift = mid - 0.1 * width_f;
  const double sigma = std::hypot(1.2 * width_f / std::sqrt(12.0), 0.1);
  const double cos_n = std::abs(near_line.normal().dot(f.axis));
  near_line.centroid = f.mid + shift * f.axis;
  near_line.var_offset_px2 = std::pow(sigma * cos_n, 2);
  ev.averaged = true;
  ev.near_moved = true;
  ev.threshold_shift_px = shift;
  ev.threshold_sigma_px = sigma;
  ev.band_depth_px = width_f;
  return true;
}

}  // namespace

std::string MarkingEvidence::summary() const {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "side stripes %d/%d left, %d/%d right (inset %.2f / %.2f px%s%s); threshold stripes %s%s "
                "(%d, shift %.2f +- %.2f px%s)%s",
                edge_found[0], edge_scans[0], edge_found[1], edge_scans[1], edge_inset_px[0], edge_inset_px[1],
                edge_moved[0] ? ", left moved" : "", edge_moved[1] ? ", right moved" : "",
                stripes_searched ? "" : "not sought, ", stripes_found ? "found" : "not found", stripe_count,
                threshold_shift_px, threshold_sigma_px, near_moved && !near_moved_to_sides ? ", near line moved" : "",
                near_moved_to_sides ? "; side stripes begin above the near line: near line moved half-way" : "");
  std::string out = buf;
  if (stripes_found) {
    char more[64];
    std::snprintf(more, sizeof more, "; threshold stripes over %.3f to %.3f of the width", stripes_extent[0],
                  stripes_extent[1]);
    out += more;
  }
  if (edge_blur_sigma_px[0] > 0.0 || edge_blur_sigma_px[1] > 0.0) {
    char more[96];
    std::snprintf(more, sizeof more, "; side stripes finer than the blur (sigma %.2f / %.2f px)", edge_blur_sigma_px[0],
                  edge_blur_sigma_px[1]);
    out += more;
  }
  if (edge_clip_bias_px[0] > 0.0 || edge_clip_bias_px[1] > 0.0) {
    char more[96];
    std::snprintf(more, sizeof more, "; side stripes clipped by saturation (outward bias up to %.2f / %.2f px)",
                  edge_clip_bias_px[0], edge_clip_bias_px[1]);
    out += more;
  }
  if (inner_step[0] || inner_step[1]) {
    char more[96];
    std::snprintf(more, sizeof more, "; grey step inside the edges %.2f / %.2f px", inner_step[0] ? inner_step_px[0] : std::nan(""),
                  inner_step[1] ? inner_step_px[1] : std::nan(""));
    out += more;
  }
  if (averaged) {
    char more[160];
    std::snprintf(more, sizeof more,
                  "; side stripes and threshold band found averaged along the runway (band %.2f px deep, "
                  "threshold %.2f +- %.2f px up the axis)",
                  band_depth_px, threshold_shift_px, threshold_sigma_px);
    out += more;
  }
  if (near_moved_to_sides) {
    char more[96];
    std::snprintf(more, sizeof more, " (%.1f / %.1f px up the axis)", sides_begin_px[0], sides_begin_px[1]);
    out += more;
  }
  return out;
}

MarkingEvidence verifyMarkings(const cv::Mat& grey, int offset_u, int offset_v, ImageLine& left, ImageLine& right,
                               ImageLine* near_line, const ImageLine* far_line, const MarkingOptions& o) {
  MarkingEvidence ev;
  ev.edge_inset_px[0] = ev.edge_inset_px[1] = std::nan("");
  for (int e = 0; e < 2; ++e) ev.sides_begin_px[e] = ev.sides_begin_sigma_px[e] = ev.inner_step_px[e] = std::nan("");
  if (grey.empty() || grey.type() != CV_32F || (!near_line && !far_line)) return ev;
  const GreySampler s{grey, cv::Point(offset_u, offset_v)};
  if (!near_line) {
    // Past the threshold: the side stripes from the far line down to the
    // image's bottom (the far end's threshold stripes, seen at a grazing
    // angle, are not sought).
    const Frame f(left, right, *far_line);
    if (!f.valid || !(f.axis.y() < -1e-6)) return ev;
    const double bottom = offset_v + grey.rows - 1.0;
    sideStripes(s, left, right, *far_line, -1.0, (bottom - f.mid.y()) / f.axis.y(), o, ev);
    return ev;
  }
  // Up the axis to the far line, or to where the runway is 8 px wide.
  auto tauTop = [&] {
    const Frame f(left, right, *near_line);
    if (!f.valid) return 0.0;
    double top = f.d_near * (1.0 - std::min(1.0, 8.0 / f.width));
    if (far_line)
      if (const auto x = cross(*far_line, f.mid, f.axis)) top = std::min(top, (*x - f.mid).dot(f.axis) - 1.0);
    return top;
  };
  // The threshold stripes on the hypothesis' edges (shoulders included,
  // which the stripes' spread tolerates), the near line moved onto them; then
  // the side stripes above it (a blast pad has none), the edges moved onto
  // them; and, an edge moved, the stripes again between the runway's own
  // edges (their lateral fractions change).
  ImageLine stripes;
  for (int round = 0; round < 2; ++round) {
    MarkingEvidence trial = ev;
    if (thresholdStripes(s, left, right, *near_line, tauTop(), o, trial, &stripes)) {
      const bool was_moved = ev.near_moved;
      // Once moved, the near line follows the stripes' latest measurement.
      const bool moved = was_moved ? (*near_line = stripes, true) : moveToStripes(left, right, *near_line, stripes, trial);
      ev = trial;
      ev.near_moved = was_moved || moved;
    } else if (round == 0) {
      ev.stripes_searched = trial.stripes_searched;
    }
    if (round == 1) break;
    const bool edges_before[2] = {ev.edge_moved[0], ev.edge_moved[1]};
    ev.edge_scans[0] = ev.edge_scans[1] = ev.edge_found[0] = ev.edge_found[1] = 0;
    ev.sides_from_near[0] = ev.sides_from_near[1] = false;
    ev.inner_step[0] = ev.inner_step[1] = false;
    ev.inner_step_px[0] = ev.inner_step_px[1] = std::nan("");
    sideStripes(s, left, right, *near_line, 1.0, tauTop(), o, ev);
    if (ev.edge_moved[0] == edges_before[0] && ev.edge_moved[1] == edges_before[1]) break;
  }
  // Not confirmed scan line by scan line: the markings averaged along the
  // runway.
  if (o.grey && !ev.stripes_found && !(ev.marked() && ev.thresholdConfirmed()))
    averagedMarkings(s, left, right, *near_line, tauTop(), o, ev);
  // The threshold stripes, where resolved, say where the runway starts;
  // elsewhere the side stripes' start bounds it.
  if (!ev.stripes_found && !ev.averaged) moveToSideStripesStart(left, right, *near_line, ev);
  return ev;
}

}  // namespace hybridnav::vision
