#include "hybridnav/app/config.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <functional>
#include <sstream>

namespace hybridnav::app {
namespace {

bool isIndex(const std::string& part) {
  return !part.empty() && part.find_first_not_of("0123456789") == std::string::npos;
}

/// A list index; nothing if it does not fit (an index past 2^64 is past any list).
std::optional<std::size_t> parseIndex(const std::string& part) {
  std::size_t index = 0;
  const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), index);
  if (error != std::errc() || end != part.data() + part.size()) return std::nullopt;
  return index;
}

std::string lineOf(const std::string& name, const YAML::Node& node) {
  return name + ":" + std::to_string(node.Mark().line + 1) + ": ";
}

/// The shortest text that reads back as the same double, so that a run
/// replayed from its config_used.yaml uses bit-identical values.
std::string format(double value) {
  char buffer[64];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return error == std::errc() ? std::string(buffer, end) : std::string("nan");
}

/// A text value as a YAML scalar that reads back as the same text.
std::string yamlScalar(const std::string& text) {
  const bool plain = !text.empty() && text.find_first_of("\"\\#\n\t\r") == std::string::npos &&
                     std::string("-?:,[]{}&*!|>'%@` ").find(text.front()) == std::string::npos &&
                     text.back() != ' ' && text.back() != ':' && text.find(": ") == std::string::npos &&
                     text != "~" && text != "null" && text != "Null" && text != "NULL";
  if (plain) return text;
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"' || ch == '\\') out += '\\', out += ch;
    else if (ch == '\n') out += "\\n";
    else if (ch == '\t') out += "\\t";
    else if (ch == '\r') out += "\\r";
    else out += ch;
  }
  return out + "\"";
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

void requireFile(const std::string& path, const std::string& what) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw ConfigError(path + ": " + what + " cannot be read (" + ec.message() + ")");
  if (!std::filesystem::exists(status)) throw ConfigError(path + ": " + what + " not found");
  if (std::filesystem::is_directory(status)) throw ConfigError(path + ": is a directory, expected a " + what);
}

void checkYamlKeys(const YAML::Node& root, const std::string& name, bool reject_empty) {
  std::function<void(const YAML::Node&)> walk = [&](const YAML::Node& node) {
    if (node.IsSequence()) {
      for (const auto& item : node) walk(item);
    } else if (node.IsMap()) {
      std::map<std::string, int> first_line;
      for (const auto& item : node) {
        if (!item.first.IsScalar())
          throw ConfigError(lineOf(name, item.first) + "a key must be a plain name, found a " +
                            (item.first.IsSequence() ? "list" : item.first.IsMap() ? "mapping" : "null") +
                            " used as a key");
        const std::string key = item.first.Scalar();
        const auto [it, inserted] = first_line.emplace(key, item.first.Mark().line + 1);
        if (!inserted)
          throw ConfigError(lineOf(name, item.first) + "key '" + key + "' given twice (first on line " +
                            std::to_string(it->second) + ")");
        if (reject_empty && item.second.IsNull())
          throw ConfigError(lineOf(name, item.first) + "key '" + key +
                            "' has no value (give one, or remove the key for its default)");
        walk(item.second);
      }
    }
  };
  walk(root);
}

YAML::Node loadYamlFile(const std::string& path, const std::string& what) {
  requireFile(path, what);
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open the file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  checkYamlKeys(root, path, false);
  return root;
}

YAML::Node parseYamlText(const std::string& yaml, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  checkYamlKeys(root, name, false);
  return root;
}

Config Config::load(const std::string& path) {
  requireFile(path, "YAML file");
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
  checkYamlKeys(c.root_, path, true);
  return c;
}

