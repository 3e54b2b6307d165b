#pragma once
/// \file
/// `hybridnav export`: a result folder in the formats other tools read.
///  - from a `run` or `montecarlo` folder (truth.csv, nav.csv,
///    config_used.yaml): the truth and navigation tracks and the aerodrome's
///    runways as KML 2.2 (Google Earth; heights above mean sea level through
///    the aerodrome's geoid undulation) or GeoJSON (RFC 7946: lon, lat and
///    ellipsoidal height), each navigation point with its error;
///  - from a `render` folder (frames.csv, groundtruth.csv, camera_used.yaml):
///    COCO keypoint annotations (one category "runway", keypoints
///    near_left, near_right, far_left, far_right) or the LARD dataset's
///    metadata CSV (Ducoffe et al. 2023).
#include <string>
#include <vector>

namespace hybridnav::app {

/// Runs `hybridnav export ARGS`; returns the exit code (throws ConfigError on bad input).
int exportCommand(const std::vector<std::string>& args);

}  // namespace hybridnav::app
