#include "hybridnav/app/commands.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "hybridnav/app/arguments.hpp"
#include "hybridnav/app/config.hpp"
#include "hybridnav/app/detector_commands.hpp"
#include "hybridnav/app/image_video.hpp"
#include "hybridnav/app/export_command.hpp"
#include "hybridnav/app/plots.hpp"
#include "hybridnav/app/render_command.hpp"
#include "hybridnav/app/report.hpp"
#include "hybridnav/app/replay.hpp"
#include "hybridnav/app/results.hpp"
#include "hybridnav/app/run_checks.hpp"
#include "hybridnav/app/scenario_loader.hpp"
#include "hybridnav/fusion/evaluation.hpp"
#include "hybridnav/fusion/gnss_files.hpp"
#include "hybridnav/fusion/montecarlo.hpp"
#include "hybridnav/fusion/simulation.hpp"
#include "hybridnav/geometry/rotation.hpp"
#include "hybridnav/vision/evaluation.hpp"

namespace hybridnav::app {
namespace {

struct Options {
  std::string scenario;
  std::string out;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;
  std::string sensors = "gnss,baro";
  std::string video = "geometry";
  std::string params;   // detector parameters (--video images)
  std::string backend = "osmesa";
  std::optional<int> msaa;
  bool save_frames = false;
  std::string replay;  ///< result folder whose run is repeated
  int runs = 100;
  int threads = 0;
  bool quiet = false;
  bool help = false;
};

const char* kCommonHelp =
    "  --scenario F      scenario YAML (default: assets/scenarios/lfbo_approach.yaml)\n"
    "  --seed N          run seed (default: the scenario's sim.seed)\n"
    "  --set KEY=VALUE   override a scenario key, repeatable (e.g. --set imu.class=B+,\n"
    "                    --set sim.errors=off, --set trajectory.segments.2.bank_deg=20)\n"
    "  --out DIR         result folder (required); written as DIR.partial, renamed when complete\n"
    "  --quiet           no progress on stderr\n"
    "  --help            this text\n";

const char* kSensorsHelp =
    "  --sensors LIST    comma list of gnss (tightly coupled pseudoranges, error-state EKF), baro (the\n"
    "                    third-order baro-inertial loop), wss (wheel speed sensors on the runway), video\n"
    "                    (angles of the runway corners, video.* keys), or none (free inertial).\n"
    "                    Default: gnss,baro.\n"
    "  --video geometry  video angles simulated from the true geometry with video.noise_px (default)\n"
    "  --video images    each video epoch rendered (render.* conditions, render.msaa), the detector run on\n"
    "                    it, tracking around the filter's predicted corners (cold start when it has none),\n"
    "                    its corners fed with its covariance; writes video.csv and approach.mp4\n"
    "  --params F        detector parameters for --video images (default assets/detector/msaa4.yaml,\n"
    "                    tuned for 4x anti-aliased frames)\n"
    "  --msaa N          samples per pixel of the rendered frames (default render.msaa, 4)\n"
    "  --backend B       osmesa (default) or egl\n"
    "  --save-frames     keep the rendered frames in DIR/images/ (a render folder eval-detector reads)\n";

const char* kReplayHelp =
    "  --replay DIR      repeat the run of result folder DIR exactly: its config_used.yaml (every key,\n"
    "                    numbers bit-exact), its sensors and seed; --seed S+k repeats run k of a\n"
    "                    montecarlo folder. Not with --scenario or --set.\n";

std::string simulateHelp() {
  return std::string(
             "usage: hybridnav simulate --out DIR [--scenario F] [--seed N] [--set KEY=VALUE]...\n"
             "Generates the trajectory truth and the raw sensor outputs:\n"
             "  truth.csv   truth at output.rate_hz (t_s since scenario start; deg, m, m/s, deg)\n"
             "  imu.csv     every IMU increment: body-frame dtheta (rad) and dv (m/s) over (t_s-dt_s, t_s]\n"
             "  baro.csv    baro altitude (ellipsoidal m) at baro.rate_hz\n"
             "  gnss.csv    pseudoranges of gnss.mode at gnss.rate_hz (t_s: seconds of GPS week)\n"
             "  wss.csv     wheel speeds (m/s) at wss.rate_hz, on the ground above the dead zone\n"
             "  video.csv   video.* landmarks' pixels from the geometry with their noise, at video.rate_hz\n"
             "              (landing scenarios)\n"
             "  config_used.yaml, segments.csv\n") +
         kReplayHelp + kCommonHelp;
}

std::string monteCarloHelp() {
  return std::string(
             "usage: hybridnav montecarlo --out DIR [--runs N] [--threads N] [--scenario F] [--seed S]\n"
             "                            [--sensors LIST] [--video geometry|images] [--set KEY=VALUE]...\n"
             "Runs the scenario N times (default 100) with seeds S, S+1, ... (run k is `hybridnav run --seed S+k`),\n"
             "new sensor errors, initial errors and GNSS start epoch (gnss.start_spread_s) per run, on every core.\n"
             "  --runs N          number of runs (default 100)\n"
             "  --threads N       worker threads (default: every core; with images each renders on its own)\n"
             "Writes summary.json and report.md (95th percentiles over all 1 Hz samples of all runs per window,\n"
             "against thesis Table 4; update counts and NIS per sensor), epoch_stats.csv (mean and RMS of the\n"
             "errors across runs per epoch), truth.csv, nav.csv, errors.csv and the sensors' files of the first\n"
             "run, config_used.yaml.\n") +
         kSensorsHelp + kCommonHelp;
}

std::string runHelp() {
  return std::string(
             "usage: hybridnav run --out DIR [--scenario F] [--seed N] [--sensors LIST] [--video geometry|images]\n"
             "                     [--set KEY=VALUE]...\n"
             "One navigation run: the INS mechanised from the simulated IMU, aided by LIST through the\n"
             "error-state EKF (closed loop unless filter.closed_loop=off).\n"
             "Writes truth.csv, nav.csv (same columns plus one-sigma columns, nan without a filter),\n"
             "errors.csv (nav minus truth: NED m, m/s, deg), summary.json and report.md (95th percentiles\n"
             "per window; update counts and NIS per sensor), epoch_stats.csv, config_used.yaml; with wss,\n"
             "wss.csv (t_s, wheel, speed, innovation, NIS, status); with video, video.csv (per frame and corner:\n"
             "predicted pixel and sigma, measured pixel and covariance, true pixel, innovation, NIS, status).\n") +
         kSensorsHelp + kReplayHelp + kCommonHelp;
}

Options parseOptions(const std::vector<std::string>& args, bool allow_sensors, bool allow_runs) {
  Options o;
  long seed = -1, runs = o.runs, threads = o.threads;
  Arguments a;
  a.text("--scenario", &o.scenario).text("--out", &o.out).list("--set", &o.sets).flag("--quiet", &o.quiet);
  a.integer("--seed", 0, 999999999999999L, &seed);
  double msaa = -1.0;
  if (allow_sensors) {
    a.text("--sensors", &o.sensors).text("--video", &o.video).text("--params", &o.params).text("--backend", &o.backend);
    a.number("--msaa", 0, 16, &msaa).flag("--save-frames", &o.save_frames);
  }
  if (allow_runs) a.integer("--runs", 1, 100000, &runs).integer("--threads", 1, 256, &threads);
  else a.text("--replay", &o.replay);
  a.parse(args);
  o.help = a.help();
  if (msaa >= 0.0) o.msaa = static_cast<int>(msaa);
  if (seed >= 0) o.seed = static_cast<std::uint64_t>(seed);
  o.runs = static_cast<int>(runs);
  o.threads = static_cast<int>(threads);
  return o;
}

fusion::SensorSet parseSensors(const std::string& list) {
  fusion::SensorSet set;
  if (list == "none" || list.empty()) return set;
  std::istringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "baro") set.baro = true;
    else if (item == "gnss") set.gnss = true;
    else if (item == "wss") set.wss = true;
    else if (item == "video") set.video = true;
    else throw ConfigError("--sensors: unknown sensor '" + item + "' (accepted: gnss, baro, wss, video, none)");
  }
  return set;
}

