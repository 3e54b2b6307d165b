// Geometry of the detector (line fits, intersections and their covariance),
// pixel-to-angle conversion with and without distortion, the detector on
// synthetic runways, and a regression test on stored rendered LFBO frames.
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "hybridnav/geometry/video_measurement.hpp"
#include "hybridnav/vision/detector.hpp"
#include "hybridnav/vision/evaluation.hpp"

using namespace hybridnav;
using vision::ImageLine;
using Eigen::Matrix2d;
using Eigen::Vector2d;

namespace {

ImageLine exactLine(const Vector2d& c, double angle_rad, double var_offset, double var_theta) {
  ImageLine l;
  l.centroid = c;
  l.direction = {std::cos(angle_rad), std::sin(angle_rad)};
  l.var_offset_px2 = var_offset;
  l.var_theta_rad2 = var_theta;
  return l;
}

using Quad = std::array<Vector2d, 4>;  // NL, NR, FL, FR

/// Quadrilaterals on grass, each in its colour over the ones before,
/// anti-aliased by drawing at 8x and averaging down (area coverage), BGR.
cv::Mat syntheticQuads(const std::vector<std::pair<Quad, cv::Scalar>>& quads, int width = 640, int height = 512) {
  constexpr int kScale = 8;
  cv::Mat big(height * kScale, width * kScale, CV_8UC3, cv::Scalar(60, 120, 95));  // B, G, R: grass
  // Pixel-centre convention: pixel (i, j) of the small image covers
  // [i - 0.5, i + 0.5); in the big image its sub-pixel k covers
  // [(i - 0.5) + k / 8, ...], so x_big = (x + 0.5) * 8.
  auto big_pt = [&](const Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() + 0.5) * kScale * 16.0)),
                     static_cast<int>(std::lround((p.y() + 0.5) * kScale * 16.0)));
  };
  for (const auto& [c, colour] : quads) {
    const std::vector<cv::Point> poly = {big_pt(c[0]), big_pt(c[2]), big_pt(c[3]), big_pt(c[1])};
    cv::fillConvexPoly(big, poly, colour, cv::LINE_8, 4);  // 4 fractional bits
  }
  cv::Mat small;
  cv::resize(big, small, cv::Size(width, height), 0.0, 0.0, cv::INTER_AREA);
  return small;
}

/// A runway trapezoid of asphalt grey on grass.
cv::Mat syntheticRunway(const Quad& corners, int width = 640, int height = 512) {
  return syntheticQuads({{corners, cv::Scalar(90, 88, 88)}}, width, height);
}

/// The far end seen from the runway: the runway from below the image up to its
/// far end at row `far_v`, 40 px wide, crossing its edges at about 7 deg; right
/// behind the far end a grey town band (as grey as asphalt to the vegetation
/// index) up to row 195, sky above, grass beside; with `grass_band_px` > 0, a
/// band of grass that high between the far end and the town (as beyond the 14L
/// far end); with `paint`, the far end's markings as seen from the runway:
/// threshold bars within 0.15 px of the end, and the aiming point's two bars a
/// row below; with `lines`, the edge lines and the centreline, each 2 % of the
/// runway's width (0.9 m of 45 m: a tenth of a pixel across the edges at the
/// far end). Drawn at 8x and averaged down.
cv::Mat rolloutView(double far_v, std::array<Vector2d, 2>* far_corners, double grass_band_px = 0.0,
                    bool paint = false, bool lines = false) {
  constexpr int kScale = 8, kWidth = 640, kHeight = 512;
  cv::Mat big(kHeight * kScale, kWidth * kScale, CV_8UC3, cv::Scalar(60, 120, 95));  // grass
  auto big_pt = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround((x + 0.5) * kScale * 16.0)),
                     static_cast<int>(std::lround((y + 0.5) * kScale * 16.0)));
  };
  auto band = [&](double y0, double y1, const cv::Scalar& colour) {
    const std::vector<cv::Point> quad = {big_pt(-1.0, y0), big_pt(kWidth, y0), big_pt(kWidth, y1), big_pt(-1.0, y1)};
    cv::fillConvexPoly(big, quad, colour, cv::LINE_8, 4);
  };
  band(-1.0, 195.0, cv::Scalar(210, 165, 130));   // sky
  band(195.0, far_v - grass_band_px, cv::Scalar(185, 194, 199));  // town
  const double slope = 0.12, ul = 300.2, ur = 340.1;  // rows per pixel of the edges; far corners' u
  const double bottom = 700.0;
  const std::vector<cv::Point> runway = {big_pt(ul, far_v), big_pt(ur, far_v),
                                         big_pt(ur + (bottom - far_v) / slope, bottom),
                                         big_pt(ul - (bottom - far_v) / slope, bottom)};
  cv::fillConvexPoly(big, runway, cv::Scalar(90, 88, 88), cv::LINE_8, 4);
  if (paint) {
    auto rect = [&](double u0, double u1, double v0, double v1) {
      const std::vector<cv::Point> quad = {big_pt(u0, v0), big_pt(u1, v0), big_pt(u1, v1), big_pt(u0, v1)};
      cv::fillConvexPoly(big, quad, cv::Scalar(230, 235, 235), cv::LINE_8, 4);
    };
    for (double u = ul + 3.0; u + 1.6 < ur - 3.0; u += 3.2) rect(u, u + 1.6, far_v, far_v + 0.15);
    rect(ul + 6.0, ul + 14.0, far_v + 1.2, far_v + 1.5);
    rect(ur - 14.0, ur - 6.0, far_v + 1.2, far_v + 1.5);
  }
  if (lines) {
    // Stripes from fraction f0 to f1 of the runway's width, far end to bottom.
    auto stripe = [&](double f0, double f1) {
      auto u = [&](double v, double f) {
        const double l = ul - (v - far_v) / slope, r = ur + (v - far_v) / slope;
        return l + f * (r - l);
      };
      const std::vector<cv::Point> quad = {big_pt(u(far_v, f0), far_v), big_pt(u(far_v, f1), far_v),
                                           big_pt(u(bottom, f1), bottom), big_pt(u(bottom, f0), bottom)};
      cv::fillConvexPoly(big, quad, cv::Scalar(230, 235, 235), cv::LINE_8, 4);
    };
    stripe(0.0, 0.02);
    stripe(0.98, 1.0);
    stripe(0.49, 0.51);
  }
  cv::Mat small;
  cv::resize(big, small, cv::Size(kWidth, kHeight), 0.0, 0.0, cv::INTER_AREA);
  *far_corners = {Vector2d(ul, far_v), Vector2d(ur, far_v)};
  return small;
}

