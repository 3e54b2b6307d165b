// `hybridnav export`: tracks as KML / GeoJSON, rendered sequences as COCO
// keypoints / LARD metadata.
#include "hybridnav/app/export_command.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "hybridnav/app/arguments.hpp"
#include "hybridnav/app/camera_loader.hpp"
#include "hybridnav/app/config.hpp"
#include "hybridnav/app/results.hpp"
#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/geometry/rotation.hpp"
#include "hybridnav/geometry/video_measurement.hpp"
#include "hybridnav/vision/evaluation.hpp"

namespace hybridnav::app {
namespace {

namespace fs = std::filesystem;
namespace earth = fusion::earth;
using geometry::kDegToRad;
using geometry::kRadToDeg;

std::string exportHelp() {
  return "usage: hybridnav export --from DIR --format kml|geojson|coco|lard --out F [--aerodrome F] [--every N]\n"
         "Writes a result folder in a format other tools read.\n"
         "From a run or montecarlo folder (truth.csv, nav.csv, config_used.yaml; montecarlo: its first run):\n"
         "  kml      KML 2.2 for Google Earth: the aerodrome's runways, the truth and navigation tracks, and\n"
         "           a point per navigation sample with its error (t_s, error_m, horizontal_error_m,\n"
         "           vertical_error_m, sigma_horizontal_m, sigma_vertical_m); altitudes above mean sea level\n"
         "           (ellipsoidal height minus the aerodrome asset's geoid undulation)\n"
         "  geojson  the same as an RFC 7946 FeatureCollection: [lon, lat, ellipsoidal height]\n"
         "From a render folder (frames.csv, groundtruth.csv, camera_used.yaml):\n"
         "  coco     COCO keypoint annotations: category \"runway\", keypoints near_left, near_right, far_left,\n"
         "           far_right as pixel indices (the centre of the top-left pixel is (0, 0)); visibility 2 seen,\n"
         "           1 inside the image but hidden by a building, 0 not labelled (behind the camera or outside\n"
         "           the image); bbox, area and segmentation: the runway clipped to the image, pixel-corner\n"
         "           coordinates (x = u + 0.5); one annotation per frame with a labelled corner\n"
         "  lard     the LARD dataset's metadata CSV (';'-separated, its 29 columns): the frames that show the\n"
         "           whole runway, corners A-D in image reading order, x = u + 0.5\n"
         "  --from DIR       the result folder\n"
         "  --out F          the file to write (written as F.partial, renamed when complete); image paths in\n"
         "                   coco and lard are relative to its folder\n"
         "  --aerodrome F    aerodrome asset for kml, geojson and lard (default: config_used.yaml's aerodrome,\n"
         "                   looked up beside the shipped scenarios, then in DIR)\n"
         "  --every N        kml, geojson: keep one track sample in N (default 1)\n";
}

struct Options {
  std::string from, format, out, aerodrome;
  long every = 1;
  bool help = false;
};

/// A CSV file with one header line, read whole; cells by column name, and
/// every error names the file, the line and the column.
class CsvTable {
 public:
  CsvTable(const std::string& path, const std::vector<std::string>& required) : path_(path) {
    std::ifstream in(path);
    if (!in) throw ConfigError(path + ": cannot open the file");
    std::string line;
    if (!std::getline(in, line)) throw ConfigError(path + ":1: empty file (expected a header line)");
    const auto names = split(line);
    for (std::size_t i = 0; i < names.size(); ++i) columns_[names[i]] = i;
    for (const auto& c : required)
      if (!columns_.count(c)) throw ConfigError(path + ":1: no column " + c + " (not a hybridnav result file?)");
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty()) continue;
      rows_.push_back(split(line));
      if (rows_.back().size() < names.size())
        fail(rows_.size() - 1, "", "truncated row (" + std::to_string(rows_.back().size()) + " fields, expected " +
                                       std::to_string(names.size()) + ")");
    }
  }
  std::size_t rows() const { return rows_.size(); }
  const std::string& text(std::size_t row, const std::string& column) const {
    return rows_[row][columns_.at(column)];
  }
  /// A number; "nan" reads as NaN (nav.csv without a filter).
  double number(std::size_t row, const std::string& column) const {
    const std::string& t = text(row, column);
    if (t == "nan" || t == "-nan") return std::nan("");
    if (const auto v = parseNumber(t)) return *v;
    fail(row, column, "'" + t + "' is not a number");
  }
  [[noreturn]] void fail(std::size_t row, const std::string& column, const std::string& what) const {
    throw ConfigError(path_ + ":" + std::to_string(row + 2) + ": " + (column.empty() ? "" : column + ": ") + what);
  }

