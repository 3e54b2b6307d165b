// The marking verification (vision/markings.hpp) on a metric synthetic
// approach: a pinhole camera over a flat runway drawn from its Annex 14
// markings (side stripes, threshold stripes), with paved shoulders and a
// blast pad lighter than the runway, anti-aliased by drawing at 8x. The
// detector takes the pavement's outline; the markings must put the corners
// back on the runway, with covariances that cover the remaining error.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "hybridnav/vision/detector.hpp"
#include "hybridnav/vision/markings.hpp"

using namespace hybridnav;
using Eigen::Matrix2d;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

struct Approach {
  double range_m = 600.0;    // camera to the threshold, along the runway
  double lateral_m = 3.0;    // camera right of the centreline
  double height_m = 46.0;    // above the runway
  double yaw_deg = 1.0;      // heading right of the runway's
  double width_m = 45.0;
  double length_m = 3000.0;
  double shoulder_m = 0.0;   // paved shoulders each side
  double blast_pad_m = 0.0;  // paved area before the threshold
  bool markings = true;      // side and threshold stripes
  bool side_stripes = true;  // with markings: the side stripes too
  bool shoulder_lines = false;  // with markings: stripes on the shoulders' outer edges instead
  bool threshold_stripes = true;  // with markings: the threshold stripes too
  bool touchdown_pairs = false;   // with markings: a touchdown zone's pair of bars, 150 m in (Annex 14, 5.2.6)
  cv::Scalar ground{60, 120, 95};  // B, G, R: grass
  cv::Scalar shoulder_colour{135, 138, 140};  // shoulders and blast pad: concrete
};

constexpr int kWidth = 800, kHeight = 600;
constexpr double kFocal = 1000.0, kCu = 399.5, kCv = 299.5;