/// Twelve rows of a far end across the pixel (203 + the fractional parts of
/// k times the golden ratio): the 8x drawings resolve it to 1/8 px, which
/// rows a multiple of 1/8 apart would alias.
std::vector<double> subPixelRows() {
  std::vector<double> rows;
  for (int k = 1; k <= 12; ++k) rows.push_back(203.0 + std::fmod(0.6180339887 * k, 1.0));
  return rows;
}

/// The base parameters the MSAA 4 campaign sets for anti-aliased frames, with
/// the blurs it tunes; profile_half_px as given.
vision::DetectorParams msaaParams(double profile_half_px) {
  vision::DetectorParams params;
  params.edge_quantisation_px = 0.25;
  params.far_end_by_grey = 1;
  params.area_edges = 1;
  params.blur_sigma_px = 0.4;
  params.refine_blur_sigma_px = 0.4;
  params.profile_half_px = profile_half_px;
  return params;
}

}  // namespace

TEST_CASE("fitLine recovers a line and its variances match the scatter", "[vision][geometry]") {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  const Vector2d c0(300.0, 200.0);
  const double angle = 1.2;
  const Vector2d d(std::cos(angle), std::sin(angle)), n(-d.y(), d.x());
  double nees_offset = 0.0, nees_theta = 0.0;
  constexpr int kTrials = 400;
  for (int trial = 0; trial < kTrials; ++trial) {
    std::vector<Vector2d> pts;
    for (int i = -20; i <= 20; ++i) pts.push_back(c0 + i * 2.0 * d + noise(rng) * n);
    const ImageLine l = vision::fitLine(pts, std::vector<double>(pts.size(), 1.0));
    const double dtheta = std::asin(std::clamp(d.x() * l.direction.y() - d.y() * l.direction.x(), -1.0, 1.0));
    const double doff = l.distance(c0);
    nees_offset += doff * doff / l.var_offset_px2;
    nees_theta += dtheta * dtheta / l.var_theta_rad2;
    if (trial == 0) {
      CHECK(std::abs(l.direction.dot(d)) == Approx(1.0).margin(1e-3));
      CHECK(l.points == 41);
      CHECK(l.rms_px == Approx(0.3).epsilon(0.35));
    }
  }
  // Normalised squared errors average 1 (chi-square 1 dof, 400 trials: +- 0.14 at 2 sigma).
  CHECK(nees_offset / kTrials == Approx(1.0).margin(0.2));
  CHECK(nees_theta / kTrials == Approx(1.0).margin(0.2));
  CHECK_THROWS_AS(vision::fitLine({Vector2d(1, 2)}, {1.0}), std::invalid_argument);
}

TEST_CASE("intersect: point and covariance against a Monte Carlo of the lines", "[vision][geometry]") {
  const ImageLine a = exactLine({100.0, 100.0}, 0.3, 0.04, 1e-4);
  const ImageLine b = exactLine({140.0, 80.0}, 1.9, 0.09, 4e-4);
  Matrix2d cov;
  const auto x = vision::intersect(a, b, &cov);
  REQUIRE(x);
  CHECK(std::abs(a.distance(*x)) < 1e-9);
  CHECK(std::abs(b.distance(*x)) < 1e-9);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  Matrix2d mc = Matrix2d::Zero();
  constexpr int kTrials = 20000;
  for (int k = 0; k < kTrials; ++k) {
    auto perturb = [&](const ImageLine& l) {
      ImageLine p = l;
      const double dt = g(rng) * std::sqrt(l.var_theta_rad2);
      const double c = std::cos(dt), s = std::sin(dt);
      p.direction = {c * l.direction.x() - s * l.direction.y(), s * l.direction.x() + c * l.direction.y()};
      p.centroid += g(rng) * std::sqrt(l.var_offset_px2) * l.normal();
      return p;
    };
    const auto y = vision::intersect(perturb(a), perturb(b));
    REQUIRE(y);
    mc += (*y - *x) * (*y - *x).transpose();
  }
  mc /= kTrials;
  CHECK((mc - cov).norm() / cov.norm() < 0.05);
  // Parallel lines do not intersect.
  CHECK_FALSE(vision::intersect(a, exactLine({0.0, 50.0}, 0.3, 0.0, 0.0)));
}

TEST_CASE("pixel to camera angles: the thesis convention, distortion and the Jacobian", "[vision][geometry]") {
  geometry::CameraIntrinsics k;
  k.fx = 1500.0;
  k.fy = 1480.0;
  k.cx = 640.2;
  k.cy = 511.7;
  const Vector2d uv(900.0, 300.0);
  const Vector2d a = geometry::pixelToAngles(k, uv);
  CHECK(std::tan(a.x()) == Approx((900.0 - 640.2) / 1500.0));
  CHECK(std::tan(a.y()) == Approx((300.0 - 511.7) / 1480.0));
  for (double k1 : {0.0, -0.2, 0.15}) {
    k.k1 = k1;
    k.k2 = k1 == 0.0 ? 0.0 : 0.05;
    Matrix2d J;
    const Vector2d alpha = geometry::pixelToAngles(k, uv, &J);
    // Round trip through the projection.
    CHECK((geometry::anglesToPixel(k, alpha) - uv).norm() < 1e-8);
    // The ray of the pixel has the same angles.
    const Eigen::Vector3d ray = k.ray(uv);
    CHECK(std::atan(ray.x() / ray.z()) == Approx(alpha.x()).margin(1e-12));
    CHECK(std::atan(ray.y() / ray.z()) == Approx(alpha.y()).margin(1e-12));
    // Jacobian against central differences.
    const double h = 1e-3;
    for (int c = 0; c < 2; ++c) {
      Vector2d e = Vector2d::Zero();
      e[c] = h;
      const Vector2d numeric = (geometry::pixelToAngles(k, uv + e) - geometry::pixelToAngles(k, uv - e)) / (2.0 * h);
      CHECK((numeric - J.col(c)).norm() < 1e-9 * (1.0 + J.col(c).norm()) + 1e-11);
    }
    // Covariance carried through.
    const Matrix2d cov_px = (Matrix2d() << 0.3, 0.05, 0.05, 0.2).finished();
    const geometry::VideoAngleMeasurement m =
        geometry::pixelMeasurement(k, 12.5, geometry::RunwayCorner::FarRight, uv, cov_px, 0.8);
    CHECK((m.cov_rad2 - J * cov_px * J.transpose()).norm() < 1e-18);
    CHECK(m.alpha_u_rad == Approx(alpha.x()));
    CHECK(m.corner == geometry::RunwayCorner::FarRight);
  }
}