LoadedScenario load(const Options& o) {
  if (!o.replay.empty()) {
    if (!o.scenario.empty() || !o.sets.empty())
      throw ConfigError("--replay " + o.replay +
                        ": the scenario is the folder's config_used.yaml; --scenario and --set are not accepted with it");
    return loadUsedScenario((std::filesystem::path(o.replay) / "config_used.yaml").string(), o.seed);
  }
  std::vector<std::string> sets = o.sets;
  if (o.seed) sets.push_back("sim.seed=" + std::to_string(*o.seed));
  return loadScenario(o.scenario.empty() ? defaultScenarioPath() : o.scenario, sets);
}

std::function<void(double)> progressPrinter(const std::string& label, bool quiet) {
  if (quiet) return {};
  const bool tty = isatty(2) != 0;
  auto last = std::make_shared<int>(-1);
  return [label, tty, last](double fraction) {
    const int percent = static_cast<int>(fraction * 100.0);
    if (percent == *last || (!tty && percent % 10 != 0)) return;
    *last = percent;
    std::fprintf(stderr, tty ? "\r%s: %3d%%" : "%s: %d%%\n", label.c_str(), percent);
    if (tty && percent >= 100) std::fputc('\n', stderr);
  };
}

void writeSegments(const std::string& path, const fusion::Trajectory& trajectory) {
  std::string text = "index,kind,t_start_s,t_end_s\n";
  const auto& segs = trajectory.segments();
  for (std::size_t i = 0; i < segs.size(); ++i) {
    char line[128];
    std::snprintf(line, sizeof line, "%zu,%s,%.4f,%.4f\n", i, fusion::segmentKindName(segs[i].kind),
                  segs[i].t_start_s, segs[i].t_end_s);
    text += line;
  }
  writeTextFile(path, text);
}

