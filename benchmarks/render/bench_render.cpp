// Render plus read-back time of one 1280 x 1024 frame (the cockpit camera).
//
//   build-render/bin/bench_render --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// The airport scene is laid out as the program lays out LFBO (two parallel
// 3.3 km runways 300 m apart with their markings, taxiways, apron, terminal,
// textured fields, roads and the town beyond), seen on a 3 degree slope.
// Arguments: MSAA samples, distance to the threshold (m; 0: on the runway).
// Also: CAT I fog frames, the camera effects (noise, blur) alone, one report figure.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "hybridnav/geometry/camera.hpp"
#include "hybridnav/geometry/rotation.hpp"
#include "hybridnav/render/plots.hpp"
#include "hybridnav/render/renderer.hpp"
#include "hybridnav/render/scene.hpp"
#ifdef HYBRIDNAV_BENCH_APP
#include "hybridnav/app/process_memory.hpp"
#endif

namespace {

using hybridnav::geometry::kDegToRad;
namespace render = hybridnav::render;

hybridnav::geometry::CameraIntrinsics cockpit() {
  hybridnav::geometry::CameraIntrinsics k;  // defaults: 1280 x 1024, 45 deg horizontal
  return k;
}

render::AirportSpec airport() {
  render::AirportSpec spec;
  spec.runways.push_back(render::RunwaySpec{.designator = "14R",
                                            .reverse_designator = "32L",
                                            .threshold_l = {0.0, 0.0, 0.0},
                                            .end_l = {3350.0, 0.0, 1.0},
                                            .width_m = 45.0});
  spec.runways.push_back(render::RunwaySpec{.designator = "14L",
                                            .reverse_designator = "32R",
                                            .threshold_l = {1077.0, -300.0, 0.3},
                                            .end_l = {4077.0, -300.0, 0.6},
                                            .width_m = 45.0});
  for (double s = 0.0; s <= 3400.0; s += 560.0)
    spec.taxiways.push_back({"link", {{s, 0.0, 0.0}, {s, -150.0, 0.0}}, 18.0});
  spec.taxiways.push_back({"parallel", {{-60.0, -150.0, 0.0}, {3410.0, -150.0, 0.0}}, 23.0});
  spec.aprons.push_back(
      {"apron", {{1000.0, -480.0, 0.0}, {2300.0, -480.0, 0.0}, {2300.0, -720.0, 0.0}, {1000.0, -720.0, 0.0}}});
  for (int k = 0; k < 8; ++k) {
    render::BuildingSpec b;
    b.base_centre_l = {1050.0 + 160.0 * k, -780.0, 0.0};
    b.length_m = 140.0;
    b.height_m = 15.0;
    spec.buildings.push_back(b);
  }
  render::addSyntheticSurroundings(spec);
  return spec;
}

hybridnav::geometry::CameraPose approachPose(double distance_m) {
  hybridnav::geometry::CameraMount mount;
  mount.pitch_rad = -5.0 * kDegToRad;
  mount.lever_arm_b = {18.0, 0.0, -3.5};
  const Eigen::Vector3d body = distance_m > 0.0
                                   ? Eigen::Vector3d(-distance_m, 0.0, -distance_m * std::tan(3.0 * kDegToRad))
                                   : Eigen::Vector3d(800.0, 0.0, 0.0);
  const double pitch = distance_m > 0.0 ? 2.5 * kDegToRad : 0.0;
  return hybridnav::geometry::CameraPose::fromBody(body, hybridnav::geometry::eulerToDcmBodyToLevel(0.0, pitch, 0.0),
                                                   mount);
}

void renderFrame(benchmark::State& state, const render::Scene& scene, render::Backend backend,
                 const render::Conditions& conditions = {}) {
  render::RenderOptions options;
  options.conditions = conditions;
  options.backend = backend;
  options.multisamples = static_cast<int>(state.range(0));
  render::SceneRenderer renderer(scene, cockpit(), options);
  render::RgbImage image;
  const auto pose = approachPose(static_cast<double>(state.range(1)));
  renderer.render(pose, image);  // shaders compiled, textures uploaded
  // The camera moves between frames (7 m, one video period at approach
  // speed), as in a sequence: no frame is a repeat of the previous one.
  const double distance = static_cast<double>(state.range(1));
  int frame = 0;
  for (auto _ : state) {
    const double d = distance > 0.0 ? distance - 7.0 * (frame % 8) : 0.0;
    auto moved = approachPose(d);
    if (distance <= 0.0) moved.position_l.x() += 7.0 * (frame % 8);
    renderer.render(moved, image);
    benchmark::DoNotOptimize(image.rgb.data());
    ++frame;
  }
  state.SetLabel(renderer.context().description());
}

void BM_AirportOsmesa(benchmark::State& state) {
  static const render::Scene scene = render::buildAirportScene(airport());
  renderFrame(state, scene, render::Backend::OSMesa);
}

void BM_AirportEgl(benchmark::State& state) {
  if (!render::OffscreenContext::available(render::Backend::Egl)) {
    state.SkipWithError("EGL unavailable");
    return;
  }
  static const render::Scene scene = render::buildAirportScene(airport());
  renderFrame(state, scene, render::Backend::Egl);
}

/// CAT I fog: one more (untextured) depth pass, the range image and the blend.
void BM_AirportFogOsmesa(benchmark::State& state) {
  static const render::Scene scene = render::buildAirportScene(airport());
  render::Conditions fog;
  fog.visibility_m = render::kRvrCat1_m;
  renderFrame(state, scene, render::Backend::OSMesa, fog);
}

/// Exposure, 1 px blur and 2 DN noise on a 1280 x 1024 frame (no GL).
void BM_SensorEffects(benchmark::State& state) {
  render::RgbImage image;
  image.width = 1280;
  image.height = 1024;
  image.rgb.assign(1280 * 1024 * 3, 100);
  render::Conditions c;
  c.exposure_ev = 0.3;
  c.blur_sigma_px = static_cast<double>(state.range(0)) / 10.0;
  c.noise_sigma_dn = 2.0;
  std::uint64_t frame = 0;
  for (auto _ : state) {
    render::applySensorEffects(image, c, frame++);
    benchmark::DoNotOptimize(image.rgb.data());
  }
}

/// One 960 x 420 report figure of 3 x 4000 points (the plotter reused).
void BM_Plot(benchmark::State& state) {
  std::vector<double> t, e, s;
  for (int i = 0; i < 4000; ++i) t.push_back(0.1 * i), e.push_back(std::sin(0.01 * i)), s.push_back(1.0);
  render::PlotRenderer plotter(960, 420);
  const render::PlotSpec spec = render::errorSigmaPlot("north", "m", t, e, s);
  plotter.render(spec);  // fonts and shaders
  for (auto _ : state) benchmark::DoNotOptimize(plotter.render(spec).rgb.data());
}

void BM_BareRunwayOsmesa(benchmark::State& state) {
  static const render::Scene scene = [] {
    render::Scene s;
    render::addRunwayMarkings(s, airport().runways.front());
    return s;
  }();
  renderFrame(state, scene, render::Backend::OSMesa);
}

}  // namespace

BENCHMARK(BM_AirportOsmesa)
    ->Args({0, 5000})
    ->Args({0, 2000})
    ->Args({0, 500})
    ->Args({0, 0})
    ->Args({2, 2000})
    ->Args({4, 5000})
    ->Args({4, 2000})
    ->Args({4, 500})
    ->Args({4, 0})
    ->ArgNames({"msaa", "distance_m"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_AirportEgl)
    ->Args({0, 2000})
    ->ArgNames({"msaa", "distance_m"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_BareRunwayOsmesa)
    ->Args({0, 2000})
    ->ArgNames({"msaa", "distance_m"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_AirportFogOsmesa)
    ->Args({0, 2000})
    ->Args({0, 500})
    ->Args({4, 500})
    ->ArgNames({"msaa", "distance_m"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SensorEffects)->Arg(0)->Arg(10)->ArgName("blur_decipx")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Plot)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
#ifdef HYBRIDNAV_BENCH_APP
  hybridnav::app::keepFreedFrameMemory();  // as the hybridnav program does
#endif
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
