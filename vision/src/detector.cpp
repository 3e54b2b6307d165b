#include "hybridnav/vision/detector.hpp"

#include "hybridnav/vision/markings.hpp"
#include "bilinear_sampler.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace hybridnav::vision {
namespace {

using Eigen::Vector2d;
constexpr double kPi = 3.14159265358979323846;

using Sampler = BilinearSampler;

/// A Hough segment oriented upwards (a: lower end, b: upper end).
struct Segment {
  Vector2d a, b, dir;
  double length = 0.0;
  double contrast = 0.0;  ///< C(left side) - C(right side)
};

double median(std::vector<double> x) {
  std::nth_element(x.begin(), x.begin() + static_cast<long>(x.size() / 2), x.end());
  return x[x.size() / 2];
}

Vector2d rightOf(const Vector2d& dir) { return {-dir.y(), dir.x()}; }

/// An 8-bit image as CV_32F, Gaussian-smoothed in floating point (sigma in px; none below 0.05).
cv::Mat floatBlurred(const cv::Mat& image8, double sigma_px) {
  cv::Mat f;
  image8.convertTo(f, CV_32F);
  if (sigma_px > 0.05) cv::GaussianBlur(f, f, cv::Size(0, 0), sigma_px);
  return f;
}

/// Keeps the elements of each vector whose `keep` flag is set, in order.
template <class... Vectors>
void keepWhere(const std::vector<char>& keep, Vectors&... vectors) {
  auto one = [&](auto& v) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (keep[i]) v[k++] = v[i];
    v.resize(k);
  };
  (one(vectors), ...);
}

/// Flags the edge points whose transition spans at most the median number of
/// pixels: the image's own (its optics and anti-aliasing); a longer one has
/// paint (or a shadow) next to the edge.
std::vector<char> typicalTransitions(const std::vector<double>& transition_px) {
  const double typical = median(transition_px);
  std::vector<char> keep(transition_px.size());
  for (std::size_t i = 0; i < keep.size(); ++i) keep[i] = transition_px[i] <= typical;
  return keep;
}

/// Line through p along d, as u at row v (d must not be horizontal).
double uAtRow(const Vector2d& p, const Vector2d& d, double v) { return p.x() + (v - p.y()) * d.x() / d.y(); }

/// The shortest focal length (px) of a camera `width` px wide that looks at
/// a runway: a 120 deg horizontal field of view (wider than a cockpit or nose
/// camera short of a fisheye).
double focalLowerBound(int width) {
  return 0.5 * width / std::tan(60.0 * kPi / 180.0);
}

std::optional<Vector2d> intersectRays(const Vector2d& p, const Vector2d& d, const Vector2d& q, const Vector2d& e) {
  const double den = d.x() * e.y() - d.y() * e.x();
  if (std::abs(den) < 1e-9) return std::nullopt;
  const Vector2d w = q - p;
  const double t = (w.x() * e.y() - w.y() * e.x()) / den;
  return p + t * d;
}

/// An edge pair hypothesis and everything the refinement found for it.
struct Hypothesis {
  Vector2d lp, ld, rp, rd;  ///< left and right edge: point and upward direction
  Vector2d vp;              ///< vanishing point
  double score = 0.0;
  double polarity = 1.0;  ///< +1: grass brighter than pavement in the contrast image
  double v_lo = 0.0, v_hi = 0.0;  ///< rows spanned by the supporting segments (v_lo < v_hi)
  std::optional<ImageLine> left, right, near_line, far_line;
  double contrast = 0.0;
  double fraction_left = 0.0, fraction_right = 0.0, fraction_near = 0.0, fraction_far = 0.0;
};

class Pipeline {
 public:
  /// `luma`, `veg`: the unblurred grey level and vegetation index of the
  /// region (vegetation channel with far_end_by_grey only, else empty): the
  /// grey level tells the pavement from the grey things beyond a far end seen
  /// from the runway (buildings, sky) that the vegetation index cannot, and
  /// both unmix the pixels across it (farEndByArea).
  /// `profiles`: the contrast image in which the runway's ends are walked to
  /// and the lines' edge points located (refine_blur_sigma_px; the same Mat as
  /// `contrast`, where the segments are found, when it is negative).
  Pipeline(const DetectorParams& p, const cv::Mat& contrast, const cv::Mat& profiles, const cv::Mat& luma,
           const cv::Mat& veg, cv::Point offset, int width, int height, bool vegetation)
      : p_(p),
        s_{contrast, offset},
        r_{profiles, offset},
        luma_{luma, offset},
        veg_{veg, offset},
        width_(width),
        height_(height),
        vegetation_(vegetation) {}

  /// Edge points of a line: profiles of length 2h along the normal of the
  /// coarse line (point c0, unit direction d) at along-positions [t0, t1];
  /// `sign` is the expected sign of the derivative along the normal.
  std::optional<ImageLine> refine(const Vector2d& c0, const Vector2d& d, double t0, double t1, double sign,
                                  double* fraction) const {
    const Vector2d n(-d.y(), d.x());
    const double length = t1 - t0;
    *fraction = 0.0;
    if (length < 0.5) return std::nullopt;
    // Short lines (a distant runway end) are sampled more densely, down to
    // 0.5 px: the points are then correlated, which the variance accounts for.
    const double step = std::clamp(std::min(p_.profile_step_px, length / p_.min_line_points), 0.5,
                                   std::max(p_.profile_step_px, length / 240.0));
    const int count = std::max(1, static_cast<int>(std::floor(length / step)) + 1);
    const double h = p_.profile_half_px;
    const double ds = 0.5;
    const int ns = static_cast<int>(std::round(2.0 * h / ds)) + 1;
    std::vector<double> prof(static_cast<std::size_t>(ns));
    std::vector<Vector2d> pts;
    std::vector<double> w;
    int tried = 0;
    for (int i = 0; i < count; ++i) {
      const double t = count == 1 ? 0.5 * (t0 + t1) : t0 + length * i / (count - 1);
      const Vector2d c = c0 + t * d;
      if (!r_.inside(c - h * n) || !r_.inside(c + h * n)) continue;
      ++tried;
      for (int k = 0; k < ns; ++k) {
        const Vector2d x = c + (-h + k * ds) * n;
        prof[static_cast<std::size_t>(k)] = r_(x);
      }
      int best = -1;
      double best_g = 0.0;
      for (int k = 1; k + 1 < ns; ++k) {
        const double g = sign * (prof[static_cast<std::size_t>(k + 1)] - prof[static_cast<std::size_t>(k - 1)]);
        if (g > best_g) {
          best_g = g;
          best = k;
        }
      }
      if (best < 2 || best > ns - 3) continue;
      // Step height across the peak (2 px either side, clamped to the profile).
      const int lo = std::max(0, best - 4), hi = std::min(ns - 1, best + 4);
      const double step_height = sign * (prof[static_cast<std::size_t>(hi)] - prof[static_cast<std::size_t>(lo)]);
      if (step_height < p_.min_contrast) continue;
      const double gm = sign * (prof[static_cast<std::size_t>(best)] - prof[static_cast<std::size_t>(best - 2)]);
      const double g0 = best_g;
      const double gp = sign * (prof[static_cast<std::size_t>(best + 2)] - prof[static_cast<std::size_t>(best)]);
      const double den = gm - 2.0 * g0 + gp;
      const double delta = den < 0.0 ? std::clamp(0.5 * (gm - gp) / den, -0.5, 0.5) : 0.0;
      const double s = -h + (best + delta) * ds;
      pts.push_back(c + s * n);
      w.push_back(step_height);
    }
    const double min_points = std::min(p_.min_line_points, std::max(3.0, length / step));
    return fitEdgePoints(std::move(pts), std::move(w), d, length, min_points, tried, fraction);
  }

  /// The robust line through a line's edge points (found in `tried` profiles
  /// along a line of `length` px, coarse direction d; at least `min_points`
  /// inliers), with the variances of correlated, quantised edge points;
  /// *fraction: the share of the profiles that gave inliers.
  std::optional<ImageLine> fitEdgePoints(std::vector<Vector2d> pts, std::vector<double> w, const Vector2d& d,
                                         double length, double min_points, int tried, double* fraction) const {
    if (tried == 0) return std::nullopt;
    if (static_cast<double>(pts.size()) < min_points) return std::nullopt;
    // Robust fit: refit without the points beyond max_residual (and beyond 3 sigma).
    ImageLine line = fitLine(pts, w, p_.sigma_floor_px);
    for (int iter = 0; iter < 3; ++iter) {
      std::vector<Vector2d> keep;
      std::vector<double> kw;
      const double limit = std::min(p_.max_residual_px, std::max(3.0 * line.rms_px, 0.5));
      for (std::size_t i = 0; i < pts.size(); ++i)
        if (std::abs(line.distance(pts[i])) <= limit) {
          keep.push_back(pts[i]);
          kw.push_back(w[i]);
        }
      if (static_cast<double>(keep.size()) < min_points) return std::nullopt;
      if (keep.size() == pts.size() && iter > 0) break;
      line = fitLine(keep, kw, p_.sigma_floor_px);
      pts.swap(keep);
      w.swap(kw);
    }
    if (line.direction.dot(d) < 0.0) line.direction = -line.direction;
    // Edge points closer than error_correlation_px (at least 1 px) share their
    // errors (the blur, the texture beside the edge, what lies beyond it): the
    // fit counts 1 + span / that many independent points, not all of them.
    {
      double t_min = 1e300, t_max = -1e300;
      for (const auto& x : pts) {
        t_min = std::min(t_min, line.direction.dot(x - line.centroid));
        t_max = std::max(t_max, line.direction.dot(x - line.centroid));
      }
      const double span = t_max - t_min;
      const double independent = 1.0 + span / std::max(1.0, p_.error_correlation_px);
      const double factor = std::max(1.0, static_cast<double>(pts.size()) / independent);
      line.var_offset_px2 *= factor;
      line.var_theta_rad2 *= factor;
      line.span_px = span;
    }
    // Quantisation: an image sampled at pixel centres (a render without
    // anti-aliasing) shows an edge along a pixel row or column only to within
    // a pixel, variance q^2 / 12 with q = edge_quantisation_px (1/4 for 4x
    // multisampling), whatever the scatter of its points. A slanted edge
    // crosses k = length x |sin| rows (or columns) and averages k + 1
    // independent phases of that error.
    const double slant = std::min(std::abs(line.direction.x()), std::abs(line.direction.y()));
    const double crossings = length * slant;
    const double q = p_.edge_quantisation_px;
    line.var_offset_px2 += q * q / (12.0 * (1.0 + crossings));
    *fraction = static_cast<double>(line.points) / static_cast<double>(tried);
    return line;
  }

  /// Mean of `img` over two bands either side of the centreline between the
  /// edges (lp, ld), (rp, rd) at row v (the centreline's paint is not the
  /// runway's end), and the runway's width there.
  double interiorMean(const Sampler& img, const Hypothesis& hy, double v, double* width) const {
    const double ul = uAtRow(hy.lp, hy.ld, v), ur = uAtRow(hy.rp, hy.rd, v);
    const double w = ur - ul;
    *width = w;
    if (!(w >= 1.0)) return std::nan("");  // also a nan width (a horizontal edge)
    const int n = std::clamp(static_cast<int>(w / 6.0), 1, 5);
    double in = 0.0;
    for (int k = 0; k < n; ++k) {
      const double f = 0.2 + 0.2 * (n == 1 ? 0.5 : double(k) / (n - 1));
      in += img({ul + w * f, v}) + img({ur - w * f, v});
    }
    return in / (2 * n);
  }

  /// Mean of `img` at row v just outside the edges (lp, ld), (rp, rd): the
  /// grass beside the runway, a quarter of its width out (2.5 px at least).
  double exteriorMean(const Sampler& img, const Hypothesis& hy, double v) const {
    const double ul = uAtRow(hy.lp, hy.ld, v), ur = uAtRow(hy.rp, hy.rd, v);
    const double off = std::max(2.5, 0.25 * (ur - ul));
    return 0.5 * (img({ul - off, v}) + img({ur + off, v}));
  }

  /// Interior and exterior contrast at row v for edges (lp, ld), (rp, rd), in
  /// the localisation image (refine_blur_sigma_px): the pair test's levels,
  /// the pavement and grass levels of a hypothesis and the walks to its ends.
  bool rowSample(const Hypothesis& hy, double v, double* interior, double* exterior) const {
    double w;
    *interior = interiorMean(r_, hy, v, &w);
    if (!(w >= 1.0)) return false;
    *exterior = exteriorMean(r_, hy, v);
    return true;
  }

  /// Walks rows from v0 by dv (+0.5 down, -0.5 up) until the interior stops
  /// being pavement, `beyond(v)` > 0 (its interior sample at row v, or nan
  /// where the row cannot be sampled); the crossing row (interpolated) or nan.
  double walk(double v0, double dv, double v_stop, const std::function<double(double)>& beyond) const {
    double prev = std::nan("");
    for (double v = v0; dv > 0.0 ? v <= v_stop : v >= v_stop; v += dv) {
      const double b = beyond(v);
      if (std::isnan(b)) break;
      if (b > 0.0) {
        // Confirm half a pixel further (a single bilinear sample is not an end), then interpolate the crossing.
        const double b2 = beyond(v + dv);
        if (!std::isnan(b2) && !(b2 > 0.0)) {
          prev = b;
          continue;
        }
        if (std::isnan(prev)) return std::nan("");
        return v - dv * b / (b - prev + 1e-12);
      }
      prev = b;
    }
    return std::nan("");
  }