 private:
  static std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream in(line);
    for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
    if (!line.empty() && line.back() == ',') out.emplace_back();
    return out;
  }
  std::string path_;
  std::map<std::string, std::size_t> columns_;
  std::vector<std::vector<std::string>> rows_;
};

/// Checks that `dir` is a hybridnav result folder with the files `format` needs.
void requireFiles(const std::string& dir, const std::vector<std::string>& files, const std::string& format,
                  const std::string& kind) {
  if (!fs::is_directory(dir)) throw ConfigError("--from " + dir + ": not a folder");
  const bool marked = fs::exists(fs::path(dir) / "hybridnav.json");
  for (const auto& f : files)
    if (!fs::exists(fs::path(dir) / f))
      throw ConfigError(marked ? (fs::path(dir) / f).string() + ": not found (" + format +
                                     " needs the --out folder of " + kind + ")"
                               : dir + ": not a hybridnav result folder (no hybridnav.json, no " + f + "; " +
                                     format + " needs the --out folder of " + kind + ")");
}

std::string jsonNumberOrNull(double v, int decimals) {
  if (!std::isfinite(v)) return "null";
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

/// Writes `text` to `path` through `path`.partial and a rename, so a failed
/// export leaves no half-written file and an earlier file stays until then.
void writeAtomically(const std::string& path, const std::string& text) {
  if (fs::is_directory(path)) throw ConfigError("--out " + path + ": is a folder (expected a file name)");
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::binary);
    if (!out) throw ConfigError("--out " + path + ": cannot write (" + std::strerror(errno) + ")");
    out << text;
    out.close();
    if (!out) {
      fs::remove(partial);
      throw ConfigError("--out " + path + ": write failed (" + std::strerror(errno) + ")");
    }
  }
  std::error_code ec;
  fs::rename(partial, path, ec);
  if (ec) {
    fs::remove(partial);
    throw ConfigError("--out " + path + ": cannot write (" + ec.message() + ")");
  }
}

/// config_used.yaml of a result folder: its flat "key: value" map.
YAML::Node folderConfig(const std::string& dir) {
  return loadYamlFile((fs::path(dir) / "config_used.yaml").string(), "configuration");
}

std::string configText(const YAML::Node& config, const std::string& dir, const std::string& key) {
  if (!config[key]) throw ConfigError((fs::path(dir) / "config_used.yaml").string() + ": no key " + key);
  return config[key].as<std::string>();
}

/// The aerodrome asset of a result folder: --aerodrome, else config_used.yaml's
/// `aerodrome` (a path relative to the scenario it came from, which the
/// folder does not record: tried beside the shipped scenarios, then in DIR).
geometry::Aerodrome folderAerodrome(const std::string& dir, const YAML::Node& config, const std::string& override) {
  if (!override.empty()) return loadAerodrome(override);
  const std::string named = configText(config, dir, "aerodrome");
  std::vector<fs::path> tried = {fs::path(named)};
  if (fs::path(named).is_relative())
    tried = {fs::path(assetsDir()) / "scenarios" / named, fs::path(dir) / named};
  std::string list;
  for (const auto& p : tried) {
    if (fs::exists(p)) return loadAerodrome(p.lexically_normal().string());
    list += (list.empty() ? "" : ", ") + p.lexically_normal().string();
  }
  throw ConfigError((fs::path(dir) / "config_used.yaml").string() + ": aerodrome '" + named + "' not found (tried " +
                    list + "); pass --aerodrome F");
}

