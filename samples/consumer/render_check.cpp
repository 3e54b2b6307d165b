// Links the installed renderer: the ground-truth corners of a runway in its
// local frame (no OpenGL context needed). Exits 1 if they are off.
#include <cmath>
#include <cstdio>

#include "hybridnav/render/ground_truth.hpp"
#include "hybridnav/render/scene.hpp"

int main() {
  hybridnav::render::RunwaySpec runway;
  runway.end_l = Eigen::Vector3d(3500.0, 0.0, 0.0);
  runway.width_m = 45.0;
  const auto corners = hybridnav::render::thresholdCorners(runway);
  for (const auto& c : corners)
    std::printf("%s: %.1f %.1f %.1f m\n", c.name.c_str(), c.point_l.x(), c.point_l.y(), c.point_l.z());
  return corners.size() == 4 && std::abs(corners[1].point_l.y() - corners[0].point_l.y() - 45.0) < 1e-9 ? 0 : 1;
}
