#include "hybridnav/app/scenario_loader.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "hybridnav/app/camera_loader.hpp"
#include "hybridnav/app/domain_randomization.hpp"
#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/fusion/gnss_files.hpp"
#include "hybridnav/fusion/simulation.hpp"
#include "hybridnav/geometry/rotation.hpp"

#ifndef HYBRIDNAV_SOURCE_ASSETS
#define HYBRIDNAV_SOURCE_ASSETS "assets"
#endif

namespace hybridnav::app {
namespace fs = std::filesystem;
using geometry::kDegToRad;

namespace {

constexpr double kFoot_m = 0.3048;
/// Seeds go through doubles in places (JSON, YAML echo): at most 2^53.
constexpr std::int64_t kMaxSeed = 9007199254740992;

/// Rejects a rate that does not divide the IMU rate into whole IMU periods:
/// the run loop steps at the IMU period, so such a sensor would run at a rate
/// other than the one asked for (or drift off its own time grid).
void requireOnImuGrid(Config& c, const std::string& key, double rate_hz, double imu_rate_hz) {
  const double periods = imu_rate_hz / rate_hz;
  const double whole = std::round(periods);
  if (whole >= 1.0 && std::abs(periods - whole) <= 1e-9 * periods) return;
  std::ostringstream accepted;
  accepted.precision(10);
  accepted << "imu.rate_hz / N for a whole N (imu.rate_hz = " << imu_rate_hz << " Hz: for example "
           << imu_rate_hz / std::max(1.0, std::floor(periods)) << " or " << imu_rate_hz / (std::floor(periods) + 1.0)
           << " Hz)";
  std::ostringstream value;
  value.precision(10);
  value << rate_hz;
  c.fail(key, value.str(), accepted.str());
}

Eigen::Vector3d vec3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

std::vector<double> toVector(const Eigen::Vector3d& v, double scale) {
  return {v[0] * scale, v[1] * scale, v[2] * scale};
}

void loadTriad(Config& c, const std::string& prefix, fusion::TriadErrorSpec& t, bool gyro) {
  // Human units in the file: gyro deg/h, deg/sqrt(h); accel ug, ug/sqrt(Hz).
  const double bias_unit = gyro ? kDegToRad / 3600.0 : 1e-6 * fusion::earth::kStandardGravity_mps2;
  const double rw_unit = gyro ? kDegToRad / 60.0 : 1e-6 * fusion::earth::kStandardGravity_mps2;
  const std::string b = gyro ? "_degph" : "_ug";
  const double big = 1e9;
  t.bias_repeatability = c.number(prefix + ".bias_repeatability" + b, t.bias_repeatability / bias_unit, 0, big, "") * bias_unit;
  t.bias_instability = c.number(prefix + ".bias_instability" + b, t.bias_instability / bias_unit, 0, big, "") * bias_unit;
  t.correlation_time_s = c.number(prefix + ".correlation_time_s", t.correlation_time_s, 1e-3, 1e7, "s");
  t.scale_factor = c.number(prefix + ".scale_factor_ppm", t.scale_factor * 1e6, 0, 1e5, "ppm") * 1e-6;
  t.misalignment_rad = c.number(prefix + ".misalignment_urad", t.misalignment_rad * 1e6, 0, 1e5, "urad") * 1e-6;
  const std::string rw_key = gyro ? prefix + ".arw_deg_per_rth" : prefix + ".vrw_ug_per_rthz";
  t.random_walk = c.number(rw_key, t.random_walk / rw_unit, 0, big, "") * rw_unit;
}

std::string absolutePath(const std::string& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  return ec ? path : absolute.lexically_normal().string();
}

/// Whether `path` names a regular file; false, not an exception, for a name
/// the system refuses (too long, not a directory on the way).
bool isFile(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}
bool isDirectory(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec);
}

std::string resolve(const std::string& reference, const std::string& relative_to_file) {
  fs::path p(reference);
  if (p.is_absolute()) return p.string();
  const fs::path beside = fs::path(relative_to_file).parent_path() / p;
  std::error_code ec;
  if (fs::exists(beside, ec)) return beside.string();
  return (fs::path(assetsDir()) / p).string();
}

/// render.domain_randomization: with a seed, every randomized key the
/// scenario and --set leave out takes its drawn value, and is then read and
/// checked as if given.
void drawRenderWorld(Config& c, RenderConditionsSpec& r) {
  r.domain_randomization = static_cast<std::uint64_t>(c.integer("render.domain_randomization", 0, 0, kMaxSeed));
  r.randomization.clear();
  if (r.domain_randomization == 0) return;
  r.randomization = drawWorld(r.domain_randomization);
  for (DrawnValue& drawn : r.randomization) {
    drawn.used = !c.has(drawn.key);
    if (drawn.used) c.set(drawn.key + "=" + drawn.value);
  }
}

/// render.*: image conditions of the rendered video (video.* is the filter's).
/// RVR by name (ICAO approach categories) or in metres.
void loadRenderConditions(Config& c, std::uint64_t sim_seed, RenderConditionsSpec& r) {
  drawRenderWorld(c, r);
  const std::string visibility = c.text("render.visibility", "clear");
  const std::map<std::string, double> named = {
      {"clear", std::numeric_limits<double>::infinity()}, {"cat1", 550.0}, {"cat2", 300.0}, {"cat3", 175.0}};
  if (const auto it = named.find(visibility); it != named.end()) {
    r.visibility_m = it->second;
  } else {
    char* end = nullptr;
    r.visibility_m = std::strtod(visibility.c_str(), &end);
    if (end == visibility.c_str() || *end != '\0' || !(r.visibility_m >= 10.0 && r.visibility_m <= 1e6))
      c.fail("render.visibility", "'" + visibility + "'",
             "clear, cat1 (RVR 550 m), cat2 (300 m), cat3 (175 m) or a runway visual range in [10, 1e6] m");
  }
  auto triple = [&c](const std::string& key, std::array<double, 3>& value, double lo, double hi,
                     const std::string& accepted) {
    const std::vector<double> read = c.numbers(key, 3, {value[0], value[1], value[2]});
    for (std::size_t i = 0; i < 3; ++i) {
      if (!(read[i] >= lo && read[i] <= hi)) c.fail(key, std::to_string(read[i]), accepted);
      value[i] = read[i];
    }
  };
  triple("render.fog_color", r.fog_color, 0.0, 1.0, "linear RGB values in [0, 1]");
  triple("render.white_balance", r.white_balance, 0.5, 2.0, "[r, g, b] gains, each in [0.5, 2]");
  r.exposure_ev = c.number("render.exposure_ev", r.exposure_ev, -8.0, 8.0, "stops");
  r.blur_sigma_px = c.number("render.blur_sigma_px", r.blur_sigma_px, 0.0, 20.0, "px");
  r.noise_sigma_dn = c.number("render.noise_sigma_dn", r.noise_sigma_dn, 0.0, 100.0, "DN (8-bit)");
  r.noise_seed = static_cast<std::uint64_t>(c.integer("render.noise_seed", static_cast<std::int64_t>(sim_seed), 0, kMaxSeed));
  r.noise_seed_follows_run = r.noise_seed == sim_seed;
  r.multisamples = static_cast<int>(c.integer("render.msaa", r.multisamples, 0, 16));
  r.ground_cover = c.choice("render.ground_cover", r.ground_cover, {"green", "dry", "soil", "snow", "wet"});
  r.shoulder_m = c.number("render.shoulder_m", r.shoulder_m, 0.0, 60.0, "m");
  r.blast_pad_m = c.number("render.blast_pad_m", r.blast_pad_m, 0.0, 400.0, "m");
  r.vignetting = c.number("render.vignetting", r.vignetting, 0.0, 0.95, "(light lost in the image corners)");
  r.jpeg_quality = static_cast<int>(c.integer("render.jpeg_quality", r.jpeg_quality, 0, 100));
  r.occluder = c.choice("render.occluder", r.occluder, {"none", "glare_shield", "frame"});
}

/// wss.*: the wheel speed sensors (thesis 3.5.2, 6.2.1.3, appendix B).
void loadWheelSpeed(Config& c, fusion::WheelSpeedSpec& w) {
  w.errors = c.onOff("wss.errors", true);
  w.count = static_cast<int>(c.integer("wss.count", w.count, 1, 16));
  w.rate_hz = c.number("wss.rate_hz", w.rate_hz, 0.1, 1000.0, "Hz");
  w.radius_m = c.number("wss.radius_m", w.radius_m, 0.05, 5.0, "m");
  w.radius_bias_sigma = c.number("wss.radius_bias_sigma_pct", w.radius_bias_sigma * 100.0, 0.0, 10.0, "%") / 100.0;
  w.scale_factor_sigma = c.number("wss.scale_factor_sigma_pct", w.scale_factor_sigma * 100.0, 0.0, 10.0, "%") / 100.0;
  w.radius_variation_per_mps =
      c.number("wss.radius_growth_ppm_per_mps", w.radius_variation_per_mps * 1e6, -5000.0, 5000.0, "ppm per m/s") * 1e-6;
  w.noise_sigma_mps = c.number("wss.noise_sigma_mps", w.noise_sigma_mps, 0.0, 10.0, "m/s");
  w.dead_zone_mps = c.number("wss.dead_zone_mps", w.dead_zone_mps, 0.0, 100.0, "m/s");
  const std::size_t arms = c.sequenceSize("wss.lever_arms_m");
  if (arms != 0 && static_cast<int>(arms) != w.count)
    c.fail("wss.lever_arms_m", std::to_string(arms) + " entries", "one [x, y, z] (body frame, m) per sensor, or none");
  for (std::size_t i = 0; i < arms; ++i)
    w.lever_arms_b.push_back(vec3(c.numbers("wss.lever_arms_m." + std::to_string(i), 3, {0.0, 0.0, 0.0})));
}

/// One line's one axis of a corner error model file (`near.u.sigma_px`, ...).
void loadCornerErrorAxis(Config& c, const std::string& prefix, std::size_t bins, fusion::CornerErrorAxis& axis) {
  for (const auto& [name, values] : {std::pair{"sigma_px", &axis.sigma_px}, std::pair{"reported_px", &axis.reported_px},
                                     std::pair{"pair_correlation", &axis.pair_correlation}}) {
    const std::string key = prefix + "." + name;
    if (c.sequenceSize(key) != bins)
      c.fail(key, std::to_string(c.sequenceSize(key)) + " values",
             std::to_string(bins) + " (one per range bin: one more than range_edges_m)");
    *values = c.numbers(key, bins, {});
  }
  // The systematic part is optional (models fitted before it have none).
  if (const std::size_t n_mean = c.sequenceSize(prefix + ".mean_px"); n_mean != 0) {
    if (n_mean != bins)
      c.fail(prefix + ".mean_px", std::to_string(n_mean) + " values",
             std::to_string(bins) + " (one per range bin: one more than range_edges_m), or none");
    axis.mean_px = c.numbers(prefix + ".mean_px", bins, {});
  }
  const std::size_t n = c.sequenceSize(prefix + ".components");
  for (std::size_t j = 0; j < n; ++j) {
    const std::string key = prefix + ".components." + std::to_string(j);
    fusion::CornerErrorAxis::Component component;
    component.fraction = c.number(key + ".fraction", 0.0, 0.0, 1.0, "");
    component.tau_s = c.number(key + ".tau_s", 1.0, 1e-3, 1e6, "s");
    axis.components.push_back(component);
  }
}

}  // namespace