  /// A runway edge (point p, upward direction d, along-range [t0, t1]) from
  /// the partial-area effect in the unblurred vegetation index, as the far
  /// end (farEndByArea): on each pixel column (an edge within 45 deg of the
  /// rows) or row (else) across it, the pixels between the last steady
  /// pavement pixel and the first steady grass pixel are read as grass
  /// fractions between those two levels, and the edge lies that much grass
  /// from the pavement's side. Gradient peaks put the edges of a distant
  /// runway 0.05 to 0.09 px inside the pavement (measured at 14R's far
  /// corners, MSAA 4), which moves a far corner seen from the runway along
  /// the far end 5 to 10 times as far: the painted edge line, a tenth of a
  /// pixel wide there, has a tenth of the grass's vegetation index. With the
  /// grey level (far_end_by_grey) and a paint member (`paint`: grey level,
  /// vegetation index; nan: none), the transition pixels are unmixed into
  /// grass, paint and the pavement plateau (0.016 / 0.004 px left there, 0.056
  /// / 0.049 with the vegetation index alone). A scan line with no steady grass (the
  /// thin band between an edge and the town near a far corner), a transition
  /// wider than the scan lines' median or not monotonic gives no point.
  /// `sign`: the derivative sign of the vegetation index along the normal (-d.y, d.x).
  std::optional<ImageLine> edgeByArea(const Vector2d& p, const Vector2d& d, double t0, double t1, double sign,
                                      double tau, const Eigen::Vector2d& paint, double* fraction) const {
    *fraction = 0.0;
    if (!(t1 - t0 >= 2.0)) return std::nullopt;
    const bool columns = std::abs(d.x()) >= std::abs(d.y());  // scan lines along the image's columns
    const Vector2d e = columns ? Vector2d(0.0, 1.0) : Vector2d(1.0, 0.0);
    const Vector2d n(-d.y(), d.x());
    const int gdir = sign * n.dot(e) > 0.0 ? 1 : -1;  // along +e the index rises towards the grass when +1
    const Vector2d a = p + t0 * d, b = p + t1 * d;
    const double s0 = columns ? std::min(a.x(), b.x()) : std::min(a.y(), b.y());
    const double s1 = columns ? std::max(a.x(), b.x()) : std::max(a.y(), b.y());
    const int reach = std::max(3, static_cast<int>(std::ceil(p_.profile_half_px)));
    std::vector<Vector2d> pts;
    std::vector<double> w, rows;
    int tried = 0;
    for (int s = static_cast<int>(std::ceil(s0)); s <= static_cast<int>(std::floor(s1)); ++s) {
      // The line's crossing of this scan line.
      const double c0 = columns ? p.y() + (s - p.x()) * d.y() / d.x() : p.x() + (s - p.y()) * d.x() / d.y();
      const int kc = static_cast<int>(std::lround(c0));
      auto at = [&](int k) { return columns ? veg_({double(s), double(k)}) : veg_({double(k), double(s)}); };
      auto pointAt = [&](double k) { return columns ? Vector2d(s, k) : Vector2d(k, s); };
      if (!veg_.inside(pointAt(kc - reach - 1)) || !veg_.inside(pointAt(kc + reach + 1))) continue;
      ++tried;
      // Levels: walking out from the crossing, the first pixel on each side
      // as the next one further out (within a tenth of the step).
      const double step_est = std::abs(at(kc + gdir * reach) - at(kc - gdir * reach));
      if (step_est < p_.min_contrast) continue;
      const double tol = 0.1 * step_est;
      auto steadyPair = [&](int k, int dir) { return std::abs(at(k) - at(k + dir)) <= tol; };
      // Pavement below tau, grass above it: a painted edge line's plateau
      // (the vegetation index of paint is near the asphalt's) is pavement.
      auto pavement = [&](int k) { return at(k) < tau && steadyPair(k, -gdir); };
      auto grassy = [&](int k) { return at(k) > tau && steadyPair(k, gdir); };
      int kp = kc, kg = kc;
      while (std::abs(kp - kc) < reach && !pavement(kp)) kp -= gdir;
      while (std::abs(kg - kc) < reach && !grassy(kg)) kg += gdir;
      if (kp == kg || !pavement(kp) || !grassy(kg) || (kg - kp) * gdir < 0) continue;
      const double P = at(kp), G = at(kg);
      if (!(G - P >= p_.min_contrast)) continue;
      // With the grey level and a paint member: the transition pixels
      // unmixed into grass, paint and the pavement plateau's member (a
      // painted edge line a fraction of a pixel wide reads as a tenth grass
      // to the vegetation index alone), unless that plateau is paint itself.
      auto lumaAt = [&](int k) { return columns ? luma_({double(s), double(k)}) : luma_({double(k), double(s)}); };
      Eigen::Matrix3d m;
      bool three = false;
      Eigen::FullPivLU<Eigen::Matrix3d> lu;
      if (std::isfinite(paint.x()) && !luma_.img.empty()) {
        const Eigen::Vector2d pave_m(lumaAt(kp), P), grass_m(lumaAt(kg), G);
        if (paint.x() - pave_m.x() > 2.0 * p_.min_contrast) {
          m << grass_m.x(), paint.x(), pave_m.x(), grass_m.y(), paint.y(), pave_m.y(), 1.0, 1.0, 1.0;
          lu.compute(m);
          three = lu.rcond() > 1e-3;
        }
      }
      double grass = 0.0, prev = 0.0;
      bool ok = true;
      for (int k = kp + gdir; k != kg; k += gdir) {
        const double f = three ? lu.solve(Eigen::Vector3d(lumaAt(k), at(k), 1.0))(0) : (at(k) - P) / (G - P);
        if (f < prev - 0.05) ok = false;
        prev = f;
        grass += f;
      }
      if (!ok) continue;
      // The grass fractions' sum from the grass pixel's boundary towards the pavement.
      const double edge = kg - 0.5 * gdir - gdir * grass;
      pts.push_back(pointAt(edge));
      w.push_back(G - P);
      rows.push_back(std::abs(kg - kp) - 1);
    }
    if (tried == 0 || pts.size() < 3) return std::nullopt;
    keepWhere(typicalTransitions(rows), pts, w);
    const double min_points = std::min(p_.min_line_points, std::max(3.0, (t1 - t0) / 1.0));
    return fitEdgePoints(std::move(pts), std::move(w), d, t1 - t0, min_points, tried, fraction);
  }

  /// Whether an edge (unit direction upwards) shows its grass-pavement
  /// contrast past its crossing with the far line, between 3 and 60 px on,
  /// short of the vanishing point: on half of at least four profiles,
  /// sampled 2.5 px either side (`inner`: +1 when the pavement is to the
  /// edge's right, as for the left edge) where the inner sample lies beyond
  /// the far line by 1 px or more (an edge near the rows, as seen from the
  /// runway, has the runway's own interior under it just past the corner).
  bool edgeGoesOn(const ImageLine& edge, const ImageLine& far, const Vector2d& vp, double inner,
                  double polarity) const {
    const auto corner = intersectRays(edge.centroid, edge.direction, far.centroid, far.direction);
    if (!corner) return false;
    const Vector2d n = inner * rightOf(edge.direction);
    const double t_end = std::min(60.0, edge.direction.dot(vp - *corner) - 3.0);
    const double beyond = far.distance(vp) > 0.0 ? 1.0 : -1.0;
    int samples = 0, contrast = 0;
    for (double t = 3.0; t <= t_end; t += 1.5) {
      const Vector2d x = *corner + t * edge.direction;
      if (!r_.inside(x - 2.5 * n) || !r_.inside(x + 2.5 * n) || beyond * far.distance(x + 2.5 * n) < 1.0) continue;
      ++samples;
      if (polarity * (r_(x - 2.5 * n) - r_(x + 2.5 * n)) > p_.min_contrast) ++contrast;
    }
    return samples >= 4 && 2 * contrast >= samples;
  }

  /// Share of the interior at row v (between 10 and 90 % of the width, the
  /// centreline's band excluded) that is off the pavement: grass (the contrast
  /// image past tau) or a grey level more than luma_step / 2 from the
  /// pavement's; nan where the row cannot be sampled.
  double offPavementShare(const Hypothesis& hy, double v, double tau, double pave_luma, double luma_step) const {
    return interiorShare(hy, v, [&](const Vector2d& x) {
      return hy.polarity * (r_(x) - tau) > 0.0 || std::abs(luma_(x) - pave_luma) > 0.5 * luma_step;
    });
  }
  /// Share of the interior at row v (as offPavementShare samples it) for
  /// which off(x) holds; nan where the row cannot be sampled.
  template <class Off>
  double interiorShare(const Hypothesis& hy, double v, const Off& off_at) const {
    const double ul = uAtRow(hy.lp, hy.ld, v), ur = uAtRow(hy.rp, hy.rd, v);
    const double w = ur - ul;
    if (!(w >= 4.0) || !r_.inside({ul, v}) || !r_.inside({ur, v})) return std::nan("");
    const int n = std::clamp(static_cast<int>(w / 1.5), 4, 40);
    int off = 0, count = 0;
    for (int k = 0; k < n; ++k) {
      const double f = 0.1 + 0.8 * (k + 0.5) / n;
      if (std::abs(f - 0.5) < 0.06) continue;
      const Vector2d x(ul + w * f, v);
      ++count;
      if (off_at(x)) ++off;
    }
    return count > 0 ? static_cast<double>(off) / count : std::nan("");
  }