TEST_CASE("detector parameters: table, validation and errors naming the parameter", "[vision][params]") {
  vision::DetectorParams p;
  CHECK_NOTHROW(vision::validate(p));
  for (const auto& info : vision::parameterTable()) {
    const double v = p.*info.member;
    INFO(info.name);
    CHECK(v >= info.min);
    CHECK(v <= info.max);
  }
  vision::setParameter(p, "canny_low", 30.0);
  CHECK(p.canny_low == 30.0);
  CHECK(vision::getParameter(p, "canny_low") == 30.0);
  CHECK(vision::getParameter(p, "min_aspect") == p.min_aspect);
  CHECK_THROWS_WITH(vision::getParameter(p, "cany_low"), Catch::Contains("unknown detector parameter 'cany_low'"));
  CHECK_THROWS_WITH(vision::setParameter(p, "cany_low", 1.0), Catch::Contains("unknown detector parameter 'cany_low'") &&
                                                                  Catch::Contains("canny_low"));
  CHECK_THROWS_WITH(vision::setParameter(p, "channel", 3.0), Catch::Contains("channel = 3") && Catch::Contains("[0, 2]"));
  CHECK_THROWS_WITH(vision::setParameter(p, "channel", 0.5), Catch::Contains("an integer"));
  p.canny_high = 10.0;
  CHECK_THROWS_WITH(vision::validate(p), Catch::Contains("canny_high"));
}

TEST_CASE("min_aspect: a runway seen from 20 m above its threshold is wider than deep; a flat band is no runway",
          "[vision][detector]") {
  // Depth / near width is about height / width: 0.45 here, as 14R from
  // 21.5 m at 86 m out (frame 684, rejected by the old ratio of 0.5).
  const std::array<Vector2d, 4> low = {Vector2d(120.3, 450.6), Vector2d(520.1, 450.6), Vector2d(310.2, 270.4),
                                       Vector2d(330.4, 270.4)};
  const cv::Mat image = syntheticRunway(low);
  const vision::Detection d = vision::RunwayDetector().detect(image);
  INFO(d.reason);
  REQUIRE(d.corners.size() == 4);
  for (const auto& c : d.corners) CHECK((c.uv - low[static_cast<int>(c.corner)]).norm() < 0.5);
  vision::DetectorParams strict;
  strict.min_aspect = 0.5;
  CHECK(vision::RunwayDetector(strict).detect(image).corners.empty());
  // A band 8 times wider than deep (a town or a field on the horizon).
  const std::array<Vector2d, 4> flat = {Vector2d(120.3, 330.6), Vector2d(520.1, 330.6), Vector2d(150.2, 280.4),
                                        Vector2d(490.4, 280.4)};
  CHECK(vision::RunwayDetector().detect(syntheticRunway(flat)).corners.empty());
  vision::DetectorParams loose;
  loose.min_aspect = 0.0;
  CHECK(vision::RunwayDetector(loose).detect(syntheticRunway(flat)).corners.size() == 4);  // the gate rejects it
}

TEST_CASE("detector on a synthetic anti-aliased runway: sub-pixel corners, honest covariance", "[vision][detector]") {
  // A runway seen from the approach: near end 60 px wide, far end 24 px, 120 px deep.
  const std::array<Vector2d, 4> truth = {Vector2d(290.3, 400.6), Vector2d(350.1, 400.9), Vector2d(308.2, 280.4),
                                         Vector2d(331.9, 280.2)};
  const cv::Mat image = syntheticRunway(truth);
  const vision::RunwayDetector detector;
  vision::DetectorParams no_markings;
  no_markings.markings = 0;
  const vision::RunwayDetector unmarked(no_markings);
  const vision::Detection d = detector.detect(image);
  INFO(d.reason);
  REQUIRE(d.corners.size() == 4);
  // One shade from edge to edge: no shoulder's boundary inside.
  REQUIRE(d.markings);
  CHECK_FALSE(d.markings->inner_step[0]);
  CHECK_FALSE(d.markings->inner_step[1]);
  for (const auto& c : d.corners) {
    const Vector2d e = c.uv - truth[static_cast<int>(c.corner)];
    INFO(geometry::cornerName(c.corner) << " error " << e.transpose());
    CHECK(e.norm() < 0.25);
    const double sigma_max = std::sqrt(Eigen::SelfAdjointEigenSolver<Matrix2d>(c.cov_px2).eigenvalues()(1));
    CHECK(sigma_max > 0.05);
    CHECK(sigma_max < 1.0);
    // No threshold stripes on a runway wide enough to show them: the
    // markings' verification halves the outline's confidence.
    CHECK(c.confidence == Approx(0.5 * unmarked.detect(image).find(c.corner)->confidence));
    CHECK(c.confidence >= 0.5 * 0.5);
  }
  SECTION("tracking near the truth finds the same corners, fast path") {
    std::vector<vision::CornerPrior> priors;
    for (int c = 0; c < 4; ++c)
      priors.push_back({static_cast<geometry::RunwayCorner>(c), truth[c] + Vector2d(1.5, -1.0), Matrix2d::Identity() * 4.0});
    const vision::Detection t = detector.detect(image, priors);
    CHECK(t.tracking);
    REQUIRE(t.corners.size() == 4);
    for (const auto& c : t.corners) CHECK((c.uv - truth[static_cast<int>(c.corner)]).norm() < 0.25);
  }
  SECTION("a prediction far from the runway finds nothing (the gate)") {
    const std::vector<vision::CornerPrior> priors = {
        {geometry::RunwayCorner::NearLeft, Vector2d(100.0, 100.0), Matrix2d::Identity()},
        {geometry::RunwayCorner::NearRight, Vector2d(150.0, 100.0), Matrix2d::Identity()}};
    CHECK(detector.detect(image, priors).corners.empty());
  }
}