/// Image of a runway point (s along from the threshold, l right of the axis),
/// the camera looking at the runway point 300 m past the threshold.
Vector2d project(const Approach& a, double s, double l) {
  const Vector3d camera(-a.range_m, a.lateral_m, -a.height_m);  // x along, y right, z down
  const double pitch = std::atan2(a.height_m, a.range_m + 300.0), yaw = a.yaw_deg * M_PI / 180.0;
  const Vector3d fwd(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
  const Vector3d right(-std::sin(yaw), std::cos(yaw), 0.0);
  const Vector3d down = fwd.cross(right);
  const Vector3d q = Vector3d(s, l, 0.0) - camera;
  return {kCu + kFocal * right.dot(q) / fwd.dot(q), kCv + kFocal * down.dot(q) / fwd.dot(q)};
}

/// Threshold stripes of a 45 m runway as the renderer draws them (Annex 14,
/// 5.2.4): 12, within 3 m of the edges, a double space at the centre.
std::vector<std::pair<double, double>> stripeSpans(double width_m) {
  const int per_side = 6;
  const double span = 0.5 * width_m - 3.0;
  const double stripe = std::min(1.8, 0.5 * span / per_side), space = span / per_side - stripe;
  std::vector<std::pair<double, double>> out;
  for (int side = -1; side <= 1; side += 2)
    for (int k = 0; k < per_side; ++k) {
      const double inner = space + k * (stripe + space);
      out.emplace_back(side * inner, side * (inner + stripe));
    }
  return out;
}

cv::Mat render(const Approach& a) {
  constexpr int kScale = 8;
  cv::Mat big(kHeight * kScale, kWidth * kScale, CV_8UC3, a.ground);
  big(cv::Rect(0, 0, big.cols, 120 * kScale)).setTo(cv::Scalar(220, 180, 140));  // sky band
  auto rect = [&](double s0, double s1, double l0, double l1, const cv::Scalar& colour) {
    std::vector<cv::Point> quad;
    for (const auto& [s, l] : {std::pair{s0, l0}, std::pair{s1, l0}, std::pair{s1, l1}, std::pair{s0, l1}}) {
      const Vector2d p = project(a, s, l);
      quad.emplace_back(static_cast<int>(std::lround((p.x() + 0.5) * kScale * 16.0)),
                        static_cast<int>(std::lround((p.y() + 0.5) * kScale * 16.0)));
    }
    cv::fillConvexPoly(big, quad, colour, cv::LINE_8, 4);
  };
  const double half = 0.5 * a.width_m;
  const cv::Scalar concrete = a.shoulder_colour, asphalt(74, 74, 78), white(228, 232, 232);
  if (a.shoulder_m > 0.0) {
    rect(-a.blast_pad_m, a.length_m + a.blast_pad_m, -half - a.shoulder_m, -half, concrete);
    rect(-a.blast_pad_m, a.length_m + a.blast_pad_m, half, half + a.shoulder_m, concrete);
  }
  if (a.blast_pad_m > 0.0) {
    rect(-a.blast_pad_m, 0.0, -half, half, concrete);
    rect(a.length_m, a.length_m + a.blast_pad_m, -half, half, concrete);
  }
  rect(0.0, a.length_m, -half, half, asphalt);
  if (a.markings) {
    if (a.side_stripes) {
      rect(0.0, a.length_m, -half, -half + 0.9, white);
      rect(0.0, a.length_m, half - 0.9, half, white);
    }
    if (a.shoulder_lines) {
      const double outer = half + a.shoulder_m;
      rect(0.0, a.length_m, -outer, -outer + 0.9, white);
      rect(0.0, a.length_m, outer - 0.9, outer, white);
    }
    if (a.threshold_stripes)
      for (const auto& [l0, l1] : stripeSpans(a.width_m)) rect(6.0, 36.0, l0, l1, white);
    if (a.touchdown_pairs)
      for (const double side : {-1.0, 1.0}) rect(150.0, 172.5, side * 9.0, side * 15.0, white);
    for (double s = 75.0; s + 30.0 <= a.length_m - 75.0; s += 50.0) rect(s, s + 30.0, -0.45, 0.45, white);
  }
  cv::Mat small;
  cv::resize(big, small, cv::Size(kWidth, kHeight), 0.0, 0.0, cv::INTER_AREA);
  return small;
}

Vector2d truth(const Approach& a, geometry::RunwayCorner c) {
  const double half = 0.5 * a.width_m;
  switch (c) {
    case geometry::RunwayCorner::NearLeft: return project(a, 0.0, -half);
    case geometry::RunwayCorner::NearRight: return project(a, 0.0, half);
    case geometry::RunwayCorner::FarLeft: return project(a, a.length_m, -half);
    default: return project(a, a.length_m, half);
  }
}

vision::DetectorParams params(bool markings) {
  vision::DetectorParams p;  // the shipped anti-aliased frames' base (assets/detector/msaa4.yaml)
  p.edge_quantisation_px = 0.25;
  p.far_end_by_grey = 1;
  p.area_edges = 1;
  p.blur_sigma_px = 0.4;
  p.refine_blur_sigma_px = 0.4;
  p.max_pavement_level = 30;
  p.profile_half_px = 3;
  p.error_correlation_px = 1;
  p.covariance_scale = 2;
  p.max_sigma_px = 1;
  p.markings = markings ? 1 : 0;
  return p;
}

double nees(const vision::CornerDetection& c, const Vector2d& t) {
  const Vector2d e = c.uv - t;
  return e.dot(c.cov_px2.inverse() * e);
}

/// Both near corners found, each within its covariance (NEES under 13.8,
/// the 99.9 % gate of 2 dof).
void checkNearCornersHonest(const vision::Detection& d, const Approach& a) {
  for (const geometry::RunwayCorner c : {geometry::RunwayCorner::NearLeft, geometry::RunwayCorner::NearRight}) {
    const auto* found = d.find(c);
    REQUIRE(found);
    const Vector2d t = truth(a, c);
    INFO(geometry::cornerName(c) << " error " << (found->uv - t).transpose() << ", nees " << nees(*found, t));
    CHECK(nees(*found, t) < 13.8);
  }
}

}  // namespace

TEST_CASE("markings: a plain runway is confirmed, its corners unchanged", "[vision][markings]") {
  for (const double range : {450.0, 900.0}) {
    Approach a;
    a.range_m = range;
    a.height_m = 15.0 + range * std::tan(3.0 * M_PI / 180.0);
    const cv::Mat image = render(a);
    const vision::Detection off = vision::RunwayDetector(params(false)).detect(image);
    const vision::Detection on = vision::RunwayDetector(params(true)).detect(image);
    INFO("range " << range << " m: " << on.reason);
    REQUIRE(on.markings);
    INFO(on.markings->summary());
    CHECK(on.markings->stripes_searched);
    CHECK(on.markings->stripes_found);
    CHECK(on.markings->stripe_count == 12);
    // The stripes put the threshold where the pavement starts, within their
    // own uncertainty.
    CHECK(std::abs(on.markings->threshold_shift_px) < 3.0 * on.markings->threshold_sigma_px + 0.3);
    CHECK(!on.markings->near_moved);
    CHECK(!on.markings->edge_moved[0]);
    CHECK(!on.markings->edge_moved[1]);
    REQUIRE(on.corners.size() == off.corners.size());
    REQUIRE(on.corners.size() >= 2);
    for (std::size_t i = 0; i < on.corners.size(); ++i) {
      CHECK(on.corners[i].uv == off.corners[i].uv);
      CHECK(on.corners[i].confidence == off.corners[i].confidence);
      CHECK((on.corners[i].uv - truth(a, on.corners[i].corner)).norm() < 0.5);
    }
  }
}

