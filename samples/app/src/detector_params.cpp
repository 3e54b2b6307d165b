#include "hybridnav/app/detector_params.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "hybridnav/app/config.hpp"
#include "hybridnav/app/results.hpp"

namespace hybridnav::app {

double yamlNumber(const YAML::Node& node, const std::string& where) {
  const std::string text = node.IsScalar() ? node.as<std::string>() : "";
  const std::optional<double> value = parseNumber(text);
  if (!value) throw ConfigError(where + ": '" + text + "' is not a number");
  return *value;
}
namespace {

std::string format(double v) {
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

vision::DetectorParams fromNode(const YAML::Node& root, const std::string& name) {
  vision::DetectorParams p;
  if (!root || root.IsNull()) return p;  // an empty file: the defaults
  if (!root.IsMap()) throw ConfigError(name + ": expected a mapping of detector parameter names to numbers");
  for (const auto& item : root) {
    const std::string key = item.first.as<std::string>();
    const std::string where = name + ":" + std::to_string(item.first.Mark().line + 1) + ": " + key;
    bool known = false;
    for (const auto& info : vision::parameterTable()) known = known || key == info.name;
    if (!known) throw ConfigError(where + ": unknown key (accepted: " + detectorParameterNames() + ")");
    if (!item.second.IsScalar()) throw ConfigError(where + ": expected a number");
    const double value = yamlNumber(item.second, where);
    try {
      vision::setParameter(p, key, value);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(where + ": " + e.what());
    }
  }
  try {
    vision::validate(p);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(name + ": " + e.what());
  }
  return p;
}

}  // namespace

std::string detectorParameterNames() {
  std::string names;
  for (const auto& info : vision::parameterTable()) names += (names.empty() ? "" : ", ") + std::string(info.name);
  return names;
}

vision::DetectorParams loadDetectorParams(const std::string& path) {
  return fromNode(loadYamlFile(path, "detector parameter file"), path);
}

vision::DetectorParams parseDetectorParams(const std::string& yaml, const std::string& name) {
  return fromNode(parseYamlText(yaml, name), name);
}

std::string detectorParamsYaml(const vision::DetectorParams& params, const std::string& header) {
  std::ostringstream out;
  if (!header.empty()) {
    std::istringstream lines(header);
    for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  }
  out << "# Runway detector parameters (hybridnav --params F); lengths in pixels of the\n"
         "# full-resolution image. Every key is optional; absent keys keep their defaults.\n";
  for (const auto& info : vision::parameterTable()) {
    out << "\n# " << info.meaning << "\n# range [" << format(info.min) << ", " << format(info.max) << "]"
        << (info.integer ? ", integer" : "") << "\n";
    out << info.name << ": " << format(params.*info.member) << "\n";
  }
  return out.str();
}

void writeDetectorParams(const std::string& path, const vision::DetectorParams& params, const std::string& header) {
  writeTextFile(path, detectorParamsYaml(params, header));
}

}  // namespace hybridnav::app