std::string commandLine(const std::string& command, const std::vector<std::string>& args) {
  std::string line = "build/bin/hybridnav " + command;
  for (const auto& a : args) line += " " + (a.find_first_of(" *?[]'\"$") == std::string::npos ? a : "'" + a + "'");
  return line;
}

enum class Mode { Simulate, Run, MonteCarlo };

int simulateRunOrMonteCarlo(const std::vector<std::string>& args, Mode mode) {
  const char* name = mode == Mode::Simulate ? "simulate" : mode == Mode::Run ? "run" : "montecarlo";
  const Options o = parseOptions(args, mode != Mode::Simulate, mode == Mode::MonteCarlo);
  if (o.help) {
    std::cout << (mode == Mode::Simulate ? simulateHelp() : mode == Mode::Run ? runHelp() : monteCarloHelp());
    return 0;
  }
  if (o.out.empty()) throw ConfigError(std::string(name) + ": --out DIR is required (see --help)");
  const std::optional<ReplayRecord> replayed =
      o.replay.empty() ? std::nullopt : std::optional<ReplayRecord>(readReplayRecord(o.replay));
  const bool sensors_given = std::find(args.begin(), args.end(), "--sensors") != args.end();
  const std::string sensor_list = replayed && !sensors_given ? replayed->sensors : o.sensors;
  const fusion::SensorSet sensors = mode != Mode::Simulate ? parseSensors(sensor_list) : fusion::SensorSet{};
  const auto started = std::chrono::steady_clock::now();
  const LoadedScenario loaded = load(o);
  ResultDir dir(o.out);
  fusion::RunOptions options;
  options.sensors = sensors;
  options.keep_imu = mode == Mode::Simulate;
  options.simulate_sensors = mode == Mode::Simulate;
  if (o.video != "geometry" && o.video != "images")
    throw ConfigError("--video '" + o.video + "': accepted geometry (angles simulated from the geometry) or images "
                      "(rendered frames through the detector)");
  const bool images = sensors.video && o.video == "images";
  if (!images && (o.save_frames || !o.params.empty() || o.msaa))
    throw ConfigError("--save-frames, --params and --msaa go with --sensors ...,video --video images");
  if (sensors.video && loaded.scenario.trajectory.anchor == fusion::Anchor::Start)
    throw ConfigError(loaded.scenario.source_file +
                      ": --sensors video needs a scenario landing on a runway (trajectory.anchor: touchdown or runways)");
  if (images) {
    // The image-based source replaces the geometry one.
    options.sensors.video = false;
    ImageVideoOptions image_options;
    image_options.params_file = o.params;
    image_options.backend = o.backend;
    image_options.multisamples = o.msaa;
    if (o.save_frames) image_options.frames_dir = dir.file("images");
    image_options.movie_path = dir.file("approach.mp4");
    options.extra_sources.push_back(imageVideoFactory(loaded, image_options));
  }
  options.progress = mode == Mode::MonteCarlo ? std::function<void(double)>{} : progressPrinter(name, o.quiet);
  std::optional<fusion::Trajectory> built;
  std::vector<fusion::RunResult> runs;
  std::vector<std::uint64_t> seeds;
  try {
    built.emplace(loaded.scenario.trajectory);
    if (mode == Mode::MonteCarlo) {
      fusion::MonteCarloOptions mc;
      mc.runs = o.runs;
      mc.threads = o.threads;
      mc.run = options;
      const auto printer = progressPrinter("montecarlo", o.quiet);
      if (printer) mc.progress = [printer](int done, int total) { printer(static_cast<double>(done) / total); };
      fusion::MonteCarloResult campaign = fusion::runMonteCarlo(loaded.scenario, *built, mc);
      runs = std::move(campaign.runs);
      seeds = std::move(campaign.seeds);
    } else {
      runs.push_back(fusion::runScenario(loaded.scenario, *built, options));
      seeds.push_back(loaded.scenario.seed);
    }
  } catch (const std::invalid_argument& e) {
    throw ConfigError(loaded.scenario.source_file + ": " + e.what());
  }
  for (std::size_t k = 0; k < runs.size(); ++k) {
    requireFiniteRun(runs[k], seeds[k]);
    gnssCoverageLoss(loaded, runs[k], seeds[k]);  // throws when the file does not cover the run's start
  }
  if (replayed) checkReplay(*replayed, seeds, runs);
  dir.addJson(runRecordJson(args, sensor_list, seeds, runs));
  const fusion::Trajectory& trajectory = *built;
  if (images && o.save_frames) writeConfigUsed(dir.file("images/config_used.yaml"), loaded.used);
  const fusion::RunResult& first = runs.front();
  writeNavCsv(dir.file("truth.csv"), first.truth, false);
  writeConfigUsed(dir.file("config_used.yaml"), loaded.used, drawsComment(seeds, runs));
  writeSegments(dir.file("segments.csv"), trajectory);
  for (const auto& [source, outputs] : first.source_outputs)
    for (const auto& [file, text] : outputs.files) writeTextFile(dir.file(file), text);
  if (mode == Mode::Simulate) {
    writeImuCsv(dir.file("imu.csv"), first.imu);
    writeBaroCsv(dir.file("baro.csv"), first.baro_t_s, first.baro_h_m);
    writeGnssCsv(dir.file("gnss.csv"), first.gnss);
  } else {
    writeNavCsv(dir.file("nav.csv"), first.nav, true, first.sigma);
    writeErrorsCsv(dir.file("errors.csv"), first.truth, first.nav);
    writeEpochStatsCsv(dir.file("epoch_stats.csv"), fusion::epochStats(runs));
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    writeTextFile(dir.file("summary.json"), summaryJson(loaded, trajectory, runs, sensors, wall));
    writeTextFile(dir.file("report.md"),
                  reportMarkdown(loaded, trajectory, runs, sensors, wall, commandLine(name, args)) +
                      writeResultPlots(dir.file("plots"), runs, o.quiet));
  }
  dir.commit(name);
  if (!o.quiet) std::fprintf(stderr, "wrote %s\n", dir.finalPath().c_str());
  return 0;
}

}  // namespace

