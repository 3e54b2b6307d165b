#pragma once
/// \file
/// A YAML configuration tree with dotted keys ("imu.class",
/// "trajectory.segments.2.bank_deg"), command-line overrides, and a record of
/// every key read so that unknown (mistyped) keys are reported, and every
/// value used, defaults included, can be echoed with its unit.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace hybridnav::app {

/// A configuration error: the message names the file, the key and what is accepted.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The whole of `text` as a finite number; nothing if it is empty, has
/// trailing characters, or is not finite.
std::optional<double> parseNumber(const std::string& text);

/// Reads a YAML (or JSON) file; ConfigError "<path>: <what> not found",
/// "is a directory", "cannot open", "<path>:<line>: malformed YAML: ...", or
/// a key given twice or a key that is not a plain name (checkYamlKeys).
YAML::Node loadYamlFile(const std::string& path, const std::string& what = "file");

/// The same from YAML text; `name` is used in messages.
YAML::Node parseYamlText(const std::string& yaml, const std::string& name);

/// ConfigError "<path>: <what> not found" or "... is a directory, expected a
/// file" unless `path` names an existing file (not a folder).
void requireFile(const std::string& path, const std::string& what);

/// Rejects (ConfigError "<name>:<line>: ...") a mapping that gives a key twice
/// (YAML keeps both and a lookup would silently take the first) and a key
/// that is not a plain scalar name (a complex `? [a, b]` key), anywhere in the
/// tree; with `reject_empty`, also a key without a value (`key:` alone, `~`).
void checkYamlKeys(const YAML::Node& root, const std::string& name, bool reject_empty);

class Config {
 public:
  /// Loads a YAML file; throws ConfigError naming the file (and line) on failure.
  static Config load(const std::string& path);
  static Config fromString(const std::string& yaml, const std::string& name);
  /// Loads a config_used.yaml (one dotted key per line, as writeConfigUsed
  /// writes it) back into a tree, so that a run can be repeated from its folder.
  static Config loadFlat(const std::string& path);

  /// Applies "KEY=VALUE" (VALUE parsed as YAML, so lists work).
  void set(const std::string& assignment);

  bool has(const std::string& key) const;
  double number(const std::string& key, double fallback);
  double number(const std::string& key);  ///< required
  /// A number if the key is present; nothing (and no default echoed) otherwise.
  std::optional<double> maybeNumber(const std::string& key);
  /// A number that must lie in [lo, hi].
  double number(const std::string& key, double fallback, double lo, double hi, const std::string& unit);
  /// A whole number in [lo, hi], written as digits (1.5, 1e3 and 0x10 are
  /// rejected: a seed or a week must not be rounded silently).
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi);
  /// The same if the key is present; nothing (and no default echoed) otherwise.
  std::optional<std::int64_t> maybeInteger(const std::string& key, std::int64_t lo, std::int64_t hi);
  /// Records a value derived from the others (or resolved at load) as used.
  void echo(const std::string& key, const std::string& value) { used_[key] = value; }
  std::string text(const std::string& key, const std::string& fallback);
  std::string text(const std::string& key);  ///< required
  /// A choice among `accepted`.
  std::string choice(const std::string& key, const std::string& fallback, const std::vector<std::string>& accepted);
  /// "on"/"off" (also true/false).
  bool onOff(const std::string& key, bool fallback);
  std::vector<double> numbers(const std::string& key, std::size_t count, const std::vector<double>& fallback);
  std::size_t sequenceSize(const std::string& key);

  /// Throws ConfigError for the first key of the file that was never read.
  void rejectUnknownKeys() const;
  /// Every key read, with the value used (defaults included) as YAML text
  /// that reads back to the same value (numbers to the same double), sorted.
  const std::map<std::string, std::string>& used() const { return used_; }
  const std::string& name() const { return name_; }
  [[noreturn]] void fail(const std::string& key, const std::string& value, const std::string& accepted) const;

 private:
  YAML::Node find(const std::string& key) const;
  YAML::Node root_;
  std::string name_;
  std::set<std::string> read_;
  std::map<std::string, std::string> used_;
};

/// Splits "a.b.0.c" into its parts.
std::vector<std::string> splitKey(const std::string& key);

}  // namespace hybridnav::app