fusion::CornerErrorModel loadCornerErrorModel(const std::string& path) {
  if (!isFile(path)) throw ConfigError(path + ": corner error model file not found");
  Config c = Config::load(path);
  fusion::CornerErrorModel model;
  const std::size_t edges = c.sequenceSize("range_edges_m");
  model.range_edges_m = c.numbers("range_edges_m", edges, {});
  const char* const lines[2] = {"near", "far"};
  const char* const axes[2] = {"along", "across"};  // the corner's runway edge
  // The ground phase is optional: without it the roll-out uses the air's figures.
  const char* const phases[2] = {"air", c.has("ground") ? "ground" : "air"};
  for (std::size_t p = 0; p < 2; ++p)
    for (std::size_t l = 0; l < 2; ++l)
      for (std::size_t a = 0; a < 2; ++a)
        loadCornerErrorAxis(c, std::string(phases[p]) + "." + lines[l] + "." + axes[a], model.bins(),
                            model.phases[p][l][a]);
  c.rejectUnknownKeys();
  try {
    model.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(path + ": " + e.what());
  }
  return model;
}

namespace {

/// video.*: the video sensor the filter uses (thesis 4.1.8, 6.2.1.4); the
/// images' conditions are render.*.
void loadVideo(Config& c, const std::string& scenario_path, fusion::VideoSpec& v) {
  v.errors = c.onOff("video.errors", true);
  v.rate_hz = c.number("video.rate_hz", v.rate_hz, 0.1, 1000.0, "Hz");
  v.noise_px = c.number("video.noise_px", v.noise_px, 0.0, 100.0, "px");
  if (const std::string model = c.text("video.noise_model", "white"); model != "white") {
    const std::string model_path = resolve(model, scenario_path);
    if (!isFile(model_path))
      c.fail("video.noise_model", "'" + model_path + "'", "white, or a corner error model file (docs/formats.md)");
    c.echo("video.noise_model", absolutePath(model_path));
    v.corner_errors = loadCornerErrorModel(model_path);
    if (const auto seed = c.maybeInteger("video.noise_model_seed", 0, kMaxSeed))
      v.corner_errors_seed = static_cast<std::uint64_t>(*seed);
  }
  v.latency_s = c.number("video.latency_s", v.latency_s, 0.0, 5.0, "s");
  v.stamp_at_capture = c.choice("video.timestamp", "capture", {"capture", "arrival"}) == "capture";
  v.landmarks = *fusion::parseLandmarkSet(c.choice("video.landmarks", "corners", {"far", "corners", "all"}));
  v.model = c.choice("video.model", "pinhole", {"pinhole", "thesis"}) == "pinhole" ? fusion::VideoModelKind::Pinhole
                                                                                   : fusion::VideoModelKind::Thesis;
  const std::string jacobian = c.choice("video.thesis_jacobian", "d40", {"d40", "printed", "exact"});
  v.thesis_jacobian = jacobian == "exact"     ? fusion::ThesisJacobian::Exact
                      : jacobian == "printed" ? fusion::ThesisJacobian::Printed
                                              : fusion::ThesisJacobian::D40;
  v.simulate_with_thesis_model = c.choice("video.simulator", "exact", {"exact", "thesis"}) == "thesis";
  v.max_range_m = c.number("video.max_range_m", v.max_range_m, 10.0, 1e6, "m");
  v.edge_margin_px = c.number("video.edge_margin_px", v.edge_margin_px, 0.0, 1000.0, "px");
  v.landmark_sigma_m = c.number("video.landmark_sigma_m", v.landmark_sigma_m, 0.0, 1000.0, "m");
  v.boresight_sigma_rad = c.number("video.boresight_sigma_deg", 0.0, 0.0, 10.0, "deg") * kDegToRad;
  v.bias_sigma_px = c.maybeNumber("video.bias_sigma_px");
  if (v.bias_sigma_px && !(*v.bias_sigma_px >= 0.0 && *v.bias_sigma_px <= 100.0))
    c.fail("video.bias_sigma_px", std::to_string(*v.bias_sigma_px), "range [0, 100] px");
  v.bias_tau_s = c.number("video.bias_tau_s", v.bias_tau_s, 0.01, 1e6, "s");
  v.bias_fraction = c.number("video.bias_fraction", v.bias_fraction, 0.0, 0.95, "");
  if (const auto p = c.maybeNumber("video.gate_probability")) {
    fusion::GateConfig gate;
    gate.probability = *p;
    if (!(gate.probability >= 0.5 && gate.probability < 1.0))
      c.fail("video.gate_probability", std::to_string(*p), "range [0.5, 1)");
    v.gate = gate;
  }
  const std::string camera = resolve(c.text("video.camera", defaultCameraPath()), scenario_path);
  if (!isFile(camera)) c.fail("video.camera", "'" + camera + "'", "an existing camera asset file");
  c.echo("video.camera", absolutePath(camera));  // config_used.yaml replays from any folder
  v.camera = loadCamera(camera);
}

/// Reads the navigation file of gnss.ephemeris and checks that it gives the
/// mode's systems usable orbits at every start epoch a seed can draw,
/// [gnss.start, gnss.start + gnss.start_spread_s]; where the orbits end
/// during a run, the run counts the epochs without any (run_checks.hpp).
std::vector<fusion::gnss::KeplerEphemeris> loadCheckedEphemerides(const fusion::GnssScenario& g) {
  namespace gnss = fusion::gnss;
  std::vector<gnss::KeplerEphemeris> ephemerides;
  try {
    ephemerides = fusion::loadEphemerides(g);
  } catch (const gnss::NavigationFileError& e) {
    throw ConfigError(e.what());
  }
  const bool galileo = gnss::usesGalileo(g.simulator.mode);
  const std::string systems = galileo ? "GPS or Galileo" : "GPS";
  const gnss::UsableSpan span = gnss::usableSpan(ephemerides, galileo, g.start);
  if (span.empty())
    throw ConfigError(g.ephemeris + ": no healthy " + systems + " orbit in the file (gnss.mode needs " + systems + ")");
  if (span.first_s > 0.0 || span.last_s < g.start_spread_s) {
    std::ostringstream out;
    out.precision(10);
    out << g.ephemeris << ": the file's " << systems << " orbits are usable from "
        << describeGpsTime(g.start.plus(span.first_s)) << " to " << describeGpsTime(g.start.plus(span.last_s))
        << ", but a run may start anywhere from gnss.start = " << describeGpsTime(g.start)
        << " to gnss.start + gnss.start_spread_s (" << g.start_spread_s
        << " s): accepted a gnss.start and a gnss.start_spread_s inside the file's span";
    throw ConfigError(out.str());
  }
  return ephemerides;
}

}  // namespace