TEST_CASE("markings: shoulders and a blast pad are not the runway", "[vision][markings]") {
  struct Case {
    double shoulder, pad, range;
  };
  for (const Case& k : {Case{7.5, 0.0, 600.0}, Case{0.0, 120.0, 600.0}, Case{7.5, 120.0, 450.0},
                        Case{7.5, 120.0, 900.0}, Case{10.0, 250.0, 450.0}}) {
    Approach a;
    a.shoulder_m = k.shoulder;
    a.blast_pad_m = k.pad;
    a.range_m = k.range;
    a.height_m = 15.0 + k.range * std::tan(3.0 * M_PI / 180.0);
    const cv::Mat image = render(a);
    INFO("shoulders " << k.shoulder << " m, blast pad " << k.pad << " m, range " << k.range << " m");
    // The pavement's outline alone puts the near corners off the runway.
    const vision::Detection off = vision::RunwayDetector(params(false)).detect(image);
    double worst_off = 0.0;
    for (const auto& c : off.corners) worst_off = std::max(worst_off, (c.uv - truth(a, c.corner)).norm());
    CHECK(worst_off > 3.0);
    const vision::Detection on = vision::RunwayDetector(params(true)).detect(image);
    INFO(on.reason);
    REQUIRE(on.markings);
    INFO(on.markings->summary());
    CHECK(on.markings->near_moved == (k.pad > 0.0));
    CHECK(on.markings->edge_moved[0] == (k.shoulder > 0.0));
    CHECK(on.markings->edge_moved[1] == (k.shoulder > 0.0));
    for (const auto& c : on.corners) UNSCOPED_INFO(geometry::cornerName(c.corner) << " at " << c.uv.transpose());
    const auto* nl = on.find(geometry::RunwayCorner::NearLeft);
    const auto* nr = on.find(geometry::RunwayCorner::NearRight);
    REQUIRE(nl);
    REQUIRE(nr);
    for (const auto* c : {nl, nr}) {
      const Vector2d t = truth(a, c->corner);
      INFO(geometry::cornerName(c->corner) << " at " << c->uv.transpose() << ", truth " << t.transpose());
      INFO("covariance " << c->cov_px2);
      CHECK((c->uv - t).norm() < 0.6);
      CHECK(nees(*c, t) < 13.8);  // chi-square, 2 dof, 99.9 %
    }
  }
}

TEST_CASE("markings: a wide runway without threshold stripes is reported with less confidence", "[vision][markings]") {
  Approach a;
  a.markings = false;
  const cv::Mat image = render(a);
  const vision::Detection off = vision::RunwayDetector(params(false)).detect(image);
  const vision::Detection on = vision::RunwayDetector(params(true)).detect(image);
  REQUIRE(on.markings);
  CHECK(on.markings->stripes_searched);
  CHECK(!on.markings->stripes_found);
  REQUIRE(on.corners.size() == off.corners.size());
  REQUIRE(!on.corners.empty());
  for (std::size_t i = 0; i < on.corners.size(); ++i) {
    CHECK(on.corners[i].uv == off.corners[i].uv);
    CHECK(on.corners[i].confidence == Approx(params(true).unmarked_confidence * off.corners[i].confidence));
  }
  // At 3 km the threshold stripes are not resolved (not sought), the side
  // stripes are: a marked runway keeps its confidence, an unmarked one (a
  // road, a field's outline) does not.
  for (const bool marked : {true, false}) {
    Approach far;
    far.range_m = 3000.0;
    far.height_m = 15.0 + 3000.0 * std::tan(3.0 * M_PI / 180.0);
    far.markings = marked;
    const cv::Mat image3 = render(far);
    const vision::Detection d = vision::RunwayDetector(params(true)).detect(image3);
    const vision::Detection d_off = vision::RunwayDetector(params(false)).detect(image3);
    REQUIRE(d.markings);
    INFO((marked ? "marked: " : "unmarked: ") << d.markings->summary());
    CHECK(!d.markings->stripes_searched);
    CHECK(d.markings->unmarked() == !marked);
    REQUIRE(d.corners.size() == d_off.corners.size());
    REQUIRE(!d.corners.empty());
    for (std::size_t i = 0; i < d.corners.size(); ++i)
      CHECK(d.corners[i].confidence ==
            Approx((marked ? 1.0 : params(true).unmarked_confidence) * d_off.corners[i].confidence));
  }
}

