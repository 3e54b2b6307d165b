#include "hybridnav/app/commands.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "hybridnav/app/arguments.hpp"
#include "hybridnav/app/campaign.hpp"
#include "hybridnav/app/config.hpp"
#include "hybridnav/app/detector_commands.hpp"
#include "hybridnav/app/export_command.hpp"
#include "hybridnav/app/image_video.hpp"
#include "hybridnav/app/parallel.hpp"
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
#include "hybridnav/fusion/run_record.hpp"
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
  bool resume = false;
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
             "usage: hybridnav montecarlo --out DIR [--runs N] [--threads N] [--resume] [--scenario F] [--seed S]\n"
             "                            [--sensors LIST] [--video geometry|images] [--set KEY=VALUE]...\n"
             "       mpirun -np R hybridnav montecarlo ...   (the runs spread over R MPI ranks)\n"
             "Runs the scenario N times (default 100) with seeds S, S+1, ... (run k is `hybridnav run --seed S+k`),\n"
             "new sensor errors, initial errors and GNSS start epoch (gnss.start_spread_s) per run, on every core.\n"
             "  --runs N          number of runs (default 100)\n"
             "  --threads N       worker threads per process (default: every core; under MPI the cores of the\n"
             "                    machine shared among its ranks; with images each run renders on its own)\n"
             "  --resume          complete the unfinished campaign in DIR.partial: the runs recorded there are\n"
             "                    kept, the others (failed, or never run) are run; same scenario, options and build\n"
             "Each run is recorded in DIR.partial/runs/ as it ends; the statistics are pooled from the records in\n"
             "seed order once all N are there, the same whichever ranks ran them. A failed run is listed with its\n"
             "seed and error and the campaign exits 1 naming the missing seeds, DIR.partial kept for --resume\n"
             "(docs/campaigns.md). Writes summary.json and report.md (95th percentiles over all 1 Hz samples of\n"
             "all runs per window, against thesis Table 4; update counts and NIS per sensor), epoch_stats.csv\n"
             "(mean and RMS of the errors across runs per epoch), truth.csv, nav.csv, errors.csv and the sensors'\n"
             "files of the first run, config_used.yaml, campaign.json (configuration, ranks, time per phase).\n") +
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
  if (allow_runs)
    a.integer("--runs", 1, 100000, &runs).integer("--threads", 1, 256, &threads).flag("--resume", &o.resume);
  else
    a.text("--replay", &o.replay);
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

const char* commandName(Mode mode) {
  return mode == Mode::Simulate ? "simulate" : mode == Mode::Run ? "run" : "montecarlo";
}

/// A command's options, scenario and run options, checked; the parts that
/// write into the result folder (image source) are added once it exists.
struct Prepared {
  Options o;
  /// The run record of --replay DIR, when given.
  std::optional<ReplayRecord> replayed;
  /// As given to --sensors, or the replayed folder's.
  std::string sensor_list;
  fusion::SensorSet sensors;
  LoadedScenario loaded;
  fusion::RunOptions options;
  bool images = false;
  ImageVideoOptions image_options;
};

Prepared prepare(const std::vector<std::string>& args, Mode mode) {
  Prepared p;
  p.o = parseOptions(args, mode != Mode::Simulate, mode == Mode::MonteCarlo);
  const Options& o = p.o;
  if (o.help) return p;
  if (o.out.empty()) throw ConfigError(std::string(commandName(mode)) + ": --out DIR is required (see --help)");
  if (!o.replay.empty()) p.replayed = readReplayRecord(o.replay);
  const bool sensors_given = std::find(args.begin(), args.end(), "--sensors") != args.end();
  p.sensor_list = p.replayed && !sensors_given ? p.replayed->sensors : o.sensors;
  p.sensors = mode != Mode::Simulate ? parseSensors(p.sensor_list) : fusion::SensorSet{};
  p.loaded = load(o);
  fusion::RunOptions& options = p.options;
  options.sensors = p.sensors;
  options.keep_imu = mode == Mode::Simulate;
  options.simulate_sensors = mode == Mode::Simulate;
  if (o.video != "geometry" && o.video != "images")
    throw ConfigError("--video '" + o.video + "': accepted geometry (angles simulated from the geometry) or images "
                      "(rendered frames through the detector)");
  p.images = p.sensors.video && o.video == "images";
  if (!p.images && (o.save_frames || !o.params.empty() || o.msaa))
    throw ConfigError("--save-frames, --params and --msaa go with --sensors ...,video --video images");
  if (p.sensors.video && p.loaded.scenario.trajectory.anchor == fusion::Anchor::Start)
    throw ConfigError(
        p.loaded.scenario.source_file +
        ": --sensors video needs a scenario landing on a runway (trajectory.anchor: touchdown or runways)");
  if (p.images) {
    // The image-based source replaces the geometry one.
    options.sensors.video = false;
    p.image_options.params_file = o.params;
    p.image_options.backend = o.backend;
    p.image_options.multisamples = o.msaa;
    imageVideoFactory(p.loaded, p.image_options);  // checks the parameters and the renderer now
  }
  return p;
}

