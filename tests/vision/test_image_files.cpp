// Image files as the detector's commands read them (vision::decodeImage):
// complete PNG and JPEG decode; truncated, oversized or other files are an
// ImageFileError naming the file, before any pixel is decoded.
#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <iterator>
#include <string>
#include <vector>

#include "hybridnav/vision/evaluation.hpp"

using namespace hybridnav;

namespace {

std::vector<unsigned char> encoded(const std::string& extension, int width, int height) {
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(40, 120, 60));
  cv::rectangle(image, {width / 4, height / 3}, {width / 2, height / 2}, cv::Scalar(90, 90, 90), cv::FILLED);
  std::vector<unsigned char> bytes;
  REQUIRE(cv::imencode(extension, image, bytes));
  return bytes;
}

std::string errorOf(const std::vector<unsigned char>& bytes) {
  try {
    vision::decodeImage(bytes, "f");
  } catch (const vision::ImageFileError& e) {
    return e.what();
  }
  return "(no error)";
}

/// A PNG signature, an IHDR chunk of the given size and an IEND chunk (CRCs not checked).
std::vector<unsigned char> pngHeader(std::uint32_t width, std::uint32_t height) {
  std::vector<unsigned char> b = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
  for (std::uint32_t v : {width, height})
    for (int shift = 24; shift >= 0; shift -= 8) b.push_back(static_cast<unsigned char>(v >> shift));
  const unsigned char tail[] = {8, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 'I', 'E', 'N', 'D', 0, 0, 0, 0};
  b.insert(b.end(), std::begin(tail), std::end(tail));
  return b;
}

}  // namespace

TEST_CASE("complete PNG and JPEG files decode at their size", "[vision][images]") {
  for (const char* extension : {".png", ".jpg"}) {
    const cv::Mat image = vision::decodeImage(encoded(extension, 96, 64), "f");
    CHECK(image.cols == 96);
    CHECK(image.rows == 64);
    CHECK(image.type() == CV_8UC3);
  }
}

TEST_CASE("truncated PNG and JPEG files are errors, not partly grey images", "[vision][images]") {
  for (const char* extension : {".png", ".jpg"}) {
    INFO(extension);
    const std::vector<unsigned char> whole = encoded(extension, 96, 64);
    for (double fraction : {0.9, 0.5, 0.1}) {
      const std::vector<unsigned char> cut(whole.begin(), whole.begin() + static_cast<long>(fraction * static_cast<double>(whole.size())));
      CHECK_THAT(errorOf(cut), Catch::StartsWith("f: ") && (Catch::Contains("ends early") || Catch::Contains("not a")));
    }
  }
  // Trailing bytes after a complete JPEG (some cameras append data) are accepted.
  std::vector<unsigned char> trailing = encoded(".jpg", 32, 32);
  trailing.insert(trailing.end(), 100, 0);
  CHECK(errorOf(trailing) == "(no error)");
}

TEST_CASE("image sizes are bounded from the header; other formats are refused", "[vision][images]") {
  CHECK_THAT(errorOf(pngHeader(20000, 20000)), Catch::Contains("f: 20000 x 20000 px: accepted 1 to 8192 px"));
  CHECK_THAT(errorOf(pngHeader(8193, 10)), Catch::Contains("8193 x 10 px"));
  CHECK_THAT(errorOf(pngHeader(0, 10)), Catch::Contains("0 x 10 px"));
  CHECK_THAT(errorOf({'B', 'M', 0, 0}), Catch::Contains("not a PNG or JPEG image"));
  CHECK_THAT(errorOf({}), Catch::Contains("not a PNG or JPEG image"));
  // A JPEG frame header declaring 9000 x 9000 px (SOF0 after SOI).
  const std::vector<unsigned char> jpeg = {0xFF, 0xD8, 0xFF, 0xC0, 0, 11, 8, 0x23, 0x28, 0x23, 0x28, 1, 1, 0x11, 0,
                                           0xFF, 0xDA, 0, 8, 1, 1, 0, 0, 0x3F, 0, 0xFF, 0xD9};
  CHECK_THAT(errorOf(jpeg), Catch::Contains("9000 x 9000 px"));
  CHECK_THROWS_AS(vision::readImage("/nonexistent/x.png"), vision::ImageFileError);
}
