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

#include "hybridnav/pipeline/airport_scene.hpp"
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
  std::optional<int> multisamples;  ///< --msaa; default render.msaa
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
         "                     nor behind the cockpit occluder\n"
         "  frames.csv         frame,t_s,file and the camera position in the local NED frame at the\n"
         "                     landing threshold (m)\n"
         "  contact_sheet.png  the first frames within 5 km, 2 km, 500 m of the threshold and on the\n"
         "                     runway, ground-truth corners circled in red\n"
         "  camera_used.yaml, config_used.yaml\n"
         "  randomization.json with render.domain_randomization: every drawn key and value, and whether it\n"
         "                     was used (a key the scenario or --set gives wins); also printed on stderr\n"
         "  --scenario F      scenario YAML (default: assets/scenarios/lfbo_approach.yaml)\n"
         "  --camera F        camera asset (default: the scenario's video.camera, assets/cameras/cockpit.yaml;\n"
         "                    at most 8192 px a side)\n"
         "  --every N         keep one video frame in N (default 1)\n"
         "  --rate HZ         video frame rate (default 10)\n"
         "  --from S, --to S  only frames with t in [S, T] seconds since scenario start\n"
         "  --backend B       osmesa (default) or egl (Mesa surfaceless)\n"
         "  --msaa N          multisample anti-aliasing samples per pixel (default: the scenario's render.msaa, 4,\n"
         "                    as a camera integrates over its pixels; 0 or 1: point sampled;\n"
         "                    at most what the OpenGL implementation offers, llvmpipe 4)\n"
         "  --set KEY=VALUE   override a scenario key, repeatable; image conditions:\n"
         "                    render.visibility=clear|cat1|cat2|cat3|METRES (runway visual range; fog from the\n"
         "                    depth buffer, contrast times exp(-ln(20) range / RVR), Koschmieder),\n"
         "                    render.fog_color=[r,g,b] (0-1), render.exposure_ev (stops), render.blur_sigma_px,\n"
         "                    render.noise_sigma_dn (Gaussian, 8-bit DN), render.noise_seed (default sim.seed;\n"
         "                    frame n draws the stream (seed, n)); the world: render.ground_cover=green|dry|\n"
         "                    soil|snow|wet, render.shoulder_m (paved shoulders, m), render.blast_pad_m (paved\n"
         "                    area with chevrons before each threshold, m); the camera: render.white_balance=\n"
         "                    [r,g,b] (gains, 0.5-2), render.vignetting (light lost in the corners, cos^4 law,\n"
         "                    0-0.95), render.jpeg_quality (0: none, 1-100: each frame through libjpeg),\n"
         "                    render.occluder=none|glare_shield|frame (cockpit structure; corners behind it are\n"
         "                    not visible); haze is render.visibility=20000 with render.fog_color=[0.7,0.76,0.84];\n"
         "                    all default to today's world. render.domain_randomization=SEED (0: off) draws\n"
         "                    the world and camera keys once per sequence from the ranges of docs/renderer.md\n"
         "  --out DIR         result folder (required); written as DIR.partial, renamed when complete\n"
         "  --quiet           no progress on stderr\n";
}

RenderArgs parseArgs(const std::vector<std::string>& args) {
  RenderArgs o;
  long msaa = -1;
  Arguments a;
  a.text("--out", &o.out).text("--scenario", &o.scenario).text("--camera", &o.camera).text("--backend", &o.backend);
  a.list("--set", &o.sets).flag("--quiet", &o.quiet).integer("--every", 1, 1000000, &o.every);
  a.number("--rate", 0.1, 100.0, &o.rate_hz).number("--from", -1e7, 1e7, &o.from_s).number("--to", -1e7, 1e7, &o.to_s);
  a.integer("--msaa", 0, 16, &msaa);
  a.parse(args);
  o.help = a.help();
  if (msaa >= 0) o.multisamples = static_cast<int>(msaa);
  if (o.from_s > o.to_s)
    throw ConfigError("--from " + std::to_string(o.from_s) + " --to " + std::to_string(o.to_s) +
                      ": accepted --from S <= --to T");
  return o;
}

#if HYBRIDNAV_HAVE_RENDER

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

}  // namespace

render::RenderOptions renderOptions(const LoadedScenario& loaded, const std::string& backend,
                                    std::optional<int> multisamples) {
  const auto parsed = render::parseBackend(backend);
  if (!parsed) throw ConfigError("--backend '" + backend + "': accepted osmesa or egl");
  render::RenderOptions options;
  options.backend = *parsed;
  options.multisamples = multisamples.value_or(loaded.render.multisamples);
  const RenderConditionsSpec& spec = loaded.render;
  options.conditions.visibility_m = spec.visibility_m;
  options.conditions.fog_color = {static_cast<float>(spec.fog_color[0]), static_cast<float>(spec.fog_color[1]),
                                  static_cast<float>(spec.fog_color[2])};
  options.conditions.exposure_ev = spec.exposure_ev;
  options.conditions.blur_sigma_px = spec.blur_sigma_px;
  options.conditions.noise_sigma_dn = spec.noise_sigma_dn;
  options.conditions.noise_seed = spec.noise_seed;
  options.conditions.white_balance = {static_cast<float>(spec.white_balance[0]),
                                      static_cast<float>(spec.white_balance[1]),
                                      static_cast<float>(spec.white_balance[2])};
  options.conditions.vignetting = spec.vignetting;
  options.conditions.jpeg_quality = spec.jpeg_quality;
  options.conditions.occluder.kind = *render::parseOccluder(spec.occluder);  // checked at load
  return options;
}