TEST_CASE("markings: bad input leaves the lines alone", "[vision][markings]") {
  vision::ImageLine left, right, near_line;
  left.centroid = {300.0, 400.0};
  left.direction = Vector2d(0.2, -1.0).normalized();
  right.centroid = {400.0, 400.0};
  right.direction = Vector2d(-0.2, -1.0).normalized();
  near_line.centroid = {350.0, 450.0};
  near_line.direction = {1.0, 0.0};
  const vision::ImageLine l0 = left, r0 = right, n0 = near_line;
  // No image, the wrong type, no end line: nothing measured, nothing moved.
  for (const cv::Mat& grey : {cv::Mat(), cv::Mat(600, 800, CV_8U, cv::Scalar(90))}) {
    const vision::MarkingEvidence ev = vision::verifyMarkings(grey, 0, 0, left, right, &near_line, nullptr);
    CHECK(!ev.stripes_searched);
    CHECK(ev.edge_scans[0] == 0);
  }
  const cv::Mat flat(600, 800, CV_32F, cv::Scalar(90.0f));
  CHECK(vision::verifyMarkings(flat, 0, 0, left, right, nullptr, nullptr).edge_scans[0] == 0);
  // A flat grey image: searched, nothing found, nothing moved.
  const vision::MarkingEvidence ev = vision::verifyMarkings(flat, 0, 0, left, right, &near_line, nullptr);
  CHECK(ev.stripes_searched);
  CHECK(!ev.stripes_found);
  CHECK(ev.edge_found[0] == 0);
  CHECK(left.centroid == l0.centroid);
  CHECK(right.centroid == r0.centroid);
  CHECK(near_line.centroid == n0.centroid);
  CHECK(!ev.summary().empty());
}

TEST_CASE("markings: where only the side stripes are resolved, a blast pad widens the near line's uncertainty",
          "[vision][markings]") {
  // From 2 to 3 km the threshold stripes (1.8 m) are under 1.2 px and not
  // sought; the side stripes still are found, from the threshold on. The
  // pavement's start is then only a bound on where the runway starts: the
  // near line must move into the interval, with a variance that covers the
  // threshold, and corners that stay confident must be right.
  for (const double range : {2000.0, 2600.0}) {
    for (const double pad : {0.0, 250.0}) {
      Approach a;
      a.blast_pad_m = pad;
      a.range_m = range;
      a.lateral_m = 0.0;
      a.height_m = 15.0 + range * std::tan(3.0 * M_PI / 180.0);
      const cv::Mat image = render(a);
      INFO("range " << range << " m, blast pad " << pad << " m");
      const vision::Detection on = vision::RunwayDetector(params(true)).detect(image);
      const vision::Detection off = vision::RunwayDetector(params(false)).detect(image);
      REQUIRE(on.markings);
      INFO(on.markings->summary());
      CHECK(!on.markings->stripes_found);
      if (pad == 0.0) {
        // A plain runway: nothing moves.
        CHECK(!on.markings->near_moved_to_sides);
        REQUIRE(on.corners.size() == off.corners.size());
        for (std::size_t i = 0; i < on.corners.size(); ++i) CHECK(on.corners[i].uv == off.corners[i].uv);
        continue;
      }
      CHECK(on.markings->near_moved_to_sides);
      REQUIRE(on.near_line);
      REQUIRE(off.near_line);
      // At the runway's axis: the threshold's image, the pavement's start,
      // and the moved near line between them, its sigma covering both.
      const Vector2d t0 = project(a, 0.0, 0.0), start = project(a, -pad, 0.0);
      const double to_threshold = on.near_line->distance(t0);
      const double sigma = std::sqrt(on.near_line->var_offset_px2);
      INFO("threshold " << t0.transpose() << ", pad start " << start.transpose() << ", near line "
                        << to_threshold << " px from the threshold, sigma " << sigma << " px");
      CHECK(std::abs(off.near_line->distance(t0)) > 3.0 * std::sqrt(off.near_line->var_offset_px2));
      CHECK(std::abs(to_threshold) < 2.0 * sigma);
      // The near corners, if still reported, are covered. (The far end's own
      // pad moves the far line, which nothing here corrects.)
      for (const auto corner : {geometry::RunwayCorner::NearLeft, geometry::RunwayCorner::NearRight})
        if (const auto* c = on.find(corner)) {
          const Vector2d t = truth(a, corner);
          INFO(geometry::cornerName(corner) << " at " << c->uv.transpose() << ", truth " << t.transpose());
          CHECK(nees(*c, t) < 13.8);  // chi-square, 2 dof, 99.9 %
        }
    }
  }
}

namespace {

/// Bare ground as the randomized worlds draw it where the vegetation index
/// fails: a brown soil (its G - B a third of grass's), lighter than asphalt;
/// and wet ground, darker than it (as is most ground under haze or at a
/// dark exposure in those worlds).
const cv::Scalar kSoil(88, 104, 122);
const cv::Scalar kWet(40, 53, 45);
/// Ground under a bluish haze or white-balance cast: no green left at all.
const cv::Scalar kHazy(70, 60, 64);

/// The base above with the contrast image chosen per frame (2) or the grey
/// level (0), smoothed by the measured noise
/// (assets/detector/msaa4_any_ground.yaml: channel 2).
vision::DetectorParams anyGround(double channel = 2) {
  vision::DetectorParams p = params(true);
  p.channel = channel;
  p.noise_blur_per_dn = 0.4;
  return p;
}

}  // namespace

