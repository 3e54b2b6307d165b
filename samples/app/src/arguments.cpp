#include "hybridnav/app/arguments.hpp"

#include <cmath>
#include <sstream>

#include "hybridnav/app/config.hpp"

namespace hybridnav::app {
namespace {
std::string format(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}
}  // namespace

Arguments& Arguments::flag(const std::string& name, bool* target) {
  flags_[name] = target;
  return *this;
}

Arguments& Arguments::text(const std::string& name, std::string* target) {
  with_value_[name] = [target](const std::string& v) { *target = v; };
  return *this;
}

Arguments& Arguments::list(const std::string& name, std::vector<std::string>* target) {
  with_value_[name] = [target](const std::string& v) { target->push_back(v); };
  return *this;
}

Arguments& Arguments::integer(const std::string& name, long lo, long hi, long* target) {
  with_value_[name] = [name, lo, hi, target](const std::string& v) {
    const bool digits = !v.empty() && v.size() <= 18 && v.find_first_not_of("0123456789") == std::string::npos;
    const long value = digits ? std::stol(v) : lo - 1;
    if (!digits || value < lo || value > hi)
      throw ConfigError(name + " '" + v + "': accepted an integer in [" + std::to_string(lo) + ", " +
                        std::to_string(hi) + "]");
    *target = value;
  };
  return *this;
}

Arguments& Arguments::number(const std::string& name, double lo, double hi, double* target) {
  with_value_[name] = [name, lo, hi, target](const std::string& v) {
    const std::optional<double> value = parseNumber(v);
    if (!value || !(*value >= lo && *value <= hi))
      throw ConfigError(name + " '" + v + "': accepted a number in [" + format(lo) + ", " + format(hi) + "]");
    *target = *value;
  };
  return *this;
}

void Arguments::parse(const std::vector<std::string>& args) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      help_ = true;
    } else if (auto f = flags_.find(a); f != flags_.end()) {
      *f->second = true;
    } else if (auto w = with_value_.find(a); w != with_value_.end()) {
      if (i + 1 >= args.size()) throw ConfigError("option " + a + ": a value is required");
      if (args[i + 1].empty()) throw ConfigError("option " + a + ": an empty value (see --help for what it accepts)");
      w->second(args[++i]);
    } else {
      throw ConfigError("unknown option '" + a + "' (see --help)");
    }
  }
}

}  // namespace hybridnav::app
