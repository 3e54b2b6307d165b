#pragma once
/// \file
/// Runway detector parameters in YAML: a flat mapping of the names of
/// vision::parameterTable() to numbers (`canny_low: 20`), any subset, the
/// others keeping their defaults. Unknown keys and values out of range are
/// rejected with a one-line ConfigError naming the file, the key and what is
/// accepted.
#include <string>

#include "hybridnav/vision/detector.hpp"

namespace YAML {
class Node;
}

namespace hybridnav::app {

/// A finite number from a YAML scalar; ConfigError "<where>: '<text>' is not a number" otherwise.
double yamlNumber(const YAML::Node& node, const std::string& where);

/// Loads a detector parameter file (see above); throws ConfigError.
vision::DetectorParams loadDetectorParams(const std::string& path);
/// Parses detector parameters from YAML text; `name` is used in messages.
vision::DetectorParams parseDetectorParams(const std::string& yaml, const std::string& name);

/// Every parameter with its value, its meaning and range as comments; loads
/// back with loadDetectorParams. `header` is written first as comment lines.
std::string detectorParamsYaml(const vision::DetectorParams& params, const std::string& header = "");
void writeDetectorParams(const std::string& path, const vision::DetectorParams& params, const std::string& header = "");

/// The accepted parameter names, comma separated (for messages).
std::string detectorParameterNames();

}  // namespace hybridnav::app