TEST_CASE("no runway, no detection: grass, sky and a road that never ends", "[vision][detector]") {
  cv::Mat image(512, 640, CV_8UC3, cv::Scalar(60, 120, 95));
  image(cv::Rect(0, 0, 640, 200)).setTo(cv::Scalar(220, 170, 120));  // sky
  const vision::RunwayDetector detector;
  CHECK(detector.detect(image).corners.empty());
  // A straight grey road from the bottom of the image to the horizon: no end, no runway.
  const std::vector<cv::Point> road = {{300, 511}, {340, 511}, {322, 200}, {318, 200}};
  cv::fillConvexPoly(image, road, cv::Scalar(90, 88, 88));
  CHECK(detector.detect(image).corners.empty());
  CHECK_THROWS_AS(detector.detect(cv::Mat()), std::invalid_argument);
}

TEST_CASE("regression on stored LFBO frames with their ground truth", "[vision][detector][regression]") {
  // tests/data/lfbo_frames: frames 100 (turn, no runway in view), 560 (4.4 km),
  // 620 (2.3 km) and 665 (750 m) of `hybridnav render --rate 2` on lfbo_approach.
  const vision::Sequence sequence = vision::loadSequence(std::string(HYBRIDNAV_SOURCE_DIR) + "/tests/data/lfbo_frames");
  REQUIRE(sequence.frames.size() == 4);
  const vision::RunwayDetector detector;
  const auto results = vision::runDetector(sequence, detector, {});
  const auto frames = vision::evaluatedFrames(sequence, results);
  CHECK(frames[0].result.corners.empty());  // no runway in view
  double max_error = 0.0;
  int found = 0;
  for (std::size_t i = 1; i < frames.size(); ++i)
    for (const auto& c : frames[i].result.corners) {
      const auto& t = frames[i].truth[static_cast<int>(c.corner)];
      REQUIRE(t.visible);
      max_error = std::max(max_error, (c.uv - t.uv).norm());
      ++found;
    }
  CHECK(found == 12);  // all four corners in each of the three frames
  CHECK(max_error < 0.7);
  const vision::EvaluationSummary s = vision::summarize(frames);
  CHECK(s.false_detection_frames == 0);
  CHECK(s.all_visible.nees_per_dof > 0.25);
  CHECK(s.all_visible.nees_per_dof < 2.0);
}

TEST_CASE("regression on stored roll-out frames: the far corners from the pixels' areas, and none through fog",
          "[vision][detector][regression]") {
  // tests/data/lfbo_rollout_*: `hybridnav render --rate 2 --msaa 4` on
  // lfbo_approach, frame 740 in clear weather (far end 1.7 km ahead, against
  // the town and the sky), the same on 14L, frame 708 (far end 2.3 km
  // ahead, a band of grass thinner than a pixel between it and the town's
  // grey ground line, once read as pavement: 3.0 and 4.4 px), and frame
  // 709 at CAT I (the runway fades into fog; its aiming point, 400 m ahead,
  // was once taken for the far end: 253 px). Parameters as the MSAA 4
  // campaign tunes them.
  const vision::RunwayDetector detector(msaaParams(4));
  const std::string data = std::string(HYBRIDNAV_SOURCE_DIR) + "/tests/data/";
  // Measured: 14R 0.19 and 0.07 px, 14L 0.72 and 0.56 px (the far end's
  // row 0.09 px off, at a crossing angle of 9 deg; 3.0 and 4.4 px before
  // the pavement's share was confined to the rows up to the grass band).
  for (const char* name : {"lfbo_rollout_clear", "lfbo_rollout_14L"}) {
    const vision::Sequence clear = vision::loadSequence(data + name);
    REQUIRE(clear.frames.size() == 1);
    const auto frames = vision::evaluatedFrames(clear, vision::runDetector(clear, detector, {}));
    INFO(name);
    REQUIRE(frames[0].result.corners.size() == 2);
    for (const auto& c : frames[0].result.corners) {
      const auto& t = frames[0].truth[static_cast<int>(c.corner)];
      REQUIRE(t.visible);
      const Vector2d e = c.uv - t.uv;
      INFO(geometry::cornerName(c.corner) << " error " << e.transpose());
      CHECK(e.norm() < 1.0);
      CHECK(e.dot(c.cov_px2.inverse() * e) < 9.0);
    }
  }
  {
    const vision::Sequence fog = vision::loadSequence(data + "lfbo_rollout_cat1");
    REQUIRE(fog.frames.size() == 1);
    const auto frames = vision::evaluatedFrames(fog, vision::runDetector(fog, detector, {}));
    for (const auto& c : frames[0].result.corners) {
      const auto& t = frames[0].truth[static_cast<int>(c.corner)];
      CHECK((c.uv - t.uv).norm() < 5.0);
    }
  }
}

TEST_CASE("grey images (photographs) take the grey path, which reports only a marked runway", "[vision][detector]") {
  // A plain trapezoid is outlined in the grey level, but any paved or bare
  // patch, a centreline dash or a cockpit window is one too: without its
  // painted markings it is not reported (test_markings.cpp has marked ones).
  const std::array<Vector2d, 4> truth = {Vector2d(290.3, 400.6), Vector2d(350.1, 400.9), Vector2d(308.2, 280.4),
                                         Vector2d(331.9, 280.2)};
  cv::Mat grey;
  cv::cvtColor(syntheticRunway(truth), grey, cv::COLOR_BGR2GRAY);
  const vision::Detection d = vision::RunwayDetector().detect(grey);
  INFO(d.reason);
  CHECK(d.contrast == "grey");
  CHECK(d.corners.empty());
  REQUIRE(d.left);
  REQUIRE(d.right);
  REQUIRE(d.near_line);
  // The outline itself was found: the near line through the near corners.
  CHECK(std::abs(d.near_line->distance(truth[0])) < 0.5);
  CHECK(std::abs(d.near_line->distance(truth[1])) < 0.5);
  CHECK_THAT(d.reason, Catch::Contains("not confirmed by its painted markings"));
  // The same grey picture decoded as BGR (as `hybridnav detect` reads files) takes the same path.
  cv::Mat grey_bgr;
  cv::cvtColor(grey, grey_bgr, cv::COLOR_GRAY2BGR);
  const vision::Detection b = vision::RunwayDetector().detect(grey_bgr);
  CHECK(b.contrast == "grey");
  CHECK(b.corners.empty());
  CHECK(b.reason == d.reason);
}

