// Any decoded photograph: sizes from 320x240 to 4096x3072, grey, BGRA and
// 16-bit images give a result (finite corners, confidences in [0, 1]) and
// never an exception; the 16-bit image gives the 8-bit one's detection; and
// frames without a runway (textures, noise, the stored turn frame) give no fix.
#include <catch2/catch.hpp>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "hybridnav/vision/detector.hpp"

using namespace hybridnav;

namespace {

cv::Mat storedFrame(const std::string& name) {
  const cv::Mat m = cv::imread(std::string(HYBRIDNAV_SOURCE_DIR) + "/tests/data/lfbo_frames/frames/" + name);
  REQUIRE_FALSE(m.empty());
  return m;
}

void checkSane(const vision::Detection& d) {
  for (const auto& c : d.corners) {
    CHECK(c.uv.allFinite());
    CHECK(c.cov_px2.allFinite());
    CHECK(c.confidence >= 0.0);
    CHECK(c.confidence <= 1.0);
  }
}

}  // namespace

TEST_CASE("any decoded photograph: sizes, grey, BGRA and 16-bit give a result, never an exception",
          "[vision][detector][robustness]") {
  const vision::RunwayDetector detector;
  const cv::Mat runway = storedFrame("000665.png");  // 750 m out, 1280x1024
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(1920, 1080), cv::Size(4096, 3072)}) {
    cv::Mat bgr;
    cv::resize(runway, bgr, size, 0.0, 0.0, size.width < runway.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
    cv::Mat grey, bgra, deep, deep_grey;
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
    bgr.convertTo(deep, CV_16UC3, 257.0);
    grey.convertTo(deep_grey, CV_16U, 257.0);
    for (const cv::Mat* m : {&bgr, &grey, &bgra, &deep, &deep_grey}) {
      INFO(size.width << "x" << size.height << ", OpenCV type " << m->type());
      vision::Detection d;
      REQUIRE_NOTHROW(d = detector.detect(*m));
      checkSane(d);
    }
    // 16-bit is the 8-bit image times 257: the same detection, and BGRA the BGR one's.
    const vision::Detection a = detector.detect(bgr), b = detector.detect(deep), c = detector.detect(bgra);
    REQUIRE(a.corners.size() == b.corners.size());
    REQUIRE(a.corners.size() == c.corners.size());
    for (std::size_t i = 0; i < a.corners.size(); ++i) {
      CHECK((a.corners[i].uv - b.corners[i].uv).norm() < 1e-9);
      CHECK((a.corners[i].uv - c.corners[i].uv).norm() < 1e-9);
    }
  }
  // The frame at its own size is found (the conversions above are not
  // tested on images where nothing is detected).
  CHECK(detector.detect(runway).corners.size() == 4);
  // Two-channel and float images are read too.
  cv::Mat two(240, 320, CV_8UC2, cv::Scalar(90, 40)), real(240, 320, CV_32FC3, cv::Scalar(0.3, 0.5, 0.2));
  REQUIRE_NOTHROW(checkSane(detector.detect(two)));
  REQUIRE_NOTHROW(checkSane(detector.detect(real)));
}

TEST_CASE("frames without a runway give no fix: noise, textures, the camera turned away",
          "[vision][detector][robustness]") {
  const vision::RunwayDetector detector;
  cv::RNG rng(20261216);
  // Uniform and Gaussian noise, colour and grey.
  cv::Mat uniform(768, 1024, CV_8UC3), gauss(768, 1024, CV_8UC1);
  rng.fill(uniform, cv::RNG::UNIFORM, 0, 256);
  rng.fill(gauss, cv::RNG::NORMAL, 120, 40);
  CHECK(detector.detect(uniform).corners.empty());
  CHECK(detector.detect(gauss).corners.empty());
  // Smoothed noise: blotches of grey and green (fields). Finer blotches
  // (sigma 2 and 6 px) gave false fixes at confidences 0.3 to 0.6 until the
  // markings' verification: their outlines are wide enough to show threshold
  // stripes and show none, which halves the confidence below the reporting
  // threshold (docs/detector.md, "Painted markings").
  for (const double sigma : {15.0, 6.0, 2.0}) {
    cv::Mat blotches;
    cv::GaussianBlur(uniform, blotches, cv::Size(), sigma);
    cv::normalize(blotches, blotches, 0, 255, cv::NORM_MINMAX);
    const vision::Detection d = detector.detect(blotches);
    INFO("blotches of sigma " << sigma << " px: " << (d.markings ? d.markings->summary() : d.reason));
    CHECK(d.corners.empty());
  }
  // The rendered frame of the turn (runway out of view) and the sky half of
  // a frame with the runway: the camera pointing away.
  CHECK(detector.detect(storedFrame("000100.png")).corners.empty());
  const cv::Mat frame = storedFrame("000665.png");
  CHECK(detector.detect(frame(cv::Rect(0, 0, frame.cols, frame.rows / 3)).clone()).corners.empty());
}
