#include "hybridnav/app/render_command.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "hybridnav/app/arguments.hpp"
#include "hybridnav/app/camera_loader.hpp"
#include "hybridnav/app/config.hpp"
#include "hybridnav/app/results.hpp"
#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/fusion/trajectory.hpp"
#include "hybridnav/geometry/camera.hpp"
#include "hybridnav/geometry/rotation.hpp"

#if HYBRIDNAV_HAVE_RENDER
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hybridnav/render/ground_truth.hpp"
#include "hybridnav/render/renderer.hpp"
#include "hybridnav/render/scene.hpp"
#endif

namespace hybridnav::app {
namespace {

namespace earth = fusion::earth;

struct RenderArgs {
  std::string out;
  std::string scenario;
  std::string camera;
  std::string backend = "osmesa";
  std::vector<std::string> sets;
  long every = 1;
  double rate_hz = 10.0;
  double from_s = -std::numeric_limits<double>::infinity();
  double to_s = std::numeric_limits<double>::infinity();
  int multisamples = 0;
  bool quiet = false;
  bool help = false;
};

std::string renderHelp() {
  return "usage: hybridnav render --out DIR [--scenario F] [--every N] [--camera F] [--backend osmesa|egl]\n"
         "                        [--rate HZ] [--from S] [--to S] [--msaa N] [--set KEY=VALUE]... [--quiet]\n"
         "Renders the approach as the aircraft camera sees it, offscreen (no display, no GPU), with the\n"
         "exact image positions of the landing runway's threshold corners:\n"
         "  frames/NNNNNN.png  RGB frames; NNNNNN is the video frame index (frame n is at t = n / rate)\n"
         "  groundtruth.csv    frame,t_s,corner,u_px,v_px,visible,range_m; t_s since scenario start;\n"
         "                     corner near_left, near_right (landing threshold), far_left, far_right\n"
         "                     (opposite threshold), left/right as seen on approach; u right, v down,\n"
         "                     the centre of the top-left pixel is (0, 0); u, v are nan behind the camera;\n"
         "                     visible = in front of the camera, inside the image, not behind a building\n"
         "  frames.csv         frame,t_s,file and the camera position in the local NED frame at the\n"
         "                     landing threshold (m)\n"
         "  contact_sheet.png  the first frames within 5 km, 2 km, 500 m of the threshold and on the\n"
         "                     runway, ground-truth corners circled in red\n"
         "  camera_used.yaml, config_used.yaml\n"
         "  --scenario F      scenario YAML (default: assets/scenarios/lfbo_approach.yaml)\n"
         "  --camera F        camera asset (default: assets/cameras/cockpit.yaml; at most 8192 px a side)\n"
         "  --every N         keep one video frame in N (default 1)\n"
         "  --rate HZ         video frame rate (default 10)\n"
         "  --from S, --to S  only frames with t in [S, T] seconds since scenario start\n"
         "  --backend B       osmesa (default) or egl (Mesa surfaceless)\n"
         "  --msaa N          multisample anti-aliasing samples per pixel (default 0: off; 4 triples the time;\n"
         "                    at most what the OpenGL implementation offers, llvmpipe 4)\n"
         "  --set KEY=VALUE   override a scenario key, repeatable; image conditions:\n"
         "                    render.visibility=clear|cat1|cat2|cat3|METRES (runway visual range; fog from the\n"
         "                    depth buffer, contrast times exp(-ln(20) range / RVR), Koschmieder),\n"
         "                    render.fog_color=[r,g,b] (0-1), render.exposure_ev (stops), render.blur_sigma_px,\n"
         "                    render.noise_sigma_dn (Gaussian, 8-bit DN), render.noise_seed (default sim.seed;\n"
         "                    frame n draws the stream (seed, n))\n"
         "  --out DIR         result folder (required); written as DIR.partial, renamed when complete\n"
         "  --quiet           no progress on stderr\n";
}

RenderArgs parseArgs(const std::vector<std::string>& args) {
  RenderArgs o;
  long msaa = 0;
  Arguments a;
  a.text("--out", &o.out).text("--scenario", &o.scenario).text("--camera", &o.camera).text("--backend", &o.backend);
  a.list("--set", &o.sets).flag("--quiet", &o.quiet).integer("--every", 1, 1000000, &o.every);
  a.number("--rate", 0.1, 100.0, &o.rate_hz).number("--from", -1e7, 1e7, &o.from_s).number("--to", -1e7, 1e7, &o.to_s);
  a.integer("--msaa", 0, 16, &msaa);
  a.parse(args);
  o.help = a.help();
  o.multisamples = static_cast<int>(msaa);
  if (o.from_s > o.to_s)
    throw ConfigError("--from " + std::to_string(o.from_s) + " --to " + std::to_string(o.to_s) +
                      ": accepted --from S <= --to T");
  return o;
}

#if HYBRIDNAV_HAVE_RENDER

earth::Geodetic thresholdOf(const geometry::Runway& r) {
  return {r.threshold_lat_rad, r.threshold_lon_rad, r.threshold_h_m};
}
earth::Geodetic endOf(const geometry::Runway& r) {
  return {r.end_lat_rad, r.end_lon_rad, r.end_h_m};
}

/// The airport in the local NED frame at `origin`, exact through ECEF. The
/// runways come from the asset; the taxiways, apron and buildings are a
/// synthetic layout derived from them (the asset has no taxiway data yet).
render::AirportSpec airportSpec(const geometry::Aerodrome& aerodrome, const geometry::Runway& landing,
                                const earth::Geodetic& origin, std::size_t& landing_index) {
  render::AirportSpec spec;
  spec.earth_radius_m = std::sqrt(earth::meridianRadius(origin.lat_rad) * earth::transverseRadius(origin.lat_rad));
  auto local = [&](const earth::Geodetic& p) { return earth::nedOffset(origin, p); };
  std::vector<const geometry::Runway*> order = {&landing};
  for (const auto& r : aerodrome.runways)
    if (r.name != landing.name) order.push_back(&r);
  std::vector<std::string> done;
  for (const geometry::Runway* r : order) {
    if (std::find(done.begin(), done.end(), r->name) != done.end()) continue;
    render::RunwaySpec s;
    s.designator = r->name;
    s.threshold_l = local(thresholdOf(*r));
    s.end_l = local(endOf(*r));
    s.width_m = r->width_m;
    done.push_back(r->name);
    for (const auto& q : aerodrome.runways)
      if (q.name != r->name && (local(thresholdOf(q)) - s.end_l).norm() < 50.0 &&
          (local(endOf(q)) - s.threshold_l).norm() < 50.0) {
        s.reverse_designator = q.name;
        done.push_back(q.name);
        break;
      }
    spec.runways.push_back(s);
  }
  landing_index = 0;

  // Synthetic taxiways: midway between parallel runways closer than 600 m,
  // else 180 m to the left; connectors every 600 m and at both ends.
  const render::RunwaySpec& main = spec.runways.front();
  const Eigen::Vector3d along = main.direction(), right = main.right();
  auto lateral = [&](const Eigen::Vector3d& p) { return (p - main.threshold_l).dot(right); };
  double taxi_offset = -180.0;
  const render::RunwaySpec* parallel = nullptr;
  for (std::size_t i = 1; i < spec.runways.size(); ++i) {
    const double l = lateral(spec.runways[i].threshold_l);
    if (std::abs(spec.runways[i].direction().dot(along)) > 0.99 && std::abs(l) < 600.0) {
      taxi_offset = 0.5 * l;
      parallel = &spec.runways[i];
    }
  }
  const double length = main.length_m();
  auto onMain = [&](double s, double l) { return main.threshold_l + s * along + l * right; };
  render::TaxiwaySpec taxiway;
  taxiway.name = "parallel taxiway";
  taxiway.centreline_l = {onMain(-60.0, taxi_offset), onMain(length + 60.0, taxi_offset)};
  spec.taxiways.push_back(taxiway);
  for (double s = 0.0; s <= length + 1.0; s += std::max(1.0, length / std::round(length / 600.0))) {
    render::TaxiwaySpec link;
    link.name = "link";
    link.width_m = 18.0;
    // Links stop short of the runway edges: pavements of one layer must not overlap.
    const double side = taxi_offset < 0.0 ? -1.0 : 1.0;
    const double edge = side * (0.5 * main.width_m + 0.5 * link.width_m + 1.0);
    link.centreline_l = {onMain(s, edge), onMain(s, taxi_offset)};
    spec.taxiways.push_back(link);
    if (parallel) {
      const double l_other =
          lateral(parallel->threshold_l) - side * (0.5 * parallel->width_m + 0.5 * link.width_m + 1.0);
      const double s_other = (parallel->threshold_l - main.threshold_l).dot(along);
      link.centreline_l = {onMain(s + 150.0, taxi_offset), onMain(s + 150.0, l_other)};
      if (s + 150.0 > s_other + 30.0 && s + 150.0 < s_other + parallel->length_m() - 30.0)
        spec.taxiways.push_back(link);
    }
  }
  // Apron and terminal buildings beyond the outermost runway on the taxiway side.
  double outer = taxi_offset;
  for (const auto& r : spec.runways) {
    const double l = lateral(r.threshold_l);
    if ((taxi_offset < 0.0) == (l < 0.0) && std::abs(l) > std::abs(outer)) outer = l;
  }
  const double side = taxi_offset < 0.0 ? -1.0 : 1.0;
  const double apron_in = outer + side * 180.0, apron_out = outer + side * 420.0;
  const double s0 = 0.30 * length, s1 = 0.70 * length;
  spec.aprons.push_back(
      {"apron", {onMain(s0, apron_in), onMain(s1, apron_in), onMain(s1, apron_out), onMain(s0, apron_out)}});
  render::TaxiwaySpec apron_link;
  apron_link.name = "apron link";
  apron_link.centreline_l = {onMain(0.5 * length, outer), onMain(0.5 * length, apron_in)};
  spec.taxiways.push_back(apron_link);
  const double heading = std::atan2(along.y(), along.x());
  for (int k = 0; k < 6; ++k) {
    render::BuildingSpec b;
    const double s = s0 + (s1 - s0) * (k + 0.5) / 6.0;
    b.base_centre_l = onMain(s, apron_out + side * 45.0);
    b.length_m = (s1 - s0) / 6.0 - 20.0;
    b.width_m = 50.0;
    b.height_m = k % 3 == 1 ? 22.0 : 14.0;
    b.heading_rad = heading;
    spec.buildings.push_back(b);
  }
  for (int k = 0; k < 5; ++k) {  // hangars near the landing threshold
    render::BuildingSpec b;
    b.base_centre_l = onMain(-250.0 + 90.0 * k, apron_in - side * 20.0);
    b.length_m = 70.0;
    b.width_m = 60.0;
    b.height_m = 18.0;
    b.heading_rad = heading;
    spec.buildings.push_back(b);
  }
  render::addSyntheticSurroundings(spec);
  return spec;
}

void writeCameraUsed(const std::string& path, const geometry::Camera& camera, const std::string& source) {
  const auto& k = camera.intrinsics;
  const auto& m = camera.mount;
  char text[1024];
  std::snprintf(text, sizeof text,
                "# Camera used (from %s); pixel-centre convention: the top-left pixel's centre is (0, 0).\n"
                "name: %s\nintrinsics:\n  width_px: %d\n  height_px: %d\n  fx_px: %.6f\n  fy_px: %.6f\n"
                "  cx_px: %.6f\n  cy_px: %.6f\n  k1: %.9g\n  k2: %.9g\n"
                "  horizontal_fov_deg: %.4f\n  vertical_fov_deg: %.4f\n"
                "mount:\n  lever_arm_m: [%.4f, %.4f, %.4f]\n  roll_deg: %.6f\n  pitch_deg: %.6f\n  yaw_deg: %.6f\n",
                source.c_str(), camera.name.c_str(), k.width, k.height, k.fx, k.fy, k.cx, k.cy, k.k1, k.k2,
                k.horizontalFov_rad() * geometry::kRadToDeg, k.verticalFov_rad() * geometry::kRadToDeg,
                m.lever_arm_b.x(), m.lever_arm_b.y(), m.lever_arm_b.z(), m.roll_rad * geometry::kRadToDeg,
                m.pitch_rad * geometry::kRadToDeg, m.yaw_rad * geometry::kRadToDeg);
  writeTextFile(path, text);
}

int run(const RenderArgs& o) {
  const auto backend = render::parseBackend(o.backend);
  if (!backend) throw ConfigError("--backend '" + o.backend + "': accepted osmesa or egl");
  const LoadedScenario loaded = loadScenario(o.scenario.empty() ? defaultScenarioPath() : o.scenario, o.sets);
  const std::string camera_path = o.camera.empty() ? defaultCameraPath() : o.camera;
  const geometry::Camera camera = loadCamera(camera_path);
  const fusion::TrajectorySpec& trajectory_spec = loaded.scenario.trajectory;
  if (trajectory_spec.anchor == fusion::Anchor::Start || loaded.aerodrome.runways.empty())
    throw ConfigError(loaded.scenario.source_file +
                      ": render needs a scenario landing on a runway of an aerodrome (trajectory.anchor: touchdown or runways)");
  const geometry::Runway& landing = trajectory_spec.runway;
  const earth::Geodetic origin = thresholdOf(landing);
  std::size_t landing_index = 0;
  const render::AirportSpec airport = airportSpec(loaded.aerodrome, landing, origin, landing_index);
  const render::RunwaySpec& landing_l = airport.runways[landing_index];
  // The four threshold corners, then the asset's other landmarks.
  std::vector<render::Landmark> corners = render::thresholdCorners(landing_l);
  for (const auto& l : loaded.aerodrome.landmarks)
    corners.push_back({l.name, earth::nedOffset(origin, {l.lat_rad, l.lon_rad, l.h_m})});
  const double ground_h_m = std::min(landing.threshold_h_m, landing.end_h_m);

  ResultDir dir(o.out);
  std::filesystem::create_directories(dir.file("frames"));
  writeConfigUsed(dir.file("config_used.yaml"), loaded.used);
  writeCameraUsed(dir.file("camera_used.yaml"), camera, camera_path);

  const auto started = std::chrono::steady_clock::now();
  render::RenderOptions options;
  options.backend = *backend;
  options.multisamples = o.multisamples;
  const RenderConditionsSpec& spec = loaded.render;
  options.conditions.visibility_m = spec.visibility_m;
  options.conditions.fog_color = {static_cast<float>(spec.fog_color[0]), static_cast<float>(spec.fog_color[1]),
                                  static_cast<float>(spec.fog_color[2])};
  options.conditions.exposure_ev = spec.exposure_ev;
  options.conditions.blur_sigma_px = spec.blur_sigma_px;
  options.conditions.noise_sigma_dn = spec.noise_sigma_dn;
  options.conditions.noise_seed = spec.noise_seed;
  const render::Scene scene = render::buildAirportScene(airport);
  std::optional<render::SceneRenderer> built;
  try {
    built.emplace(scene, camera.intrinsics, options);
  } catch (const render::RenderOptionError& e) {
    throw ConfigError(std::string("--msaa ") + std::to_string(o.multisamples) + ": " + e.what());
  }
  render::SceneRenderer& renderer = *built;
  if (!o.quiet) std::fprintf(stderr, "render: %s\n", renderer.context().description().c_str());

  std::FILE* truth_csv = std::fopen(dir.file("groundtruth.csv").c_str(), "w");
  std::FILE* frames_csv = std::fopen(dir.file("frames.csv").c_str(), "w");
  if (!truth_csv || !frames_csv) throw std::runtime_error(dir.file("groundtruth.csv") + ": cannot open for writing");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> truth_guard(truth_csv, &std::fclose);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> frames_guard(frames_csv, &std::fclose);
  std::fputs("frame,t_s,corner,u_px,v_px,visible,range_m\n", truth_csv);
  std::fputs("frame,t_s,file,x_l_m,y_l_m,z_l_m,height_m,distance_to_threshold_m\n", frames_csv);

  // Contact sheet: the first frames within 5 km, 2 km, 500 m of the threshold and on the runway.
  struct ContactTile {
    double distance_m;
    std::string label;
    cv::Mat image;
  };
  std::vector<ContactTile> sheet = {
      {5000.0, "5 km", {}}, {2000.0, "2 km", {}}, {500.0, "500 m", {}}, {-1.0, "on the runway", {}}};
  const fusion::Trajectory trajectory(trajectory_spec);
  fusion::TrajectoryGenerator generator(trajectory);
  const double frame_period_s = 1.0 / o.rate_hz;
  const Eigen::Matrix3d C_e2l = earth::C_n2e(origin.lat_rad, origin.lon_rad).transpose();
  long written = 0;
  double render_s = 0.0;
  render::RgbImage image;
  const long frame_count = static_cast<long>(std::floor(trajectory.duration_s() / frame_period_s + 1e-9)) + 1;
  int last_percent = -1;
  for (long frame = 0; frame < frame_count; ++frame) {
    const double t_frame = static_cast<double>(frame) * frame_period_s;
    while (generator.state().t_s < t_frame - 1e-9 && generator.step()) {
    }
    if (frame % o.every != 0 || t_frame < o.from_s || t_frame > o.to_s) continue;
    const fusion::TrajectoryState& state = generator.state();
    const Eigen::Vector3d position_l = earth::nedOffset(origin, state.position);
    const Eigen::Matrix3d C_b2l = C_e2l * earth::C_n2e(state.position.lat_rad, state.position.lon_rad) * state.C_b2n;
    const geometry::CameraPose pose = geometry::CameraPose::fromBody(position_l, C_b2l, camera.mount);
    const double camera_h_m = state.position.h_m - (state.C_b2n * camera.mount.lever_arm_b).z();
    if (camera_h_m < ground_h_m + 0.2) {
      char message[160];
      std::snprintf(message, sizeof message,
                    "t = %.2f s: the camera is %.2f m from the runway level (under the ground below 0.2 m)", state.t_s,
                    camera_h_m - ground_h_m);
      throw ConfigError(std::string(message) + "; check " + camera_path + ": mount.lever_arm_m");
    }
    const auto t0 = std::chrono::steady_clock::now();
    renderer.render(pose, image, static_cast<std::uint64_t>(frame));
    render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    char name[32];
    std::snprintf(name, sizeof name, "%06ld.png", frame);
    const cv::Mat rgb(image.height, image.width, CV_8UC3, image.rgb.data());
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    const std::string file = (std::filesystem::path(dir.file("frames")) / name).string();
    if (!cv::imwrite(file, bgr, {cv::IMWRITE_PNG_COMPRESSION, 3})) throw std::runtime_error(file + ": cannot write");
    const auto projections = render::projectLandmarks(camera.intrinsics, pose, corners, &scene);
    const double before_threshold_m = -pose.position_l.dot(landing_l.direction());
    for (std::size_t i = 0; i < sheet.size(); ++i) {
      ContactTile& tile = sheet[i];
      const bool wanted =
          tile.distance_m > 0.0 ? !state.on_ground && before_threshold_m <= tile.distance_m : state.on_ground;
      if (!tile.image.empty() || !wanted) continue;
      tile.image = bgr.clone();
      for (const auto& p : projections)
        if (p.visible)
          cv::circle(tile.image, {static_cast<int>(std::lround(p.uv.x())), static_cast<int>(std::lround(p.uv.y()))}, 6,
                     {0, 0, 255}, 2, cv::LINE_AA);
      char caption[96];
      std::snprintf(caption, sizeof caption, "frame %ld  t %.1f s  %s", frame, state.t_s, tile.label.c_str());
      cv::putText(tile.image, caption, {16, 40}, cv::FONT_HERSHEY_SIMPLEX, 1.1, {255, 255, 255}, 2, cv::LINE_AA);
    }
    for (const auto& p : projections)
      std::fprintf(truth_csv, "%ld,%.4f,%s,%.4f,%.4f,%d,%.3f\n", frame, state.t_s, p.name.c_str(), p.uv.x(), p.uv.y(),
                   p.visible ? 1 : 0, p.range_m);
    std::fprintf(frames_csv, "%ld,%.4f,frames/%s,%.3f,%.3f,%.3f,%.3f,%.3f\n", frame, state.t_s, name,
                 pose.position_l.x(), pose.position_l.y(), pose.position_l.z(), camera_h_m - landing.threshold_h_m,
                 pose.position_l.head<2>().norm());
    ++written;
    const int percent = static_cast<int>(100 * (frame + 1) / frame_count);
    if (!o.quiet && percent != last_percent && percent % 10 == 0) {
      std::fprintf(stderr, "render: %d%% (%ld frames)\n", percent, written);
      last_percent = percent;
    }
  }
  if (written == 0) {
    std::ostringstream out;
    out << "--from " << o.from_s << " --to " << o.to_s << " --every " << o.every << ": no frame in that window (the "
        << "trajectory lasts " << trajectory.duration_s() << " s, frames every " << frame_period_s
        << " s): accepted a window holding at least one frame";
    throw ConfigError(out.str());
  }
  if (std::fflush(truth_csv) != 0 || std::fflush(frames_csv) != 0)
    throw std::runtime_error("groundtruth.csv: write error");
  truth_guard.reset();
  frames_guard.reset();
  {
    const int tile_w = camera.intrinsics.width / 2, tile_h = camera.intrinsics.height / 2;
    cv::Mat contact(2 * tile_h, 2 * tile_w, CV_8UC3, cv::Scalar(0, 0, 0));
    for (std::size_t i = 0; i < sheet.size(); ++i) {
      if (sheet[i].image.empty()) continue;
      cv::Mat tile;
      cv::resize(sheet[i].image, tile, {tile_w, tile_h}, 0.0, 0.0, cv::INTER_AREA);
      tile.copyTo(
          contact(cv::Rect(static_cast<int>(i % 2) * tile_w, static_cast<int>(i / 2) * tile_h, tile_w, tile_h)));
    }
    if (!cv::imwrite(dir.file("contact_sheet.png"), contact))
      throw std::runtime_error(dir.file("contact_sheet.png") + ": cannot write");
  }
  dir.commit("render");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (!o.quiet)
    std::fprintf(stderr, "wrote %ld frames to %s (%.1f ms render + read-back per frame, %.1f s in all)\n", written,
                 dir.finalPath().c_str(), written ? 1000.0 * render_s / static_cast<double>(written) : 0.0, wall);
  return 0;
}

#endif

}  // namespace

int renderCommand(const std::vector<std::string>& args) {
  const RenderArgs o = parseArgs(args);
  if (o.help) {
    std::cout << renderHelp();
    return 0;
  }
  if (o.out.empty()) throw ConfigError("render: --out DIR is required (see --help)");
#if HYBRIDNAV_HAVE_RENDER
  return run(o);
#else
  throw ConfigError("render: this build has no renderer (configure with -DHYBRIDNAV_BUILD_RENDER=ON and VTK)");
#endif
}

}  // namespace hybridnav::app