std::string describeGpsTime(const fusion::gnss::GpsTime& t, bool exact) {
  // Calendar date of the GPS time scale (no leap seconds), from days since 1980-01-06.
  const long days = t.week * 7 + static_cast<long>(std::floor(t.sow / 86400.0));
  const double second_of_day = t.sow - std::floor(t.sow / 86400.0) * 86400.0;
  // Civil date from days since 1970-01-01 (era-based arithmetic, inverse of days-from-civil).
  const long z = days + 3657 + 719468;
  const long era = (z >= 0 ? z : z - 146096) / 146097;
  const long doe = z - era * 146097;
  const long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const long doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const long mp = (5 * doy + 2) / 153;
  const long day = doy - (153 * mp + 2) / 5 + 1;
  const long month = mp < 10 ? mp + 3 : mp - 9;
  const long year = yoe + era * 400 + (month <= 2 ? 1 : 0);
  const int hour = static_cast<int>(second_of_day / 3600.0);
  const int minute = static_cast<int>((second_of_day - hour * 3600.0) / 60.0);
  const double second = second_of_day - hour * 3600.0 - minute * 60.0;
  char text[128];
  std::snprintf(text, sizeof text, exact ? "GPS week %ld, %.17g s (%04ld-%02ld-%02ld %02d:%02d:%06.3f GPS)"
                                        : "GPS week %ld, %.3f s (%04ld-%02ld-%02ld %02d:%02d:%06.3f GPS)",
                t.week, t.sow, year, month, day, hour, minute, second);
  return text;
}

