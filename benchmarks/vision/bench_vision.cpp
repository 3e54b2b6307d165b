// Runway detector speed at 1280 x 1024 on one core (OpenCV threads off):
// cold start on the whole image and tracking from predicted corners, on the
// stored rendered LFBO frames of tests/data/lfbo_frames (4.4 km, 2.3 km and
// 750 m from the threshold). Targets (docs/detector.md#speed): cold >= 15 frames/s,
// tracking >= 50 frames/s. The *Area benchmarks add what the MSAA campaign's
// base parameters switch on for anti-aliased frames (far_end_by_grey and
// area_edges, with refine_blur_sigma_px 0.4 as tuned). Run: build/bin/bench_vision
//
// At full HD (the *1080p benchmarks, built with the app library): the shipped
// defaults (assets/detector/msaa4.yaml, what `detect` uses without --params) on
// the frames of tests/data/lfbo_frames_1080p, the default approach rendered
// with assets/cameras/cockpit_1080p.yaml at 4.4 km, 2.3 km, 750 m from the
// threshold and on the roll-out. Targets: cold start at most 100 ms, tracking
// at most 20 ms per frame on one core.
#include <benchmark/benchmark.h>

#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "hybridnav/vision/detector.hpp"
#include "hybridnav/vision/evaluation.hpp"
#ifdef HYBRIDNAV_BENCH_APP
#include "hybridnav/app/detector_params.hpp"
#include "hybridnav/app/image_video.hpp"
#include "hybridnav/app/process_memory.hpp"
#endif

namespace {

using namespace hybridnav;

const vision::Sequence& sequence(const std::string& folder) {
  static std::map<std::string, vision::Sequence> loaded;
  auto it = loaded.find(folder);
  if (it == loaded.end())
    it = loaded.emplace(folder, vision::loadSequence(std::string(HYBRIDNAV_SOURCE_DIR) + "/tests/data/" + folder)).first;
  return it->second;
}

const cv::Mat& image(const std::string& folder, std::size_t i) {
  static std::map<std::string, std::vector<cv::Mat>> images;
  std::vector<cv::Mat>& v = images[folder];
  if (v.empty())
    for (const auto& f : sequence(folder).frames) v.push_back(vision::readImage(f.image_path));
  return v.at(i);
}

/// The navigation prediction of a tracking frame: the truth off by (1.5, -1) px, sigma 3 px.
std::vector<vision::CornerPrior> priors(const vision::Sequence& s, std::size_t i) {
  std::vector<vision::CornerPrior> out;
  for (int c = 0; c < geometry::kRunwayCornerCount; ++c) {
    const auto& t = s.frames.at(i).truth[static_cast<std::size_t>(c)];
    if (t.visible)
      out.push_back({static_cast<geometry::RunwayCorner>(c), t.uv + Eigen::Vector2d(1.5, -1.0),
                     Eigen::Matrix2d::Identity() * 9.0});
  }
  return out;
}

/// Detects on frame state.range(0) of the stored sequence `folder`, cold or
/// tracking from priors(); the label names the frame's size and range.
void measure(benchmark::State& state, const vision::RunwayDetector& detector, const std::string& folder,
             bool tracking) {
  const std::size_t i = static_cast<std::size_t>(state.range(0));
  const vision::Sequence& s = sequence(folder);
  const cv::Mat& frame = image(folder, i);
  const auto prior = tracking ? priors(s, i) : std::vector<vision::CornerPrior>{};
  std::size_t corners = 0;
  for (auto _ : state) {
    const vision::Detection d = detector.detect(frame, prior);
    corners = d.corners.size();
    benchmark::DoNotOptimize(corners);
  }
  state.counters["corners"] = static_cast<double>(corners);
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(std::to_string(frame.cols) + "x" + std::to_string(frame.rows) + ", " +
                 std::to_string(static_cast<int>(s.frames.at(i).distance_to_threshold_m)) + " m to the threshold");
}

void run(benchmark::State& state, bool tracking, bool area = false) {
  vision::DetectorParams params;
  if (area) {
    params.far_end_by_grey = 1;
    params.area_edges = 1;
    params.refine_blur_sigma_px = 0.4;
  }
  measure(state, vision::RunwayDetector(params), "lfbo_frames", tracking);
}

void BM_DetectCold(benchmark::State& state) { run(state, false); }
void BM_DetectTracking(benchmark::State& state) { run(state, true); }
void BM_DetectColdArea(benchmark::State& state) { run(state, false, true); }
void BM_DetectTrackingArea(benchmark::State& state) { run(state, true, true); }

#ifdef HYBRIDNAV_BENCH_APP
void run1080p(benchmark::State& state, bool tracking, bool markings = true) {
  vision::DetectorParams params = app::loadDetectorParams(app::defaultDetectorParamsPath());
  if (!markings) params.markings = 0;
  measure(state, vision::RunwayDetector(params), "lfbo_frames_1080p", tracking);
}
void BM_Detect1080pCold(benchmark::State& state) { run1080p(state, false); }
void BM_Detect1080pTracking(benchmark::State& state) { run1080p(state, true); }
// Without the painted markings' verification (markings 0): its cost.
void BM_Detect1080pColdNoMarkings(benchmark::State& state) { run1080p(state, false, false); }
void BM_Detect1080pTrackingNoMarkings(benchmark::State& state) { run1080p(state, true, false); }
BENCHMARK(BM_Detect1080pCold)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Detect1080pTracking)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Detect1080pColdNoMarkings)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Detect1080pTrackingNoMarkings)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

// Frames 1..3 of the stored sequence (frame 0 has no runway in view).
BENCHMARK(BM_DetectCold)->DenseRange(1, 3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DetectTracking)->DenseRange(1, 3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DetectColdArea)->DenseRange(1, 3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DetectTrackingArea)->DenseRange(1, 3)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
#ifdef HYBRIDNAV_BENCH_APP
  hybridnav::app::keepFreedFrameMemory();  // as the hybridnav program does
#endif
  cv::setNumThreads(1);  // one core: OpenCV's own thread pool off
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
