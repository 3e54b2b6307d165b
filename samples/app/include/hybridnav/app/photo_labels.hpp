#pragma once
/// \file
/// Corner labels of photographs, as `eval-detector --images DIR --labels F`
/// reads them:
///  - LabelMe JSON (one file per image, or a folder of them): the polygon
///    whose label is "runway", four points; a file without one labels an
///    image without a runway (any detection there is a false one);
///  - the LARD dataset's CSV (Ducoffe et al., "LARD - Landing Approach Runway
///    Detection", arXiv 2304.09938, 2023): ';'-separated, a header naming at least image,
///    width, height and x_A, y_A ... x_D, y_D (corners in reading order:
///    by rows, then columns).
/// Either way the four points are named by their place in the image, as a
/// runway ahead is seen: the two lowest (largest v) are the near end, the
/// one of them further left near_left; the two others the far end. Both
/// formats count pixels from the top-left pixel's corner (x = u + 0.5, as
/// `hybridnav export --format lard|coco` writes them); the labels returned
/// are in hybridnav's convention (camera.hpp: centre of the top-left pixel at
/// (0, 0)).
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "hybridnav/geometry/video_measurement.hpp"

namespace hybridnav::app {

struct PhotoLabel {
  std::string image;  ///< image file name, relative to the images folder
  std::string entry;  ///< where it was read ("labels.csv:12", "a.json"), for messages
  bool has_runway = false;
  std::array<Eigen::Vector2d, geometry::kRunwayCornerCount> corners{};  ///< px (camera.hpp), indexed by RunwayCorner
  int width_px = 0, height_px = 0;  ///< image size the label declares (0: not given)
};

/// The four points of a runway outline named by their place in the image
/// (file comment). Throws std::invalid_argument when they are not four
/// finite points or enclose no area.
std::array<Eigen::Vector2d, geometry::kRunwayCornerCount> cornersFromOutline(const std::vector<Eigen::Vector2d>& points);

/// One LabelMe JSON file. ConfigError naming the file (and shape) when it is
/// not LabelMe JSON, has more than one "runway" polygon or one that has not
/// four points, or a point outside the declared image.
PhotoLabel readLabelMe(const std::string& path);

/// A LARD CSV file. ConfigError naming the file and line on a missing
/// column, a malformed number or a corner outside the declared image.
std::vector<PhotoLabel> readLardCsv(const std::string& path);

/// A folder of LabelMe files (every *.json in it, by name), one LabelMe file
/// (.json) or a LARD file (.csv); ConfigError otherwise, or when it labels
/// no image or one image twice.
std::vector<PhotoLabel> readPhotoLabels(const std::string& path);

}  // namespace hybridnav::app
