#include "hybridnav/app/replay.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "hybridnav/app/config.hpp"
#include "hybridnav/app/results.hpp"
#include "hybridnav/app/scenario_loader.hpp"

namespace hybridnav::app {
namespace {

std::string exact(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

}  // namespace

ReplayRecord readReplayRecord(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / "hybridnav.json").string();
  requireFile((std::filesystem::path(dir) / "config_used.yaml").string(), "config_used.yaml of the folder to replay");
  const YAML::Node root = loadYamlFile(path, "hybridnav.json of the folder to replay");
  ReplayRecord record;
  record.dir = dir;
  const YAML::Node runs = root.IsMap() ? root["runs"] : YAML::Node();
  if (!runs || !runs.IsSequence())
    throw ConfigError(path + ": no \"runs\" record (not a simulate, run or montecarlo folder of this version)");
  try {
    if (root["sensors"]) record.sensors = root["sensors"].as<std::string>();
    for (const auto& run : runs) {
      const std::uint64_t seed = run["seed"].as<std::uint64_t>();
      const fusion::gnss::GpsTime start{run["gnss_start"]["week"].as<long>(), run["gnss_start"]["sow"].as<double>()};
      record.starts.emplace_back(seed, start);
    }
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed run record (" + e.msg + ")");
  }
  return record;
}

void checkReplay(const ReplayRecord& record, const std::vector<std::uint64_t>& seeds,
                 const std::vector<fusion::RunResult>& runs) {
  for (std::size_t k = 0; k < seeds.size() && k < runs.size(); ++k) {
    for (const auto& [seed, start] : record.starts) {
      if (seed != seeds[k]) continue;
      if (start.week != runs[k].gnss_start.week || start.sow != runs[k].gnss_start.sow)
        throw std::runtime_error("internal failure: the replay of " + record.dir + " with seed " +
                                 std::to_string(seed) + " drew the GNSS start " +
                                 describeGpsTime(runs[k].gnss_start) + ", the folder records " +
                                 describeGpsTime(start));
    }
  }
}

std::string runRecordJson(const std::vector<std::string>& args, const std::string& sensors,
                          const std::vector<std::uint64_t>& seeds, const std::vector<fusion::RunResult>& runs) {
  std::string json = ", \"args\": [";
  for (std::size_t i = 0; i < args.size(); ++i) json += (i ? ", \"" : "\"") + jsonEscape(args[i]) + "\"";
  json += "], \"sensors\": \"" + jsonEscape(sensors) + "\", \"runs\": [";
  for (std::size_t k = 0; k < seeds.size() && k < runs.size(); ++k) {
    json += std::string(k ? ", " : "") + "{\"seed\": " + std::to_string(seeds[k]) +
            ", \"gnss_start\": {\"week\": " + std::to_string(runs[k].gnss_start.week) +
            ", \"sow\": " + exact(runs[k].gnss_start.sow) + "}}";
  }
  return json + "]";
}

std::string drawsComment(const std::vector<std::uint64_t>& seeds, const std::vector<fusion::RunResult>& runs) {
  std::string text = "# Drawn per run (seed: GNSS time at t = 0 = gnss.start + U(0, gnss.start_spread_s)):\n";
  for (std::size_t k = 0; k < seeds.size() && k < runs.size(); ++k)
    text += "#   seed " + std::to_string(seeds[k]) + ": " + describeGpsTime(runs[k].gnss_start) + "\n";
  return text;
}

}  // namespace hybridnav::app