TEST_CASE("tracking mode re-acquires by a cold start when its prediction is stale", "[vision][detector][regression]") {
  // Frames 665 (750 m), 560 (4.4 km), 620 (2.3 km): after 665 the prediction
  // for 560 is 40 px off, beyond the gate, so tracking loses the corners and
  // the cold start of the same frame finds them; 620 then tracks from 560.
  vision::Sequence stored = vision::loadSequence(std::string(HYBRIDNAV_SOURCE_DIR) + "/tests/data/lfbo_frames");
  vision::Sequence sequence = stored;
  sequence.frames = {stored.frames[3], stored.frames[1], stored.frames[2]};
  REQUIRE(sequence.frames[0].frame == 665);
  const vision::RunwayDetector detector;
  {
    // Tracking alone (the stale prediction) finds nothing on frame 560.
    std::vector<vision::CornerPrior> stale;
    for (const auto& c : detector.detect(vision::readImage(sequence.frames[0].image_path)).corners)
      stale.push_back(vision::priorFromDetection(c, 3.0));
    REQUIRE(stale.size() == 4);
    CHECK(detector.detect(vision::readImage(sequence.frames[1].image_path), stale).corners.empty());
  }
  vision::RunOptions options;
  options.mode = vision::EvaluationMode::Track;
  const auto results = vision::runDetector(sequence, detector, options);
  REQUIRE(results.size() == 3);
  CHECK_FALSE(results[0].tracking);  // first frame: no prior
  CHECK(results[1].tracking);
  CHECK(results[2].tracking);
  for (const auto& r : results) CHECK(r.corners.size() == 4);
  const vision::EvaluationSummary s = vision::summarize(vision::evaluatedFrames(sequence, results));
  CHECK(s.all_visible.max_px < 0.7);
}

TEST_CASE("far_end_by_grey: the far end seen from the runway, a grey town behind it, found when the image resolves it",
          "[vision][detector]") {
  // The vegetation index sees no end (town and sky are as grey as asphalt);
  // the grey level does. Along the edge, an error of the end's row moves the
  // corner 1 / 0.12 = 8 times as far: with the pixel grid's full-pixel step
  // (edge_quantisation_px 1, no anti-aliasing) the corners are too uncertain
  // to report, with the 1/8 px step of this 8x supersampled image they are not.
  for (const double far_v : {203.3, 203.62}) {
    std::array<Vector2d, 2> truth;
    const cv::Mat image = rolloutView(far_v, &truth);
    vision::DetectorParams params;
    params.far_end_by_grey = 1;
    CHECK(vision::RunwayDetector(params).detect(image).corners.empty());  // point-sampled frames: too uncertain
    params.edge_quantisation_px = 0.125;
    const vision::Detection d = vision::RunwayDetector(params).detect(image);
    INFO("far end at row " << far_v << ": " << d.reason);
    REQUIRE(d.corners.size() == 2);
    for (const auto& c : d.corners) {
      REQUIRE((c.corner == geometry::RunwayCorner::FarLeft || c.corner == geometry::RunwayCorner::FarRight));
      const Vector2d e = c.uv - truth[c.corner == geometry::RunwayCorner::FarLeft ? 0 : 1];
      const Eigen::Vector2d sigma = Eigen::SelfAdjointEigenSolver<Matrix2d>(c.cov_px2).eigenvalues().cwiseSqrt();
      INFO(geometry::cornerName(c.corner) << " error " << e.transpose() << ", sigmas " << sigma.transpose());
      CHECK(e.norm() < 0.6);
      CHECK(e.dot(c.cov_px2.inverse() * e) < 9.0);
      CHECK(sigma(1) < 1.0);
    }
    CHECK(vision::RunwayDetector().detect(image).corners.empty());  // far_end_by_grey off: no far end
    // covariance_scale calibrates the reported covariance only: the same
    // corners, however large it makes their sigma (max_sigma_px reads the fit).
    params.covariance_scale = 25.0;
    const vision::Detection scaled = vision::RunwayDetector(params).detect(image);
    REQUIRE(scaled.corners.size() == d.corners.size());
    for (std::size_t k = 0; k < d.corners.size(); ++k) {
      CHECK(scaled.corners[k].uv == d.corners[k].uv);
      CHECK((scaled.corners[k].cov_px2 - 25.0 * d.corners[k].cov_px2).norm() < 1e-9 * scaled.corners[k].cov_px2.norm());
    }
  }
}

TEST_CASE("far_end_by_grey: the far end's row from the pixels' pavement fractions, with paint and thin grass",
          "[vision][detector]") {
  // Seen from the runway the far end lies along the rows: its row error moves
  // the corners along the edges 1 / 0.12 = 8 times as far. Column by column,
  // the pixels across it are unmixed into pavement, grass and what lies
  // beyond (the town); the threshold bars in the crossing row itself and the
  // aiming point a row below are recognised and left out. Over twelve
  // sub-pixel rows of the end, behind it the town directly or a band of grass.
  for (const bool paint : {false, true})
  for (const double band : {0.0, 1.5}) {
    double sum = 0.0, worst = 0.0;
    int n = 0;
    for (const double far_v : subPixelRows()) {
      std::array<Vector2d, 2> truth;
      const cv::Mat image = rolloutView(far_v, &truth, band, paint);
      vision::DetectorParams params;
      params.far_end_by_grey = 1;
      params.edge_quantisation_px = 0.125;
      const vision::Detection d = vision::RunwayDetector(params).detect(image);
      INFO("paint " << paint << ", grass band " << band << " px, far end at row " << far_v << ": " << d.reason);
      REQUIRE(d.far_line);
      const double e = d.far_line->distance(0.5 * (truth[0] + truth[1]));
      sum += e;
      worst = std::max(worst, std::abs(e));
      ++n;
    }
    INFO("paint " << paint << ", grass band " << band << " px: far end row error mean " << sum / n << " px, largest "
                   << worst << " px");
    // Measured: mean -0.003 px, largest 0.076 px without paint (the 8x
    // drawing's own 1/8 px steps); -0.025 and 0.088 px with it.
    CHECK(std::abs(sum / n) < 0.035);
    CHECK(worst < 0.1);
  }
}