  /// The far end against a grey background (a town, the sky), or under a
  /// thin band of grass, seen from the runway: nearly along the image rows,
  /// where the gradient peak of a profile resolves it to a tenth of a pixel at
  /// best, while its row error moves the corners along the edges 5 to 10
  /// times as far. Each pixel column between the edges gives its own crossing
  /// by the partial-area effect (cf. Trujillo-Pino et al., Image Vision
  /// Comput. 31, 2013): a pixel of the transition mixes the pavement, the
  /// grass and the background (read in the same column above the transition)
  /// in proportion to the areas they cover, whatever the optics' blur;
  /// unmixing its grey level and vegetation index (three members, two
  /// channels and the fractions' sum) gives its pavement fraction, and the
  /// column's pavement length is their sum over the rows from the pavement
  /// up to the first without any or beyond the grass band. Skipped: a column
  /// whose background is not steady or is off the pavement's grey by less
  /// than 1.5 luma_step, whose pavement fraction does not grow monotonically
  /// downwards over those rows (paint next to the end, as the aiming point
  /// seen from the runway), whose transition spans more rows than the
  /// columns' median, and the crossings beyond the cluster nearest the
  /// pavement (paint in the transition row itself). The line is the robust fit of the crossings
  /// (fitEdgePoints: with the quantisation of a near-horizontal edge).
  /// `pave` and `grass`: the two members' (grey level, vegetation index).
  std::optional<ImageLine> farEndByArea(const Vector2d& lp, const Vector2d& ld, const Vector2d& rp, const Vector2d& rd,
                                        const Vector2d& c, const Vector2d& d, const Eigen::Vector2d& pave,
                                        const Eigen::Vector2d& grass, double luma_step, double* fraction) const {
    *fraction = 0.0;
    if (!(std::abs(d.x()) > 0.9)) return std::nullopt;
    const auto a = intersectRays(c, d, lp, ld), b = intersectRays(c, d, rp, rd);
    if (!a || !b) return std::nullopt;
    const double span = std::abs(b->x() - a->x());
    const double e = std::min(p_.corner_exclusion_px, 0.2 * span);
    const int u0 = static_cast<int>(std::ceil(std::min(a->x(), b->x()) + e));
    const int u1 = static_cast<int>(std::floor(std::max(a->x(), b->x()) - e));
    constexpr int reach = 6;  // rows searched either side of the coarse line
    constexpr int kRows = 2 * reach + 2;  // the column's rows read, rc - reach - 1 to rc + reach
    std::vector<Vector2d> pts;
    std::vector<double> w, rows, signs;
    int tried = 0;
    for (int u = u0; u <= u1; ++u) {
      const double f = (u - std::min(a->x(), b->x())) / span;
      if (std::abs(f - 0.5) < 0.06) continue;  // the centreline's paint
      const int rc = static_cast<int>(std::lround(c.y() + (u - c.x()) * d.y() / d.x()));
      const double x = u;
      const int v0 = rc - reach - 1;
      if (!luma_.inside({x, double(v0)}) || !luma_.inside({x, double(rc + reach)})) continue;
      ++tried;
      // The column's (grey level, vegetation index), read once.
      std::array<Eigen::Vector2d, kRows> column;
      for (int k = 0; k < kRows; ++k) column[k] = {luma_({x, double(v0 + k)}), veg_({x, double(v0 + k)})};
      auto at = [&](int v) -> const Eigen::Vector2d& { return column[static_cast<std::size_t>(v - v0)]; };
      // The background: up from the row to the first one off the pavement's
      // grey, further up to the first steady pair of rows (above the pixels
      // that mix it with grass or pavement), then down while it stays steady.
      int top = rc;
      while (top > rc - reach && std::abs(at(top).x() - pave.x()) < 1.5 * luma_step) --top;
      const double step0 = std::abs(at(top).x() - pave.x());
      if (step0 < 1.5 * luma_step) continue;
      auto steady = [&](int v) { return (at(v) - at(v + 1)).norm() <= 0.05 * step0; };
      while (top > rc - reach && !steady(top - 1)) --top;
      if (!steady(top - 1)) continue;
      while (top + 1 < rc + reach && steady(top)) ++top;
      const Eigen::Vector2d bg = at(top);
      const double step = bg.x() - pave.x();
      if (std::abs(step) < 1.5 * luma_step) continue;
      // Pavement fraction of a pixel: unmixed from the three members, or from
      // the pavement and the background alone when the grass is no third
      // member (a background as green: the grey level says it all).
      Eigen::Matrix3d m;
      m << bg.x(), grass.x(), pave.x(), bg.y(), grass.y(), pave.y(), 1.0, 1.0, 1.0;
      const Eigen::FullPivLU<Eigen::Matrix3d> lu(m);
      const bool three = lu.rcond() > 1e-3;
      // (background, grass, pavement) shares of each row from the background down.
      std::array<Eigen::Vector3d, kRows> shares;
      auto shareOf = [&](int v) -> const Eigen::Vector3d& { return shares[static_cast<std::size_t>(v - v0)]; };
      // Down from the background to the first pavement row.
      int bottom = top + 1;
      for (; bottom < rc + reach; ++bottom) {
        const Eigen::Vector2d& px = at(bottom);
        Eigen::Vector3d& sh = shares[static_cast<std::size_t>(bottom - v0)];
        if (three) {
          sh = lu.solve(Eigen::Vector3d(px.x(), px.y(), 1.0));
        } else {
          const double pf = (px.x() - bg.x()) / (pave.x() - bg.x());
          sh = {1.0 - pf, 0.0, pf};
        }
        if (sh(2) >= 0.95) break;
      }
      if (bottom >= rc + reach || std::abs(at(rc + reach).x() - pave.x()) > 0.5 * luma_step) continue;
      // The pavement's share is in the run of rows right above it, up to
      // the first row with none of it (grass, or the grass mixed with the
      // background) or past the grass: the grass lies between the pavement
      // and whatever is beyond, and a row with less of it than a row
      // nearer the pavement is beyond the band. What the run leaves out is
      // no pavement, whatever the three members make of it: a town's grey
      // ground line behind a band of grass thinner than a pixel reads as
      // half pavement (14L frame 708, 2.3 km: the end 0.4-0.8 px too far),
      // and where the background is no third member either (the town's
      // ground line again), the rows above a grass band made the pavement's
      // fractions non-monotonic (14L frame 770: one column of 40 kept, and
      // the gradient peaks' fallback 0.26 px off). Within the run the
      // fraction must not grow upwards (paint next to the end).
      int run_top = bottom;
      for (double g_max = 0.0; run_top - 1 > top; --run_top) {
        const Eigen::Vector3d& sh = shareOf(run_top - 1);
        if (sh(2) <= 0.05 || (g_max >= 0.1 && sh(1) < g_max - 0.05)) break;
        g_max = std::max(g_max, sh(1));
      }
      double covered = 0.0, prev = 0.0;
      bool ok = true;
      for (int v = run_top; v < bottom; ++v) {
        const double pf = shareOf(v)(2);
        if (pf < prev - 0.05) ok = false;
        covered += pf;
        prev = pf;
      }
      if (!ok) continue;
      // Pavement from the bottom of the last transition row up: the crossing.
      pts.emplace_back(x, bottom - 0.5 - covered);
      w.push_back(std::abs(step));
      rows.push_back(bottom - top - 1);
      signs.push_back(step > 0.0 ? 1.0 : -1.0);
    }
    if (tried == 0 || pts.empty()) return std::nullopt;
    // The support (the corners' confidence) counts the columns that gave a
    // crossing: those left out below have paint next to the end, no failure
    // of its evidence.
    const int crossings = static_cast<int>(pts.size());
    keepWhere(typicalTransitions(rows), pts, w, signs);
    // Paint in a transition row itself (the threshold bars, a fraction of a
    // pixel from the end when seen from the runway) reads as background (or
    // beyond it) to the grey level: it only ever moves a crossing into the
    // pavement, shortening the runway, when the background is the brighter
    // (and out of it when the darker: `away` counts both as positive). The
    // crossings kept: the window of kCluster px that lengthens the runway
    // most among those holding at least half as many as the densest one
    // (the columns clear of paint agree to a few hundredths of a pixel; a
    // bar's edge leaves a partial, scattered shift).
    int shortened = 0;
    if (pts.size() >= 4) {
      constexpr double kCluster = 0.1;
      const ImageLine rough = fitLine(pts, w);
      std::vector<double> away(pts.size());
      for (std::size_t i = 0; i < pts.size(); ++i)
        away[i] = signs[i] * (pts[i].y() - rough.centroid.y() -
                              (pts[i].x() - rough.centroid.x()) * rough.direction.y() / rough.direction.x());
      std::vector<double> sorted = away;
      std::sort(sorted.begin(), sorted.end());
      // Points in the window [sorted[i], sorted[i] + kCluster].
      std::vector<std::size_t> count(sorted.size());
      std::size_t densest = 0;
      for (std::size_t i = 0, j = 0; i < sorted.size(); ++i) {
        while (j < sorted.size() && sorted[j] <= sorted[i] + kCluster) ++j;
        count[i] = j - i;
        densest = std::max(densest, count[i]);
      }
      double lo = sorted[0];
      for (std::size_t i = 0; i < sorted.size(); ++i)
        if (2 * count[i] >= densest) {
          lo = sorted[i];
          break;
        }
      std::vector<char> keep(pts.size());
      for (std::size_t i = 0; i < keep.size(); ++i) {
        keep[i] = away[i] >= lo - 1e-9 && away[i] <= lo + kCluster;
        if (away[i] > lo + kCluster) ++shortened;
      }
      keepWhere(keep, pts, w);
    }
    // Three crossings suffice: each is a column's exact pavement length.
    auto line = fitEdgePoints(std::move(pts), std::move(w), d, span - 2.0 * e, 3.0, crossings, fraction);
    // The columns the paint shortened agree with the line as well as those
    // fitted: the support counts both (14R frame 747, the threshold bars in
    // the row below the end: 9 columns fitted, 33 crossed, 17 of them
    // shortened by 0.3 to 0.6 px).
    if (line) *fraction = std::min(1.0, (line->points + shortened) / static_cast<double>(crossings));
    // Its points must spread across the runway, not bunch at one side.
    if (line && std::abs(line->centroid.x() - 0.5 * (a->x() + b->x())) > 0.2 * span) line.reset();
    return line;
  }

  /// Finds the near threshold and the far end of a hypothesis along its rows,
  /// then refines the four lines. Returns false when no end was found.
  bool complete(Hypothesis& hy) const {
    // Pavement level between the supporting segments' rows.
    std::vector<double> ins, exs, lumas, lumas_out;
    for (double v = hy.v_lo; v <= hy.v_hi; v += std::max(1.0, (hy.v_hi - hy.v_lo) / 20.0)) {
      double in, ex;
      if (rowSample(hy, v, &in, &ex)) {
        ins.push_back(in);
        exs.push_back(ex);
        if (grey_far_end()) {
          double w;
          lumas.push_back(interiorMean(luma_, hy, v, &w));
          lumas_out.push_back(exteriorMean(luma_, hy, v));
        }
      }
    }
    if (ins.size() < 2) return false;
    const double pave = median(ins), grass = median(exs);
    if (hy.polarity * (grass - pave) < p_.min_contrast) return false;
    if (vegetation_ && pave > p_.max_pavement_level) return false;
    const double tau = 0.5 * (pave + grass);
    // Beyond the pavement: the contrast image past its midpoint between
    // pavement and grass. With far_end_by_grey, when that finds no far end,
    // the vegetation channel also takes a grey level far from the pavement's
    // (offPavementShare): a town or the sky right behind the far end, on the
    // horizon when seen from the runway, is as grey as asphalt to the
    // vegetation index. (Only then: to the grey level, the far end's paint
    // would also end the pavement, a few tenths of a pixel early when seen
    // from the approach.)
    const double pave_luma = grey_far_end() ? median(lumas) : 0.0;
    const double grass_luma = grey_far_end() ? median(lumas_out) : 0.0;
    // The paint member (grey level, vegetation index): the brightest of the
    // centreline's samples between the segments' rows, a dash's.
    Eigen::Vector2d paint(std::nan(""), 0.0);
    if (grey_far_end() && p_.area_edges >= 0.5)
      for (double v = hy.v_lo; v <= hy.v_hi; v += std::max(0.5, (hy.v_hi - hy.v_lo) / 60.0)) {
        const Vector2d x(0.5 * (uAtRow(hy.lp, hy.ld, v) + uAtRow(hy.rp, hy.rd, v)), std::round(v));
        const Vector2d xi(std::round(x.x()), x.y());
        if (!luma_.inside(xi)) continue;
        if (!(luma_(xi) <= paint.x())) paint = {luma_(xi), veg_(xi)};
      }
    const double luma_step = 3.0 * p_.min_contrast;
    // The grey level (not the vegetation index) sees the painted markings:
    // between the touchdown zone's bars and the threshold stripes the lanes'
    // mean is no pavement level, and the walk counts the share of the row on
    // the grass's side of tau instead, as walkToGreyEnd does (paint covers at
    // most about half of a row, the threshold stripes' band included).
    // Paint is brighter than the pavement and whatever surrounds it: on a
    // runway darker than its surroundings the share would count it as
    // ground, and the threshold stripes' band (half of its rows' width, the
    // side stripes added) end the runway 30 m early. Samples brighter than
    // both levels by marking_contrast are paint, on the pavement.
    const double paint_level = std::max(pave, grass) + p_.marking_contrast;
    auto beyondNear = [&](double v) {
      if (!vegetation_)
        return interiorShare(hy, v, [&](const Vector2d& x) {
                 const double r = r_(x);
                 return hy.polarity * (r - tau) > 0.0 && !(hy.polarity > 0.0 && r > paint_level);
               }) -
               0.7;
      double in, ex;
      return rowSample(hy, v, &in, &ex) ? hy.polarity * (in - tau) : std::nan("");
    };
    // Walk down from the segments to the near threshold and up to the far end.
    const double v_mid = 0.5 * (hy.v_lo + hy.v_hi);
    const double v_bottom = s_.offset.y + s_.img.rows - 1.0;
    const double v_top = std::max(static_cast<double>(s_.offset.y), hy.vp.y() + 0.5);
    const double near_v = walk(v_mid, 0.5, v_bottom, beyondNear);
    double far_v = walk(v_mid, -0.5, v_top, beyondNear);
    const bool far_by_luma = grey_far_end() && std::isnan(far_v);
    // Up from the segments to the first row where most of the interior is
    // off the pavement (grass by the vegetation index, or a grey level far
    // from the pavement's: a town, the sky). The share, not the mean: the
    // paint near a far end (aiming point, threshold bars) covers at most
    // about half a row, and the first patch of it does not end the runway.
    // Along the coarse edges first; they may meet below the far end (a
    // distant end's segments, blurred, lean), and the walk is then retried
    // along the edges refined (the first pass below).
    auto walkToGreyEnd = [&](const Hypothesis& h) {
      const double top = std::max(static_cast<double>(s_.offset.y), h.vp.y() + 0.5);
      return walk(v_mid, -0.5, top, [&](double v) { return offPavementShare(h, v, tau, pave_luma, luma_step) - 0.7; });
    };
    if (far_by_luma) far_v = walkToGreyEnd(hy);
    if (std::isnan(near_v) && std::isnan(far_v) && !far_by_luma) return false;
    hy.contrast = std::abs(grass - pave);

    // Coarse end lines: rows; then alternate end and edge refinements.
    Vector2d near_c, near_d(1.0, 0.0), far_c, far_d(1.0, 0.0);
    if (!std::isnan(near_v)) near_c = {0.5 * (uAtRow(hy.lp, hy.ld, near_v) + uAtRow(hy.rp, hy.rd, near_v)), near_v};
    if (!std::isnan(far_v)) far_c = {0.5 * (uAtRow(hy.lp, hy.ld, far_v) + uAtRow(hy.rp, hy.rd, far_v)), far_v};
    const double ex = p_.corner_exclusion_px;
    for (int pass = 0; pass < 2; ++pass) {
      const Vector2d lp = hy.left ? hy.left->centroid : hy.lp, ld = hy.left ? hy.left->direction : hy.ld;
      const Vector2d rp = hy.right ? hy.right->centroid : hy.rp, rd = hy.right ? hy.right->direction : hy.rd;
      if (far_by_luma && std::isnan(far_v) && hy.left && hy.right) {
        Hypothesis refined = hy;
        refined.lp = lp, refined.ld = ld, refined.rp = rp, refined.rd = rd;
        if (const auto vp = intersectRays(lp, ld, rp, rd)) {
          refined.vp = *vp;
          far_v = walkToGreyEnd(refined);
          if (!std::isnan(far_v)) far_c = {0.5 * (uAtRow(lp, ld, far_v) + uAtRow(rp, rd, far_v)), far_v};
        }
      }
      // End lines between the edges. Along +d (to the right); normal (-d.y, d.x)
      // points down for d = (1, 0): near: pavement (up) to grass (down): derivative
      // sign = polarity; far: the opposite.
      auto endLine = [&](const Vector2d& c, const Vector2d& d, double sign, double* fraction) {
        const auto a = intersectRays(c, d, lp, ld), b = intersectRays(c, d, rp, rd);
        if (!a || !b) return std::optional<ImageLine>();
        const double ta = d.dot(*a - c), tb = d.dot(*b - c);
        const double e = std::min(ex, 0.2 * std::abs(tb - ta));
        auto line = refine(c, d, std::min(ta, tb) + e, std::max(ta, tb) - e, sign, fraction);
        // Its points must spread across the runway, not bunch at one side.
        if (line && std::abs(d.dot(line->centroid - c) - 0.5 * (ta + tb)) > 0.2 * std::abs(tb - ta)) line.reset();
        return line;
      };
      if (!std::isnan(near_v)) {
        hy.near_line = endLine(near_c, near_d, hy.polarity, &hy.fraction_near);
        if (hy.near_line) {
          near_c = hy.near_line->centroid;
          near_d = hy.near_line->direction;
        }
      }
      if (!std::isnan(far_v)) {
        // With the grey level, the partial-area far end first (the runway's
        // end against a town or the sky, and under a thin band of grass seen
        // from the runway); else the vegetation index's profiles.
        hy.far_line.reset();
        if (grey_far_end())
          hy.far_line = farEndByArea(lp, ld, rp, rd, far_c, far_d, {pave_luma, pave}, {grass_luma, grass}, luma_step,
                                     &hy.fraction_far);
        if (!hy.far_line && !far_by_luma) hy.far_line = endLine(far_c, far_d, -hy.polarity, &hy.fraction_far);
        if (hy.far_line) {
          far_c = hy.far_line->centroid;
          far_d = hy.far_line->direction;
        }
      }
      // Edges between the end lines (or the image border): along the upward
      // direction; normal (-d.y, d.x) points right for d = (0, -1)... rightOf(d)
      // = (-d.y, d.x) is the image right. Left edge: grass (left) to pavement
      // (right): derivative along the right normal = -polarity.
      auto edgeLine = [&](const Vector2d& p, const Vector2d& d, double sign, double* fraction) {
        double t_lo = -1e9, t_hi = 1e9;  // along d (upwards)
        auto clip = [&](const Vector2d& c, const Vector2d& e, bool lower) {
          if (const auto x = intersectRays(p, d, c, e)) {
            const double t = d.dot(*x - p);
            if (lower)
              t_lo = std::max(t_lo, t + ex);
            else
              t_hi = std::min(t_hi, t - ex);
          }
        };
        if (hy.near_line || !std::isnan(near_v)) clip(near_c, near_d, true);
        if (hy.far_line || !std::isnan(far_v)) clip(far_c, far_d, false);
        // Never past the vanishing point, and within the image.
        t_hi = std::min(t_hi, d.dot(hy.vp - p) - 2.0);
        const double big = 4.0 * (width_ + height_);
        t_lo = std::max(t_lo, -big);
        t_hi = std::min(t_hi, big);
        // Clip to the sampled region along the line.
        double a = t_lo, b = t_hi;
        const double x0 = s_.offset.x + 1.0, x1 = s_.offset.x + s_.img.cols - 2.0;
        const double y0 = s_.offset.y + 1.0, y1 = s_.offset.y + s_.img.rows - 2.0;
        for (int axis = 0; axis < 2; ++axis) {
          const double o = axis == 0 ? p.x() : p.y(), dd = axis == 0 ? d.x() : d.y();
          const double lo = axis == 0 ? x0 : y0, hi = axis == 0 ? x1 : y1;
          if (std::abs(dd) < 1e-12) {
            if (o < lo || o > hi) return std::optional<ImageLine>();
            continue;
          }
          double ta = (lo - o) / dd, tb = (hi - o) / dd;
          if (ta > tb) std::swap(ta, tb);
          a = std::max(a, ta);
          b = std::min(b, tb);
        }
        if (vegetation_ && p_.area_edges >= 0.5)
          if (auto line = edgeByArea(p, d, a, b, sign, tau, paint, fraction)) return line;
        return refine(p, d, a, b, sign, fraction);
      };
      hy.left = edgeLine(lp, ld, -hy.polarity, &hy.fraction_left);
      hy.right = edgeLine(rp, rd, hy.polarity, &hy.fraction_right);
      if (!hy.left || !hy.right) return false;
    }
    // A far end ends the edges: where both edges go on past it (their
    // grass-pavement contrast beyond the corners, towards the vanishing
    // point), it is paint or a change of the pavement's grey, as the aiming
    // point seen through fog, which the grey level takes for an end.
    if (grey_far_end() && hy.far_line && edgeGoesOn(*hy.left, *hy.far_line, hy.vp, 1.0, hy.polarity) &&
        edgeGoesOn(*hy.right, *hy.far_line, hy.vp, -1.0, hy.polarity))
      hy.far_line.reset();
    // An end line crosses the runway: it must be near the perpendicular of
    // the edges' bisector (a fit that slid onto an edge's points is not).
    // And lean at most half as far as the edges do: seen from the runway the
    // edges themselves lie within 5 to 10 deg of that perpendicular.
    const Vector2d bis = (hy.left->direction + hy.right->direction).normalized();
    const double edge_lean = std::min(std::asin(std::min(1.0, std::abs(hy.left->direction.dot(bis)))),
                                      std::asin(std::min(1.0, std::abs(hy.right->direction.dot(bis)))));
    const double max_lean = std::sin(std::min(p_.max_end_lean_deg * kPi / 180.0, 0.5 * edge_lean));
    if (hy.near_line && std::abs(hy.near_line->direction.dot(bis)) > max_lean) hy.near_line.reset();
    if (hy.far_line && std::abs(hy.far_line->direction.dot(bis)) > max_lean) hy.far_line.reset();
    if (!hy.near_line && !hy.far_line) return false;
    if (!hy.near_line) {
      // Only the far end: the near end must be below the image, the pavement
      // filling its lower part (over the threshold, on the runway).
      const double v_low = s_.offset.y + s_.img.rows - 1.0;
      const double w_low = uAtRow(hy.right->centroid, hy.right->direction, v_low) -
                           uAtRow(hy.left->centroid, hy.left->direction, v_low);
      if (!(w_low >= 0.25 * width_)) return false;
    }
    if (hy.near_line && hy.far_line) {
      // A runway seen from height h at distance D from its near end, L long
      // and W wide, is h / W x L / (D + L) as deep in the image as its near
      // end is wide: 1.2 at 1 km on a 3 deg path, 0.48 at 86 m (21.5 m up,
      // 14R frame 684, which a ratio of 0.5 used to reject); a town band or
      // a field on the horizon is far flatter.
      const Vector2d nl = *intersectRays(hy.near_line->centroid, hy.near_line->direction, hy.left->centroid, hy.left->direction);
      const Vector2d nr = *intersectRays(hy.near_line->centroid, hy.near_line->direction, hy.right->centroid, hy.right->direction);
      const double near_width = (nr - nl).norm();
      const double depth = std::abs(hy.far_line->distance(0.5 * (nl + nr)));
      if (depth < p_.min_aspect * near_width) return false;
      if (!plausibleLength(hy, near_width)) return false;
    }
    return hy.near_line || hy.far_line;
  }

