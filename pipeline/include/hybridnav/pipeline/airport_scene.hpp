#pragma once
/// \file
/// The aerodrome asset as the renderer's scene, and the camera placed from
/// the truth, in the local frame l both share: NED at the landing runway's
/// threshold, computed exactly through ECEF (the renderer never sees
/// geodetic coordinates). Used by `hybridnav render` and by the image-based
/// video source, so that what is rendered and what the filter's landmarks
/// say agree to rounding.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/fusion/trajectory.hpp"
#include "hybridnav/geometry/camera.hpp"
#include "hybridnav/geometry/runway.hpp"
#include "hybridnav/render/ground_truth.hpp"
#include "hybridnav/render/scene.hpp"

namespace hybridnav::pipeline {

/// The local frame l of a landing: NED at the landing threshold.
struct LocalFrame {
  fusion::earth::Geodetic origin;
  Eigen::Matrix3d C_e2l = Eigen::Matrix3d::Identity();
  explicit LocalFrame(const geometry::Runway& landing);
  /// A geodetic point in l (m).
  Eigen::Vector3d toLocal(const fusion::earth::Geodetic& p) const;
};

/// The airport of `aerodrome` in l: its runways (the landing one first) with
/// both designators, and a synthetic layout of taxiways, apron, buildings and
/// surroundings derived from them (the asset has no taxiway data).
render::AirportSpec airportSpec(const geometry::Aerodrome& aerodrome, const geometry::Runway& landing);

/// The landmarks of the renderer's ground truth: the landing runway's four
/// threshold corners, then the asset's other landmarks, in l.
std::vector<render::Landmark> groundTruthLandmarks(const render::AirportSpec& airport,
                                                   const geometry::Aerodrome& aerodrome, const LocalFrame& frame);

/// The camera's pose in l for a truth state.
geometry::CameraPose cameraPose(const fusion::TrajectoryState& state, const LocalFrame& frame,
                                const geometry::CameraMount& mount);

/// Height (m) of the camera's optical centre above `ground_h_m` (ellipsoidal).
double cameraHeightAbove(const fusion::TrajectoryState& state, const geometry::CameraMount& mount, double ground_h_m);

/// A render folder's tables (docs/formats.md#render), written alike by
/// `render` and by `run --video images --save-frames`: their header lines,
/// a frames.csv row (the camera position in the threshold's local frame, its
/// height above the threshold) and a frame's groundtruth.csv rows.
inline constexpr const char* kFramesCsvHeader = "frame,t_s,file,x_l_m,y_l_m,z_l_m,height_m,distance_to_threshold_m\n";
inline constexpr const char* kGroundTruthCsvHeader = "frame,t_s,corner,u_px,v_px,visible,range_m\n";
std::string framesCsvRow(long frame, double t_s, const std::string& file, const geometry::CameraPose& pose,
                         double height_m);
std::string groundTruthCsvRows(long frame, double t_s, const std::vector<render::LandmarkProjection>& projections);

}  // namespace hybridnav::pipeline