TEST_CASE("area_edges: the edges from the pixels' grass fractions, unbiased where the far end meets them",
          "[vision][detector]") {
  // An anti-aliased image holds each edge's position in its pixels' areas:
  // read as grass fractions between the pavement's and the grass's levels
  // (8x supersampled here, as 4x MSAA frames), column by column for these
  // edges 7 deg off the rows. Their distance to the true far corners, which
  // the far end moves 8 times as far along it, over twelve sub-pixel rows;
  // without and with painted edge lines a tenth of a pixel across there,
  // whose vegetation index (2 (G - B) = 10) is a twelfth of the grass's: the
  // gradient peaks take a part of them for grass, the areas unmix the
  // pixels with the grey level into grass, paint (the centreline's) and
  // asphalt.
  auto inwardBias = [](double area, bool lines, double* worst) {
    double inward = 0.0;
    int n = 0;
    *worst = 0.0;
    for (const double far_v : subPixelRows()) {
      std::array<Vector2d, 2> truth;
      const cv::Mat image = rolloutView(far_v, &truth, 0.0, true, lines);
      vision::DetectorParams params;
      params.far_end_by_grey = 1;
      params.area_edges = area;
      params.edge_quantisation_px = 0.125;
      params.blur_sigma_px = 0.4;  // as tuned on the MSAA 4 frames
      params.refine_blur_sigma_px = 0.4;
      const vision::Detection d = vision::RunwayDetector(params).detect(image);
      INFO("area_edges " << area << ", edge lines " << lines << ", far end at row " << far_v << ": " << d.reason);
      REQUIRE(d.left);
      REQUIRE(d.right);
      // Positive: the fitted edge inside the runway at the true corner.
      for (const double e : {-d.left->distance(truth[0]), d.right->distance(truth[1])}) {
        inward += e;
        *worst = std::max(*worst, std::abs(e));
        ++n;
      }
    }
    return inward / n;
  };
  double worst_peaks = 0.0, worst_areas = 0.0, worst_peaks_lines = 0.0, worst_areas_lines = 0.0;
  const double peaks = inwardBias(0.0, false, &worst_peaks), areas = inwardBias(1.0, false, &worst_areas);
  const double peaks_lines = inwardBias(0.0, true, &worst_peaks_lines);
  const double areas_lines = inwardBias(1.0, true, &worst_areas_lines);
  INFO("edges inside the true far corners, mean (largest) px: gradient peaks "
       << peaks << " (" << worst_peaks << "), areas " << areas << " (" << worst_areas << "); with edge lines "
       << peaks_lines << " (" << worst_peaks_lines << ") and " << areas_lines << " (" << worst_areas_lines << ")");
  // Measured: gradient peaks -0.006 px (largest 0.060), areas -0.018 (0.034);
  // with edge lines 0.055 (0.079) and 0.001 (0.016). 14R's roll-out frames,
  // tuned blurs: gradient peaks 0.085 / 0.054 px (left / right edge), areas
  // with the vegetation index alone 0.056 / 0.049, with the paint member
  // 0.016 / 0.004.
  CHECK(std::abs(areas) < 0.03);
  CHECK(worst_areas < 0.08);
  CHECK(std::abs(areas_lines) < 0.03);
  CHECK(worst_areas_lines < 0.08);
  CHECK(peaks_lines > 0.04);  // the flaw the areas avoid: revise if the gradient-peak estimator improves
  CHECK(std::abs(areas_lines) < 0.5 * peaks_lines);
}

TEST_CASE("refine_blur_sigma_px: a far end under a thin band of grass is located without the band's bias",
          "[vision][detector]") {
  // Blurred together, the two edges of a 2 px band of grass (pavement to grass
  // at the far end, grass to town above) push the far end's gradient peak
  // towards the pavement: a Gaussian model gives 0.16 px at an effective sigma
  // of 0.95 px (blur 0.8), 0.01 px at 0.64 px (blur 0.4). Along the edges the
  // corners move 1 / 0.12 = 8 times as far. Averaged over four sub-pixel rows.
  double bias_wide = 0.0, bias_light = 0.0;
  const std::vector<double> rows = {203.1, 203.35, 203.6, 203.85};
  for (const double far_v : rows) {
    std::array<Vector2d, 2> truth;
    const cv::Mat image = rolloutView(far_v, &truth, 2.0);
    vision::DetectorParams params;
    params.blur_sigma_px = 0.8;
    params.edge_quantisation_px = 0.125;
    auto endRow = [&](double refine_blur) {
      params.refine_blur_sigma_px = refine_blur;
      const vision::Detection d = vision::RunwayDetector(params).detect(image);
      INFO("far end at row " << far_v << ", refine_blur_sigma_px " << refine_blur << ": " << d.reason);
      REQUIRE(d.far_line);
      // The end line's row midway between the true corners, against the truth.
      const Vector2d mid = 0.5 * (truth[0] + truth[1]);
      return d.far_line->distance(mid) * (d.far_line->normal().y() < 0.0 ? 1.0 : -1.0);
    };
    bias_wide += endRow(-1.0) / static_cast<double>(rows.size());   // the detection's 0.8 px blur
    bias_light += endRow(0.4) / static_cast<double>(rows.size());
  }
  INFO("mean error of the far end's row (px, positive: towards the pavement): blur 0.8 " << bias_wide
                                                                                        << ", 0.4 " << bias_light);
  // Measured: 0.25 px and 0.065 px (the rest, and a +-0.15 px dependence on
  // the end's sub-pixel row, is the profile's gradient peak on a pixel grid).
  CHECK(bias_wide > 0.15);  // the flaw refine_blur_sigma_px avoids: revise if the edge-point estimator improves
  CHECK(std::abs(bias_light) < 0.1);
}

