#pragma once
// Internal to the vision area: bilinear sampling of a float image.
#include <Eigen/Core>
#include <algorithm>
#include <opencv2/core.hpp>

namespace hybridnav::vision {

/// Bilinear sample of a CV_32F image (clamped at the border), in the
/// pixel-centre convention; `offset` is the image position of img(0, 0).
struct BilinearSampler {
  cv::Mat img;       // a header: shares the pixels, whatever the caller's Mat's lifetime
  cv::Point offset;  // image coordinates of img(0, 0)
  bool inside(const Eigen::Vector2d& p) const {
    const double x = p.x() - offset.x, y = p.y() - offset.y;
    return x >= 0.0 && y >= 0.0 && x <= img.cols - 1.0 && y <= img.rows - 1.0;
  }
  double operator()(const Eigen::Vector2d& p) const {
    const double x = std::clamp(p.x() - offset.x, 0.0, img.cols - 1.001);
    const double y = std::clamp(p.y() - offset.y, 0.0, img.rows - 1.001);
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    const double fx = x - x0, fy = y - y0;
    const float* r0 = img.ptr<float>(y0);
    const float* r1 = img.ptr<float>(y0 + 1);
    const double a = static_cast<double>(r0[x0]), b = static_cast<double>(r0[x0 + 1]);
    const double c = static_cast<double>(r1[x0]), d = static_cast<double>(r1[x0 + 1]);
    return (1.0 - fy) * ((1.0 - fx) * a + fx * b) + fy * ((1.0 - fx) * c + fx * d);
  }
};

}  // namespace hybridnav::vision