bool isInputError(const std::exception& e) {
  return dynamic_cast<const ConfigError*>(&e) != nullptr || dynamic_cast<const std::invalid_argument*>(&e) != nullptr ||
         dynamic_cast<const fusion::gnss::NavigationFileError*>(&e) != nullptr ||
         dynamic_cast<const vision::ImageFileError*>(&e) != nullptr;
}

std::string programUsage() {
  return "usage: hybridnav <command> [options]   (hybridnav <command> --help for its options)\n"
         "commands:\n"
         "  simulate       trajectory truth and raw sensor files (IMU, baro, GNSS, wheel speeds, video)\n"
         "  run            one navigation run: the INS aided by GNSS, baro, wheel speeds and video (from the\n"
         "                 geometry or from rendered images through the detector) through the EKF\n"
         "  montecarlo     N runs with new seeds in parallel, thesis-style statistics per flight phase\n"
         "  render         offscreen approach images (PNG) and their ground-truth corners\n"
         "  detect         runway corners of one image (JSON on stdout)\n"
         "  eval-detector  detector statistics on a rendered sequence against its ground truth\n"
         "  tune           grid search of the detector parameters on rendered sequences\n"
         "  export         tracks as KML or GeoJSON, rendered sequences as COCO keypoints or LARD labels\n"
         "  --version      the version and the git commit it was built from\n"
         "  --help         this list\n"
         "exit code (every command): 0 done; 2 bad input of any kind (option, scenario key, value, file),\n"
         "with one line on stderr naming the file, key or value and what is accepted, and no result\n"
         "folder written or replaced; 1 an internal failure (a bug: please report it).\n";
}