  /// Whether a hypothesis' two ends (its near one `near_width` px wide) are
  /// as wide as a runway's can be. Each
  /// end is f W / z wide in the image (z its depth along the optical axis, f
  /// the focal length in pixels), so f (1 / w_far - 1 / w_near) is
  /// (z_far - z_near) / W: the runway's length in widths (times the cosine of
  /// its angle to the optical axis, under 10 deg on an approach), whatever
  /// its width and range. The far width is taken wider by 1 px plus three
  /// sigmas of its edges (blur, the fits' scatter) and an unknown focal
  /// length as that of the widest camera (focalLowerBound): both only shorten
  /// the runway implied. (Seed 203 of the randomized worlds, a field's
  /// boundary 19.6 km out, the runway out of view: ends 5.3 and 1.2 px wide,
  /// 1015 widths long at the camera's 1545 px.)
  bool plausibleLength(const Hypothesis& hy, double near_width) const {
    const ImageLine& far = *hy.far_line;
    const auto a = intersectRays(far.centroid, far.direction, hy.left->centroid, hy.left->direction);
    const auto b = intersectRays(far.centroid, far.direction, hy.right->centroid, hy.right->direction);
    if (!a || !b || !(near_width > 0.0)) return true;
    const double var = hy.left->perpendicularVariance(*a) + hy.right->perpendicularVariance(*b);
    const double far_hi = (*b - *a).norm() + 1.0 + 3.0 * std::sqrt(var);
    const double f = p_.focal_px > 0.0 ? p_.focal_px : focalLowerBound(width_);
    return f * (1.0 / far_hi - 1.0 / near_width) <= p_.max_length_widths;
  }

 private:
  const DetectorParams& p_;
  Sampler s_;
  Sampler r_;  ///< localisation image: rows measured, edge points located
  Sampler luma_;  ///< unblurred grey level (far_end_by_grey)
  Sampler veg_;   ///< unblurred vegetation index (far_end_by_grey)
  int width_, height_;
  bool vegetation_;
  /// far_end_by_grey on the vegetation channel (the luma image is then given).
  bool grey_far_end() const { return vegetation_ && !luma_.img.empty(); }
};

/// Merges collinear segments of the same polarity (greedy, by length).
std::vector<Segment> mergeSegments(std::vector<Segment> segs) {
  std::sort(segs.begin(), segs.end(), [](const Segment& a, const Segment& b) { return a.length > b.length; });
  std::vector<Segment> out;
  std::vector<bool> used(segs.size(), false);
  for (std::size_t i = 0; i < segs.size(); ++i) {
    if (used[i]) continue;
    Segment m = segs[i];
    const Vector2d n = rightOf(m.dir);
    double t_lo = 0.0, t_hi = m.length;
    double contrast_sum = m.contrast * m.length, length_sum = m.length;
    for (std::size_t j = i + 1; j < segs.size(); ++j) {
      if (used[j] || (segs[j].contrast > 0.0) != (m.contrast > 0.0)) continue;
      if (std::abs(segs[j].dir.dot(m.dir)) < std::cos(2.0 * kPi / 180.0)) continue;
      if (std::abs(n.dot(segs[j].a - m.a)) > 1.5 || std::abs(n.dot(segs[j].b - m.a)) > 1.5) continue;
      used[j] = true;
      t_lo = std::min({t_lo, m.dir.dot(segs[j].a - m.a), m.dir.dot(segs[j].b - m.a)});
      t_hi = std::max({t_hi, m.dir.dot(segs[j].a - m.a), m.dir.dot(segs[j].b - m.a)});
      contrast_sum += segs[j].contrast * segs[j].length;
      length_sum += segs[j].length;
    }
    const Vector2d a = m.a + t_lo * m.dir, b = m.a + t_hi * m.dir;
    m.a = a;
    m.b = b;
    m.length = t_hi - t_lo;
    m.contrast = contrast_sum / length_sum;
    out.push_back(m);
  }
  return out;
}

/// Confidence of a corner in [0, 1]: the share of the profiles of its two
/// lines that gave inlier edge points, discounted when the grass-pavement
/// contrast is weak (below three times min_contrast).
double confidenceOf(const Hypothesis& hy, double edge_fraction, double end_fraction, double min_contrast) {
  const double support = std::clamp(std::min(edge_fraction, end_fraction), 0.0, 1.0);
  const double contrast = std::clamp(hy.contrast / (3.0 * min_contrast), 0.0, 1.0);
  return support * (0.5 + 0.5 * contrast);
}

/// Largest ratio of the far end's image width to the near end's.
constexpr double kMaxFarNearRatio = 0.98;

/// Median grey level under which a frame counts as under-exposed (the LFBO
/// frames: 60 to 134 in every ground cover; at -1.5 EV 30 to 47).
constexpr double kDarkMedian = 55.0;

/// Largest exposure gain: 2.5 keeps the pavement mask's threshold (30) above
/// 12 in the frame's own index, over JPEG's chroma blocking (a gain of 4 made
/// 8x8 blocks of a -1.3 EV, quality 83 frame into a runway).
constexpr double kMaxGain = 2.5;

/// The gain that brings an under-exposed frame's median grey level to 100
/// (at most kMaxGain; 1 for a frame exposed normally). The vegetation index is a colour difference and scales
/// with the exposure; the pavement mask's threshold does not.
double exposureGain(const cv::Mat& image8) {
  // Every eighth row and column (32 400 pixels of a 1920x1080 frame), the
  // grey level as cv::COLOR_BGR2GRAY weighs the channels.
  std::array<int, 256> level{};
  int n = 0;
  const int channels = image8.channels();
  for (int y = 0; y < image8.rows; y += 8) {
    const unsigned char* r = image8.ptr<unsigned char>(y);
    for (int x = 0; x < image8.cols; x += 8, ++n) {
      const unsigned char* px = r + static_cast<std::ptrdiff_t>(x) * channels;
      const int grey = channels == 3 ? (29 * px[0] + 150 * px[1] + 77 * px[2] + 128) >> 8 : px[0];
      ++level[static_cast<std::size_t>(grey)];
    }
  }
  int acc = 0, median = 255;
  for (int k = 0; k < 256; ++k)
    if ((acc += level[static_cast<std::size_t>(k)]) * 2 >= n) {
      median = k;
      break;
    }
  return median < kDarkMedian ? std::min(kMaxGain, 100.0 / std::max(1, median)) : 1.0;
}

/// Whether an 8-bit BGR image's B, G, R differ anywhere (a grey photograph
/// decoded as BGR has three equal planes): read in place, up to the first
/// pixel that differs (a colour frame's first, as a rule), not split.
bool coloured(const cv::Mat& bgr) {
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x)
      if (row[x][0] != row[x][1] || row[x][1] != row[x][2]) return true;
  }
  return false;
}