namespace {

int run(const RenderArgs& o) {
  const LoadedScenario loaded = loadScenario(o.scenario.empty() ? defaultScenarioPath() : o.scenario, o.sets);
  // The scenario's video camera (video.camera) unless --camera says otherwise.
  const std::string camera_path = o.camera.empty() ? loaded.used.at("video.camera") : o.camera;
  const geometry::Camera camera = o.camera.empty() ? loaded.scenario.video.camera : loadCamera(camera_path);
  const fusion::TrajectorySpec& trajectory_spec = loaded.scenario.trajectory;
  if (trajectory_spec.anchor == fusion::Anchor::Start || loaded.aerodrome.runways.empty())
    throw ConfigError(loaded.scenario.source_file +
                      ": render needs a scenario landing on a runway of an aerodrome (trajectory.anchor: touchdown or runways)");
  const geometry::Runway& landing = trajectory_spec.runway;
  const pipeline::LocalFrame frame_l(landing);
  render::AirportSpec airport = pipeline::airportSpec(loaded.aerodrome, landing);
  airport.world.ground_cover = *render::parseGroundCover(loaded.render.ground_cover);  // checked at load
  airport.world.shoulder_m = loaded.render.shoulder_m;
  airport.world.blast_pad_m = loaded.render.blast_pad_m;
  const render::RunwaySpec& landing_l = airport.runways.front();
  // The four threshold corners, then the asset's other landmarks.
  const std::vector<render::Landmark> corners = pipeline::groundTruthLandmarks(airport, loaded.aerodrome, frame_l);
  const double ground_h_m = std::min(landing.threshold_h_m, landing.end_h_m);

  ResultDir dir(o.out);
  std::filesystem::create_directories(dir.file("frames"));
  writeConfigUsed(dir.file("config_used.yaml"), loaded.used);
  writeCameraUsed(dir.file("camera_used.yaml"), camera, camera_path);
  if (loaded.render.domain_randomization != 0) {
    writeTextFile(dir.file("randomization.json"),
                  randomizationJson(loaded.render.domain_randomization, loaded.render.randomization));
    std::fprintf(stderr, "render: render.domain_randomization=%llu drew:\n",
                 static_cast<unsigned long long>(loaded.render.domain_randomization));
    for (const DrawnValue& drawn : loaded.render.randomization)
      std::fprintf(stderr, "  %s=%s%s\n", drawn.key.c_str(), drawn.value.c_str(),
                   drawn.used ? "" : (" (not used: set to " + loaded.used.at(drawn.key) + ")").c_str());
  }

  const auto started = std::chrono::steady_clock::now();
  const render::RenderOptions options = renderOptions(loaded, o.backend, o.multisamples);
  const render::Scene scene = render::buildAirportScene(airport);
  std::optional<render::SceneRenderer> built;
  try {
    built.emplace(scene, camera.intrinsics, options);
  } catch (const render::RenderOptionError& e) {
    throw ConfigError((o.multisamples ? std::string("--msaa ") : std::string("render.msaa ")) +
                      std::to_string(options.multisamples) + ": " + e.what());
  }
  render::SceneRenderer& renderer = *built;
  if (!o.quiet) std::fprintf(stderr, "render: %s\n", renderer.context().description().c_str());

  std::FILE* truth_csv = std::fopen(dir.file("groundtruth.csv").c_str(), "w");
  std::FILE* frames_csv = std::fopen(dir.file("frames.csv").c_str(), "w");
  if (!truth_csv || !frames_csv) throw std::runtime_error(dir.file("groundtruth.csv") + ": cannot open for writing");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> truth_guard(truth_csv, &std::fclose);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> frames_guard(frames_csv, &std::fclose);
  std::fputs(pipeline::kGroundTruthCsvHeader, truth_csv);
  std::fputs(pipeline::kFramesCsvHeader, frames_csv);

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
    const geometry::CameraPose pose = pipeline::cameraPose(state, frame_l, camera.mount);
    const double above_ground_m = pipeline::cameraHeightAbove(state, camera.mount, ground_h_m);
    if (above_ground_m < 0.2) {
      char message[160];
      std::snprintf(message, sizeof message,
                    "t = %.2f s: the camera is %.2f m from the runway level (under the ground below 0.2 m)", state.t_s,
                    above_ground_m);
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
    const auto projections =
        render::projectLandmarks(camera.intrinsics, pose, corners, &scene, options.conditions.occluder);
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
    std::fputs(pipeline::groundTruthCsvRows(frame, state.t_s, projections).c_str(), truth_csv);
    std::fputs(pipeline::framesCsvRow(frame, state.t_s, std::string("frames/") + name, pose,
                                      pipeline::cameraHeightAbove(state, camera.mount, landing.threshold_h_m))
                   .c_str(),
               frames_csv);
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
