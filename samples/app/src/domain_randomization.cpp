#include "hybridnav/app/domain_randomization.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace hybridnav::app {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// FNV-1a of the key's name: the key's own stream.
std::uint64_t nameHash(std::string_view name) {
  std::uint64_t hash = 0xCBF29CE484222325ULL;
  for (const char ch : name) hash = (hash ^ static_cast<unsigned char>(ch)) * 0x100000001B3ULL;
  return hash;
}

/// Uniform draws in [0, 1) from one key's stream (SplitMix64, Steele et al. 2014).
class Stream {
 public:
  Stream(std::uint64_t seed, std::string_view key) : state_(splitmix64(seed) ^ nameHash(key)) {}
  double next() {
    state_ += 0x9E3779B97F4A7C15ULL;
    return static_cast<double>(splitmix64(state_) >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

std::vector<std::string> splitChoices(std::string_view choices) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in{std::string(choices)};
  while (std::getline(in, item, '|')) out.push_back(item);
  return out;
}

/// A number on the row's grid (min + k step, at most max), with as many
/// decimals as the step has.
std::string drawNumber(Stream& stream, double min, double max, double step) {
  const double steps = std::floor((max - min) / step + 1e-9);
  const double k = std::min(steps, std::floor(stream.next() * (steps + 1.0)));
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, min + k * step);
  return text;
}

std::string jsonString(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

std::string formatRange(const RandomizedKey& row) {
  char text[160];
  auto number = [](double value) {
    std::ostringstream out;
    out << value;
    return out.str();
  };
  switch (row.kind) {
    case DrawKind::Choice: {
      std::string list;
      for (const auto& c : splitChoices(row.choices)) {
        if (!list.empty()) list += ", ";
        list += c;
      }
      return list;
    }
    case DrawKind::Triple: {
      std::string list;
      for (std::size_t i = 0; i < 3; ++i) {
        if (i > 0) list += ", ";
        list += number(row.min[i]);
        list += "-";
        list += number(row.max[i]);
      }
      return "[" + list + "]";
    }
    case DrawKind::Uniform: break;
  }
  std::snprintf(text, sizeof text, "%s to %s", number(row.min[0]).c_str(), number(row.max[0]).c_str());
  std::string range = text;
  if (row.off_probability > 0.0) range += ", or " + std::string(row.off);
  return range;
}

}  // namespace

std::vector<DrawnValue> drawWorld(std::uint64_t seed) {
  std::vector<DrawnValue> drawn;
  for (const RandomizedKey& row : kRandomizedKeys) {
    Stream stream(seed, row.key);
    DrawnValue value{std::string(row.key), {}, true};
    switch (row.kind) {
      case DrawKind::Choice: {
        const std::vector<std::string> choices = splitChoices(row.choices);
        const auto index = static_cast<std::size_t>(stream.next() * static_cast<double>(choices.size()));
        value.value = choices[std::min(index, choices.size() - 1)];
        break;
      }
      case DrawKind::Triple:
        value.value = "[";
        for (std::size_t i = 0; i < 3; ++i) {
          if (i > 0) value.value += ",";
          value.value += drawNumber(stream, row.min[i], row.max[i], row.step);
        }
        value.value += "]";
        break;
      case DrawKind::Uniform:
        // The "off" draw comes first, so the range's draw is the same either way.
        const bool off = stream.next() < row.off_probability;
        const std::string number = drawNumber(stream, row.min[0], row.max[0], row.step);
        value.value = off ? std::string(row.off) : number;
        break;
    }
    drawn.push_back(value);
  }
  return drawn;
}

std::string randomizationJson(std::uint64_t seed, const std::vector<DrawnValue>& drawn) {
  std::string out = "{\"seed\": " + std::to_string(seed) + ", \"keys\": [";
  for (std::size_t i = 0; i < drawn.size(); ++i) {
    const DrawnValue& d = drawn[i];
    out += i > 0 ? ",\n  " : "\n  ";
    out += "{\"key\": " + jsonString(d.key) + ", \"value\": " + jsonString(d.value) + ", \"used\": ";
    out += d.used ? "true}" : "false}";
  }
  return out + "\n]}\n";
}

std::string randomizationTableMarkdown() {
  std::string out = "| key | drawn from | meaning |\n|---|---|---|\n";
  for (const RandomizedKey& row : kRandomizedKeys)
    out += "| `" + std::string(row.key) + "` | " + formatRange(row) + " | " + std::string(row.meaning) + " |\n";
  return out;
}

}  // namespace hybridnav::app