TEST_CASE("vegetation split: green grass splits from the pavement, bare soil does not", "[vision][markings]") {
  Approach a;
  const double green = vision::vegetationSplit(render(a));
  a.ground = kSoil;
  const double soil = vision::vegetationSplit(render(a));
  a.ground = kWet;
  const double wet = vision::vegetationSplit(render(a));
  INFO("green " << green << ", soil " << soil << ", wet " << wet);
  CHECK(green >= 35.0);
  CHECK(soil < 35.0);
  CHECK(wet < 35.0);
  cv::Mat grey;
  cv::cvtColor(render(a), grey, cv::COLOR_BGR2GRAY);
  CHECK(vision::vegetationSplit(grey) == 0.0);
}

TEST_CASE("noise sigma: Immerkaer's estimate of white noise on a smooth image", "[vision][statistics]") {
  cv::Mat image(600, 800, CV_8UC1);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) image.at<unsigned char>(y, x) = static_cast<unsigned char>(60 + x / 10 + y / 20);
  CHECK(vision::noiseSigma(image) < 0.3);  // a ramp: the Laplacians cancel it (rounding leaves a little)
  cv::Mat noise(image.size(), CV_32F);
  cv::RNG rng(20261225);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 5.0);
  cv::Mat noisy;
  image.convertTo(noisy, CV_32F);
  noisy += noise;
  noisy.convertTo(noisy, CV_8U);  // rounds: adds 1/12 DN^2
  const double sigma = vision::noiseSigma(noisy);
  INFO("sigma " << sigma);
  CHECK(std::abs(sigma - std::sqrt(25.0 + 1.0 / 12.0)) < 0.25);
}

TEST_CASE("grey level on bare ground: confirmed by the markings, the near corners", "[vision][markings]") {
  // A runway brighter than the wet ground around it, and darker than the
  // soil: there its white side stripes are brighter than both, and the
  // outline is found at their inner edge, the stripe's outer boundary (the
  // runway's edge) outside it. The grey level alone (channel 0); channel 2
  // takes it where the index finds nothing (below).
  for (const cv::Scalar& ground : {kWet, kSoil})
  for (const double range : {450.0, 900.0}) {
    Approach a;
    a.range_m = range;
    a.height_m = 15.0 + range * std::tan(3.0 * M_PI / 180.0);
    a.ground = ground;
    const cv::Mat image = render(a);
    const vision::Detection d = vision::RunwayDetector(anyGround(0)).detect(image);
    INFO("ground " << ground << ", range " << range << ": " << d.reason << " / " << (d.markings ? d.markings->summary() : "no markings"));
    CHECK(d.contrast == "grey");
    // The threshold stripes' middle on the axis (a wrong edge moves it).
    REQUIRE(d.markings);
    if (d.markings->stripes_found) CHECK(std::abs(d.markings->stripes_centre_fraction - 0.5) < 0.01);
    REQUIRE(d.corners.size() == 2);
    CHECK(d.find(geometry::RunwayCorner::NearLeft));
    CHECK(d.find(geometry::RunwayCorner::NearRight));
    for (const auto& c : d.corners) {
      const Vector2d t = truth(a, c.corner);
      INFO("corner " << geometry::cornerName(c.corner) << " error " << (c.uv - t).norm() << " px, nees " << nees(c, t));
      // Within half a pixel, covered by the covariance (without the model
      // error grey_line_model_sigma_px NEES was 16 to 42 here), and not
      // swollen by it: an edge moved onto its side stripe has the stripe
      // points' extent as its span (without it the model error grew with
      // the squared distance from their centroid: sigma_u 9 to 18 px).
      CHECK((c.uv - t).norm() < 0.5);
      CHECK(nees(c, t) < 13.8);  // chi-square 2 dof, 99.9 %
      CHECK(c.cov_px2(0, 0) < 1.0);
    }
  }
}