TEST_CASE("corners sharing a line: the filter is handed that line's error once", "[vision][detector][statistics]") {
  // Both near corners lie on the threshold line, so an error of its offset
  // moves them together. A filter updating corner by corner treats them as
  // independent: the information it takes on a common shift of the two is
  // C_l^-1 + C_r^-1. Over noisy draws of one synthetic runway, the common
  // shift's squared error normalised by that information must not exceed
  // what 2 dof give (with the line's variance counted per corner on it, not
  // once, it would exceed it by the share of the line's error).
  const std::array<Vector2d, 4> truth = {Vector2d(290.3, 400.6), Vector2d(350.1, 400.9), Vector2d(308.2, 280.4),
                                         Vector2d(331.9, 280.2)};
  const cv::Mat clean = syntheticRunway(truth);
  const vision::RunwayDetector detector;
  std::mt19937 rng(20261222);
  std::normal_distribution<double> noise(0.0, 6.0);
  double common = 0.0, single = 0.0;
  int draws = 0, corners = 0;
  for (int k = 0; k < 60; ++k) {
    cv::Mat image = clean.clone();
    for (auto it = image.begin<cv::Vec3b>(); it != image.end<cv::Vec3b>(); ++it)
      for (int c = 0; c < 3; ++c) (*it)[c] = cv::saturate_cast<uchar>((*it)[c] + noise(rng));
    const vision::Detection d = detector.detect(image);
    for (const auto& c : d.corners) {
      const Vector2d e = c.uv - truth[static_cast<int>(c.corner)];
      single += e.dot(c.cov_px2.inverse() * e) / 2.0;
      ++corners;
    }
    const auto* l = d.find(geometry::RunwayCorner::NearLeft);
    const auto* r = d.find(geometry::RunwayCorner::NearRight);
    if (!l || !r) continue;
    const Vector2d shift = 0.5 * ((l->uv - truth[0]) + (r->uv - truth[1]));
    const Matrix2d information = l->cov_px2.inverse() + r->cov_px2.inverse();
    common += shift.dot(information * shift) / 2.0;
    ++draws;
  }
  REQUIRE(draws >= 50);
  INFO("common shift, per dof: " << common / draws << "; each corner, per dof: " << single / corners);
  // Measured: 0.60 per dof; 1.20 with each line's variance counted per corner.
  CHECK(common / draws < 0.9);
  CHECK(common / draws > 0.3);
  CHECK(single / corners < 1.5);
}

TEST_CASE("line model error: sigma^2 at either end of the span, half of it at the centroid", "[vision][geometry]") {
  ImageLine l = exactLine(Vector2d(100.0, 50.0), 0.3, 0.0, 0.0);
  l.span_px = 80.0;
  CHECK(l.modelVariance(l.centroid, 0.2) == Approx(0.5 * 0.04));
  CHECK(l.modelVariance(l.centroid + 40.0 * l.direction, 0.2) == Approx(0.04));
  CHECK(l.modelVariance(l.centroid - 40.0 * l.direction + 3.0 * l.normal(), 0.2) == Approx(0.04));
  CHECK(l.modelVariance(l.centroid + 80.0 * l.direction, 0.2) == Approx(2.5 * 0.04));  // a span beyond the end
  // The detector adds it to the reported covariance, not to the fit's (the
  // sigma gate reads the fit): a larger model error never hides a corner.
  const std::array<Vector2d, 4> truth = {Vector2d(290.3, 400.6), Vector2d(350.1, 400.9), Vector2d(308.2, 280.4),
                                         Vector2d(331.9, 280.2)};
  const cv::Mat image = syntheticRunway(truth);
  vision::DetectorParams p;
  const vision::Detection a = vision::RunwayDetector(p).detect(image);
  p.line_model_sigma_px = 0.3;
  const vision::Detection b = vision::RunwayDetector(p).detect(image);
  REQUIRE(a.corners.size() == 4);
  REQUIRE(b.corners.size() == 4);
  for (int c = 0; c < 4; ++c) {
    CHECK((a.corners[c].uv - b.corners[c].uv).norm() == 0.0);
    CHECK(b.corners[c].cov_px2.trace() > a.corners[c].cov_px2.trace() + 2.0 * 0.3 * 0.3 * 0.5);
  }
}

TEST_CASE("track_far_band_px: tracking the roll-out's far end in a band below it finds what the full search finds",
          "[vision][detector][regression]") {
  // The roll-out frames of tests/data (1280 x 1024, far end 1.7 and 2.3 km
  // ahead) and the full-HD one: tracked from the far corners' truth off by
  // (1.5, -1) px at 3 px, searching every row below the far end (0: 500 to
  // 750 rows) and a band of 100 rows below the lower far corner: the corners
  // agree to 0.05 px.
  vision::DetectorParams params = msaaParams(3);
  const std::string data = std::string(HYBRIDNAV_SOURCE_DIR) + "/tests/data/";
  for (const auto& [name, index] : std::vector<std::pair<std::string, std::size_t>>{
           {"lfbo_rollout_clear", 0}, {"lfbo_rollout_14L", 0}, {"lfbo_frames_1080p", 3}}) {
    const vision::Sequence s = vision::loadSequence(data + name);
    const auto& frame = s.frames.at(index);
    const cv::Mat image = vision::readImage(frame.image_path);
    std::vector<vision::CornerPrior> priors;
    for (auto c : {geometry::RunwayCorner::FarLeft, geometry::RunwayCorner::FarRight}) {
      REQUIRE(frame.truth[static_cast<int>(c)].visible);
      priors.push_back({c, frame.truth[static_cast<int>(c)].uv + Vector2d(1.5, -1.0), Matrix2d::Identity() * 9.0});
    }
    const vision::Detection full = vision::RunwayDetector(params).detect(image, priors);
    params.track_far_band_px = 100;
    const vision::Detection band = vision::RunwayDetector(params).detect(image, priors);
    params.track_far_band_px = 0;
    INFO(name << ": " << band.reason);
    REQUIRE(full.corners.size() == 2);
    REQUIRE(band.corners.size() == 2);
    for (const auto& c : band.corners) {
      const auto* f = full.find(c.corner);
      REQUIRE(f);
      CHECK((c.uv - f->uv).norm() < 0.05);
      CHECK((c.uv - frame.truth[static_cast<int>(c.corner)].uv).norm() < 1.0);
    }
  }
}

TEST_CASE("photometric_adapt: an under-exposed frame is read as if exposed normally", "[vision][detector]") {
  const std::array<Vector2d, 4> truth = {Vector2d(290.3, 400.6), Vector2d(350.1, 400.9), Vector2d(308.2, 280.4),
                                         Vector2d(331.9, 280.2)};
  cv::Mat dark;
  syntheticRunway(truth).convertTo(dark, CV_8UC3, 0.15);  // -2.7 EV: grass index 18, under max_pavement_level
  vision::DetectorParams fixed;
  fixed.photometric_adapt = 0;
  CHECK(vision::RunwayDetector(fixed).detect(dark).corners.empty());
  const vision::Detection d = vision::RunwayDetector().detect(dark);
  INFO(d.reason);
  REQUIRE(d.corners.size() == 4);
  for (const auto& c : d.corners) CHECK((c.uv - truth[static_cast<int>(c.corner)]).norm() < 0.3);
  // A normally exposed frame is untouched: the same corners either way.
  const cv::Mat normal = syntheticRunway(truth);
  const vision::Detection a = vision::RunwayDetector().detect(normal), b = vision::RunwayDetector(fixed).detect(normal);
  REQUIRE(a.corners.size() == b.corners.size());
  for (std::size_t i = 0; i < a.corners.size(); ++i) CHECK(a.corners[i].uv == b.corners[i].uv);
}