const geometry::Runway& landingRunway(const geometry::Aerodrome& aerodrome, const std::string& name,
                                      const std::string& dir) {
  for (const auto& r : aerodrome.runways)
    if (r.name == name) return r;
  throw ConfigError((fs::path(dir) / "config_used.yaml").string() + ": trajectory.runway '" + name +
                    "' is not a runway of aerodrome " + aerodrome.icao);
}

earth::Geodetic thresholdOf(const geometry::Runway& r) { return {r.threshold_lat_rad, r.threshold_lon_rad, r.threshold_h_m}; }
earth::Geodetic endOf(const geometry::Runway& r) { return {r.end_lat_rad, r.end_lon_rad, r.end_h_m}; }

/// A runway strip as its four corners, counterclockwise seen from above
/// (near left, near right, far right, far left as seen on approach).
std::array<earth::Geodetic, 4> runwayOutline(const geometry::Runway& r) {
  const earth::Geodetic t = thresholdOf(r), e = endOf(r);
  const Eigen::Vector3d along = earth::nedOffset(t, e);
  const Eigen::Vector2d d = along.head<2>().normalized();
  const Eigen::Vector3d right(-d.y(), d.x(), 0.0);
  const double half = 0.5 * r.width_m;
  return {earth::addNedOffset(t, -half * right), earth::addNedOffset(t, half * right),
          earth::addNedOffset(t, along + half * right), earth::addNedOffset(t, along - half * right)};
}

/// One runway per strip (an asset lists each landing direction).
std::vector<const geometry::Runway*> runwayStrips(const geometry::Aerodrome& aerodrome) {
  std::vector<const geometry::Runway*> strips;
  for (const auto& r : aerodrome.runways) {
    bool seen = false;
    for (const auto* s : strips)
      seen = seen || (std::abs(s->end_lat_rad - r.threshold_lat_rad) < 1e-9 &&
                      std::abs(s->end_lon_rad - r.threshold_lon_rad) < 1e-9);
    if (!seen) strips.push_back(&r);
  }
  return strips;
}

std::string stripName(const geometry::Aerodrome& aerodrome, const geometry::Runway& r) {
  for (const auto& other : aerodrome.runways)
    if (std::abs(other.threshold_lat_rad - r.end_lat_rad) < 1e-9 &&
        std::abs(other.threshold_lon_rad - r.end_lon_rad) < 1e-9)
      return r.name + "/" + other.name;
  return r.name;
}

// ---------------------------------------------------------------- tracks

struct TrackPoint {
  double t_s = 0.0;
  earth::Geodetic truth, nav;
  Eigen::Vector3d error_n_m = Eigen::Vector3d::Zero();  ///< nav minus truth, NED
  double sigma_horizontal_m = std::nan(""), sigma_vertical_m = std::nan("");
};

struct Tracks {
  std::string scenario;
  geometry::Aerodrome aerodrome;
  std::vector<TrackPoint> points;
};

Tracks loadTracks(const Options& o) {
  const std::string& dir = o.from;
  requireFiles(dir, {"truth.csv", "nav.csv", "config_used.yaml"}, o.format, "run or montecarlo");
  const std::vector<std::string> columns = {"t_s", "lat_deg", "lon_deg", "h_m"};
  const CsvTable truth((fs::path(dir) / "truth.csv").string(), columns);
  std::vector<std::string> nav_columns = columns;
  for (const char* c : {"sigma_n_m", "sigma_e_m", "sigma_h_m"}) nav_columns.emplace_back(c);
  const CsvTable nav((fs::path(dir) / "nav.csv").string(), nav_columns);
  if (truth.rows() != nav.rows())
    throw ConfigError((fs::path(dir) / "nav.csv").string() + ": " + std::to_string(nav.rows()) +
                      " rows, truth.csv has " + std::to_string(truth.rows()));
  const YAML::Node config = folderConfig(dir);
  Tracks tracks;
  tracks.scenario = config["name"] ? config["name"].as<std::string>() : fs::path(dir).filename().string();
  tracks.aerodrome = folderAerodrome(dir, config, o.aerodrome);
  auto geodetic = [](const CsvTable& csv, std::size_t i) {
    return earth::Geodetic{csv.number(i, "lat_deg") * kDegToRad, csv.number(i, "lon_deg") * kDegToRad,
                           csv.number(i, "h_m")};
  };
  for (std::size_t i = 0; i < truth.rows(); i += static_cast<std::size_t>(o.every)) {
    TrackPoint p;
    p.t_s = truth.number(i, "t_s");
    if (std::abs(nav.number(i, "t_s") - p.t_s) > 1e-6)
      nav.fail(i, "t_s", "differs from truth.csv's (" + truth.text(i, "t_s") + ")");
    p.truth = geodetic(truth, i);
    p.nav = geodetic(nav, i);
    p.error_n_m = earth::nedOffset(p.truth, p.nav);
    p.sigma_horizontal_m = std::hypot(nav.number(i, "sigma_n_m"), nav.number(i, "sigma_e_m"));
    p.sigma_vertical_m = nav.number(i, "sigma_h_m");
    tracks.points.push_back(p);
  }
  if (tracks.points.empty()) throw ConfigError((fs::path(dir) / "truth.csv").string() + ": no sample");
  return tracks;
}