TEST_CASE("channel 2 on bare ground: an unmarked runway or a blast pad the markings do not place is not reported",
          "[vision][markings]") {
  Approach a;
  a.range_m = 900.0;
  a.height_m = 15.0 + a.range_m * std::tan(3.0 * M_PI / 180.0);
  a.ground = kWet;
  a.markings = false;
  const vision::Detection plain = vision::RunwayDetector(anyGround()).detect(render(a));
  INFO(plain.reason);
  CHECK(plain.corners.empty());
  // Marked, behind a 120 m blast pad (10.6 px of pavement before the
  // threshold): the threshold stripes put the near corners on the runway.
  a.markings = true;
  a.blast_pad_m = 120.0;
  const vision::Detection pad = vision::RunwayDetector(anyGround()).detect(render(a));
  INFO(pad.reason << " / " << (pad.markings ? pad.markings->summary() : "no markings"));
  REQUIRE(pad.markings);
  CHECK(pad.markings->stripes_found);
  CHECK(pad.find(geometry::RunwayCorner::NearLeft));
  CHECK(pad.find(geometry::RunwayCorner::NearRight));
  for (const auto& c : pad.corners) {
    const Vector2d t = truth(a, c.corner);
    INFO("corner " << geometry::cornerName(c.corner) << " error " << (c.uv - t).norm() << " px");
    CHECK((c.uv - t).norm() < 0.5);
  }
}

TEST_CASE("channel 2: the vegetation index where it outlines the runway, else the grey level", "[vision][markings]") {
  Approach a;
  a.range_m = 900.0;
  a.height_m = 15.0 + a.range_m * std::tan(3.0 * M_PI / 180.0);
  for (const cv::Scalar& ground : {kSoil, kHazy}) {
    a.ground = ground;
    const cv::Mat image = render(a);
    const vision::Detection d = vision::RunwayDetector(anyGround()).detect(image);
    INFO("ground " << ground << ": " << d.reason);
    // The soil's brown still reads as vegetation to the index (its split is
    // low, but the pavement's outline holds, confirmed by the markings); the
    // haze's blue leaves it nothing, and the grey level takes over.
    CHECK(d.contrast == (ground == kSoil ? "vegetation" : "grey"));
    CHECK(vision::vegetationSplit(image) < 35.0);
    REQUIRE(d.find(geometry::RunwayCorner::NearLeft));
    REQUIRE(d.find(geometry::RunwayCorner::NearRight));
    for (const auto& c : d.corners) CHECK((c.uv - truth(a, c.corner)).norm() < 0.5);
  }
}

TEST_CASE("markings: threshold stripes farther inside the edges than a runway's say the outline is a shoulder's",
          "[vision][markings]") {
  // The outermost stripes' centres 3.9 m inside a 45 m runway's edges
  // (0.087 of its width); with 7.5 m shoulders in the outline, lines
  // painted on their outer edges and none on the runway's (the side stripes
  // seem to confirm the outline), (7.5 + 3.9) / 60 = 0.19.
  Approach plain;
  const vision::Detection own = vision::RunwayDetector(params(true)).detect(render(plain));
  REQUIRE(own.markings);
  INFO(own.markings->summary());
  CHECK(own.markings->stripes_extent[0] == Approx(3.9 / 45.0).margin(0.01));
  CHECK(own.markings->stripes_extent[1] == Approx(1.0 - 3.9 / 45.0).margin(0.01));
  CHECK_FALSE(own.markings->stripesInsideShoulders());
  Approach a;
  a.shoulder_m = 7.5;
  a.side_stripes = false;
  a.shoulder_lines = true;
  const cv::Mat image = render(a);
  const vision::Detection d = vision::RunwayDetector(params(true)).detect(image);
  REQUIRE(d.markings);
  INFO(d.markings->summary());
  CHECK(d.markings->stripes_extent[0] == Approx(11.4 / 60.0).margin(0.015));
  CHECK(d.markings->stripesInsideShoulders());
  CHECK(std::isfinite(d.markings->edge_inset_px[0]));  // "confirmed" by the shoulders' lines
  // The vegetation index reports the shoulders' corners, their covariance
  // covering the shoulder.
  REQUIRE(d.find(geometry::RunwayCorner::NearLeft));
  REQUIRE(d.find(geometry::RunwayCorner::NearRight));
  for (const auto& c : d.corners) {
    if (c.corner != geometry::RunwayCorner::NearLeft && c.corner != geometry::RunwayCorner::NearRight) continue;
    const Vector2d t = truth(a, c.corner);
    INFO(geometry::cornerName(c.corner) << " error " << (c.uv - t).norm() << " px, nees " << nees(c, t));
    CHECK((c.uv - t).norm() > 5.0);
    CHECK(nees(c, t) < 9.21);
  }
  // The grey level on bare ground, the same paint: the outline (the
  // shoulders', 0.19 to 0.81) is confirmed by every other check and
  // reported by none, for this reason alone.
  a.ground = kWet;
  const vision::Detection g = vision::RunwayDetector(anyGround(0)).detect(render(a));
  INFO("grey level: " << g.reason << " / " << (g.markings ? g.markings->summary() : "no markings"));
  CHECK(g.contrast == "grey");
  CHECK(g.corners.empty());
  CHECK(g.reason.find("threshold stripes farther inside than a runway's") != std::string::npos);
}