TEST_CASE("a quadrilateral as wide at its far end as at its near end is no runway", "[vision][detector]") {
  // As 8x8 JPEG blocks, amplified, draw them: edges parallel in the image.
  const std::array<Vector2d, 4> rectangle = {Vector2d(290.3, 400.6), Vector2d(350.1, 400.6), Vector2d(290.3, 300.4),
                                             Vector2d(350.1, 300.4)};
  const vision::Detection d = vision::RunwayDetector().detect(syntheticRunway(rectangle));
  CHECK(d.corners.empty());
  // Converging by 20 %: a runway from about 4 times its length, its edges
  // meeting 500 px above the near end, 100 px above the image.
  const std::array<Vector2d, 4> runway = {Vector2d(290.3, 400.6), Vector2d(350.1, 400.6), Vector2d(296.3, 300.4),
                                          Vector2d(344.1, 300.4)};
  CHECK(vision::RunwayDetector().detect(syntheticRunway(runway)).corners.size() == 4);
}

TEST_CASE("max_length_widths: ends whose widths imply a runway hundreds of widths long are no runway",
          "[vision][detector]") {
  // Each end is f W / z wide: a near end 24 px wide and a far end 4 px wide
  // 120 px above it, seen with a focal length of 1500 px, make a runway
  // 1500 x (1/4 - 1/24) = 313 widths long (a field boundary on the horizon);
  // one 16 px wide at the far end, 31 widths (3 km x 90 m, or 1.5 km x 45 m).
  const std::array<Vector2d, 4> implausible = {Vector2d(308.3, 420.6), Vector2d(332.3, 420.6), Vector2d(318.3, 300.4),
                                               Vector2d(322.3, 300.4)};
  const std::array<Vector2d, 4> runway = {Vector2d(308.3, 420.6), Vector2d(332.3, 420.6), Vector2d(312.3, 300.4),
                                          Vector2d(328.3, 300.4)};
  vision::DetectorParams p;
  p.focal_px = 1500.0;
  const vision::Detection rejected = vision::RunwayDetector(p).detect(syntheticRunway(implausible));
  INFO(rejected.reason);
  CHECK(rejected.corners.empty());
  const vision::Detection kept = vision::RunwayDetector(p).detect(syntheticRunway(runway));
  INFO(kept.reason);
  CHECK(kept.corners.size() == 4);
  // The check, not something else, rejected it: off, the ends are reported.
  vision::DetectorParams off = p;
  off.max_length_widths = 10000.0;
  CHECK(vision::RunwayDetector(off).detect(syntheticRunway(implausible)).corners.size() >= 2);
  // The focal length unknown, the widest camera's (120 deg: 185 px across
  // 640 px) is assumed, under which these ends imply 29 widths only.
  CHECK(vision::RunwayDetector().detect(syntheticRunway(implausible)).corners.size() >= 2);
}

TEST_CASE("edges that meet far off the image are no runway: a mast's sides", "[vision][detector]") {
  // A grey mast standing in the grass, 8.1 px wide at its foot and tapering
  // to 6.1 px above the image: its sides meet 1860 px above its foot, where
  // a runway's edges meet on the horizon, in view or near it.
  const std::array<Vector2d, 4> mast = {Vector2d(300.3, 400.6), Vector2d(308.4, 400.6), Vector2d(301.3, -60.0),
                                        Vector2d(307.4, -60.0)};
  const vision::Detection d = vision::RunwayDetector().detect(syntheticRunway(mast));
  CHECK(d.corners.empty());
  // Converging to a vanishing point 300 px above the image: a runway's near end.
  const std::array<Vector2d, 4> runway = {Vector2d(300.3, 400.6), Vector2d(340.4, 400.6), Vector2d(318.3, -60.0),
                                          Vector2d(322.4, -60.0)};
  CHECK(vision::RunwayDetector().detect(syntheticRunway(runway)).corners.size() == 2);
}

TEST_CASE("paved shoulders the side stripes do not confirm enter the corners' covariance", "[vision][detector]") {
  // A runway with shoulders a sixth of its width a side (Annex 14: 7.5 m on
  // a 45 m runway), as grey as it to the vegetation index, no paint: its
  // outline is the shoulders' outer edge, 20 px off at the near end.
  const std::array<Vector2d, 4> runway = {Vector2d(260.3, 420.6), Vector2d(380.1, 420.6), Vector2d(305.3, 250.4),
                                          Vector2d(335.1, 250.4)};
  std::array<Vector2d, 4> shoulders = runway;
  for (int end = 0; end < 2; ++end) {
    const Vector2d l = runway[2 * end], r = runway[2 * end + 1], out = (r - l) / 6.0;
    shoulders[2 * end] = l - out;
    shoulders[2 * end + 1] = r + out;
  }
  const cv::Mat image = syntheticQuads({{shoulders, cv::Scalar(112, 110, 110)}, {runway, cv::Scalar(90, 88, 88)}});
  const vision::Detection d = vision::RunwayDetector().detect(image);
  REQUIRE(d.markings);
  CHECK(d.markings->unmarked());
  // The grey level shows the shoulders' boundary 20 px inside both edges.
  for (int e = 0; e < 2; ++e) {
    CHECK(d.markings->inner_step[e]);
    CHECK(d.markings->inner_step_px[e] == Approx(20.0).margin(1.5));
  }
  int near = 0;
  for (const auto& c : d.corners) {
    const Vector2d truth = runway[static_cast<std::size_t>(c.corner)];
    const Vector2d e = c.uv - truth;
    INFO("corner " << static_cast<int>(c.corner) << " error " << e.transpose() << " sigma_u "
                   << std::sqrt(c.cov_px2(0, 0)));
    if (c.corner == vision::RunwayCorner::NearLeft || c.corner == vision::RunwayCorner::NearRight) {
      ++near;
      CHECK(e.norm() > 10.0);  // on the shoulders' edge, as the outline
    }
    CHECK(e.dot(c.cov_px2.inverse() * e) < 9.21);  // inside the filter's 99 % gate
  }
  CHECK(near == 2);
}