namespace {

int dispatch(const std::string& command, const std::vector<std::string>& args) {
  try {
    if (command == "simulate") return simulateRunOrMonteCarlo(args, Mode::Simulate);
    if (command == "run") return simulateRunOrMonteCarlo(args, Mode::Run);
    if (command == "montecarlo") return simulateRunOrMonteCarlo(args, Mode::MonteCarlo);
    if (command == "render") return renderCommand(args);
    if (command == "detect") return detectCommand(args);
    if (command == "eval-detector") return evalDetectorCommand(args);
    if (command == "tune") return tuneCommand(args);
    if (command == "export") return exportCommand(args);
    std::cerr << "hybridnav: unknown command '" << command
              << "' (accepted: simulate, run, montecarlo, render, detect, eval-detector, tune, export; see hybridnav "
                 "--help)\n";
    return 2;
  } catch (const std::exception& e) {
    if (!isInputError(e)) throw;  // an internal failure: main() reports it, exit code 1
    std::cerr << "hybridnav " << command << ": error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace

int runCommand(const std::string& command, const std::vector<std::string>& args) {
  // Every command's --help ends with the exit-code rule.
  const bool help = std::find(args.begin(), args.end(), "--help") != args.end() ||
                    std::find(args.begin(), args.end(), "-h") != args.end();
  if (help) {
    const int code = dispatch(command, args);
    if (code == 0)
      std::cout << "Exit code: 0 done; 2 bad input (option, key, value or file), with one line on stderr naming\n"
                   "it and what is accepted, and no result folder written or replaced; 1 internal failure.\n";
    return code;
  }
  return dispatch(command, args);
}

}  // namespace hybridnav::app
