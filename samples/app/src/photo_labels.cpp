#include "hybridnav/app/photo_labels.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "hybridnav/app/config.hpp"

namespace hybridnav::app {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;
using geometry::RunwayCorner;

/// A label point may lie on the image's outer boundary (half a pixel
/// beyond the outer pixels' centres), not further out.
void checkInside(const PhotoLabel& label, const std::string& where) {
  if (!label.has_runway || label.width_px <= 0 || label.height_px <= 0) return;
  for (int c = 0; c < geometry::kRunwayCornerCount; ++c) {
    const Vector2d& p = label.corners[static_cast<std::size_t>(c)];
    if (p.x() < -0.5 || p.y() < -0.5 || p.x() > label.width_px - 0.5 || p.y() > label.height_px - 0.5) {
      std::ostringstream o;
      o << where << ": " << geometry::cornerName(static_cast<RunwayCorner>(c)) << " (" << p.x() + 0.5 << ", "
        << p.y() + 0.5 << ") is outside the " << label.width_px << " x " << label.height_px
        << " px image: accepted 0 to width, 0 to height (from the top-left pixel's corner)";
      throw ConfigError(o.str());
    }
  }
}

/// LabelMe (drawn with Qt, masks with PIL) and LARD count from the top-left
/// pixel's corner (PIL's "the centre of a pixel addressed as (0, 0) lies at
/// (0.5, 0.5)"; LARD's camera puts the principal point at width / 2).
Vector2d fromPixelCorner(double x, double y) { return {x - 0.5, y - 0.5}; }

double numberOf(const YAML::Node& node, const std::string& where) {
  if (node && node.IsScalar())
    if (const auto v = parseNumber(node.Scalar())) return *v;
  throw ConfigError(where + ": expected a number");
}

std::vector<std::string> splitFields(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, separator)) {
    if (!field.empty() && field.back() == '\r') field.pop_back();
    fields.push_back(field);
  }
  if (!line.empty() && line.back() == separator) fields.emplace_back();
  return fields;
}

}  // namespace

std::array<Vector2d, geometry::kRunwayCornerCount> cornersFromOutline(const std::vector<Vector2d>& points) {
  if (points.size() != 4)
    throw std::invalid_argument(std::to_string(points.size()) + " points: a runway outline has 4");
  for (const auto& p : points)
    if (!p.allFinite()) throw std::invalid_argument("a point is not finite");
  // Shoelace area of the outline in its given order (any simple order of
  // the four corners has the same magnitude).
  std::vector<Vector2d> sorted = points;
  const Vector2d centre = 0.25 * (points[0] + points[1] + points[2] + points[3]);
  std::sort(sorted.begin(), sorted.end(), [&](const Vector2d& a, const Vector2d& b) {
    return std::atan2(a.y() - centre.y(), a.x() - centre.x()) < std::atan2(b.y() - centre.y(), b.x() - centre.x());
  });
  double area = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    const Vector2d& a = sorted[i];
    const Vector2d& b = sorted[(i + 1) % 4];
    area += a.x() * b.y() - a.y() * b.x();
  }
  if (!(std::abs(0.5 * area) > 1.0)) throw std::invalid_argument("the outline encloses no area (under 1 px^2)");
  std::vector<Vector2d> by_row = points;
  std::stable_sort(by_row.begin(), by_row.end(), [](const Vector2d& a, const Vector2d& b) { return a.y() > b.y(); });
  std::array<Vector2d, geometry::kRunwayCornerCount> out{};
  const bool near_ordered = by_row[0].x() <= by_row[1].x();
  const bool far_ordered = by_row[2].x() <= by_row[3].x();
  out[static_cast<std::size_t>(RunwayCorner::NearLeft)] = near_ordered ? by_row[0] : by_row[1];
  out[static_cast<std::size_t>(RunwayCorner::NearRight)] = near_ordered ? by_row[1] : by_row[0];
  out[static_cast<std::size_t>(RunwayCorner::FarLeft)] = far_ordered ? by_row[2] : by_row[3];
  out[static_cast<std::size_t>(RunwayCorner::FarRight)] = far_ordered ? by_row[3] : by_row[2];
  return out;
}