/// The image box (clipped) holding a hypothesis between its near line and
/// its far line, or the edges' vanishing point, with a margin.
cv::Rect markingBox(const Hypothesis& hy, int width, int height, double margin_px = 6.0) {
  std::vector<Vector2d> pts;
  for (const auto* end : {&hy.near_line, &hy.far_line})
    if (*end)
      for (const auto* edge : {&hy.left, &hy.right})
        if (*edge)
          if (const auto x = intersect(**edge, **end)) pts.push_back(*x);
  if (!hy.far_line && hy.left && hy.right)
    if (const auto x = intersect(*hy.left, *hy.right)) pts.push_back(*x);
  // Past the threshold: the edges down to the image's bottom.
  if (!hy.near_line && hy.left && hy.right)
    for (const auto* edge : {&hy.left, &hy.right}) {
      const Vector2d& c = (*edge)->centroid;
      const Vector2d& d = (*edge)->direction;
      if (std::abs(d.y()) > 1e-6) pts.push_back(c + d * ((height - 1.0 - c.y()) / d.y()));
    }
  if (pts.size() < 3) return {};
  double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
  for (const auto& q : pts) {
    if (!q.allFinite()) return {};
    u0 = std::min(u0, q.x());
    u1 = std::max(u1, q.x());
    v0 = std::min(v0, q.y());
    v1 = std::max(v1, q.y());
  }
  const int m = static_cast<int>(std::ceil(margin_px));
  const int x0 = std::clamp(static_cast<int>(std::floor(u0)) - m, 0, width);
  const int x1 = std::clamp(static_cast<int>(std::ceil(u1)) + m + 1, 0, width);
  const int y0 = std::clamp(static_cast<int>(std::floor(v0)) - m, 0, height);
  const int y1 = std::clamp(static_cast<int>(std::ceil(v1)) + m + 1, 0, height);
  if (x1 - x0 < 4 || y1 - y0 < 4) return {};
  return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace

const std::vector<ParameterInfo>& parameterTable() {
  using P = DetectorParams;
  static const std::vector<ParameterInfo> table = {
      {"channel", &P::channel, 0, 2, true,
       "contrast image: 0 grey (luma), 1 vegetation index 2 max(G - B, 0) (pavement, paint and concrete are grey, "
       "grass is green), 2 per frame: the vegetation index where its Otsu split between two classes is at least "
       "min_vegetation_split (green grass beside grey pavement); below it the index's runway if its markings do "
       "not contradict it, else the grey level; grey input images always "
       "use 0. With the grey level, a runway whose markings were sought and not found is not reported, and an "
       "edge the side stripes do not confirm may be a paved shoulder's (its covariance says so)"},
      {"blur_sigma_px", &P::blur_sigma_px, 0, 5, false, "Gaussian smoothing of the contrast image (px; 0: none)"},
      {"binarize", &P::binarize, 0, 1, true,
       "vegetation channel: 1 takes the straight pieces of the outlines of the binarised pavement mask "
       "(contrast <= max_pavement_level), 0 the probabilistic Hough segments of Canny edges of the contrast image"},
      {"polygon_epsilon_px", &P::polygon_epsilon_px, 0.3, 10, false,
       "binarised mask: tolerance of the polygon approximation of its outlines (px)"},
      {"closing_px", &P::closing_px, 0, 10, true,
       "radius of the morphological closing of the pavement mask (px; 0: none)"},
      {"canny_low", &P::canny_low, 1, 500, false, "Canny low hysteresis threshold (Sobel magnitude, 8-bit units)"},
      {"canny_high", &P::canny_high, 1, 1000, false, "Canny high hysteresis threshold (>= canny_low)"},
      {"hough_threshold", &P::hough_threshold, 2, 500, true, "votes a probabilistic Hough segment needs"},
      {"hough_min_length_px", &P::hough_min_length_px, 2, 2000, false, "shortest Hough segment kept (px)"},
      {"hough_max_gap_px", &P::hough_max_gap_px, 0, 100, false, "largest gap bridged within a Hough segment (px)"},
      {"min_edge_angle_deg", &P::min_edge_angle_deg, 0, 80, false,
       "smallest angle of a runway edge with the image horizontal (deg)"},
      {"tilt_scale_deg", &P::tilt_scale_deg, 1, 180, false,
       "cold start: a pair of edges whose bisector leans t from the image vertical scores exp(-(t / this)^2) "
       "(the runway being approached points at the camera; a parallel runway or a taxiway does not)"},
      {"min_width_px", &P::min_width_px, 1, 2000, false, "narrowest runway end (px) a detection may have"},
      {"min_contrast", &P::min_contrast, 1, 255, false,
       "smallest grass-to-pavement step in the contrast image (units of the 8-bit contrast image)"},
      {"max_pavement_level", &P::max_pavement_level, 0, 255, false,
       "vegetation channel only: the pavement side of an edge and the runway interior are below this level "
       "(asphalt, concrete and paint have G - B near 0; fog, being grey, keeps them there)"},
      {"profile_half_px", &P::profile_half_px, 1.5, 20, false,
       "half length of the profiles across a line that locate its edge points (px)"},
      {"profile_step_px", &P::profile_step_px, 0.25, 20, false, "spacing of the profiles along a line (px)"},
      {"corner_exclusion_px", &P::corner_exclusion_px, 0, 20, false,
       "profiles keep this far from a corner, where the two lines' edges blur together (px)"},
      {"max_residual_px", &P::max_residual_px, 0.2, 10, false,
       "edge points farther than this from the fitted line are outliers (px)"},
      {"min_line_points", &P::min_line_points, 2, 1000, true, "fewest inlier edge points of a refined line"},
      {"track_sigma_scale", &P::track_sigma_scale, 1, 20, false,
       "tracking: the search region extends this many prior sigmas around the predicted corners, and "
       "detections farther than this (Mahalanobis) from their prediction are dropped"},
      {"track_margin_px", &P::track_margin_px, 0, 500, false, "tracking: margin added to the search region (px)"},
      {"track_far_band_px", &P::track_far_band_px, 0, 4096, false,
       "tracking with only the far corners predicted (the roll-out): rows searched below the lowest predicted "
       "far corner, across the image's width (at least track_min_region_px in all; 0: down to the image bottom)"},
      {"track_min_region_px", &P::track_min_region_px, 0, 4096, false,
       "tracking: the search region is at least this wide and high (px), so that a prediction of one corner "
       "or one side still holds both edges"},
      {"refine_blur_sigma_px", &P::refine_blur_sigma_px, -1, 5, false,
       "Gaussian smoothing of the contrast image in which the runway is measured along rows (the pavement and "
       "grass levels of an edge pair, the walks to its ends) and the lines' edge points located (px; negative: "
       "blur_sigma_px, the segments'); a far end seen from the runway, under a thin band of grass, wants less "
       "than the segments of a distant runway"},
      {"sigma_floor_px", &P::sigma_floor_px, 0, 5, false, "lower bound of a line fit's residual sigma (px)"},
      {"far_end_by_grey", &P::far_end_by_grey, 0, 1, true,
       "vegetation channel: 1 also reads the grey level, to find a far end the vegetation index cannot see (a "
       "grey town or the sky right behind it, as from the runway: up from the edges to the first row mostly off "
       "the pavement) and to locate a far end seen from the runway, against a town, the sky or a thin band of "
       "grass, column by column from the pixels' pavement fractions (partial-area effect)"},
      {"area_edges", &P::area_edges, 0, 1, true,
       "vegetation channel: 1 locates the runway's edges column by column (row by row when steep) from the "
       "unblurred pixels' grass fractions between the pavement's and the grass's levels (partial-area effect; "
       "with far_end_by_grey the grey level also unmixes a painted edge line), falling back on the gradient "
       "peaks of profiles (0) where too few scan lines cross a steady edge; for anti-aliased images"},
      {"error_correlation_px", &P::error_correlation_px, 1, 1000, false,
       "edge points of a line closer than this (px) along it share their errors (blur, the texture beside the "
       "edge, what lies beyond it): a line spanning L px counts 1 + L / this independent points"},
      {"edge_quantisation_px", &P::edge_quantisation_px, 0, 1, false,
       "step (px) in which the image resolves the position of an edge along a pixel row or column, added to "
       "the line covariance as step^2 / 12: 1 for images sampled at pixel centres (hybridnav render without "
       "--msaa), 1 / N for N-sample anti-aliasing rendered (--msaa 4: 0.25), 0 for a camera whose optics "
       "blur every edge over several pixels"},
      {"line_model_sigma_px", &P::line_model_sigma_px, 0, 5, false,
       "error (px) of a fitted edge or end line at either end of its span that no number of edge points "
       "averages away (the edge's blur profile, paint and texture beside it); added to the line covariance as "
       "two independent end-point errors. 0: the fit's scatter and quantisation only"},
      {"covariance_scale", &P::covariance_scale, 0.01, 100, false,
       "factor applied to the fitted corner covariance (set by tuning for normalised errors near 1 per dof)"},
      {"max_end_lean_deg", &P::max_end_lean_deg, 1, 80, false,
       "an end line (threshold, far end) leaning more than this from the perpendicular of the edges' bisector "
       "is rejected (deg)"},
      {"min_aspect", &P::min_aspect, 0, 100, false,
       "smallest ratio of the runway's image depth (near to far end) to its near-end width when both ends are "
       "seen: about height / width for a long runway (0.3: 13.5 m above a 45 m runway, whose threshold is "
       "crossed at about 15 m; a town band on the horizon is far flatter)"},
      {"max_length_widths", &P::max_length_widths, 10, 10000, false,
       "largest runway length, in widths, that the widths of its two ends may imply when both are seen "
       "(focal length x (1 / far width - 1 / near width)): the longest runways are about 130 widths long at most "
       "(3 km x 23 m); a field's boundary far out may imply a thousand (the focal length: the camera's, see "
       "detect --camera)"},
      {"min_corner_angle_deg", &P::min_corner_angle_deg, 0, 89, false,
       "an edge and an end line crossing at a smaller angle give no corner (deg); above it the corner's "
       "covariance (max_sigma_px) decides: the far end seen from the runway crosses its edges at 5-10 deg, "
       "where an error of its row moves the corner along the edge 6-11 times as far"},
      {"max_sigma_px", &P::max_sigma_px, 0.1, 1000, false,
       "corners whose fitted sigma (major axis, before covariance_scale) exceeds this are not reported (px); an "
       "edge meeting its end line at a grazing angle, as the far end seen from the runway, gives such corners"},
      {"min_confidence", &P::min_confidence, 0, 1, false, "corners below this confidence are not reported"},
      {"markings", &P::markings, 0, 1, true,
       "1: each runway found is checked against its painted markings in the grey level (vision/markings.hpp): "
       "the side stripes along its edges (paved shoulders move an edge onto them) and the threshold stripes "
       "(a blast pad or a stopway before the threshold moves the near line to where they say, by the "
       "cross-ratio of their ends and the edges' vanishing point); 0: the pavement's outline is taken as is"},
      {"marking_contrast", &P::marking_contrast, 1, 255, false,
       "markings: a white marking exceeds the pavement beside it by at least this (8-bit grey)"},
      {"stripes_min_width_px", &P::stripes_min_width_px, 8, 4096, false,
       "markings: the threshold stripes are sought when the near end is at least this wide (px; 12 stripes of "
       "1.6 m on a 45 m runway are 1.4 px wide at 40 px)"},
      {"photometric_adapt", &P::photometric_adapt, 0, 1, true,
       "vegetation channel: 1 reads the frame's exposure off its grey level: an under-exposed frame (median "
       "grey under 55; the LFBO frames have 60 to 134) has its vegetation index scaled as if its median were "
       "100 (at most 2.5 times), so that the pavement mask's threshold keeps its meaning; 0: never"},
      {"unmarked_confidence", &P::unmarked_confidence, 0, 1, false,
       "markings: factor on the confidence of every corner of a runway whose markings were sought where a "
       "marked runway shows them and not found (threshold stripes on a near end at least stripes_min_width_px "
       "wide, side stripes on 12 or more scan lines per edge; 1: no penalty)"},
      {"min_vegetation_split", &P::min_vegetation_split, 0, 255, false,
       "channel 2: the vegetation index is the contrast image when the Otsu threshold of its histogram over the "
       "frame is at least this (the LFBO frames: 42 to 53 in every ground cover of the default world; dry, wet or "
       "bare ground, a colour cast: 0 to 28), else the grey level"},
      {"grey_line_model_sigma_px", &P::grey_line_model_sigma_px, 0, 5, false,
       "grey level: the lines' model error (line_model_sigma_px) is at least this (px): the markings place its "
       "edges and its threshold (side stripes' outer boundaries, the threshold stripes' ends by the "
       "cross-ratio), which blur and the stripes' own edges bias by a few tenths of a pixel"},
      {"noise_blur_per_dn", &P::noise_blur_per_dn, 0, 5, false,
       "the smoothing of the contrast image (blur_sigma_px and refine_blur_sigma_px) is raised to at least this "
       "times the sensor noise measured in the frame's grey level (sigma in 8-bit DN, Immerkaer's estimator); "
       "0: the parameters as set"},
      {"canny_median_factor", &P::canny_median_factor, 0, 50, false,
       "the Canny thresholds (canny_low, canny_high, in their ratio) are raised so that the high one is at least "
       "this times the median gradient magnitude of the smoothed contrast image: textured ground, whose "
       "gradients everywhere pass the thresholds set for sensor noise, gives fewer, stronger edges (the "
       "probabilistic Hough transform's time grows with their number); 0: the thresholds as set"},
  };
  return table;
}

namespace {

/// Throws std::invalid_argument when `value` is outside the parameter's range.
void checkRange(const ParameterInfo& info, double value) {
  if (value >= info.min && value <= info.max && (!info.integer || value == std::round(value))) return;
  char msg[256];
  std::snprintf(msg, sizeof msg, "detector parameter %s = %g is out of range (accepted: %s in [%g, %g])", info.name,
                value, info.integer ? "an integer" : "a number", info.min, info.max);
  throw std::invalid_argument(msg);
}

const ParameterInfo& parameterNamed(const std::string& name) {
  std::string names;
  for (const auto& info : parameterTable()) {
    if (name == info.name) return info;
    names += names.empty() ? info.name : std::string(", ") + info.name;
  }
  throw std::invalid_argument("unknown detector parameter '" + name + "' (accepted: " + names + ")");
}

}  // namespace

void validate(const DetectorParams& p) {
  for (const auto& info : parameterTable()) checkRange(info, p.*info.member);
  if (p.canny_high < p.canny_low)
    throw std::invalid_argument("detector parameter canny_high = " + std::to_string(p.canny_high) +
                                " is below canny_low = " + std::to_string(p.canny_low) + " (accepted: >= canny_low)");
}

void setParameter(DetectorParams& p, const std::string& name, double value) {
  const ParameterInfo& info = parameterNamed(name);
  checkRange(info, value);  // the range of this one; pairs are checked by validate()
  p.*info.member = value;
}

double getParameter(const DetectorParams& p, const std::string& name) { return p.*parameterNamed(name).member; }

ImageLine fitLine(const std::vector<Vector2d>& points, const std::vector<double>& weights, double sigma_floor_px) {
  if (points.size() < 2 || weights.size() != points.size())
    throw std::invalid_argument("fitLine: needs at least 2 points with one weight each");
  double sw = 0.0;
  Vector2d mean = Vector2d::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) {
    sw += weights[i];
    mean += weights[i] * points[i];
  }
  if (!(sw > 0.0)) throw std::invalid_argument("fitLine: weights must be positive");
  mean /= sw;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vector2d d = points[i] - mean;
    scatter += weights[i] * d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
  ImageLine line;
  line.centroid = mean;
  line.direction = eig.eigenvectors().col(1).normalized();
  const Vector2d n = line.normal();
  double sr2 = 0.0, st2 = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double r = n.dot(points[i] - mean), t = line.direction.dot(points[i] - mean);
    sr2 += weights[i] * r * r;
    st2 += weights[i] * t * t;
  }
  const auto count = static_cast<double>(points.size());
  // Effective sample size of the weights (Kish), for the variance of the mean.
  double sw2 = 0.0;
  for (double w : weights) sw2 += w * w;
  const double n_eff = sw * sw / sw2;
  const double dof = std::max(1.0, count - 2.0);
  double sigma2 = sr2 / sw * count / dof;
  sigma2 = std::max(sigma2, sigma_floor_px * sigma_floor_px);
  line.rms_px = std::sqrt(sr2 / sw);
  line.points = static_cast<int>(points.size());
  line.var_offset_px2 = sigma2 / n_eff;
  line.var_theta_rad2 = st2 > 0.0 ? sigma2 / (st2 / sw * n_eff) : 1e6;
  return line;
}