/// The image source, writing its frames and movie into the result folder.
void addImageSource(Prepared& p, const std::function<std::string(const std::string&)>& file) {
  if (!p.images) return;
  if (p.o.save_frames) p.image_options.frames_dir = file("images");
  p.image_options.movie_path = file("approach.mp4");
  p.options.extra_sources.push_back(imageVideoFactory(p.loaded, p.image_options));
}

fusion::Trajectory buildTrajectory(const LoadedScenario& loaded) {
  try {
    return fusion::Trajectory(loaded.scenario.trajectory);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(loaded.scenario.source_file + ": " + e.what());
  }
}

/// The result files of `run`, `simulate` and `montecarlo` from the runs of
/// `seeds`, the first one's tracks; each run is checked first (run_checks.hpp).
void writeResults(ResultDir& dir, const Prepared& p, Mode mode, const fusion::Trajectory& trajectory,
                  const std::vector<std::uint64_t>& seeds, const std::vector<fusion::RunResult>& runs,
                  std::chrono::steady_clock::time_point started, const std::vector<std::string>& args) {
  const LoadedScenario& loaded = p.loaded;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    requireFiniteRun(runs[k], seeds[k]);
    gnssCoverageLoss(loaded, runs[k], seeds[k]);  // throws when the file does not cover the run's start
  }
  if (p.replayed) checkReplay(*p.replayed, seeds, runs);
  dir.addJson(runRecordJson(args, p.sensor_list, seeds, runs));
  if (p.images && p.o.save_frames) writeConfigUsed(dir.file("images/config_used.yaml"), loaded.used);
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
    writeTextFile(dir.file("summary.json"), summaryJson(loaded, trajectory, runs, p.sensors, wall));
    writeTextFile(dir.file("report.md"),
                  reportMarkdown(loaded, trajectory, runs, p.sensors, wall, commandLine(commandName(mode), args)) +
                      writeResultPlots(dir.file("plots"), runs, p.o.quiet));
  }
}

int simulateOrRun(const std::vector<std::string>& args, Mode mode) {
  const auto started = std::chrono::steady_clock::now();
  Prepared p = prepare(args, mode);
  if (p.o.help) {
    std::cout << (mode == Mode::Simulate ? simulateHelp() : runHelp());
    return 0;
  }
  ResultDir dir(p.o.out);
  addImageSource(p, [&](const std::string& name) { return dir.file(name); });
  p.options.progress = progressPrinter(commandName(mode), p.o.quiet);
  const fusion::Trajectory trajectory = buildTrajectory(p.loaded);
  std::vector<fusion::RunResult> runs;
  try {
    runs.push_back(fusion::runScenario(p.loaded.scenario, trajectory, p.options));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(p.loaded.scenario.source_file + ": " + e.what());
  }
  writeResults(dir, p, mode, trajectory, {p.loaded.scenario.seed}, runs, started, args);
  dir.commit(commandName(mode));
  if (!p.o.quiet) std::fprintf(stderr, "wrote %s\n", dir.finalPath().c_str());
  return 0;
}

/// What decides the numbers of a campaign's runs: every scenario key used
/// (the seed included) and the options of the sources; a campaign resumes
/// only with the same.
std::string campaignConfiguration(const Prepared& p) {
  std::string text;
  for (const auto& [key, value] : p.loaded.used) text += key + ": " + value + "\n";
  std::string sensors;
  for (const auto& [on, name] : {std::pair{p.sensors.gnss, "gnss"}, std::pair{p.sensors.baro, "baro"},
                                 std::pair{p.sensors.wss, "wss"}, std::pair{p.sensors.video, "video"}})
    if (on) sensors.append(sensors.empty() ? "" : ",").append(name);
  text +=
      "--sensors: " + (sensors.empty() ? "none" : sensors) + "\n--video: " + (p.sensors.video ? p.o.video : "-") + "\n";
  if (p.images) {
    const std::string params = p.o.params.empty() ? defaultDetectorParamsPath() : p.o.params;
    std::ifstream in(params, std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fusion::fnv1a64(bytes.str())));
    text += std::string("--params (FNV-1a of the file): ") + hash +
            "\n--msaa: " + (p.o.msaa ? std::to_string(*p.o.msaa) : "render.msaa") + "\n--backend: " + p.o.backend +
            "\n";
  }
  return text;
}

