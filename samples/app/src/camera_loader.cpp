#include "hybridnav/app/camera_loader.hpp"

#include <cmath>
#include <filesystem>
#include <utility>
#include <stdexcept>

#include "hybridnav/app/config.hpp"
#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/geometry/rotation.hpp"

namespace hybridnav::app {

std::string defaultCameraPath() {
  return (std::filesystem::path(assetsDir()) / "cameras" / "cockpit.yaml").string();
}

geometry::Camera loadCamera(const std::string& path) {
  std::error_code ec;  // a name the system refuses (too long) is not found, not an exception
  if (!std::filesystem::exists(path, ec)) throw ConfigError(path + ": camera file not found");
  Config c = Config::load(path);
  geometry::Camera camera;
  camera.name = c.text("name", std::filesystem::path(path).stem().string());
  geometry::CameraIntrinsics& k = camera.intrinsics;
  const double max_side = geometry::CameraIntrinsics::kMaxSide_px;
  k.width = static_cast<int>(c.number("intrinsics.width_px", 1280.0, 16.0, max_side, "px"));
  k.height = static_cast<int>(c.number("intrinsics.height_px", 1024.0, 16.0, max_side, "px"));
  if (c.number("intrinsics.width_px", 1280.0) != k.width) c.fail("intrinsics.width_px", "(fractional)", "an integer");
  if (c.number("intrinsics.height_px", 1024.0) != k.height)
    c.fail("intrinsics.height_px", "(fractional)", "an integer");
  k.fx = c.number("intrinsics.fx_px");
  k.fy = c.number("intrinsics.fy_px");
  k.cx = c.number("intrinsics.cx_px", 0.5 * (k.width - 1));
  k.cy = c.number("intrinsics.cy_px", 0.5 * (k.height - 1));
  k.k1 = c.number("intrinsics.k1", 0.0);
  k.k2 = c.number("intrinsics.k2", 0.0);
  geometry::CameraMount& m = camera.mount;
  const auto lever = c.numbers("mount.lever_arm_m", 3, {0.0, 0.0, 0.0});
  m.lever_arm_b = {lever[0], lever[1], lever[2]};
  m.roll_rad = c.number("mount.roll_deg", 0.0, -180.0, 180.0, "deg") * geometry::kDegToRad;
  m.pitch_rad = c.number("mount.pitch_deg", 0.0, -90.0, 90.0, "deg") * geometry::kDegToRad;
  m.yaw_rad = c.number("mount.yaw_deg", 0.0, -180.0, 180.0, "deg") * geometry::kDegToRad;
  // The fields of view that `render` writes in camera_used.yaml are derived
  // from the focal lengths: accepted when they agree with them.
  const std::pair<const char*, double> derived[] = {{"intrinsics.horizontal_fov_deg", k.horizontalFov_rad()},
                                                    {"intrinsics.vertical_fov_deg", k.verticalFov_rad()}};
  for (const auto& [key, fov_rad] : derived)
    if (const auto fov = c.maybeNumber(key); fov && std::abs(*fov - fov_rad * geometry::kRadToDeg) > 0.01)
      c.fail(key, std::to_string(*fov),
             std::to_string(fov_rad * geometry::kRadToDeg) + " deg (derived from the focal length), or no value");
  c.rejectUnknownKeys();
  try {
    camera.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(path + ": " + e.what());
  }
  return camera;
}

}  // namespace hybridnav::app
