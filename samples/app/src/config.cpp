#include "hybridnav/app/config.hpp"

#include <filesystem>

#include <cmath>
#include <functional>
#include <sstream>

namespace hybridnav::app {
namespace {

bool isIndex(const std::string& part) {
  return !part.empty() && part.find_first_not_of("0123456789") == std::string::npos;
}

std::string format(double value) {
  std::ostringstream out;
  out.precision(12);
  out << value;
  return out.str();
}

}  // namespace

std::vector<std::string> splitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(key);
  while (std::getline(in, part, '.')) parts.push_back(part);
  return parts;
}

std::optional<double> parseNumber(const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (text.empty() || used != text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

YAML::Node loadYamlFile(const std::string& path, const std::string& what) {
  if (!std::filesystem::exists(path)) throw ConfigError(path + ": " + what + " not found");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open the file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
}

Config Config::load(const std::string& path) {
  Config c;
  c.name_ = path;
  try {
    c.root_ = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open the file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  if (!c.root_.IsMap()) throw ConfigError(path + ": expected a YAML mapping at the top level");
  return c;
}

Config Config::fromString(const std::string& yaml, const std::string& name) {
  Config c;
  c.name_ = name;
  try {
    c.root_ = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  if (c.root_.IsNull()) c.root_ = YAML::Node(YAML::NodeType::Map);
  if (!c.root_.IsMap()) throw ConfigError(name + ": expected a YAML mapping at the top level");
  return c;
}

void Config::set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set '" + assignment + "': expected KEY=VALUE, e.g. imu.class=B+");
  const std::string key = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set '" + assignment + "': malformed value: " + e.msg);
  }
  YAML::Node current;
  current.reset(root_);
  const auto parts = splitKey(key);
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node child;
    if (current.IsSequence() && isIndex(parts[i])) {
      const std::size_t index = std::stoul(parts[i]);
      if (index >= current.size())
        throw ConfigError("--set '" + key + "': index " + parts[i] + " out of range (the list has " +
                          std::to_string(current.size()) + " entries)");
      child.reset(current[index]);
    } else {
      if (!current.IsMap()) throw ConfigError("--set '" + key + "': '" + parts[i] + "' is not a section");
      if (!current[parts[i]].IsMap() && !current[parts[i]].IsSequence())
        current[parts[i]] = YAML::Node(YAML::NodeType::Map);
      child.reset(current[parts[i]]);
    }
    current.reset(child);
  }
  if (current.IsSequence() && isIndex(parts.back())) {
    const std::size_t index = std::stoul(parts.back());
    if (index >= current.size()) throw ConfigError("--set '" + key + "': index out of range");
    current[index] = value;
  } else {
    current[parts.back()] = value;
  }
}

YAML::Node Config::find(const std::string& key) const {
  // Navigate without creating entries; reset() rebinds the handle (operator=
  // would assign into the tree).
  YAML::Node current;
  current.reset(root_);
  for (const auto& part : splitKey(key)) {
    YAML::Node child;
    if (current.IsSequence() && isIndex(part)) {
      const std::size_t index = std::stoul(part);
      if (index >= current.size()) return YAML::Node();
      child.reset(current[index]);
    } else if (current.IsMap()) {
      const YAML::Node& const_current = current;
      if (!const_current[part]) return YAML::Node();
      child.reset(const_current[part]);
    } else {
      return YAML::Node();
    }
    current.reset(child);
  }
  return current;
}

bool Config::has(const std::string& key) const {
  const YAML::Node n = find(key);
  return n.IsDefined() && !n.IsNull();
}

void Config::fail(const std::string& key, const std::string& value, const std::string& accepted) const {
  throw ConfigError(name_ + ": key '" + key + "' = " + value + ": accepted " + accepted);
}

double Config::number(const std::string& key, double fallback) {
  read_.insert(key);
  const YAML::Node n = find(key);
  double value = fallback;
  if (n.IsDefined() && !n.IsNull()) {
    if (!n.IsScalar()) fail(key, "(not a scalar)", "a number");
    try {
      value = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "'" + n.Scalar() + "'", "a number");
    }
    if (!std::isfinite(value)) fail(key, n.Scalar(), "a finite number");
  }
  used_[key] = format(value);
  return value;
}

