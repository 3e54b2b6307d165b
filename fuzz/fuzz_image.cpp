// libFuzzer target: image bytes through the same decoding as `hybridnav
// detect` (PNG/JPEG checks, size bound), then the runway detector on what
// decodes, cold and tracking around four priors. ImageFileError is the
// expected answer to bad bytes; the detector must not throw at all.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hybridnav/vision/detector.hpp"
#include "hybridnav/vision/evaluation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hybridnav;
  cv::Mat image;
  try {
    image = vision::decodeImage(std::vector<unsigned char>(data, data + size), "fuzz image");
  } catch (const vision::ImageFileError&) {
    return 0;
  }
  static const vision::RunwayDetector detector{vision::DetectorParams{}};
  detector.detect(image, {});
  std::vector<vision::CornerPrior> priors;
  const double w = image.cols, h = image.rows;
  const double u[] = {0.3, 0.7, 0.45, 0.55}, v[] = {0.8, 0.8, 0.5, 0.5};
  for (int k = 0; k < geometry::kRunwayCornerCount; ++k) {
    vision::CornerPrior prior;
    prior.corner = static_cast<geometry::RunwayCorner>(k);
    prior.uv = {u[k] * w, v[k] * h};
    prior.cov_px2 = Eigen::Matrix2d::Identity() * 25.0;
    priors.push_back(prior);
  }
  detector.detect(image, priors);
  return 0;
}