std::optional<Vector2d> intersect(const ImageLine& a, const ImageLine& b, Eigen::Matrix2d* cov) {
  const auto x = intersectRays(a.centroid, a.direction, b.centroid, b.direction);
  if (!x) return std::nullopt;
  if (std::abs(a.direction.x() * b.direction.y() - a.direction.y() * b.direction.x()) < 1e-3) return std::nullopt;
  if (cov) *cov = crossingCovariance(a, b, a.perpendicularVariance(*x), b.perpendicularVariance(*x));
  return x;
}

Eigen::Matrix2d crossingCovariance(const ImageLine& a, const ImageLine& b, double var_a, double var_b) {
  // n_a . dX = da, n_b . dX = db with da, db the lines' independent
  // perpendicular errors at X.
  Eigen::Matrix2d N;
  N.row(0) = a.normal().transpose();
  N.row(1) = b.normal().transpose();
  const Eigen::Matrix2d Ni = N.inverse();
  return Ni * Eigen::Vector2d(var_a, var_b).asDiagonal() * Ni.transpose();
}

const CornerDetection* Detection::find(RunwayCorner c) const {
  for (const auto& d : corners)
    if (d.corner == c) return &d;
  return nullptr;
}

namespace {

/// Any decoded photograph as the 8-bit grey or BGR image the detector
/// reads: 16-bit scaled to 8 bits (float taken as [0, 1]), BGRA without its
/// alpha, other channel counts by their first channel.
cv::Mat eightBitImage(const cv::Mat& input) {
  cv::Mat m = input;
  if (m.depth() != CV_8U) {
    double scale = 1.0;
    switch (m.depth()) {
      case CV_16U: scale = 255.0 / 65535.0; break;
      case CV_16S: scale = 255.0 / 32767.0; break;
      case CV_32F:
      case CV_64F: scale = 255.0; break;
      default: break;
    }
    cv::Mat converted;
    m.convertTo(converted, CV_8U, scale);  // saturates
    m = converted;
  }
  if (m.channels() == 4) {
    cv::Mat bgr;
    cv::cvtColor(m, bgr, cv::COLOR_BGRA2BGR);
    return bgr;
  }
  if (m.channels() != 1 && m.channels() != 3) {
    cv::Mat first;
    cv::extractChannel(m, first, 0);
    return first;
  }
  return m;
}

}  // namespace

RunwayDetector::RunwayDetector(DetectorParams params) : params_(params) { validate(params_); }