double Config::number(const std::string& key) {
  if (!has(key)) fail(key, "(missing)", "a number (required)");
  return number(key, 0.0);
}

std::optional<double> Config::maybeNumber(const std::string& key) {
  read_.insert(key);
  if (!has(key)) return std::nullopt;
  return number(key, 0.0);
}

double Config::number(const std::string& key, double fallback, double lo, double hi, const std::string& unit) {
  const double value = number(key, fallback);
  if (!(value >= lo && value <= hi))
    fail(key, format(value), "range [" + format(lo) + ", " + format(hi) + "]" + (unit.empty() ? "" : " " + unit));
  return value;
}

std::string Config::text(const std::string& key, const std::string& fallback) {
  read_.insert(key);
  const YAML::Node n = find(key);
  std::string value = fallback;
  if (n.IsDefined() && !n.IsNull()) {
    if (!n.IsScalar()) fail(key, "(not a scalar)", "a string");
    value = n.Scalar();
  }
  used_[key] = value;
  return value;
}

std::string Config::text(const std::string& key) {
  if (!has(key)) fail(key, "(missing)", "a string (required)");
  return text(key, "");
}

std::string Config::choice(const std::string& key, const std::string& fallback,
                           const std::vector<std::string>& accepted) {
  const std::string value = text(key, fallback);
  for (const auto& a : accepted)
    if (a == value) return value;
  std::string list;
  for (const auto& a : accepted) list += (list.empty() ? "" : ", ") + a;
  fail(key, "'" + value + "'", "one of " + list);
}

bool Config::onOff(const std::string& key, bool fallback) {
  read_.insert(key);
  const YAML::Node n = find(key);
  bool value = fallback;
  if (n.IsDefined() && !n.IsNull()) {
    const std::string s = n.IsScalar() ? n.Scalar() : "";
    if (s == "on" || s == "true" || s == "yes") value = true;
    else if (s == "off" || s == "false" || s == "no") value = false;
    else fail(key, "'" + s + "'", "on or off");
  }
  used_[key] = value ? "on" : "off";
  return value;
}

std::vector<double> Config::numbers(const std::string& key, std::size_t count, const std::vector<double>& fallback) {
  read_.insert(key);
  const YAML::Node n = find(key);
  std::vector<double> values = fallback;
  if (n.IsDefined() && !n.IsNull()) {
    if (!n.IsSequence() || n.size() != count) fail(key, "(not a list of " + std::to_string(count) + ")", "a list of " + std::to_string(count) + " numbers");
    values.clear();
    for (const auto& item : n) {
      try {
        values.push_back(item.as<double>());
      } catch (const YAML::Exception&) {
        fail(key, "'" + (item.IsScalar() ? item.Scalar() : std::string("?")) + "'", "numbers");
      }
      if (!std::isfinite(values.back())) fail(key, item.Scalar(), "finite numbers");
    }
  }
  std::string s = "[";
  for (std::size_t i = 0; i < values.size(); ++i) s += (i ? ", " : "") + format(values[i]);
  used_[key] = s + "]";
  return values;
}

std::size_t Config::sequenceSize(const std::string& key) {
  read_.insert(key);
  const YAML::Node n = find(key);
  if (!n.IsDefined() || n.IsNull()) return 0;
  if (!n.IsSequence()) fail(key, "(not a list)", "a list");
  return n.size();
}

void Config::rejectUnknownKeys() const {
  std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& node,
                                                                        const std::string& prefix) {
    if (node.IsMap()) {
      for (const auto& item : node) {
        const std::string key = prefix.empty() ? item.first.Scalar() : prefix + "." + item.first.Scalar();
        if (read_.count(key)) continue;
        if (item.second.IsMap() || item.second.IsSequence()) {
          walk(item.second, key);
          continue;
        }
        throw ConfigError(name_ + ": unknown key '" + key + "' (see the keys of assets/scenarios/lfbo_approach.yaml)");
      }
    } else if (node.IsSequence()) {
      for (std::size_t i = 0; i < node.size(); ++i) walk(node[i], prefix + "." + std::to_string(i));
    } else if (!read_.count(prefix)) {
      throw ConfigError(name_ + ": unknown key '" + prefix + "'");
    }
  };
  walk(root_, "");
}

}  // namespace hybridnav::app