TEST_CASE("canny_median_factor: on textured ground the grey level still finds the marked runway", "[vision][markings]") {
  // Bare soil with a texture whose gradients pass the noise-level Canny
  // thresholds nearly everywhere (a seeded random field, smoothed over 1 px,
  // 6 DN rms): its segments hide the runway's; the thresholds raised to 4
  // times the median gradient keep the runway's outline and its markings.
  Approach a;
  a.range_m = 450.0;
  a.height_m = 15.0 + a.range_m * std::tan(3.0 * M_PI / 180.0);
  a.ground = kSoil;
  cv::Mat image = render(a);
  cv::Mat texture(image.size(), CV_32F);
  cv::RNG rng(20261225);
  rng.fill(texture, cv::RNG::NORMAL, 0.0, 1.0);
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 1.0);
  cv::Scalar mean, sd;
  cv::meanStdDev(texture, mean, sd);
  texture *= 6.0 / sd[0];
  // On the ground only: the runway's pavement (darker than the soil) and
  // its paint (brighter) stay smooth.
  cv::Mat grey, ground;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  cv::inRange(grey, 95, 200, ground);
  std::vector<cv::Mat> channels;
  cv::split(image, channels);
  for (auto& c : channels) {
    cv::Mat f;
    c.convertTo(f, CV_32F);
    cv::add(f, texture, f, ground);
    f.convertTo(c, CV_8U);
  }
  cv::merge(channels, image);
  vision::DetectorParams p = anyGround(0);
  CHECK(vision::RunwayDetector(p).detect(image).corners.empty());
  p.canny_median_factor = 4;
  const vision::Detection d = vision::RunwayDetector(p).detect(image);
  INFO(d.reason << " / " << (d.markings ? d.markings->summary() : "no markings"));
  REQUIRE(d.corners.size() == 2);
  for (const auto& c : d.corners) {
    const Vector2d t = truth(a, c.corner);
    INFO("corner " << geometry::cornerName(c.corner) << " error " << (c.uv - t).norm() << " px, nees " << nees(c, t));
    CHECK((c.uv - t).norm() < 0.6);
    CHECK(nees(c, t) < 13.8);
  }
}

TEST_CASE("markings: an edge moved onto paint clipped by over-exposure carries the clip's bias", "[vision][markings]") {
  // Shoulders move the edges onto the side stripes; the frame blurred over
  // 1 px, then exposed 1.6 times brighter and clipped at 255 (the paint at
  // about 370 before the clip): the stripes read wider, their outer
  // boundaries outwards.
  Approach a;
  a.shoulder_m = 7.5;
  a.range_m = 300.0;
  a.height_m = 15.0 + a.range_m * std::tan(3.0 * M_PI / 180.0);
  cv::Mat blurred;
  cv::GaussianBlur(render(a), blurred, cv::Size(0, 0), 1.0);
  for (const double exposure : {1.0, 1.6}) {
    cv::Mat image;
    blurred.convertTo(image, CV_8U, exposure);  // saturating
    const vision::Detection d = vision::RunwayDetector(params(true)).detect(image);
    INFO("exposure " << exposure << ": " << d.reason << " / " << (d.markings ? d.markings->summary() : "no markings"));
    REQUIRE(d.markings);
    CHECK(d.markings->edge_moved[0]);
    CHECK(d.markings->edge_moved[1]);
    if (exposure == 1.0) {
      CHECK(d.markings->edge_clip_bias_px[0] == 0.0);
      CHECK(d.markings->edge_clip_bias_px[1] == 0.0);
      continue;
    }
    CHECK(d.markings->edge_clip_bias_px[0] > 0.3);
    CHECK(d.markings->edge_clip_bias_px[1] > 0.3);
    checkNearCornersHonest(d, a);
  }
}