/// Per-point attributes, in the order they are written.
std::vector<std::pair<std::string, double>> pointAttributes(const TrackPoint& p) {
  return {{"t_s", p.t_s},
          {"error_m", p.error_n_m.norm()},
          {"horizontal_error_m", p.error_n_m.head<2>().norm()},
          {"vertical_error_m", -p.error_n_m.z()},
          {"sigma_horizontal_m", p.sigma_horizontal_m},
          {"sigma_vertical_m", p.sigma_vertical_m}};
}

std::string kmlCoordinate(const earth::Geodetic& g, double geoid_undulation_m) {
  char text[96];
  std::snprintf(text, sizeof text, "%.8f,%.8f,%.3f", g.lon_rad * kRadToDeg, g.lat_rad * kRadToDeg,
                g.h_m - geoid_undulation_m);
  return text;
}

std::string kml(const Tracks& tracks) {
  const double n_m = tracks.aerodrome.geoid_undulation_m;
  std::ostringstream k;
  k << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n"
    << "<name>hybridnav " << xmlEscape(tracks.scenario) << "</name>\n"
    << "<Style id=\"truth\"><LineStyle><color>ff00ff00</color><width>2</width></LineStyle></Style>\n"
    << "<Style id=\"navigation\"><LineStyle><color>ff0000ff</color><width>2</width></LineStyle></Style>\n"
    << "<Style id=\"point\"><IconStyle><scale>0.3</scale><Icon><href>"
       "http://maps.google.com/mapfiles/kml/shapes/shaded_dot.png</href></Icon></IconStyle>"
       "<LabelStyle><scale>0</scale></LabelStyle></Style>\n"
    << "<Style id=\"runway\"><LineStyle><color>ffffffff</color><width>1</width></LineStyle>"
       "<PolyStyle><color>c0404040</color></PolyStyle></Style>\n"
    << "<Schema name=\"navigation_point\" id=\"navigation_point\">\n";
  for (const auto& [name, value] : pointAttributes(tracks.points.front()))
    k << "  <SimpleField type=\"double\" name=\"" << name << "\"/>\n";
  k << "</Schema>\n<Folder><name>runways</name>\n";
  for (const auto* r : runwayStrips(tracks.aerodrome)) {
    k << "<Placemark><name>" << xmlEscape(tracks.aerodrome.icao + " " + stripName(tracks.aerodrome, *r))
      << "</name><styleUrl>#runway</styleUrl><Polygon><tessellate>1</tessellate><altitudeMode>clampToGround"
         "</altitudeMode><outerBoundaryIs><LinearRing><coordinates>";
    const auto outline = runwayOutline(*r);
    for (std::size_t i = 0; i <= outline.size(); ++i) k << (i ? " " : "") << kmlCoordinate(outline[i % 4], 0.0);
    k << "</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>\n";
  }
  k << "</Folder>\n<Folder><name>tracks</name>\n";
  for (const bool is_nav : {false, true}) {
    k << "<Placemark><name>" << (is_nav ? "navigation" : "truth") << "</name><styleUrl>#"
      << (is_nav ? "navigation" : "truth") << "</styleUrl><LineString><altitudeMode>absolute</altitudeMode>"
      << "<coordinates>\n";
    for (const auto& p : tracks.points) k << kmlCoordinate(is_nav ? p.nav : p.truth, n_m) << "\n";
    k << "</coordinates></LineString></Placemark>\n";
  }
  k << "</Folder>\n<Folder><name>navigation points</name>\n";
  for (const auto& p : tracks.points) {
    char description[160];
    std::snprintf(description, sizeof description, "t = %.2f s, error %.2f m (horizontal %.2f m, vertical %.2f m)",
                  p.t_s, p.error_n_m.norm(), p.error_n_m.head<2>().norm(), -p.error_n_m.z());
    k << "<Placemark><description>" << description << "</description><styleUrl>#point</styleUrl>"
      << "<ExtendedData><SchemaData schemaUrl=\"#navigation_point\">";
    for (const auto& [name, value] : pointAttributes(p))
      if (std::isfinite(value)) k << "<SimpleData name=\"" << name << "\">" << jsonNumberOrNull(value, 4) << "</SimpleData>";
    k << "</SchemaData></ExtendedData><Point><altitudeMode>absolute</altitudeMode><coordinates>"
      << kmlCoordinate(p.nav, n_m) << "</coordinates></Point></Placemark>\n";
  }
  k << "</Folder>\n</Document>\n</kml>\n";
  return k.str();
}