std::string assetsDir() {
  if (const char* env = std::getenv("HYBRIDNAV_ASSETS")) return env;
  return HYBRIDNAV_SOURCE_ASSETS;
}

std::string defaultScenarioPath() { return (fs::path(assetsDir()) / "scenarios" / "lfbo_approach.yaml").string(); }

geometry::Aerodrome loadAerodrome(const std::string& path) {
  Config c = Config::load(path);
  geometry::Aerodrome a;
  a.icao = c.text("icao");
  c.text("name", a.icao);
  a.source = c.text("source");
  a.geoid_undulation_m = c.number("geoid_undulation_m", 0.0, -120.0, 120.0, "m");
  const std::size_t n = c.sequenceSize("runways");
  if (n == 0) c.fail("runways", "(empty)", "a list of runway directions");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string k = "runways." + std::to_string(i);
    geometry::Runway r;
    r.name = c.text(k + ".name");
    r.threshold_lat_rad = c.number(k + ".threshold.lat_deg", 0, -90, 90, "deg") * kDegToRad;
    r.threshold_lon_rad = c.number(k + ".threshold.lon_deg", 0, -180, 180, "deg") * kDegToRad;
    r.threshold_h_m = c.number(k + ".threshold.elevation_ft", 0, -1500, 15000, "ft") * kFoot_m + a.geoid_undulation_m;
    r.end_lat_rad = c.number(k + ".end.lat_deg", 0, -90, 90, "deg") * kDegToRad;
    r.end_lon_rad = c.number(k + ".end.lon_deg", 0, -180, 180, "deg") * kDegToRad;
    r.end_h_m = c.number(k + ".end.elevation_ft", 0, -1500, 15000, "ft") * kFoot_m + a.geoid_undulation_m;
    r.width_m = c.number(k + ".width_m", 45.0);
    if (!(r.width_m >= 3.0 && r.width_m <= 150.0)) c.fail(k + ".width_m", std::to_string(r.width_m), "range [3, 150] m");
    const Eigen::Vector3d d = fusion::earth::nedOffset({r.threshold_lat_rad, r.threshold_lon_rad, r.threshold_h_m},
                                                       {r.end_lat_rad, r.end_lon_rad, r.threshold_h_m});
    const double length = std::hypot(d.x(), d.y());
    if (!(length >= 300.0 && length <= 6000.0))
      c.fail(k + ".end", std::to_string(length) + " m from the threshold",
             "a runway length in [300, 6000] m (thresholds must not coincide or cross)");
    r.true_bearing_rad = std::atan2(d.y(), d.x());
    a.runways.push_back(r);
  }
  const std::size_t n_landmarks = c.sequenceSize("landmarks");
  for (std::size_t i = 0; i < n_landmarks; ++i) {
    const std::string k = "landmarks." + std::to_string(i);
    geometry::GeoLandmark l;
    l.name = c.text(k + ".name");
    static const char* reserved[] = {"near_left", "near_right", "far_left", "far_right"};
    for (const char* r : reserved)
      if (l.name == r) c.fail(k + ".name", "'" + l.name + "'", "a name other than the threshold corners'");
    if (l.name.empty() || l.name.find_first_of(", \"\n") != std::string::npos)
      c.fail(k + ".name", "'" + l.name + "'", "a non-empty name without commas, quotes or spaces");
    l.lat_rad = c.number(k + ".lat_deg", 0, -90, 90, "deg") * kDegToRad;
    l.lon_rad = c.number(k + ".lon_deg", 0, -180, 180, "deg") * kDegToRad;
    l.h_m = c.number(k + ".elevation_ft", 0, -1500, 30000, "ft") * kFoot_m + a.geoid_undulation_m;
    a.landmarks.push_back(l);
  }
  c.rejectUnknownKeys();
  return a;
}