PhotoLabel readLabelMe(const std::string& path) {
  const YAML::Node root = loadYamlFile(path, "LabelMe file");
  if (!root.IsMap() || !root["shapes"] || !root["shapes"].IsSequence() || !root["imagePath"] ||
      !root["imagePath"].IsScalar())
    throw ConfigError(path + ": not a LabelMe file: expected an object with \"imagePath\" and a \"shapes\" list");
  PhotoLabel label;
  label.entry = fs::path(path).filename().string();
  // LabelMe writes imagePath relative to the JSON file; the images folder
  // holds the image under its file name.
  label.image = fs::path(root["imagePath"].Scalar()).filename().string();
  if (root["imageWidth"]) label.width_px = static_cast<int>(numberOf(root["imageWidth"], path + ": imageWidth"));
  if (root["imageHeight"]) label.height_px = static_cast<int>(numberOf(root["imageHeight"], path + ": imageHeight"));
  for (std::size_t i = 0; i < root["shapes"].size(); ++i) {
    const YAML::Node shape = root["shapes"][i];
    const std::string where = path + ": shapes[" + std::to_string(i) + "]";
    if (!shape.IsMap() || !shape["label"] || !shape["label"].IsScalar()) throw ConfigError(where + ": no \"label\"");
    if (shape["label"].Scalar() != "runway") continue;
    if (label.has_runway) throw ConfigError(where + ": a second \"runway\" shape: accepted one per image");
    const YAML::Node points = shape["points"];
    if (!points || !points.IsSequence()) throw ConfigError(where + ": no \"points\" list");
    std::vector<Vector2d> outline;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const std::string at = where + ".points[" + std::to_string(k) + "]";
      if (!points[k].IsSequence() || points[k].size() != 2) throw ConfigError(at + ": expected [x, y]");
      outline.push_back(fromPixelCorner(numberOf(points[k][0], at), numberOf(points[k][1], at)));
    }
    try {
      label.corners = cornersFromOutline(outline);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(where + ": runway polygon: " + e.what());
    }
    label.has_runway = true;
    checkInside(label, where);
  }
  return label;
}

std::vector<PhotoLabel> readLardCsv(const std::string& path) {
  requireFile(path, "LARD label file");
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw ConfigError(path + ": empty: expected a LARD header line");
  const std::vector<std::string> names = splitFields(line, ';');
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i < names.size(); ++i) column[names[i]] = i;
  static const char* kRequired[] = {"image", "width", "height", "x_A", "y_A", "x_B", "y_B", "x_C", "y_C", "x_D", "y_D"};
  for (const char* name : kRequired)
    if (!column.count(name))
      throw ConfigError(path + ":1: no column '" + name +
                        "': a LARD file (';'-separated) names image, width, height, x_A, y_A ... x_D, y_D");
  std::vector<PhotoLabel> labels;
  for (long line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty() || line == "\r") continue;
    const std::string where = path + ":" + std::to_string(line_no);
    const std::vector<std::string> f = splitFields(line, ';');
    if (f.size() < names.size())
      throw ConfigError(where + ": " + std::to_string(f.size()) + " fields, the header names " +
                        std::to_string(names.size()));
    auto number = [&](const char* name) {
      const auto v = parseNumber(f[column[name]]);
      if (!v) throw ConfigError(where + ": " + name + " '" + f[column[name]] + "': expected a number");
      return *v;
    };
    PhotoLabel label;
    label.entry = where;
    label.image = f[column["image"]];
    if (label.image.empty()) throw ConfigError(where + ": empty image name");
    label.width_px = static_cast<int>(number("width"));
    label.height_px = static_cast<int>(number("height"));
    std::vector<Vector2d> outline;
    for (const char* c : {"A", "B", "C", "D"})
      outline.push_back(fromPixelCorner(number((std::string("x_") + c).c_str()), number((std::string("y_") + c).c_str())));
    try {
      label.corners = cornersFromOutline(outline);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(where + ": corners A-D: " + e.what());
    }
    label.has_runway = true;
    checkInside(label, where);
    labels.push_back(label);
  }
  return labels;
}

std::vector<PhotoLabel> readPhotoLabels(const std::string& path) {
  std::error_code ec;
  std::vector<PhotoLabel> labels;
  const std::string ext = fs::path(path).extension().string();
  if (fs::is_directory(path, ec)) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(path, ec))
      if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) labels.push_back(readLabelMe(f));
  } else if (ext == ".json") {
    labels.push_back(readLabelMe(path));
  } else if (ext == ".csv") {
    labels = readLardCsv(path);
  } else {
    throw ConfigError("--labels " + path + ": accepted a LabelMe .json file, a folder of them, or a LARD .csv file");
  }
  if (labels.empty()) throw ConfigError("--labels " + path + ": labels no image");
  std::set<std::string> seen;
  for (const auto& l : labels)
    if (!seen.insert(l.image).second) throw ConfigError(l.entry + ": image '" + l.image + "' is labelled twice");
  return labels;
}

}  // namespace hybridnav::app