/// RFC 7946 position: [longitude, latitude, ellipsoidal height] (section 3.1.1).
std::string geoJsonPosition(const earth::Geodetic& g) {
  char text[96];
  std::snprintf(text, sizeof text, "[%.8f, %.8f, %.3f]", g.lon_rad * kRadToDeg, g.lat_rad * kRadToDeg, g.h_m);
  return text;
}

std::string geoJson(const Tracks& tracks) {
  std::ostringstream j;
  j << "{\"type\": \"FeatureCollection\",\n \"features\": [\n";
  bool first = true;
  auto feature = [&](const std::string& geometry, const std::string& properties) {
    j << (first ? "" : ",\n") << "  {\"type\": \"Feature\", \"geometry\": " << geometry
      << ", \"properties\": {" << properties << "}}";
    first = false;
  };
  for (const auto* r : runwayStrips(tracks.aerodrome)) {
    const auto outline = runwayOutline(*r);
    std::string ring;
    for (std::size_t i = 0; i <= outline.size(); ++i) ring += (i ? ", " : "") + geoJsonPosition(outline[i % 4]);
    feature("{\"type\": \"Polygon\", \"coordinates\": [[" + ring + "]]}",
            "\"kind\": \"runway\", \"name\": \"" + jsonEscape(tracks.aerodrome.icao + " " +
                                                              stripName(tracks.aerodrome, *r)) + "\"");
  }
  for (const bool is_nav : {false, true}) {
    std::string line;
    for (const auto& p : tracks.points) line += (line.empty() ? "" : ", ") + geoJsonPosition(is_nav ? p.nav : p.truth);
    feature("{\"type\": \"LineString\", \"coordinates\": [" + line + "]}",
            std::string("\"kind\": \"") + (is_nav ? "navigation" : "truth") + "\", \"scenario\": \"" +
                jsonEscape(tracks.scenario) + "\"");
  }
  for (const auto& p : tracks.points) {
    std::string properties = "\"kind\": \"navigation_point\"";
    for (const auto& [name, value] : pointAttributes(p))
      properties += ", \"" + name + "\": " + jsonNumberOrNull(value, 4);
    feature("{\"type\": \"Point\", \"coordinates\": " + geoJsonPosition(p.nav) + "}", properties);
  }
  j << "\n ]\n}\n";
  return j.str();
}

// ---------------------------------------------------------------- rendered sequences

struct RenderedSequence {
  vision::Sequence sequence;
  geometry::CameraIntrinsics intrinsics;
  std::vector<Eigen::Vector3d> camera_l;  ///< camera position, local NED at the landing threshold, per frame
  YAML::Node config;
};