namespace {

LoadedScenario loadFromConfig(Config& c, const std::string& path) {
  LoadedScenario out;
  fusion::Scenario& s = out.scenario;
  s.source_file = path;
  s.name = c.text("name", fs::path(path).stem().string());

  // Simulation switches.
  s.sim_errors = c.onOff("sim.errors", true);
  s.seed = static_cast<std::uint64_t>(c.integer("sim.seed", 1, 0, kMaxSeed));

  // IMU.
  const std::string cls = c.choice("imu.class", "A", {"A", "B+", "B-", "C+", "C-"});
  s.imu_class = *fusion::parseImuClass(cls);
  s.imu = fusion::ImuErrorSpec::forClass(s.imu_class);
  s.imu_errors = c.onOff("imu.errors", true);
  s.trajectory.imu_rate_hz = c.number("imu.rate_hz", 100.0, 1.0, 2000.0, "Hz");
  s.imu.in_run_model = c.choice("imu.in_run_model", "gauss_markov", {"gauss_markov", "flicker"}) == "flicker"
                           ? fusion::InRunBiasModel::Flicker
                           : fusion::InRunBiasModel::GaussMarkov;
  loadTriad(c, "imu.gyro", s.imu.gyro, true);
  loadTriad(c, "imu.accel", s.imu.accel, false);

  // Baro.
  s.baro_errors = c.onOff("baro.errors", true);
  s.baro.rate_hz = c.number("baro.rate_hz", s.baro.rate_hz, 0.01, 100.0, "Hz");
  s.baro.noise_sigma_m = c.number("baro.noise_sigma_m", s.baro.noise_sigma_m, 0.0, 1000.0, "m");
  s.baro.reference_pressure_error_hpa =
      c.number("baro.reference_pressure_error_hpa", s.baro.reference_pressure_error_hpa, -50.0, 50.0, "hPa");
  s.baro_loop.time_constant_s = c.number("baro.loop_time_constant_s", s.baro_loop.time_constant_s, 5.0, 2000.0, "s");

  // GNSS receiver.
  fusion::GnssScenario& g = s.gnss;
  g.errors = c.onOff("gnss.errors", true);
  const std::string mode =
      c.choice("gnss.mode", "gps+gal-dual", {"gps-l1", "gps-l1l5", "gps+gal-l1e1", "gps+gal-dual"});
  g.simulator.mode = *fusion::gnss::parseGnssMode(mode);
  g.simulator.rate_hz = c.number("gnss.rate_hz", g.simulator.rate_hz, 0.1, 20.0, "Hz");
  g.simulator.elevation_mask_rad =
      c.number("gnss.elevation_mask_deg", g.simulator.elevation_mask_rad * geometry::kRadToDeg, 0.0, 45.0, "deg") *
      kDegToRad;
  g.simulator.errors.multipath_smoothing_time_s = c.number(
      "gnss.multipath_smoothing_time_s", g.simulator.errors.multipath_smoothing_time_s, 0.5, 1000.0, "s");
  g.ephemeris = c.text("gnss.ephemeris", "nominal");
  if (g.ephemeris != "nominal") {
    g.ephemeris = resolve(g.ephemeris, path);
    if (!isFile(g.ephemeris))
      c.fail("gnss.ephemeris", "'" + g.ephemeris + "'" + (isDirectory(g.ephemeris) ? " (a directory)" : ""),
             "nominal or an existing RINEX 3 / 4 navigation or YUMA almanac file");
    c.echo("gnss.ephemeris", absolutePath(g.ephemeris));
  }
  g.start_spread_s = c.number("gnss.start_spread_s", 86400.0, 0.0, 604800.0, "s");
  // GNSS outage (coasting): none unless gnss.outage_start_s is given.
  if (c.has("gnss.outage_start_s")) {
    g.outage_start_s = c.number("gnss.outage_start_s", 0.0, 0.0, 1e6, "s");
    g.outage_duration_s = c.number("gnss.outage_duration_s", 60.0, 0.0, 1e6, "s");
  } else if (c.has("gnss.outage_duration_s")) {
    c.fail("gnss.outage_duration_s", c.text("gnss.outage_duration_s", ""), "only together with gnss.outage_start_s");
  }
  const std::string start = c.text("gnss.start", "2026-06-01T08:00:00");
  {
    int year = 0, month = 0, day = 0, hour = 0, minute = 0;
    double second = 0.0;
    char tail = 0;
    if (std::sscanf(start.c_str(), "%d-%d-%dT%d:%d:%lf%c", &year, &month, &day, &hour, &minute, &second, &tail) != 6)
      c.fail("gnss.start", "'" + start + "'", "a GPS date and time YYYY-MM-DDTHH:MM:SS");
    try {
      g.start = fusion::gnss::GpsTime::fromCalendar(year, month, day, hour, minute, second);
    } catch (const std::invalid_argument& e) {
      c.fail("gnss.start", "'" + start + "'", std::string("a valid date after 1980-01-06 (") + e.what() + ")");
    }
  }
  // A YUMA week is modulo 1024: resolved in the 1024-week era nearest the
  // start epoch unless a reference week is given.
  g.yuma_week = static_cast<long>(c.maybeInteger("gnss.yuma_week", 0, 9999).value_or(g.start.week));
  c.echo("gnss.yuma_week", std::to_string(g.yuma_week));

  // Filter.
  s.filter_closed_loop = c.onOff("filter.closed_loop", true);
  s.filter_iterations = static_cast<int>(c.integer("filter.iterations", s.filter_iterations, 1, 20));
  s.filter_scale_misalignment_angle_rad =
      c.number("filter.scale_misalignment_angle_deg", 57.29577951308232, 0.0, 3600.0, "deg") * geometry::kDegToRad;

  // Initial errors.
  fusion::InitialErrorSpec& init = s.init;
  s.init_errors = c.onOff("init.errors", true);
  init.position_sigma_m = vec3(c.numbers("init.position_sigma_m", 3, toVector(init.position_sigma_m, 1.0)));
  init.velocity_sigma_mps = vec3(c.numbers("init.velocity_sigma_mps", 3, toVector(init.velocity_sigma_mps, 1.0)));
  init.attitude_from_alignment = c.onOff("init.attitude_from_alignment", init.attitude_from_alignment);
  init.attitude_sigma_rad =
      vec3(c.numbers("init.attitude_sigma_deg", 3, toVector(init.attitude_sigma_rad, geometry::kRadToDeg))) * kDegToRad;
  init.heading_sigma_cap_rad =
      c.number("init.heading_sigma_cap_deg", init.heading_sigma_cap_rad * geometry::kRadToDeg, 0.0, 180.0, "deg") *
      kDegToRad;
  init.position_offset_m = vec3(c.numbers("init.position_offset_m", 3, {0, 0, 0}));
  init.velocity_offset_mps = vec3(c.numbers("init.velocity_offset_mps", 3, {0, 0, 0}));
  init.attitude_offset_rad = vec3(c.numbers("init.attitude_offset_deg", 3, {0, 0, 0})) * kDegToRad;
  s.wander_angle_rad = c.number("init.wander_angle_deg", 0.0, -180.0, 180.0, "deg") * kDegToRad;
  // Bounds the error-state filter can start from: its attitude errors are
  // small angles (thesis 5.2), and kilometres of position or 100 m/s of
  // velocity are already far outside what any alignment leaves.
  struct Bound {
    const char* key;
    Eigen::Vector3d value;
    double lo, hi, scale;
    const char* unit;
  };
  const Bound bounds[] = {
      {"init.position_sigma_m", init.position_sigma_m, 0.0, 1e4, 1.0, "m"},
      {"init.velocity_sigma_mps", init.velocity_sigma_mps, 0.0, 100.0, 1.0, "m/s"},
      {"init.attitude_sigma_deg", init.attitude_sigma_rad, 0.0, 10.0, geometry::kRadToDeg, "deg"},
      {"init.position_offset_m", init.position_offset_m, -1e4, 1e4, 1.0, "m"},
      {"init.velocity_offset_mps", init.velocity_offset_mps, -100.0, 100.0, 1.0, "m/s"},
      {"init.attitude_offset_deg", init.attitude_offset_rad, -10.0, 10.0, geometry::kRadToDeg, "deg"}};
  for (const Bound& b : bounds) {
    const Eigen::Vector3d v = b.value * b.scale;
    if ((v.array() < b.lo).any() || (v.array() > b.hi).any()) {
      std::ostringstream value, accepted;
      value << "[" << v[0] << ", " << v[1] << ", " << v[2] << "]";
      accepted << "three values in [" << b.lo << ", " << b.hi << "] " << b.unit;
      c.fail(b.key, value.str(), accepted.str());
    }
  }

  // Run and output.
  s.run_start_s = c.number("run.start_s", 0.0, 0.0, 1e6, "s");
  s.run_duration_s = c.number("run.duration_s", -1.0, -1.0, 1e6, "s (-1: to the end)");
  s.output_rate_hz = c.number("output.rate_hz", 10.0, 0.01, 2000.0, "Hz");

  // Trajectory.
  fusion::TrajectorySpec& t = s.trajectory;
  const std::string anchor = c.choice("trajectory.anchor", "touchdown", {"touchdown", "start", "runways"});
  t.anchor = anchor == "touchdown" ? fusion::Anchor::Touchdown
             : anchor == "start"   ? fusion::Anchor::Start
                                   : fusion::Anchor::Runways;
  if (c.has("aerodrome") || t.anchor != fusion::Anchor::Start) {
    const std::string aerodrome_path = resolve(c.text("aerodrome"), path);
    if (!isFile(aerodrome_path))
      c.fail("aerodrome", "'" + aerodrome_path + "'" + (isDirectory(aerodrome_path) ? " (a directory)" : ""),
             "an existing aerodrome asset file");
    c.echo("aerodrome", absolutePath(aerodrome_path));
    out.aerodrome = loadAerodrome(aerodrome_path);
  }
  auto runway = [&](const std::string& key) {
    const std::string name = c.text(key);
    std::string names;
    for (const auto& r : out.aerodrome.runways) {
      if (r.name == name) return r;
      names += (names.empty() ? "" : ", ") + r.name;
    }
    c.fail(key, "'" + name + "'", "one of " + names + " (runways of " + out.aerodrome.icao + ")");
  };
  if (t.anchor != fusion::Anchor::Start) {
    t.runway = runway("trajectory.runway");
    t.touchdown_distance_m = c.number("trajectory.touchdown_distance_m", t.touchdown_distance_m, 0.0, 3000.0, "m");
    t.touchdown_offset_m = c.number("trajectory.touchdown_offset_m", 0.0, -20.0, 20.0, "m");
  }
  if (t.anchor == fusion::Anchor::Runways) {
    t.takeoff_runway = runway("trajectory.takeoff_runway");
    t.takeoff_distance_m = c.number("trajectory.takeoff_distance_m", 0.0, 0.0, 3000.0, "m");
    for (double index : c.numbers("trajectory.solve_segments", 3, {0, 0, 0})) {
      if (index != std::floor(index)) c.fail("trajectory.solve_segments", std::to_string(index), "segment indices");
      t.solve_segments.push_back(static_cast<int>(index));
    }
  }
  if (t.anchor == fusion::Anchor::Start) {
    t.start.lat_rad = c.number("trajectory.start.lat_deg", 0.0, -89.0, 89.0, "deg") * kDegToRad;
    t.start.lon_rad = c.number("trajectory.start.lon_deg", 0.0, -180.0, 180.0, "deg") * kDegToRad;
    t.start.h_m = c.number("trajectory.start.h_m", 0.0, -400.0, 20000.0, "m");
    t.start_heading_rad = c.number("trajectory.start.heading_deg", 0.0, -360.0, 360.0, "deg") * kDegToRad;
  }
  t.initial_speed_mps = c.number("trajectory.initial.speed_mps", 0.0, 0.0, 350.0, "m/s");
  t.initial_path_rad = c.number("trajectory.initial.path_deg", 0.0, -20.0, 20.0, "deg") * kDegToRad;
  t.initial_aoa_rad = c.number("trajectory.initial.aoa_deg", 0.0, -20.0, 20.0, "deg") * kDegToRad;
  const std::size_t n = c.sequenceSize("trajectory.segments");
  if (n == 0) c.fail("trajectory.segments", "(empty)", "a list of segments");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string k = "trajectory.segments." + std::to_string(i);
    fusion::SegmentSpec seg;
    const std::vector<std::string> kinds{"rest",    "takeoff_roll", "climb",     "level",  "turn",
                                         "descent", "flare",        "touchdown", "rollout"};
    if (!c.has(k + ".kind")) c.fail(k + ".kind", "(missing)", "one of rest, takeoff_roll, climb, level, turn, descent, flare, touchdown, rollout (required)");
    const std::string kind = c.choice(k + ".kind", "", kinds);
    seg.kind = *fusion::parseSegmentKind(kind);
    auto optional = [&](const std::string& key, double scale) -> std::optional<double> {
      const auto value = c.maybeNumber(k + "." + key);
      return value ? std::optional<double>(*value * scale) : std::nullopt;
    };
    seg.duration_s = optional("duration_s", 1.0);
    seg.heading_change_rad = optional("heading_change_deg", kDegToRad);
    seg.speed_mps = optional("speed_mps", 1.0);
    seg.bank_rad = optional("bank_deg", kDegToRad);
    seg.path_rad = optional("path_deg", kDegToRad);
    seg.aoa_rad = optional("aoa_deg", kDegToRad);
    seg.speed_transition_s = optional("speed_transition_s", 1.0);
    seg.transition_s = c.number(k + ".transition_s", 5.0);
    t.segments.push_back(seg);
  }
  loadWheelSpeed(c, s.wss);
  loadVideo(c, path, s.video);
  if (t.anchor != fusion::Anchor::Start) s.video.runway = t.runway;
  s.video.others = out.aerodrome.landmarks;
  loadRenderConditions(c, s.seed, out.render);
  c.rejectUnknownKeys();
  requireOnImuGrid(c, "gnss.rate_hz", g.simulator.rate_hz, s.trajectory.imu_rate_hz);
  requireOnImuGrid(c, "baro.rate_hz", s.baro.rate_hz, s.trajectory.imu_rate_hz);
  requireOnImuGrid(c, "output.rate_hz", s.output_rate_hz, s.trajectory.imu_rate_hz);
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(path + ": " + e.what());
  }
  if (g.ephemeris != "nominal") out.ephemerides = loadCheckedEphemerides(g);
  out.used = c.used();
  return out;
}

}  // namespace

LoadedScenario loadScenario(const std::string& path, const std::vector<std::string>& overrides) {
  requireFile(path, "scenario file");
  Config c = Config::load(path);
  for (const auto& o : overrides) c.set(o);
  return loadFromConfig(c, path);
}

LoadedScenario loadUsedScenario(const std::string& config_used_path, std::optional<std::uint64_t> seed) {
  requireFile(config_used_path, "config_used.yaml file");
  Config c = Config::loadFlat(config_used_path);
  if (seed) {
    // The image-noise seed follows the run seed unless it was set apart from it.
    const bool follows = c.has("render.noise_seed") && c.has("sim.seed") &&
                         c.text("render.noise_seed", "") == c.text("sim.seed", "");
    c.set("sim.seed=" + std::to_string(*seed));
    if (follows) c.set("render.noise_seed=" + std::to_string(*seed));
  }
  return loadFromConfig(c, config_used_path);
}

}  // namespace hybridnav::app
