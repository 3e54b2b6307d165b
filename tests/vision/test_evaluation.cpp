// Detector evaluation statistics on hand-made detections and ground truth,
// and the loader's errors on malformed sequence files.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "hybridnav/vision/evaluation.hpp"

using namespace hybridnav::vision;
using hybridnav::geometry::RunwayCorner;
namespace fs = std::filesystem;

namespace {

TruthCorner truth(double u, double v, bool visible, double range_m) {
  TruthCorner t;
  t.present = true;
  t.uv = {u, v};
  t.visible = visible;
  t.range_m = range_m;
  return t;
}

CornerDetection detection(RunwayCorner c, const Eigen::Vector2d& uv, double sigma_px) {
  CornerDetection d;
  d.corner = c;
  d.uv = uv;
  d.cov_px2 = Eigen::Matrix2d::Identity() * sigma_px * sigma_px;
  d.confidence = 1.0;
  return d;
}

constexpr int NL = 0, NR = 1, FL = 2, FR = 3;

/// Frame 0: a 30 px wide runway, all four corners visible, near at 500 m and
/// far at 3 km. Frame 1: a 10 px runway (not eligible). Frame 2: no runway.
std::vector<EvaluatedFrame> syntheticFrames() {
  std::vector<EvaluatedFrame> frames(3);
  EvaluatedFrame& a = frames[0];
  a.frame = 0;
  a.truth[NL] = truth(100, 200, true, 500);
  a.truth[NR] = truth(130, 200, true, 520);
  a.truth[FL] = truth(110, 150, true, 3000);
  a.truth[FR] = truth(120, 150, true, 3020);
  a.result.corners = {detection(RunwayCorner::NearLeft, {100.3, 200.0}, 0.3),   // 0.3 px, NEES 1
                      detection(RunwayCorner::NearRight, {130.0, 200.6}, 0.3),  // 0.6 px, NEES 4
                      detection(RunwayCorner::FarRight, {126.0, 150.0}, 0.3)};  // 6 px: gross
  a.result.time_ms = 10.0;
  EvaluatedFrame& b = frames[1];
  b.frame = 1;
  b.truth[NL] = truth(100, 200, true, 9000);
  b.truth[NR] = truth(110, 200, true, 9000);
  b.truth[FL] = truth(104, 190, false, 12000);
  b.truth[FR] = truth(106, 190, false, 12000);
  b.result.corners = {detection(RunwayCorner::NearLeft, {101.0, 200.0}, 1.0)};
  b.result.time_ms = 20.0;
  EvaluatedFrame& c = frames[2];
  c.frame = 2;
  for (int k = 0; k < 4; ++k) c.truth[k] = truth(std::nan(""), std::nan(""), false, 1500);
  c.result.corners = {detection(RunwayCorner::NearLeft, {50.0, 50.0}, 1.0)};  // false positive
  c.result.time_ms = 30.0;
  return frames;
}

void writeFile(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

/// A valid two-frame sequence folder (the images only need to exist for the loader).
fs::path writeSequence(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("hybridnav_eval_" + name);
  fs::remove_all(dir);
  writeFile(dir / "config_used.yaml", "render.noise_sigma_dn: 0\nrender.visibility: cat2\n");
  writeFile(dir / "frames/000000.png", "");
  writeFile(dir / "frames/000001.png", "");
  writeFile(dir / "frames.csv",
            "frame,t_s,file,x_l_m,y_l_m,z_l_m,height_m,distance_to_threshold_m\n"
            "0,0.0,frames/000000.png,0,0,-100,100,2000\n"
            "1,0.5,frames/000001.png,0,0,-99,99,1990\n");
  std::string gt = "frame,t_s,corner,u_px,v_px,visible,range_m\n";
  for (int f = 0; f < 2; ++f)
    for (const char* c : {"near_left", "near_right", "far_left", "far_right", "arp"})
      gt += std::to_string(f) + ",0.0," + c + ",10.5,20.25,1,2000.0\n";
  writeFile(dir / "groundtruth.csv", gt);
  return dir;
}

}  // namespace

TEST_CASE("range bins and quantiles", "[vision][evaluation]") {
  CHECK(rangeBin(0.0) == 0);
  CHECK(rangeBin(999.9) == 0);
  CHECK(rangeBin(1000.0) == 1);
  CHECK(rangeBin(3999.0) == 2);
  CHECK(rangeBin(4000.0) == 3);
  CHECK(rangeBin(8000.0) == 4);
  CHECK(rangeBin(std::nan("")) == 4);
  CHECK(std::string(kRangeBinNames[4]) == ">8km");
  CHECK(quantile({1, 2, 3, 4, 5}, 0.5) == Approx(3.0));
  CHECK(quantile({0, 10}, 0.95) == Approx(9.5));
  CHECK(std::isnan(quantile({}, 0.5)));
}

TEST_CASE("summary: frames missed are counted by the detector's reason", "[vision][evaluation]") {
  std::vector<EvaluatedFrame> frames = syntheticFrames();
  // Frame 0 (eligible) found nothing twice over, frame 1 (too narrow) and
  // frame 2 (no runway) found nothing too: only the eligible ones count.
  frames.push_back(frames[0]);
  for (EvaluatedFrame& f : frames) f.result.corners.clear();
  frames[0].result.reason = "no pair of runway edges";
  frames[3].result.reason = "no pair of runway edges";
  frames[1].result.reason = "no edge segment";
  frames[2].result.reason = "no edge segment";
  EvaluationSummary s = summarize(frames);
  REQUIRE(s.missed_by_reason.size() == 1);
  CHECK(s.missed_by_reason.at("no pair of runway edges") == 2);
  // A frame with a corner reported is no miss, whatever its reason says.
  frames[3].result.corners = {detection(RunwayCorner::NearLeft, {100.0, 200.0}, 0.3)};
  frames[0].result.reason.clear();
  s = summarize(frames);
  REQUIRE(s.missed_by_reason.size() == 1);
  CHECK(s.missed_by_reason.at("no reason given") == 1);
}

TEST_CASE("summary: eligibility, rates, gross, NEES, bins, false detections", "[vision][evaluation]") {
  const EvaluationSummary s = summarize(syntheticFrames());
  CHECK(s.frames == 3);
  CHECK(s.corners_visible == 6);   // 4 in frame 0, 2 in frame 1
  CHECK(s.corners_eligible == 4);  // frame 1's runway is 10 px wide
  // Eligible: 4 corners, 3 reported; plus the false positive of frame 2.
  CHECK(s.overall.eligible == 4);
  CHECK(s.overall.detected == 3);
  CHECK(s.overall.detection_rate == Approx(0.75));
  CHECK(s.overall.matched == 3);
  CHECK(s.overall.false_positives == 1);
  CHECK(s.overall.gross == 2);  // the 6 px error and the false positive
  CHECK(s.overall.gross_rate == Approx(0.5));
  CHECK(s.overall.max_px == Approx(6.0));
  CHECK(s.overall.rms_px == Approx(std::sqrt((0.09 + 0.36 + 36.0) / 3.0)));
  CHECK(s.overall.rms_inliers_px == Approx(std::sqrt((0.09 + 0.36) / 2.0)));
  // NEES of the non-gross corners: 1 and 4, mean 2.5, per dof 1.25.
  CHECK(s.overall.nees_mean == Approx(2.5));
  CHECK(s.overall.nees_per_dof == Approx(1.25));
  CHECK(s.overall.nees_per_dof_all == Approx(0.5 * (1.0 + 4.0 + 400.0) / 3.0));
  // Bins: near corners at 500 m, far corners at 3 km, the false positive at 1.5 km.
  CHECK(s.by_range[0].eligible == 2);
  CHECK(s.by_range[0].detection_rate == Approx(1.0));
  CHECK(s.by_range[0].gross_rate == Approx(0.0));
  CHECK(s.by_range[1].eligible == 0);
  CHECK(std::isnan(s.by_range[1].detection_rate));
  CHECK(s.by_range[1].false_positives == 1);
  CHECK(s.by_range[1].gross_rate == Approx(1.0));
  CHECK(s.by_range[2].eligible == 2);
  CHECK(s.by_range[2].detection_rate == Approx(0.5));
  CHECK(s.by_range[2].gross_rate == Approx(1.0));
  CHECK(s.by_range[2].p95_px == Approx(6.0));
  CHECK(s.by_range[4].eligible == 0);  // frame 1 at 9 km is too narrow
  CHECK(s.below_4km.eligible == 4);
  // Without the width rule frame 1's near corners count too.
  CHECK(s.all_visible.eligible == 6);
  CHECK(s.all_visible.detected == 4);
  CHECK(s.all_visible.matched == 4);
  // Per corner.
  CHECK(s.by_corner[FL].detection_rate == Approx(0.0));
  CHECK(s.by_corner[NL].false_positives == 1);
  // Frames.
  CHECK(s.frames_without_runway == 1);
  CHECK(s.false_detection_frames == 1);
  CHECK(s.four_corner_frames == 1);
  CHECK(s.four_corner_detected == 0);
  CHECK(s.four_corner_rate == Approx(0.0));
  CHECK(s.time_ms_mean == Approx(20.0));
  CHECK(s.time_ms_max == Approx(30.0));

  const auto matched = matchedCorners(syntheticFrames());
  REQUIRE(matched.size() == 5);
  CHECK(matched[0].eligible);
  CHECK(matched[0].error_px == Approx(0.3));
  CHECK(matched[0].nees == Approx(1.0));
  CHECK_FALSE(matched[3].eligible);        // frame 1
  CHECK(std::isnan(matched[4].error_px));  // the false positive
}

TEST_CASE("a custom eligibility width and gross threshold", "[vision][evaluation]") {
  StatsOptions options;
  options.min_width_px = 5.0;  // frame 1 becomes eligible
  options.gross_px = 10.0;     // the 6 px error is no longer gross
  const EvaluationSummary s = summarize(syntheticFrames(), options);
  CHECK(s.corners_eligible == 6);
  CHECK(s.overall.gross == 1);  // only the false positive
  CHECK(s.by_range[4].eligible == 2);
  CHECK(s.by_range[4].detection_rate == Approx(0.5));
}

TEST_CASE("tracking prior: covariance raised to the minimum sigma", "[vision][evaluation]") {
  CornerDetection d = detection(RunwayCorner::FarLeft, {3.0, 4.0}, 0.2);
  d.cov_px2(0, 0) = 25.0;  // 5 px along u already
  const CornerPrior p = priorFromDetection(d, 3.0);
  CHECK(p.corner == RunwayCorner::FarLeft);
  CHECK(p.uv.isApprox(d.uv));
  CHECK(p.cov_px2(0, 0) == Approx(25.0));
  CHECK(p.cov_px2(1, 1) == Approx(9.0));
  CHECK(std::abs(p.cov_px2(0, 1)) < 1e-9);
}

TEST_CASE("sequence loader: a valid folder, and errors naming the file and line", "[vision][evaluation]") {
  const fs::path dir = writeSequence("valid");
  const Sequence s = loadSequence(dir.string());
  REQUIRE(s.frames.size() == 2);
  CHECK(s.visibility == "cat2");
  CHECK(s.frames[1].frame == 1);
  CHECK(s.frames[1].t_s == Approx(0.5));
  CHECK(s.frames[0].truth[NR].uv.isApprox(Eigen::Vector2d(10.5, 20.25)));
  CHECK(s.frames[0].truth[FR].visible);
  CHECK(s.frames[0].distance_to_threshold_m == Approx(2000.0));

  auto failure = [](const fs::path& d) {
    try {
      loadSequence(d.string());
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  using Catch::Matchers::Contains;
  {
    const fs::path d = writeSequence("truncated");
    std::ofstream(d / "groundtruth.csv", std::ios::app) << "1,0.5,near_left,10";  // cut mid-row
    CHECK_THAT(failure(d), Contains("groundtruth.csv:12: truncated row"));
  }
  {
    const fs::path d = writeSequence("bad_number");
    writeFile(d / "frames.csv",
              "frame,t_s,file,x_l_m,y_l_m,z_l_m,height_m,distance_to_threshold_m\n"
              "0,zero,frames/000000.png,0,0,-100,100,2000\n");
    CHECK_THAT(failure(d), Contains("frames.csv:2: column t_s: 'zero' is not a number"));
  }
  {
    const fs::path d = writeSequence("bad_header");
    writeFile(d / "groundtruth.csv", "frame,t,corner\n");
    CHECK_THAT(failure(d), Contains("groundtruth.csv:1: unexpected header"));
  }
  {
    const fs::path d = writeSequence("missing_corner");
    writeFile(d / "groundtruth.csv", "frame,t_s,corner,u_px,v_px,visible,range_m\n0,0,near_left,1,2,1,3\n");
    CHECK_THAT(failure(d), Contains("frame 0 has no near_right row"));
  }
  {
    const fs::path d = writeSequence("missing_image");
    fs::remove(d / "frames/000001.png");
    CHECK_THAT(failure(d), Contains("frames.csv:3: image"));
  }
  {
    const fs::path d = writeSequence("missing_file");
    fs::remove(d / "groundtruth.csv");
    CHECK_THAT(failure(d), Contains("groundtruth.csv: file not found"));
  }
  CHECK_THAT(failure(dir / "nowhere"), Contains("not a folder"));
}

TEST_CASE("eligibility past the threshold: the far end's width counts, phases split", "[vision][evaluation]") {
  EvaluatedFrame f;
  f.truth[NL] = truth(std::nan(""), std::nan(""), false, 40);  // behind the camera
  f.truth[NR] = truth(std::nan(""), std::nan(""), false, 40);
  f.truth[FL] = truth(600, 500, true, 2500);
  f.truth[FR] = truth(640, 500, true, 2500);
  CHECK(runwayWidth_px(f.truth) == Approx(40.0));
  CHECK(pastThreshold(f.truth));
  f.result.corners = {detection(RunwayCorner::FarLeft, {600.0, 500.5}, 0.5)};
  EvaluationSummary s = summarize({f});
  CHECK(s.corners_eligible == 2);  // the runway is 40 px wide at its far end
  CHECK(s.overall.detection_rate == Approx(0.5));
  CHECK(s.past_threshold.eligible == 2);
  CHECK(s.approach.eligible == 0);
  CHECK(s.all_visible.eligible == 2);
  CHECK(s.four_corner_frames == 0);
  // A far end narrower than the rule: not eligible.
  f.truth[FR] = truth(610, 500, true, 2500);
  s = summarize({f});
  CHECK(s.corners_eligible == 0);
  CHECK(s.all_visible.detection_rate == Approx(0.5));
}