RenderedSequence loadRendered(const Options& o) {
  requireFiles(o.from, {"frames.csv", "groundtruth.csv", "camera_used.yaml", "config_used.yaml"}, o.format,
               "render");
  RenderedSequence r;
  try {
    r.sequence = vision::loadSequence(o.from);
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
  r.intrinsics = loadCamera((fs::path(o.from) / "camera_used.yaml").string()).intrinsics;
  const CsvTable frames((fs::path(o.from) / "frames.csv").string(), {"frame", "x_l_m", "y_l_m", "z_l_m"});
  for (std::size_t i = 0; i < frames.rows(); ++i)
    r.camera_l.emplace_back(frames.number(i, "x_l_m"), frames.number(i, "y_l_m"), frames.number(i, "z_l_m"));
  r.config = folderConfig(o.from);
  return r;
}

/// An image path relative to the folder of the file written.
std::string imageReference(const std::string& image_path, const std::string& out) {
  const fs::path base = fs::absolute(out).parent_path();
  return fs::absolute(image_path).lexically_normal().lexically_relative(base).generic_string();
}

bool insideImage(const Eigen::Vector2d& uv, const geometry::CameraIntrinsics& k) {
  // Pixel-centre convention: the image spans [-0.5, size - 0.5).
  return uv.allFinite() && uv.x() >= -0.5 && uv.y() >= -0.5 && uv.x() < k.width - 0.5 && uv.y() < k.height - 0.5;
}

/// The convex polygon `points` clipped to the rectangle [0, w] x [0, h]
/// (Sutherland and Hodgman, Comm. ACM 17(1), 1974).
std::vector<Eigen::Vector2d> clipToImage(std::vector<Eigen::Vector2d> points, double w, double h) {
  struct HalfPlane {
    int axis;
    double sign, bound;  ///< keeps sign * (p[axis] - bound) >= 0
  };
  for (const HalfPlane& e : {HalfPlane{0, 1.0, 0.0}, HalfPlane{0, -1.0, w}, HalfPlane{1, 1.0, 0.0}, HalfPlane{1, -1.0, h}}) {
    auto inside = [&](const Eigen::Vector2d& p) { return e.sign * (p[e.axis] - e.bound) >= 0.0; };
    std::vector<Eigen::Vector2d> kept;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d& a = points[i];
      const Eigen::Vector2d& b = points[(i + 1) % points.size()];
      if (inside(a)) kept.push_back(a);
      if (inside(a) != inside(b)) kept.push_back(a + (e.bound - a[e.axis]) / (b[e.axis] - a[e.axis]) * (b - a));
    }
    points = std::move(kept);
    if (points.empty()) break;
  }
  return points;
}