TEST_CASE("markings: an edge moved onto a side stripe finer than the blur carries the blur's bias",
          "[vision][markings]") {
  // Shoulders 9 m wide (seed 130 of the randomized worlds) move the edges
  // onto the side stripes; blurred over 1 px, a stripe of 0.9 m is a ridge
  // whose steepest rise lies about a blur sigma outside its centre, not
  // half a stripe: from 1.2 km (a stripe 0.75 px wide) out, the bias's
  // bound enters the corners' covariance; close in (300 m, 3 px) the stripe
  // is resolved and the bound 0.
  for (const double range : {300.0, 1200.0, 1800.0}) {
    Approach a;
    a.shoulder_m = 9.0;
    a.shoulder_colour = cv::Scalar(84, 84, 88);  // slightly lighter than the asphalt, as 130's
    a.range_m = range;
    a.height_m = 15.0 + range * std::tan(3.0 * M_PI / 180.0);
    cv::Mat image;
    cv::GaussianBlur(render(a), image, cv::Size(0, 0), 1.0);
    const vision::Detection d = vision::RunwayDetector(params(true)).detect(image);
    INFO("range " << range << ": " << d.reason << " / " << (d.markings ? d.markings->summary() : "no markings"));
    REQUIRE(d.markings);
    CHECK(d.markings->edge_moved[0]);
    CHECK(d.markings->edge_moved[1]);
    const auto* nl = d.find(geometry::RunwayCorner::NearLeft);
    const auto* nr = d.find(geometry::RunwayCorner::NearRight);
    REQUIRE((nl && nr));
    const double w = (nr->uv - nl->uv).norm();
    for (int e = 0; e < 2; ++e) {
      INFO("blur sigma " << d.markings->edge_blur_sigma_px[e] << ", bound " << d.markings->blurBiasBound(e, w));
      if (range < 1000.0)
        CHECK(d.markings->blurBiasBound(e, w) == 0.0);
      else
        CHECK(d.markings->blurBiasBound(e, w) > 0.2);
    }
    if (range < 1000.0) continue;  // (the bound's control: there NEES 4 and 17, corners 0.3 px off)
    checkNearCornersHonest(d, a);
  }
}

/// An approach from `range_m` on a 3 deg path, over `ground`, to a runway with
/// 7.5 m shoulders and a 60 m blast pad of a surface slightly lighter than its
/// own (seed 116 of the randomized worlds: 63 against the runway's 59 DN).
Approach distantApproach(double range_m, const cv::Scalar& ground) {
  Approach a;
  a.range_m = range_m;
  a.height_m = 15.0 + range_m * std::tan(3.0 * M_PI / 180.0);
  a.ground = ground;
  a.shoulder_m = 7.5;
  a.blast_pad_m = 60.0;
  a.shoulder_colour = cv::Scalar(84, 84, 88);
  return a;
}

TEST_CASE("markings averaged along the runway: sub-pixel stripes confirm and place a distant runway",
          "[vision][markings]") {
  // From 1.8 and 2.5 km the runway is 25 and 18 px wide, its side stripes
  // half a pixel and the threshold stripes' band a pixel or so deep: no scan
  // line resolves them, their averages do. The shoulders and the blast pad
  // put the outline off the runway.
  const cv::Scalar snow(205, 200, 198);
  for (const auto& [ground, range] : {std::pair{kWet, 1800.0}, std::pair{kWet, 2500.0}, std::pair{snow, 1800.0}}) {
    const Approach a = distantApproach(range, ground);
    const vision::Detection d = vision::RunwayDetector(anyGround(0)).detect(render(a));
    INFO("ground " << ground << ", range " << range << ": " << d.reason << " / "
                   << (d.markings ? d.markings->summary() : "no markings"));
    REQUIRE(d.markings);
    CHECK(d.markings->averaged);
    CHECK_FALSE(d.markings->stripes_found);
    REQUIRE(d.corners.size() == 2);
    for (const auto& c : d.corners) {
      const Vector2d t = truth(a, c.corner);
      INFO("corner " << geometry::cornerName(c.corner) << " error " << (c.uv - t).transpose() << " px, nees "
                     << nees(c, t) << ", covariance " << c.cov_px2);
      CHECK((c.uv - t).norm() < 1.0);
      CHECK(nees(c, t) < 13.8);  // chi-square 2 dof, 99.9 %
    }
  }
}

TEST_CASE("markings averaged along the runway: without threshold stripes, what is reported stays honest",
          "[vision][markings]") {
  // No threshold stripes (the side stripes alone, or with a touchdown
  // zone's bars 150 m in): a touchdown zone's bars are not the band (they
  // leave the middle of the width dark; the lighter blast pad may pass for
  // it), and what is reported is covered by its covariance.
  for (const double range : {1800.0, 2500.0})
    for (int paint = 0; paint < 2; ++paint) {
      Approach a = distantApproach(range, kWet);
      a.threshold_stripes = false;
      a.touchdown_pairs = paint == 1;
      const vision::Detection d = vision::RunwayDetector(anyGround(0)).detect(render(a));
      INFO("range " << range << ", paint " << paint << ": " << d.reason << " / "
                    << (d.markings ? d.markings->summary() : "no markings"));
      for (const auto& c : d.corners) {
        const Vector2d t = truth(a, c.corner);
        INFO("corner " << geometry::cornerName(c.corner) << " error " << (c.uv - t).transpose() << " px, nees "
                       << nees(c, t) << ", covariance " << c.cov_px2);
        CHECK(nees(c, t) < 13.8);
      }
      // A lighter blast pad may pass for the band, the bars not.
      if (d.markings && d.markings->averaged) CHECK(d.markings->threshold_shift_px < 0.5 * (truth(a, geometry::RunwayCorner::NearLeft) - project(a, 150.0, -0.5 * a.width_m)).norm());
    }
}