double vegetationSplit(const cv::Mat& image8) {
  if (image8.channels() != 3) return 0.0;
  cv::Mat b, g, veg;
  cv::extractChannel(image8, b, 0);
  cv::extractChannel(image8, g, 1);
  cv::resize(b, b, cv::Size(), 0.5, 0.5, cv::INTER_NEAREST);
  cv::resize(g, g, cv::Size(), 0.5, 0.5, cv::INTER_NEAREST);
  cv::subtract(g, b, veg);  // saturates at 0
  veg.convertTo(veg, CV_8U, 2.0);
  cv::Mat ignored;
  return cv::threshold(veg, ignored, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
}

namespace {

/// Median of the L2 magnitude of the 3x3 Sobel gradient of an 8-bit image
/// (Canny's own, same units), from a histogram in steps of 0.5. Computed
/// apart from Canny's: handing cv::Canny these derivatives (its dx, dy
/// overload) made the grey level's frames 20 to 40 % slower at 1920x1080.
double medianGradient(const cv::Mat& image8) {
  cv::Mat dx, dy, magnitude;
  cv::Sobel(image8, dx, CV_32F, 1, 0, 3);
  cv::Sobel(image8, dy, CV_32F, 0, 1, 3);
  cv::magnitude(dx, dy, magnitude);
  std::vector<long> histogram(4096, 0);
  for (int y = 0; y < magnitude.rows; ++y) {
    const float* row = magnitude.ptr<float>(y);
    for (int x = 0; x < magnitude.cols; ++x) ++histogram[std::min<std::size_t>(4095, static_cast<std::size_t>(2.0f * row[x]))];
  }
  const long half = static_cast<long>(magnitude.total() / 2);
  long sum = 0;
  for (std::size_t k = 0; k < histogram.size(); ++k)
    if ((sum += histogram[k]) > half) return 0.5 * static_cast<double>(k) + 0.25;
  return 0.5 * 4095.0;
}

}  // namespace

/// Standard deviation (8-bit DN) of the frame's sensor noise in its grey
/// level, by Immerkaer's estimator (J. Immerkaer, "Fast noise variance
/// estimation", CVIU 64(2), 1996): the mean absolute response to the
/// difference of two Laplacians, which cancels a locally linear image,
/// times sqrt(pi / 2) / 6. Sampled on every fourth row and column; texture
/// and edges add to it, a smoothing compression (JPEG) takes from it.
double noiseSigma(const cv::Mat& image8) {
  cv::Mat grey;
  if (image8.channels() == 3)
    cv::cvtColor(image8, grey, cv::COLOR_BGR2GRAY);
  else
    grey = image8;
  double sum = 0.0;
  long n = 0;
  for (int y = 1; y + 1 < grey.rows; y += 4) {
    const unsigned char* a = grey.ptr<unsigned char>(y - 1);
    const unsigned char* b = grey.ptr<unsigned char>(y);
    const unsigned char* c = grey.ptr<unsigned char>(y + 1);
    for (int x = 1; x + 1 < grey.cols; x += 4, ++n) {
      const int r = a[x - 1] - 2 * a[x] + a[x + 1] - 2 * (b[x - 1] - 2 * b[x] + b[x + 1]) + c[x - 1] - 2 * c[x] + c[x + 1];
      sum += std::abs(r);
    }
  }
  return n == 0 ? 0.0 : std::sqrt(kPi / 2.0) * sum / (6.0 * static_cast<double>(n));
}

Detection RunwayDetector::detectEitherChannel(const cv::Mat& image, const std::vector<CornerPrior>& priors) const {
  DetectorParams q = params_;
  // A grey image has no vegetation index: the grey level alone.
  if (image.channels() != 3 || !coloured(image)) {
    q.channel = 0;
    return RunwayDetector(q).detect(image, priors);
  }
  q.channel = 1;
  if (vegetationSplit(image) >= params_.min_vegetation_split) return RunwayDetector(q).detect(image, priors);
  // The index does not separate the ground from the pavement everywhere,
  // but may still outline the runway (a brown soil or wet ground against
  // grey pavement): it is tried first, trusted only where the markings do
  // not contradict it; where it reports nothing, the grey level.
  Detection veg = RunwayDetector(q).detect(image, priors);
  if (!veg.corners.empty() && veg.markings && veg.markings->unmarked()) {
    veg.corners.clear();
    veg.reason = "runway found but its markings were sought and not found";
  }
  if (!veg.corners.empty()) return veg;
  q.channel = 0;
  Detection grey = RunwayDetector(q).detect(image, priors);
  grey.time_ms += veg.time_ms;
  if (grey.corners.empty()) grey.reason = "vegetation index: " + veg.reason + "; grey level: " + grey.reason;
  return grey;
}

Detection RunwayDetector::detect(const cv::Mat& input, const std::vector<CornerPrior>& priors) const {
  const auto t_start = std::chrono::steady_clock::now();
  const DetectorParams& p = params_;
  Detection out;
  out.tracking = !priors.empty();
  auto finish = [&](const std::string& reason) {
    out.reason = reason;
    out.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
    return out;
  };
  if (input.empty()) throw std::invalid_argument("detect: empty image");
  const cv::Mat image = eightBitImage(input);
  const int width = image.cols, height = image.rows;
  if (p.channel >= 1.5) return detectEitherChannel(image, priors);

  // Search region.
  cv::Rect roi(0, 0, width, height);
  if (!priors.empty()) {
    double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
    for (const auto& pr : priors) {
      if (!pr.uv.allFinite() || !pr.cov_px2.allFinite()) throw std::invalid_argument("detect: prior is not finite");
      const double su = std::sqrt(std::max(pr.cov_px2(0, 0), 0.0)), sv = std::sqrt(std::max(pr.cov_px2(1, 1), 0.0));
      const double mu = p.track_sigma_scale * su + p.track_margin_px, mv = p.track_sigma_scale * sv + p.track_margin_px;
      u0 = std::min(u0, pr.uv.x() - mu);
      u1 = std::max(u1, pr.uv.x() + mu);
      v0 = std::min(v0, pr.uv.y() - mv);
      v1 = std::max(v1, pr.uv.y() + mv);
    }
    // A prediction of one side only (one corner, or both left ones) still
    // needs the other edge in the region: at least track_min_region_px wide and high.
    const double grow_u = 0.5 * std::max(0.0, p.track_min_region_px - (u1 - u0));
    const double grow_v = 0.5 * std::max(0.0, p.track_min_region_px - (v1 - v0));
    u0 -= grow_u;
    u1 += grow_u;
    v0 -= grow_v;
    v1 += grow_v;
    // Without a near-corner prediction the threshold is under the nose: the
    // runway fills the image below the far end, down to the bottom.
    const bool near_predicted = std::any_of(priors.begin(), priors.end(), [](const CornerPrior& pr) {
      return pr.corner == RunwayCorner::NearLeft || pr.corner == RunwayCorner::NearRight;
    });
    // Its edges need only a band below the far end to be found and fitted
    // (track_far_band_px rows; 0: every row down to the bottom, which costs
    // nearly a cold start).
    if (!near_predicted) {
      double far_v = -1e18;
      for (const auto& pr : priors) far_v = std::max(far_v, pr.uv.y());
      v1 = p.track_far_band_px > 0.0 ? std::max(v1, far_v + p.track_far_band_px) : height;
      u0 = std::min(u0, 0.0);
      u1 = std::max(u1, static_cast<double>(width));
    }
    const int x0 = std::clamp(static_cast<int>(std::floor(u0)), 0, width);
    const int x1 = std::clamp(static_cast<int>(std::ceil(u1)) + 1, 0, width);
    const int y0 = std::clamp(static_cast<int>(std::floor(v0)), 0, height);
    const int y1 = std::clamp(static_cast<int>(std::ceil(v1)) + 1, 0, height);
    if (x1 - x0 < 8 || y1 - y0 < 8) return finish("the predicted corners are outside the image");
    roi = cv::Rect(x0, y0, x1 - x0, y1 - y0);
  }

  // Contrast image of the region (float) and its 8-bit version for Canny.
  const cv::Mat region = image(roi);
  cv::Mat c8;
  // The vegetation index needs colour: a grey image, or a grey photograph
  // decoded as BGR (all three channels equal), takes the grey path.
  const bool colour = image.channels() == 3 && coloured(region);
  const bool vegetation = p.channel >= 0.5 && colour;
  cv::Mat ch[3];
  if (vegetation) cv::split(region, ch);  // B, G, R
  out.contrast = vegetation ? "vegetation" : "grey";
  cv::Mat lf;  // vegetation channel with far_end_by_grey: the grey image too, for the far end
  // The camera's exposure, read off the whole frame: an under-exposed frame's
  // vegetation index is brought to a normally exposed one's level.
  const double gain = p.photometric_adapt >= 0.5 ? exposureGain(image) : 1.0;
  if (vegetation) {
    cv::subtract(ch[1], ch[0], c8);  // saturates at 0
    c8.convertTo(c8, CV_8U, 2.0 * gain);
    if (p.far_end_by_grey >= 0.5) {
      cv::Mat grey;
      cv::cvtColor(region, grey, cv::COLOR_BGR2GRAY);
      // Unblurred: the far end's partial-area crossings (farEndByArea) need
      // no blur, which would spread each column's transition over more rows.
      lf = floatBlurred(grey, 0.0);
    }
  } else if (image.channels() == 3) {
    cv::cvtColor(region, c8, cv::COLOR_BGR2GRAY);
  } else {
    c8 = region.clone();
  }
  // The grey level's contrasts, too, as at a normal exposure.
  if (!vegetation && gain != 1.0) c8.convertTo(c8, CV_8U, gain);
  // Where the ends are walked to and the edge points located: the segments'
  // contrast image, or the unblurred one smoothed (in floating point) by
  // refine_blur_sigma_px. Seen from the runway, the grass beyond a far end is
  // a band of 1 to 3 px, whose two edges, blurred together, push each other's
  // gradient peaks apart (a Gaussian model of a 2 px band: 0.16 px at an
  // effective sigma of 0.95 px, blur 0.8; 0.01 px at 0.64 px, blur 0.4), and
  // whose contrast the walk to the far end may miss, while the segments of a
  // distant runway want the wider blur.
  // Sensor noise, measured on the frame, raises both smoothings
  // (noise_blur_per_dn): a Gaussian of sigma s leaves 1 / (2 sqrt(pi) s) of
  // white noise's standard deviation.
  const double noise_blur = !vegetation && p.noise_blur_per_dn > 0.0 ? p.noise_blur_per_dn * noiseSigma(image) : 0.0;
  const double blur_sigma = std::max(p.blur_sigma_px, noise_blur);
  const double refine_blur = p.refine_blur_sigma_px < 0.0 ? -1.0 : std::max(p.refine_blur_sigma_px, noise_blur);
  cv::Mat rf, vf;
  if (refine_blur >= 0.0) rf = floatBlurred(c8, refine_blur);
  // The vegetation index, unblurred, for the partial-area estimators only.
  if (vegetation && (p.far_end_by_grey >= 0.5 || p.area_edges >= 0.5)) vf = floatBlurred(c8, 0.0);
  if (blur_sigma > 0.05) cv::GaussianBlur(c8, c8, cv::Size(0, 0), blur_sigma);
  cv::Mat cf;
  c8.convertTo(cf, CV_32F);
  if (rf.empty()) rf = cf;
  std::vector<cv::Vec4i> lines;
  if (vegetation && p.binarize >= 0.5) {
    // Thesis 4.3 backbone, with the pavement mask (low vegetation index)
    // outlined exactly: field boundaries and grass texture vanish, and the
    // mask's outlines, approximated by polygons, give the straight pieces
    // (more reliable on a clean mask than the probabilistic Hough transform,
    // which misses short edges of a distant runway).
    cv::Mat mask;
    cv::threshold(c8, mask, p.max_pavement_level, 255, cv::THRESH_BINARY_INV);
    if (p.closing_px >= 1.0) {
      const int k = 2 * static_cast<int>(p.closing_px) + 1;
      cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {k, k}));
    }
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
    std::vector<cv::Point> poly;
    for (const auto& contour : contours) {
      if (contour.size() < 3) continue;
      cv::approxPolyDP(contour, poly, p.polygon_epsilon_px, true);
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const cv::Point a = poly[i], b = poly[(i + 1) % poly.size()];
        const double len = std::hypot(double(b.x - a.x), double(b.y - a.y));
        // Image-border pieces of a region cut by the search window are not edges.
        const bool on_border = (a.x == b.x && (a.x == 0 || a.x == mask.cols - 1)) ||
                               (a.y == b.y && (a.y == 0 || a.y == mask.rows - 1));
        if (len >= p.hough_min_length_px && !on_border) lines.push_back({a.x, a.y, b.x, b.y});
      }
    }
  } else {
    cv::Mat edges;
    double low = p.canny_low, high = p.canny_high;
    if (p.canny_median_factor > 0.0) {
      // The median of the L2 Sobel magnitude Canny thresholds; a runway's
      // edge (15 DN or more over a pixel or two: 60 and up) stands above
      // ground whose texture makes it 15 (seed 118, dry ground, JPEG q84:
      // 377 000 edge pixels of 1.3 million at the thresholds 10 and 30).
      const double median = medianGradient(c8);
      if (p.canny_median_factor * median > high) {
        low *= p.canny_median_factor * median / high;
        high = p.canny_median_factor * median;
      }
    }
    cv::Canny(c8, edges, low, high, 3, true);
    cv::HoughLinesP(edges, lines, 1.0, kPi / 360.0, static_cast<int>(p.hough_threshold), p.hough_min_length_px,
                    p.hough_max_gap_px);
  }
  const Sampler sampler{cf, roi.tl()};

  std::vector<Segment> segs;
  const double min_angle = p.min_edge_angle_deg * kPi / 180.0;
  for (const auto& l : lines) {
    Segment s;
    s.a = {l[0] + roi.x, l[1] + roi.y};
    s.b = {l[2] + roi.x, l[3] + roi.y};
    if (s.a.y() < s.b.y()) std::swap(s.a, s.b);
    const Vector2d d = s.b - s.a;
    s.length = d.norm();
    if (s.length < 1.0) continue;
    s.dir = d / s.length;
    if (std::asin(std::min(1.0, -s.dir.y())) < min_angle) continue;
    const Vector2d r = rightOf(s.dir);
    double left = 0.0, right = 0.0;
    for (double f : {0.25, 0.5, 0.75}) {
      const Vector2d c = s.a + f * d;
      left += sampler(c - 2.5 * r);
      right += sampler(c + 2.5 * r);
    }
    s.contrast = (left - right) / 3.0;
    if (std::abs(s.contrast) < 0.5 * p.min_contrast) continue;
    // Vegetation channel: one side must be pavement (the lower one, near 0).
    if (vegetation && std::min(left, right) / 3.0 > p.max_pavement_level) continue;
    segs.push_back(s);
  }
  segs = mergeSegments(std::move(segs));
  if (segs.size() > 300) segs.resize(300);  // longest first

  // Edge pairs.
  // Edge points within the noise's smoothing share its errors: they are
  // correlated over about two of its sigmas.
  DetectorParams pipeline_params = p;
  pipeline_params.error_correlation_px = std::max(p.error_correlation_px, 2.0 * noise_blur);
  const Pipeline pipeline(pipeline_params, cf, rf, lf, vf, roi.tl(), width, height, vegetation);
  // The edges of a flat runway meet on the horizon, which a camera looking
  // ahead holds in view or near it: a vanishing point farther than one image
  // size outside the image would put the camera looking down more steeply
  // than its field of view (a cockpit window's pillars, nearly parallel,
  // meet thousands of pixels above; a mast's sides, parallel, nowhere).
  auto nearView = [&](const Vector2d& vp) {
    return vp.x() >= -width && vp.x() <= 2.0 * width && vp.y() >= -height;
  };
  std::vector<Hypothesis> hyps;
  const std::vector<double> polarities = vegetation ? std::vector<double>{1.0} : std::vector<double>{1.0, -1.0};
  for (double pol : polarities)
    for (const Segment& L : segs) {
      if (pol * L.contrast < 0.5 * p.min_contrast) continue;  // grass (left) vs pavement (right)
      for (const Segment& R : segs) {
        if (&L == &R || -pol * R.contrast < 0.5 * p.min_contrast) continue;
        const auto vp = intersectRays(L.a, L.dir, R.a, R.dir);
        if (!vp) continue;
        const double v_bot = std::max(L.a.y(), R.a.y());
        const double v_top = std::min(L.b.y(), R.b.y());
        if (!(vp->y() < v_top - 1.0)) continue;
        // (The vegetation index: its fitted edges, below.)
        if (!vegetation && !nearView(*vp)) continue;
        const double w_bot = uAtRow(R.a, R.dir, v_bot) - uAtRow(L.a, L.dir, v_bot);
        if (!(w_bot >= p.min_width_px)) continue;
        // The segments must overlap in rows or nearly (one edge seen in pieces).
        const double overlap = std::min(L.a.y(), R.a.y()) - std::max(L.b.y(), R.b.y());
        if (overlap < -0.5 * (L.length + R.length)) continue;
        Hypothesis h;
        h.lp = L.a;
        h.ld = L.dir;
        h.rp = R.a;
        h.rd = R.dir;
        h.vp = *vp;
        h.polarity = pol;
        h.v_lo = std::max(v_top, vp->y() + 1.0);
        h.v_hi = v_bot;
        // Interior/exterior at a few rows.
        int good = 0, rows = 0;
        for (int k = 0; k < 6; ++k) {
          const double v = h.v_lo + (h.v_hi - h.v_lo) * (k + 0.5) / 6.0;
          double in, ex;
          if (!pipeline.rowSample(h, v, &in, &ex)) continue;
          ++rows;
          if (pol * (ex - in) > p.min_contrast && (!vegetation || in <= p.max_pavement_level)) ++good;
        }
        if (rows == 0 || good * 3 < rows * 2) continue;
        const Vector2d bis = (L.dir + R.dir).normalized();
        const double tilt = std::acos(std::clamp(-bis.y(), -1.0, 1.0));
        double score = (L.length + R.length) * (std::abs(L.contrast) + std::abs(R.contrast)) *
                       static_cast<double>(good) / rows * std::exp(-std::pow(tilt / (p.tilt_scale_deg * kPi / 180.0), 2));
        if (!priors.empty()) {
          // Distance of the predicted corners to the edge lines, in prior sigmas.
          double m = 0.0;
          for (const auto& pr : priors) {
            const bool is_left = pr.corner == RunwayCorner::NearLeft || pr.corner == RunwayCorner::FarLeft;
            const Vector2d& a = is_left ? L.a : R.a;
            const Vector2d& d = is_left ? L.dir : R.dir;
            const Vector2d n = rightOf(d);
            const double dist = n.dot(pr.uv - a);
            const double var = n.dot(pr.cov_px2 * n) + 1.0;
            m += dist * dist / var;
          }
          m /= static_cast<double>(priors.size());
          if (m > p.track_sigma_scale * p.track_sigma_scale) continue;
          score *= std::exp(-0.5 * m);
        }
        h.score = score;
        hyps.push_back(h);
      }
    }
  if (hyps.empty()) return finish(segs.empty() ? "no edge segment" : "no pair of runway edges");
  std::sort(hyps.begin(), hyps.end(), [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });

  // The pavement's outline against the painted markings (markings.hpp):
  // shoulders and a paved area before the threshold move it off the runway.
  auto checkMarkings = [&](Hypothesis& hy) -> std::optional<MarkingEvidence> {
    if (!(p.markings >= 0.5 && hy.left && hy.right && (hy.near_line || hy.far_line))) return std::nullopt;
    // The grey level needs the side stripes' scan lines right above the
    // near line (whether they begin there confirms the threshold): their
    // inward profiles, a third of the width long, reach below the corners.
    double margin = 6.0;
    if (!vegetation && hy.near_line)
      for (const auto* edge : {&hy.left, &hy.right})
        if (const auto x = intersect(**edge, *hy.near_line))
          if (const auto y = intersect(*(edge == &hy.left ? hy.right : hy.left), *hy.near_line))
            margin = std::max(margin, std::min(0.35 * (*x - *y).norm() + 2.0, 0.25 * height));
    const cv::Rect box = markingBox(hy, width, height, margin);
    if (box.area() <= 0) return std::nullopt;
    cv::Mat grey;
    if (image.channels() == 3)
      cv::cvtColor(image(box), grey, cv::COLOR_BGR2GRAY);
    else
      grey = image(box);
    grey.convertTo(grey, CV_32F);
    MarkingOptions mo;
    // Paint's contrast scales with the exposure as the index does (the
    // LFBO frames: gain 1, the contrast as set).
    mo.contrast_dn = p.marking_contrast / gain;
    // Markings finer than the smoothing that the frame's noise asks for
    // are not resolved there: the threshold stripes (a 25th of a 45 m
    // runway's width) are sought once 2 noise-blur sigmas wide (a bar that
    // wide keeps two thirds of its contrast), and the side stripes (a
    // 50th) once about half a sigma.
    mo.stripes_min_width_px = std::max(p.stripes_min_width_px, 50.0 * noise_blur);
    mo.sides_min_width_px = 25.0 * noise_blur;
    mo.grey = !vegetation;
    return verifyMarkings(grey, box.x, box.y, *hy.left, *hy.right, hy.near_line ? &*hy.near_line : nullptr,
                          hy.far_line ? &*hy.far_line : nullptr, mo);
  };
  // How strongly the markings confirm a runway: 2 MarkingEvidence::marked,
  // 0 unmarked (sought where a marked runway shows them, not found), 1 neither.
  auto markingRank = [](const std::optional<MarkingEvidence>& m) {
    if (!m) return 1;
    return m->marked() ? 2 : m->unmarked() ? 0 : 1;
  };
  // Refine the best few distinct hypotheses. With the vegetation index the
  // first that completes is kept (the score order is the preference order:
  // its mask holds the pavement alone). The grey level outlines every paved
  // surface alike (taxiways, aprons, shoulders, a parallel runway, a cockpit
  // window's frame): each hypothesis that completes is checked against the
  // markings, and the first of the best marked is kept.
  std::optional<Hypothesis> chosen;
  int chosen_rank = -1;
  std::vector<Hypothesis> done;
  for (std::size_t i = 0; i < hyps.size() && done.size() < 6; ++i) {
    bool duplicate = false;
    for (const auto& d : done)
      if (std::abs(d.vp.x() - hyps[i].vp.x()) < 3.0 && std::abs(d.vp.y() - hyps[i].vp.y()) < 3.0 &&
          std::abs(d.ld.dot(hyps[i].ld)) > 0.9995 && std::abs(d.rd.dot(hyps[i].rd)) > 0.9995)
        duplicate = true;
    if (duplicate) continue;
    Hypothesis h = hyps[i];
    const bool ok = pipeline.complete(h);
    done.push_back(h);
    if (!ok) continue;
    // The fitted edges too: the segments' pair may meet in view while the
    // lines fitted to the whole outline are parallel.
    if (h.left && h.right) {
      const auto vp = intersect(*h.left, *h.right);
      if (!vp || !nearView(*vp)) continue;
    }
    const auto evidence = checkMarkings(h);
    const int rank = markingRank(evidence);
    if (rank > chosen_rank) {
      chosen = h;
      chosen_rank = rank;
      out.markings = evidence;
    }
    if (vegetation || rank == 2) break;
  }
  if (!chosen) return finish("no runway end found between the edge pairs");
  Hypothesis& h = *chosen;
  out.left = h.left;
  out.right = h.right;
  out.near_line = h.near_line;
  out.far_line = h.far_line;
  // The grey level's outline has no class model: any paved or bare patch,
  // a centreline dash, a cockpit window has one. A runway it finds is
  // reported only when its markings confirm it (rank 2).
  if (!vegetation && chosen_rank < 2)
    return finish("runway outline found in the grey level but not confirmed by its painted markings");
  // The threshold stripes lie symmetric about the runway's axis (Annex 14,
  // 5.2.4: from 3 m inside each edge): their outermost ones' middle off the
  // edges' by more than half a stripe's pitch (0.04 of a 45 m runway's
  // width: one outermost stripe missed) puts an edge off the runway (seed
  // 102 frame 670: 0.575, its left corner 21.6 px off; its good frames
  // 0.500 to 0.501).
  if (!vegetation && out.markings && std::abs(out.markings->stripes_centre_fraction - 0.5) > 0.04)
    return finish("runway outline found in the grey level but its threshold stripes off its axis");
  // And they begin 3 m inside the runway's edges (outermost centres at 0.065
  // to 0.13 of its width; MarkingEvidence::stripes_extent): farther in, the
  // outline is a shoulder's (seed 203, 575 m: 0.146 and 0.201, the corners
  // 24 px off at sigma 0.4 px; the runways found: 0.085 to 0.087).
  if (!vegetation && out.markings && out.markings->stripesInsideShoulders())
    return finish("runway outline found in the grey level but its threshold stripes farther inside than a runway's");
  // Shoulders are paved alike on both sides (Annex 14, 3.2): side stripes
  // found at insets differing by more than a twentieth of the width put one
  // edge on other paint.
  if (!vegetation && out.markings && h.left && h.right && h.near_line) {
    const double a = out.markings->edge_inset_px[0], b = out.markings->edge_inset_px[1];
    const auto x = intersect(*h.left, *h.near_line), y = intersect(*h.right, *h.near_line);
    if (std::isfinite(a) && std::isfinite(b) && x && y && std::abs(a - b) > 0.05 * (*x - *y).norm())
      return finish("runway outline found in the grey level but its side stripes at different insets");
  }
  const double marking_factor = out.markings && out.markings->unmarked() ? p.unmarked_confidence : 1.0;

  // Each corner is the crossing of an edge and an end line. Its covariance is
  // that of the two fits (scaled by covariance_scale, the consistency
  // calibration) plus the lines' model error (line_model_sigma_px). A line
  // crossed by two reported corners gives both the same error, which the
  // filter, updating corner by corner, would count twice: each corner takes
  // that line's variance times the number of reported corners on it, which
  // hands the filter the shared error's information once (close in, the
  // threshold line's offset moves both near corners together).
  struct Candidate {
    CornerDetection d;
    const ImageLine* edge;
    const ImageLine* end;
  };
  std::vector<Candidate> found;
  // With the grey level, an edge is where the pavement meets the ground,
  // and paved shoulders are pavement: unless the side stripes were found
  // along it (their inset measured; the edge moved onto them or confirmed
  // where it is), the edge may be a shoulder's outer edge. Annex 14 (3.2.1)
  // asks for shoulders making a 45 m runway 60 m wide, 7.5 m a side, a sixth
  // of the width: an edge anywhere over [0, w / 6] out of the runway's
  // (second moment w^2 / 108 about the edge found) enters its variance.
  // The vegetation index takes shoulders for pavement too (seed 206 of the
  // randomized worlds, 1.6 km: the outline on the shoulders' outer edges,
  // 9 px off at sigma 0.4 px, the side stripes too faint to be found): there
  // the term applies where the grey level shows a shoulder's boundary inside
  // the edge (MarkingEvidence::inner_step) and no side stripe confirms it;
  // an unpainted runway of one shade keeps its fitted covariance.
  // The threshold stripes too far inside the edges say the same whatever
  // the side stripes seemed to confirm (seed 203, 575 m: a bright line on
  // the shoulders' outer edges).
  auto confirmedEdge = [&](int e) {
    const auto& m = out.markings;
    return m && !m->stripesInsideShoulders() && (m->edge_moved[e] || std::isfinite(m->edge_inset_px[e]));
  };
  auto shoulderPossible = [&](int e) {
    const auto& m = out.markings;
    return !vegetation || (m && (m->inner_step[e] || m->stripesInsideShoulders()));
  };
  // And on ground brighter than the pavement, an edge not moved onto its
  // side stripe may be the stripe's inner edge, the stripe as bright as the
  // ground beyond (snow): the runway's edge lies up to a stripe's width
  // further out, 0.9 m on runways 30 m wide or more (Annex 14, 5.2.7), a
  // 33rd of the width at most (second moment w^2 / 3267).
  auto shoulderVariance = [&](const ImageLine& l, const Vector2d& x) {
    const int e = &l == &*h.left ? 0 : &l == &*h.right ? 1 : -1;
    if (e < 0 || std::abs(h.left->direction.y()) < 1e-6 || std::abs(h.right->direction.y()) < 1e-6) return 0.0;
    const double w = uAtRow(h.right->centroid, h.right->direction, x.y()) - uAtRow(h.left->centroid, h.left->direction, x.y());
    if (!std::isfinite(w)) return 0.0;
    double var = confirmedEdge(e) || !shoulderPossible(e) ? 0.0 : w * w / 108.0;
    // An edge moved onto clipped paint, or onto a stripe finer than the
    // blur: its outward bias, uniform up to the bound
    // MarkingEvidence::edge_clip_bias_px or blurBiasBound (second moment
    // b^2 / 3).
    if (out.markings && out.markings->edge_moved[e])
      var += std::pow(std::max(out.markings->edge_clip_bias_px[e], out.markings->blurBiasBound(e, w)), 2) / 3.0;
    if (!vegetation && h.polarity > 0.0 && !(out.markings && out.markings->edge_moved[e])) var += w * w / 3267.0;
    return var;
  };
  auto lineVariance = [&](const ImageLine& l, const Vector2d& x) {
    const double model_sigma = vegetation ? p.line_model_sigma_px : std::max(p.line_model_sigma_px, p.grey_line_model_sigma_px);
    return p.covariance_scale * l.perpendicularVariance(x) + l.modelVariance(x, model_sigma) + shoulderVariance(l, x);
  };
  // Which checks the runway's corners failed (the order of the checks
  // below), named in the reason when none is reported.
  enum Rejection { kOutside, kGrazing, kSigma, kConfidence, kTrackGate, kUnconfirmed, kRejectionCount };
  std::array<bool, kRejectionCount> rejected{};
  auto addCorner = [&](RunwayCorner c, const ImageLine& edge, double ef, const ImageLine& end, double nf) {
    Eigen::Matrix2d cov;
    const auto x = intersect(edge, end, &cov);
    // Lines that do not cross (or not finitely) count with those crossing outside the image.
    if (!x || !x->allFinite() || !(x->x() >= 0.0 && x->x() <= width - 1.0 && x->y() >= 0.0 && x->y() <= height - 1.0)) {
      rejected[kOutside] = true;
      return;
    }
    // The lines must cross at a well-conditioned angle.
    const double sin_angle = std::abs(edge.direction.x() * end.direction.y() - edge.direction.y() * end.direction.x());
    if (sin_angle < std::sin(p.min_corner_angle_deg * kPi / 180.0)) {
      rejected[kGrazing] = true;
      return;
    }
    CornerDetection d;
    d.corner = c;
    d.uv = *x;
    // An ill-conditioned corner (an edge meeting its end line at a grazing
    // angle, as the far end seen from the runway) is not reported. The gate
    // reads the fitted covariance, before covariance_scale and the model
    // error: calibrating the reported covariance does not change which
    // corners are reported (and tune may share one detector run between
    // scales).
    if (!(std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()(1)) <= p.max_sigma_px)) {
      rejected[kSigma] = true;
      return;
    }
    d.cov_px2 = crossingCovariance(edge, end, lineVariance(edge, *x), lineVariance(end, *x));
    d.confidence = marking_factor * confidenceOf(h, ef, nf, p.min_contrast);
    if (d.confidence < p.min_confidence) {
      rejected[kConfidence] = true;
      return;
    }
    // The tracking gate reads the covariance before the shared lines'
    // multiplicities (which depend on the corners that pass it): stricter
    // than the filter's own gate on the reported covariance.
    for (const auto& pr : priors)
      if (pr.corner == c) {
        const Vector2d e = d.uv - pr.uv;
        const double m2 = e.dot((pr.cov_px2 + d.cov_px2).inverse() * e);
        if (!(m2 <= p.track_sigma_scale * p.track_sigma_scale)) {
          rejected[kTrackGate] = true;
          return;
        }
      }
    found.push_back({d, &edge, &end});
  };
  // With the grey level, the markings confirm the near corners only: the
  // threshold where its stripes or the side stripes' start put it (a blast
  // pad or a stopway before it is pavement too), the far end not at all.
  const bool near_reported = vegetation || (out.markings && out.markings->thresholdConfirmed());
  if (!near_reported || (!vegetation && h.far_line)) rejected[kUnconfirmed] = true;
  if (h.near_line && near_reported) {
    addCorner(RunwayCorner::NearLeft, *h.left, h.fraction_left, *h.near_line, h.fraction_near);
    addCorner(RunwayCorner::NearRight, *h.right, h.fraction_right, *h.near_line, h.fraction_near);
  }
  if (h.far_line && vegetation) {
    addCorner(RunwayCorner::FarLeft, *h.left, h.fraction_left, *h.far_line, h.fraction_far);
    addCorner(RunwayCorner::FarRight, *h.right, h.fraction_right, *h.far_line, h.fraction_far);
  }
  auto sharing = [&](const ImageLine* l) {
    return static_cast<double>(std::count_if(found.begin(), found.end(),
                                             [&](const Candidate& o) { return o.edge == l || o.end == l; }));
  };
  for (Candidate& f : found) {
    f.d.cov_px2 = crossingCovariance(*f.edge, *f.end, sharing(f.edge) * lineVariance(*f.edge, f.d.uv),
                                     sharing(f.end) * lineVariance(*f.end, f.d.uv));
    out.corners.push_back(f.d);
  }
  // A runway end narrower than min_width_px is not a detection.
  if (out.corners.size() >= 2) {
    const auto* nl = out.find(RunwayCorner::NearLeft);
    const auto* nr = out.find(RunwayCorner::NearRight);
    if (nl && nr && (nr->uv - nl->uv).norm() < p.min_width_px) {
      out.corners.clear();
      return finish("runway found but its near end narrower than min_width_px");
    }
    // Seen from the approach the far end is farther, so narrower, than the
    // near one, by the ratio of their ranges (0.87 for a 3 km runway from
    // 20 km): a quadrilateral as wide at both ends is not a runway (8x8 JPEG
    // blocks, amplified, make such rectangles).
    const auto* fl = out.find(RunwayCorner::FarLeft);
    const auto* fr = out.find(RunwayCorner::FarRight);
    if (nl && nr && fl && fr && !((fr->uv - fl->uv).norm() < kMaxFarNearRatio * (nr->uv - nl->uv).norm())) {
      out.corners.clear();
      return finish("both ends equally wide: not a runway seen from its approach");
    }
  }
  if (!out.corners.empty()) return finish("");
  static constexpr std::array<const char*, kRejectionCount> kWhy = {
      "no crossing inside the image", "edge and end line crossing under min_corner_angle_deg",
      "fitted sigma over max_sigma_px", "confidence under min_confidence", "outside the tracking gate",
      "grey level: an end the markings do not confirm"};
  std::string why;
  for (std::size_t k = 0; k < kWhy.size(); ++k)
    if (rejected[k]) why += (why.empty() ? "" : ", ") + std::string(kWhy[k]);
  return finish(why.empty() ? "runway found but no end line crosses its edges"
                            : "runway found but no corner reported: " + why);
}

}  // namespace hybridnav::vision