double polygonArea(const std::vector<Eigen::Vector2d>& p) {
  double twice = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& a = p[i];
    const auto& b = p[(i + 1) % p.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * std::abs(twice);
}

std::string coco(const RenderedSequence& r, const std::string& out) {
  const auto& k = r.intrinsics;
  std::ostringstream images, annotations;
  long annotation_id = 0;
  for (const auto& f : r.sequence.frames) {
    images << (images.tellp() > 0 ? ",\n" : "") << "  {\"id\": " << f.frame << ", \"file_name\": \""
           << jsonEscape(imageReference(f.image_path, out)) << "\", \"width\": " << k.width
           << ", \"height\": " << k.height << ", \"frame\": " << f.frame << ", \"t_s\": " << jsonNumber(f.t_s, 9)
           << "}";
    // Keypoints as pixel indices, the COCO convention as detectron2 documents
    // it (its datasets tutorial: integers in [0, W-1], to which it adds 0.5).
    std::string keypoints;
    int labelled = 0;
    std::vector<Eigen::Vector2d> labelled_corners;
    for (const auto& t : f.truth) {
      const int visibility = t.visible ? 2 : (insideImage(t.uv, k) ? 1 : 0);
      const Eigen::Vector2d uv = visibility > 0 ? t.uv : Eigen::Vector2d::Zero();
      keypoints += (keypoints.empty() ? "" : ", ") + jsonNumberOrNull(uv.x(), 3) + ", " + jsonNumberOrNull(uv.y(), 3) +
                   ", " + std::to_string(visibility);
      if (visibility > 0) ++labelled, labelled_corners.push_back(uv + Eigen::Vector2d::Constant(0.5));
    }
    if (labelled == 0) continue;
    // The runway (near left, near right, far right, far left) clipped to the
    // image, in pixel-corner coordinates, when all four corners are in front.
    std::vector<Eigen::Vector2d> outline;
    bool in_front = true;
    for (const int c : {0, 1, 3, 2}) {
      in_front = in_front && f.truth[static_cast<std::size_t>(c)].uv.allFinite();
      outline.push_back(f.truth[static_cast<std::size_t>(c)].uv + Eigen::Vector2d::Constant(0.5));
    }
    const std::vector<Eigen::Vector2d> clipped =
        in_front ? clipToImage(outline, k.width, k.height) : labelled_corners;
    Eigen::Vector2d lo = clipped.front(), hi = clipped.front();
    for (const auto& p : clipped) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    std::string segmentation;
    for (const auto& p : clipped)
      segmentation += (segmentation.empty() ? "" : ", ") + jsonNumberOrNull(p.x(), 3) + ", " + jsonNumberOrNull(p.y(), 3);
    const double area = in_front ? polygonArea(clipped) : (hi - lo).prod();
    annotations << (annotations.tellp() > 0 ? ",\n" : "") << "  {\"id\": " << ++annotation_id
                << ", \"image_id\": " << f.frame << ", \"category_id\": 1, \"iscrowd\": 0, \"num_keypoints\": "
                << labelled << ", \"keypoints\": [" << keypoints << "], \"bbox\": [" << jsonNumberOrNull(lo.x(), 3)
                << ", " << jsonNumberOrNull(lo.y(), 3) << ", " << jsonNumberOrNull(hi.x() - lo.x(), 3) << ", "
                << jsonNumberOrNull(hi.y() - lo.y(), 3) << "], \"area\": " << jsonNumberOrNull(area, 3)
                << ", \"segmentation\": [" << (in_front ? "[" + segmentation + "]" : "") << "]}";
  }
  std::ostringstream j;
  j << "{\"info\": {\"description\": \"hybridnav render folder " << jsonEscape(r.sequence.dir)
    << "\", \"contributor\": \"hybridnav\", \"version\": \"1.0\"},\n"
    << " \"licenses\": [],\n"
    << " \"categories\": [{\"id\": 1, \"name\": \"runway\", \"supercategory\": \"runway\", \"keypoints\": "
       "[\"near_left\", \"near_right\", \"far_left\", \"far_right\"], \"skeleton\": [[1, 2], [2, 4], [4, 3], "
       "[3, 1]]}],\n"
    << " \"images\": [\n" << images.str() << "\n ],\n \"annotations\": [\n" << annotations.str() << "\n ]\n}\n";
  return j.str();
}

/// The LARD metadata columns, in the order of `Labels.default_cols` in the
/// LARD generator (github.com/deel-ai/LARD, src/labeling/labels.py; described
/// in data/infos.md, which omits watermark_height), ';'-separated.
const std::vector<std::string>& lardColumns() {
  static const std::vector<std::string> columns = {
      "image", "height", "width", "type", "original_dataset", "scenario", "airport", "runway", "time_to_landing",
      "weather", "night", "time", "slant_distance", "along_track_distance", "height_above_runway",
      "lateral_path_angle", "vertical_path_angle", "yaw", "pitch", "roll", "watermark_height", "x_A", "y_A", "x_B",
      "y_B", "x_C", "y_C", "x_D", "y_D"};
  return columns;
}

std::string lard(const RenderedSequence& r, const std::string& out, const Options& o) {
  const auto& k = r.intrinsics;
  const geometry::Aerodrome aerodrome = folderAerodrome(o.from, r.config, o.aerodrome);
  const std::string runway_name = configText(r.config, o.from, "trajectory.runway");
  const geometry::Runway& runway = landingRunway(aerodrome, runway_name, o.from);
  const Eigen::Vector2d d = earth::nedOffset(thresholdOf(runway), endOf(runway)).head<2>().normalized();
  const std::string visibility = r.config["render.visibility"] ? r.config["render.visibility"].as<std::string>() : "";
  // LARD keeps the images that show the whole runway (labels_utils.py, is_runway_image_valid).
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < r.sequence.frames.size(); ++i) {
    bool whole = true;
    for (const auto& t : r.sequence.frames[i].truth) whole = whole && insideImage(t.uv, k);
    if (whole) kept.push_back(i);
  }
  std::ostringstream csv;
  for (std::size_t c = 0; c < lardColumns().size(); ++c) csv << (c ? ";" : "") << lardColumns()[c];
  csv << "\n";
  const std::string scenario = aerodrome.icao + "_" + runway_name + "_" + std::to_string(r.sequence.frames.size());
  for (const std::size_t i : kept) {
    const auto& f = r.sequence.frames[i];
    const Eigen::Vector3d& p = r.camera_l[i];
    // The LARD geometry (src/ges/ges_camera.py, GESCamera.compute): the
    // reference point is the landing threshold's centre; along-track positive
    // before it, cross-track positive right of the centreline seen from the
    // aircraft, the lateral and vertical path angles from points 3050 m and
    // 305 m down the runway.
    const double along_m = -d.dot(p.head<2>());
    const double cross_m = -d.y() * p.x() + d.x() * p.y();
    const double height_m = -p.z();
    const double lateral_deg = std::atan2(cross_m, along_m + 3050.0) * kRadToDeg;
    const double vertical_deg = std::atan2(height_m, along_m + 305.0) * kRadToDeg;
    // Corners A to D in reading order (Labels.reorder_corners: by x + y * width),
    // in LARD's pixel-corner coordinates (GESCamera: principal point at width / 2).
    std::array<Eigen::Vector2d, 4> corners;
    for (std::size_t c = 0; c < 4; ++c) corners[c] = f.truth[c].uv + Eigen::Vector2d::Constant(0.5);
    std::sort(corners.begin(), corners.end(), [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return a.x() + a.y() * k.width < b.x() + b.y() * k.width;
    });
    char numbers[256];
    std::snprintf(numbers, sizeof numbers, "%.2f;%.2f;%.2f;%.4f;%.4f", p.norm(), along_m, height_m, lateral_deg,
                  vertical_deg);
    csv << imageReference(f.image_path, out) << ";" << k.height << ";" << k.width << ";hybridnav;"
        << fs::path(r.sequence.dir).lexically_normal().filename().string() << ";" << scenario << ";" << aerodrome.icao
        << ";" << runway_name << ";;" << (visibility.empty() || visibility == "clear" ? "" : "fog") << ";;;" << numbers
        << ";;;;0";
    for (const auto& c : corners) csv << ";" << jsonNumberOrNull(c.x(), 3) << ";" << jsonNumberOrNull(c.y(), 3);
    csv << "\n";
  }
  if (kept.empty())
    throw ConfigError((fs::path(o.from) / "groundtruth.csv").string() +
                      ": no frame shows the whole runway (LARD keeps only those)");
  return csv.str();
}

}  // namespace

int exportCommand(const std::vector<std::string>& args) {
  Options o;
  Arguments a;
  a.text("--from", &o.from).text("--format", &o.format).text("--out", &o.out).text("--aerodrome", &o.aerodrome);
  a.integer("--every", 1, 1000000, &o.every);
  a.parse(args);
  if (a.help()) {
    std::cout << exportHelp();
    return 0;
  }
  if (o.from.empty()) throw ConfigError("export: --from DIR is required (see --help)");
  if (o.out.empty()) throw ConfigError("export: --out F is required (see --help)");
  std::string text;
  if (o.format == "kml") text = kml(loadTracks(o));
  else if (o.format == "geojson") text = geoJson(loadTracks(o));
  else if (o.format == "coco") text = coco(loadRendered(o), o.out);
  else if (o.format == "lard") text = lard(loadRendered(o), o.out, o);
  else throw ConfigError("--format '" + o.format + "': accepted kml, geojson, coco, lard");
  writeAtomically(o.out, text);
  return 0;
}

}  // namespace hybridnav::app