/// `montecarlo`, in one process or over the ranks of an MPI job (campaign.hpp).
int monteCarlo(const std::vector<std::string>& args) {
  const auto started = std::chrono::steady_clock::now();
  const World& world = World::get();
  Prepared p;
  CampaignTestHooks hooks;
  together(world, [&] {
    p = prepare(args, Mode::MonteCarlo);
    if (!p.o.help) hooks = CampaignTestHooks::fromEnvironment();
  });
  if (p.o.help) {
    if (world.root()) std::cout << monteCarloHelp();
    return 0;
  }
  std::optional<fusion::Trajectory> trajectory;
  const PhaseTimer trajectory_time;
  together(world, [&] {
    try {
      p.loaded.scenario.validate();
    } catch (const std::invalid_argument& e) {
      throw ConfigError(p.loaded.scenario.source_file + ": " + e.what());
    }
    trajectory.emplace(buildTrajectory(p.loaded));
  });
  CampaignSpec spec;
  spec.trajectory = trajectory_time.elapsed();
  spec.out = p.o.out;
  spec.resume = p.o.resume;
  spec.runs = p.o.runs;
  spec.threads = p.o.threads;
  spec.quiet = p.o.quiet;
  spec.first_seed = p.loaded.scenario.seed;
  spec.configuration = campaignConfiguration(p);
  spec.progress = progressPrinter("montecarlo", p.o.quiet);
  Campaign campaign(world, spec);
  together(world, [&] { addImageSource(p, [&](const std::string& name) { return campaign.file(name); }); });
  campaign.run(p.loaded.scenario, *trajectory, p.options, hooks);
  onRoot(world, [&] {
    const std::vector<fusion::RunResult> runs = campaign.pooledRuns();
    std::vector<std::uint64_t> seeds;
    for (int k = 0; k < spec.runs; ++k) seeds.push_back(spec.first_seed + static_cast<std::uint64_t>(k));
    const PhaseTimer writing;
    // The result is that of the campaign straight through: report.md's command omits --resume.
    std::vector<std::string> reproduce = args;
    std::erase(reproduce, "--resume");
    writeResults(campaign.dir(), p, Mode::MonteCarlo, *trajectory, seeds, runs, started, reproduce);
    campaign.addPhase("statistics_and_write", writing.elapsed());
    campaign.commit("montecarlo");
    if (!p.o.quiet) std::fprintf(stderr, "wrote %s\n", campaign.dir().finalPath().c_str());
  });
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
         "  montecarlo     N runs with new seeds on every core or MPI rank (resumable), thesis-style\n"
         "                 statistics per flight phase\n"
         "  render         offscreen approach images (PNG) and their ground-truth corners\n"
         "  detect         runway corners of one image (JSON on stdout)\n"
         "  eval-detector  detector statistics on a rendered sequence against its ground truth, or on\n"
         "                 labelled photographs (--images DIR --labels F)\n"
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
    if (command == "montecarlo") return monteCarlo(args);
    if (command == "eval-detector") return evalDetectorCommand(args);
    if (command == "tune") return tuneCommand(args);
    if (launchedTasks() > 1)
      throw ConfigError("'" + command +
                        "' runs in one process: start it without mpirun or srun (montecarlo, "
                        "eval-detector and tune spread over MPI ranks)");
    if (command == "simulate") return simulateOrRun(args, Mode::Simulate);
    if (command == "run") return simulateOrRun(args, Mode::Run);
    if (command == "render") return renderCommand(args);
    if (command == "detect") return detectCommand(args);
    if (command == "export") return exportCommand(args);
    std::cerr << "hybridnav: unknown command '" << command
              << "' (accepted: simulate, run, montecarlo, render, detect, eval-detector, tune, export; see hybridnav "
                 "--help)\n";
    return 2;
  } catch (const CollectiveError& e) {
    // Every rank throws it; one line is enough.
    if (World::get().root()) std::cerr << "hybridnav " << command << ": error: " << e.what() << "\n";
    return e.exitCode();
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
  const int code = dispatch(command, args);
  if (help && code == 0 && World::get().root())
    std::cout << "Exit code: 0 done; 2 bad input (option, key, value or file), with one line on stderr naming\n"
                 "it and what is accepted, and no result folder written or replaced; 1 internal failure.\n";
  finishParallel();
  return code;
}

}  // namespace hybridnav::app
