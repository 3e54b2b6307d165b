// Uses an installed hybridnav: the earth model (fusion), the camera model
// (geometry) and the runway detector (vision) on an image given as argument.
// Exits 1 if a result is off.
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/geometry/rotation.hpp"
#include "hybridnav/vision/detector.hpp"

namespace earth = hybridnav::fusion::earth;
using hybridnav::geometry::kDegToRad;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer IMAGE (a rendered approach frame)\n");
    return 2;
  }
  // Toulouse-Blagnac 14R threshold: geodetic -> ECEF -> geodetic.
  const earth::Geodetic threshold{43.6434685 * kDegToRad, 1.3466033 * kDegToRad, 197.9};
  const Eigen::Vector3d r_e = earth::geodeticToEcef(threshold);
  const earth::Geodetic back = earth::ecefToGeodetic(r_e);
  const double round_trip_m = (earth::geodeticToEcef(back) - r_e).norm();
  // 3 km north and 100 m up, as a local NED offset and back.
  const earth::Geodetic away = earth::addNedOffset(threshold, Eigen::Vector3d(3000.0, 0.0, -100.0));
  const Eigen::Vector3d offset_n = earth::nedOffset(threshold, away);
  std::printf("ECEF of the threshold: %.3f %.3f %.3f m (round trip %.2e m)\n", r_e.x(), r_e.y(), r_e.z(),
              round_trip_m);
  std::printf("normal gravity there: %.5f m/s^2; NED offset back: %.6f %.6f %.6f m\n",
              earth::normalGravity(threshold.lat_rad, threshold.h_m), offset_n.x(), offset_n.y(), offset_n.z());
  if (round_trip_m > 1e-6 || (offset_n - Eigen::Vector3d(3000.0, 0.0, -100.0)).norm() > 1e-6) return 1;

  const cv::Mat image = cv::imread(argv[1], cv::IMREAD_COLOR);
  if (image.empty()) {
    std::fprintf(stderr, "%s: cannot read the image\n", argv[1]);
    return 2;
  }
  const hybridnav::vision::RunwayDetector detector;
  const auto detection = detector.detect(image);
  for (const auto& c : detection.corners)
    std::printf("%s at (%.2f, %.2f) px, sigma %.2f px\n", hybridnav::geometry::cornerName(c.corner), c.uv.x(),
                c.uv.y(), std::sqrt(c.cov_px2.trace() / 2.0));
  return detection.corners.size() == 4 ? 0 : 1;
}