Config Config::loadFlat(const std::string& path) {
  const YAML::Node flat = loadYamlFile(path, "config_used.yaml file");
  if (!flat.IsMap()) throw ConfigError(path + ": expected a mapping of dotted keys to values (config_used.yaml)");
  Config c;
  c.name_ = path;
  c.root_ = YAML::Node(YAML::NodeType::Map);
  for (const auto& item : flat) {
    const std::string key = item.first.Scalar();
    const auto parts = splitKey(key);
    YAML::Node current;
    current.reset(c.root_);
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const bool last = i + 1 == parts.size();
      const bool next_is_index = !last && isIndex(parts[i + 1]);
      YAML::Node child;
      if (current.IsSequence()) {
        const std::optional<std::size_t> index = parseIndex(parts[i]);
        if (!index || *index > current.size() || *index > 100000)
          throw ConfigError(lineOf(path, item.first) + "key '" + key + "': list index " + parts[i] +
                            " out of order (entries are numbered from 0)");
        if (*index == current.size()) current.push_back(YAML::Node());
        if (last) {
          current[*index] = item.second;
          break;
        }
        if (!current[*index].IsMap() && !current[*index].IsSequence())
          current[*index] = YAML::Node(next_is_index ? YAML::NodeType::Sequence : YAML::NodeType::Map);
        child.reset(current[*index]);
      } else {
        if (last) {
          current[parts[i]] = item.second;
          break;
        }
        if (!current[parts[i]].IsMap() && !current[parts[i]].IsSequence())
          current[parts[i]] = YAML::Node(next_is_index ? YAML::NodeType::Sequence : YAML::NodeType::Map);
        child.reset(current[parts[i]]);
      }
      current.reset(child);
    }
  }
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
  checkYamlKeys(c.root_, name, true);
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
  if (value.IsNull())
    throw ConfigError("--set '" + assignment + "': an empty value (give one, e.g. --set imu.rate_hz=200)");
  checkYamlKeys(value, "--set '" + assignment + "'", true);
  YAML::Node current;
  current.reset(root_);
  const auto parts = splitKey(key);
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node child;
    if (current.IsSequence() && isIndex(parts[i])) {
      const std::optional<std::size_t> index = parseIndex(parts[i]);
      if (!index || *index >= current.size())
        throw ConfigError("--set '" + key + "': index " + parts[i] + " out of range (the list has " +
                          std::to_string(current.size()) + " entries)");
      child.reset(current[*index]);
    } else {
      if (!current.IsMap()) throw ConfigError("--set '" + key + "': '" + parts[i] + "' is not a section");
      if (!current[parts[i]].IsMap() && !current[parts[i]].IsSequence())
        current[parts[i]] = YAML::Node(YAML::NodeType::Map);
      child.reset(current[parts[i]]);
    }
    current.reset(child);
  }
  if (current.IsSequence() && isIndex(parts.back())) {
    const std::optional<std::size_t> index = parseIndex(parts.back());
    if (!index || *index >= current.size())
      throw ConfigError("--set '" + key + "': index " + parts.back() + " out of range (the list has " +
                        std::to_string(current.size()) + " entries)");
    current[*index] = value;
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
      const std::optional<std::size_t> index = parseIndex(part);
      if (!index || *index >= current.size()) return YAML::Node();
      child.reset(current[*index]);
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

std::int64_t Config::integer(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) {
  read_.insert(key);
  const YAML::Node n = find(key);
  std::int64_t value = fallback;
  const std::string accepted = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (n.IsDefined() && !n.IsNull()) {
    if (!n.IsScalar()) fail(key, "(not a scalar)", accepted);
    const std::string& text = n.Scalar();
    const char* begin = text.data() + (text.size() > 1 && text[0] == '+' ? 1 : 0);
    const auto [end, error] = std::from_chars(begin, text.data() + text.size(), value);
    if (error != std::errc() || end != text.data() + text.size() || text.empty()) fail(key, "'" + text + "'", accepted);
  }
  if (value < lo || value > hi) fail(key, std::to_string(value), accepted);
  used_[key] = std::to_string(value);
  return value;
}

std::optional<std::int64_t> Config::maybeInteger(const std::string& key, std::int64_t lo, std::int64_t hi) {
  read_.insert(key);
  if (!has(key)) return std::nullopt;
  return integer(key, lo, lo, hi);
}

std::string Config::text(const std::string& key, const std::string& fallback) {
  read_.insert(key);
  const YAML::Node n = find(key);
  std::string value = fallback;
  if (n.IsDefined() && !n.IsNull()) {
    if (!n.IsScalar()) fail(key, "(not a scalar)", "a string");
    value = n.Scalar();
  }
  used_[key] = yamlScalar(value);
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
        if ((item.second.IsMap() || item.second.IsSequence()) && item.second.size() > 0) {
          walk(item.second, key);
          continue;
        }
        // An empty section is harmless only under a name that holds keys read.
        const auto section = read_.lower_bound(key + ".");
        if ((item.second.IsMap() || item.second.IsSequence()) && section != read_.end() &&
            section->rfind(key + ".", 0) == 0)
          continue;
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
