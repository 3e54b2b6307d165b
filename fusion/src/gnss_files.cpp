#include "hybridnav/fusion/gnss_files.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace hybridnav::fusion::gnss {
namespace {

/// Builds "FILE:LINE: message" errors.
class Where {
 public:
  explicit Where(const std::string& name) : name_(name) {}
  void setLine(long line) { line_ = line; }
  long line() const { return line_; }
  [[noreturn]] void fail(const std::string& message) const { failAt(line_, message); }
  [[noreturn]] void failAt(long line, const std::string& message) const {
    std::ostringstream out;
    out << name_ << ":" << line << ": " << message;
    throw NavigationFileError(out.str());
  }

 private:
  std::string name_;
  long line_ = 0;
};

std::string trim(const std::string& text) {
  const auto begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return {};
  const auto end = text.find_last_not_of(" \t\r\n");
  return text.substr(begin, end - begin + 1);
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

/// Parses a whole field as a floating point number (Fortran 'D' exponents accepted).
std::optional<double> parseNumber(std::string text) {
  text = trim(text);
  if (text.empty()) return std::nullopt;
  std::replace(text.begin(), text.end(), 'D', 'E');
  std::replace(text.begin(), text.end(), 'd', 'e');
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::optional<long> parseInteger(const std::string& raw) {
  const std::string text = trim(raw);
  if (text.empty()) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (end != text.c_str() + text.size() || errno == ERANGE) return std::nullopt;
  return value;
}

std::string inQuotes(const std::string& text) {
  std::string out(1, '\'');  // appended piecewise: GCC 12 warns (-Wrestrict) on "'" + std::string
  out.append(trim(text));
  out.push_back('\'');
  return out;
}

std::ifstream openOrThrow(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw NavigationFileError(path + ":0: is a directory, expected a file");
  std::ifstream in(path);
  if (!in) throw NavigationFileError(path + ":0: cannot open file");
  return in;
}

long resolveWeek(long week_mod_1024, long reference_week) {
  const long base = reference_week - reference_week % 1024;
  long best = base + week_mod_1024;
  for (long candidate : {best - 1024, best + 1024}) {
    if (std::abs(candidate - reference_week) < std::abs(best - reference_week)) best = candidate;
  }
  return best;
}

// ---------------------------------------------------------------- YUMA

enum class YumaField {
  Id,
  Health,
  Eccentricity,
  Toa,
  Inclination,
  RateRaan,
  SqrtA,
  Raan,
  Perigee,
  MeanAnomaly,
  Af0,
  Af1,
  Week
};
constexpr int kYumaFieldCount = 13;

std::optional<YumaField> yumaField(const std::string& raw_key) {
  // Keys are matched on their first word(s), case-insensitively, ignoring the units.
  const std::string key = lower(trim(raw_key));
  static const std::array<std::pair<const char*, YumaField>, kYumaFieldCount> kKeys{{
      {"id", YumaField::Id},
      {"health", YumaField::Health},
      {"eccentricity", YumaField::Eccentricity},
      {"time of applicability", YumaField::Toa},
      {"orbital inclination", YumaField::Inclination},
      {"rate of right ascen", YumaField::RateRaan},
      {"sqrt(a)", YumaField::SqrtA},
      {"right ascen at week", YumaField::Raan},
      {"argument of perigee", YumaField::Perigee},
      {"mean anom", YumaField::MeanAnomaly},
      {"af0", YumaField::Af0},
      {"af1", YumaField::Af1},
      {"week", YumaField::Week},
  }};
  for (const auto& [prefix, field] : kKeys) {
    if (key.rfind(prefix, 0) == 0) return field;
  }
  return std::nullopt;
}

const char* yumaFieldName(int index) {
  static const std::array<const char*, kYumaFieldCount> kNames{"ID",
                                                               "Health",
                                                               "Eccentricity",
                                                               "Time of Applicability",
                                                               "Orbital Inclination",
                                                               "Rate of Right Ascen",
                                                               "SQRT(A)",
                                                               "Right Ascen at Week",
                                                               "Argument of Perigee",
                                                               "Mean Anom",
                                                               "Af0",
                                                               "Af1",
                                                               "week"};
  return kNames[static_cast<std::size_t>(index)];
}

struct YumaRecord {
  long start_line = 0;
  std::array<std::optional<double>, kYumaFieldCount> values{};
  std::array<long, kYumaFieldCount> lines{};
};

/// The YUMA field that holds a KeplerEphemeris field, for error lines.
std::optional<YumaField> yumaFieldOf(const std::string& ephemeris_field) {
  static const std::map<std::string, YumaField> kFields{
      {"e", YumaField::Eccentricity}, {"toe", YumaField::Toa},       {"i0", YumaField::Inclination},
      {"omega_dot", YumaField::RateRaan}, {"sqrt_a", YumaField::SqrtA}, {"omega0", YumaField::Raan},
      {"omega", YumaField::Perigee},  {"m0", YumaField::MeanAnomaly}, {"af0", YumaField::Af0},
      {"af1", YumaField::Af1},        {"week", YumaField::Week},      {"health", YumaField::Health}};
  const auto it = kFields.find(ephemeris_field);
  if (it == kFields.end()) return std::nullopt;
  return it->second;
}

KeplerEphemeris finishYuma(const YumaRecord& record, const Where& where, long end_line, long reference_week) {
  for (int i = 0; i < kYumaFieldCount; ++i) {
    if (!record.values[static_cast<std::size_t>(i)]) {
      std::ostringstream out;
      out << "truncated YUMA record started on line " << record.start_line << ": field '" << yumaFieldName(i)
          << "' missing";
      where.failAt(end_line, out.str());
    }
  }
  auto value = [&](YumaField f) { return *record.values[static_cast<std::size_t>(f)]; };
  auto lineOf = [&](YumaField f) { return record.lines[static_cast<std::size_t>(f)]; };
  // Integer fields, checked before any conversion to an integer type.
  auto integer = [&](YumaField f, double lo, double hi) {
    const double v = value(f);
    if (!(v >= lo && v <= hi && v == std::floor(v))) {
      std::ostringstream out;
      out << "field '" << yumaFieldName(static_cast<int>(f)) << "' = " << v << ": accepted an integer in [" << lo
          << ", " << hi << "]";
      where.failAt(lineOf(f), out.str());
    }
    return static_cast<long>(v);
  };
  KeplerEphemeris eph;
  eph.id = {System::Gps, static_cast<int>(integer(YumaField::Id, 1, 63))};
  eph.health = static_cast<int>(integer(YumaField::Health, 0, 255));
  eph.e = value(YumaField::Eccentricity);
  eph.toe_s = value(YumaField::Toa);
  eph.i0 = value(YumaField::Inclination);
  eph.omega_dot = value(YumaField::RateRaan);
  eph.sqrt_a = value(YumaField::SqrtA);
  eph.omega0 = value(YumaField::Raan);
  eph.omega = value(YumaField::Perigee);
  eph.m0 = value(YumaField::MeanAnomaly);
  eph.af0_s = value(YumaField::Af0);
  eph.af1 = value(YumaField::Af1);
  // YUMA weeks are modulo 1024; a full week number (some generators write it) is taken as is.
  const long week = integer(YumaField::Week, 0, 9999);
  eph.week = week < 1024 ? resolveWeek(week, reference_week) : week;
  eph.toc = eph.toeTime();
  eph.gm_m3ps2 = kGmGps_m3ps2;
  eph.fit_half_interval_s = kAlmanacHalfInterval_s;
  try {
    eph.validate();
  } catch (const EphemerisFieldError& error) {
    const std::optional<YumaField> field = yumaFieldOf(error.field());
    where.failAt(field ? lineOf(*field) : record.start_line, std::string("invalid YUMA record: ") + error.what());
  }
  return eph;
}

// ---------------------------------------------------------------- RINEX 3 and 4

constexpr int kFieldWidth = 19;

/// The four 19-column fields of a broadcast-orbit line (columns 5-80).
struct OrbitLine {
  std::array<std::string, 4> fields;
};

OrbitLine splitOrbitLine(const std::string& line) {
  OrbitLine out;
  for (std::size_t k = 0; k < 4; ++k) {
    const std::size_t start = 4 + k * kFieldWidth;
    out.fields[k] = start < line.size() ? line.substr(start, kFieldWidth) : std::string();
  }
  return out;
}

bool isOrbitLine(const std::string& line) { return line.size() >= 4 && line.compare(0, 4, "    ") == 0; }

/// Number of broadcast-orbit lines after the epoch line of a RINEX 3 record
/// (RINEX 3.05 Tables A6-A16); -1 for an unknown system letter.
int orbitLineCount(char system, double version) {
  switch (system) {
    case 'R':
      return version >= 3.045 ? 4 : 3;  // 3.05 added status flags, delta tau L1/L2, URAI and health flags
    case 'S':
      return 3;
    case 'G':
    case 'E':
    case 'C':
    case 'J':
    case 'I':
      return 7;
    default:
      return -1;
  }
}

/// Lines of a stream with one line of look-ahead and the current line number.
class LineReader {
 public:
  explicit LineReader(std::istream& in) : in_(in) {}
  bool next(std::string& line) {
    if (pending_) {
      line = std::move(*pending_);
      pending_.reset();
    } else if (!std::getline(in_, line)) {
      return false;
    }
    ++number_;
    return true;
  }
  /// Hands `line` out again on the next call of next().
  void putBack(std::string line) {
    pending_ = std::move(line);
    --number_;
  }
  long number() const { return number_; }

 private:
  std::istream& in_;
  std::optional<std::string> pending_;
  long number_ = 0;
};

/// The epoch line and broadcast-orbit line of a RINEX record where each
/// KeplerEphemeris field is read (0: the epoch line), for error lines.
int orbitLineOf(const std::string& field) {
  static const std::map<std::string, int> kLines{
      {"crs", 1},  {"delta_n", 1}, {"m0", 1},     {"cuc", 2},   {"e", 2},         {"cus", 2},
      {"sqrt_a", 2}, {"toe", 3},   {"cic", 3},    {"omega0", 3}, {"cis", 3},      {"i0", 4},
      {"crc", 4},  {"omega", 4},   {"omega_dot", 4}, {"idot", 5}, {"week", 5},    {"accuracy", 6},
      {"health", 6}, {"fit_interval", 7}};
  const auto it = kLines.find(field);
  return it == kLines.end() ? 0 : it->second;
}

/// Reads the GPS or Galileo record whose epoch line is `line` (its 7
/// broadcast-orbit lines follow in `reader`).
KeplerEphemeris readKeplerRecord(const std::string& line, long record_line, LineReader& reader, const Where& where) {
  const char system = line[0];
  const std::optional<long> prn = parseInteger(line.substr(1, 2));
  if (!prn || *prn < 1 || *prn > 99)
    where.failAt(record_line, "satellite number " + inQuotes(line.substr(1, 2)) + " is not an integer in [1, 99]");
  // Epoch line: A1,I2.2,1X,I4,5(1X,I2.2),3D19.12.
  std::array<std::string, 3> clock_fields;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t start = 23 + k * kFieldWidth;
    clock_fields[k] = start < line.size() ? line.substr(start, kFieldWidth) : std::string();
  }
  constexpr int kCount = 7;
  std::array<OrbitLine, kCount> orbit;
  for (int k = 0; k < kCount; ++k) {
    std::string next;
    if (!reader.next(next)) {
      std::ostringstream out;
      char id[8];
      std::snprintf(id, sizeof id, "%c%02ld", system, *prn);
      out << "truncated " << id << " record started on line "
          << record_line << ": expected " << kCount << " broadcast-orbit lines, found " << k;
      where.failAt(reader.number(), out.str());
    }
    if (!isOrbitLine(next)) {
      std::ostringstream out;
      out << "expected broadcast-orbit line " << k + 1 << " of " << kCount << " of the record started on line "
          << record_line << " (4 blanks then 4 fields of 19 columns), found " << inQuotes(next);
      where.failAt(reader.number(), out.str());
    }
    orbit[static_cast<std::size_t>(k)] = splitOrbitLine(next);
  }

  // Field access with the line it came from: orbit line k (1..7), field j (1..4).
  auto orbitValue = [&](int k, int j, bool optional) {
    const std::string& text = orbit[static_cast<std::size_t>(k - 1)].fields[static_cast<std::size_t>(j - 1)];
    const std::optional<double> value = parseNumber(text);
    if (!value) {
      if (optional && trim(text).empty()) return 0.0;
      std::ostringstream out;
      out << "broadcast-orbit " << k << ", field " << j << " (columns " << 5 + (j - 1) * kFieldWidth << "-"
          << 4 + j * kFieldWidth << "): cannot read " << inQuotes(text) << " as a number";
      where.failAt(record_line + k, out.str());
    }
    return *value;
  };
  // An integer field, range-checked before it is converted.
  auto integerValue = [&](int k, int j, double lo, double hi, const char* what) {
    const double value = orbitValue(k, j, false);
    if (!(value >= lo && value <= hi && value == std::floor(value))) {
      std::ostringstream out;
      out << "broadcast-orbit " << k << ", field " << j << " (" << what << ") = " << value
          << ": accepted an integer in [" << lo << ", " << hi << "]";
      where.failAt(record_line + k, out.str());
    }
    return static_cast<long>(value);
  };
  auto clockValue = [&](std::size_t j) {
    const std::optional<double> value = parseNumber(clock_fields[j]);
    if (!value) {
      std::ostringstream out;
      out << "clock field " << j + 1 << ": cannot read " << inQuotes(clock_fields[j]) << " as a number";
      where.failAt(record_line, out.str());
    }
    return *value;
  };

  KeplerEphemeris eph;
  eph.id = {system == 'G' ? System::Gps : System::Galileo, static_cast<int>(*prn)};
  eph.gm_m3ps2 = system == 'G' ? kGmGps_m3ps2 : kGmGalileo_m3ps2;
  {
    std::array<std::optional<long>, 6> parts;
    const std::array<std::pair<std::size_t, std::size_t>, 6> columns{
        {{4, 4}, {9, 2}, {12, 2}, {15, 2}, {18, 2}, {21, 2}}};
    for (std::size_t k = 0; k < 6; ++k) {
      if (columns[k].first < line.size()) parts[k] = parseInteger(line.substr(columns[k].first, columns[k].second));
      if (!parts[k] || *parts[k] < 0 || *parts[k] > 9999)
        where.failAt(record_line, "malformed epoch (columns 5-23): expected 'YYYY MM DD hh mm ss'");
    }
    try {
      eph.toc = GpsTime::fromCalendar(static_cast<int>(*parts[0]), static_cast<int>(*parts[1]),
                                      static_cast<int>(*parts[2]), static_cast<int>(*parts[3]),
                                      static_cast<int>(*parts[4]), static_cast<double>(*parts[5]));
    } catch (const std::invalid_argument& error) {
      where.failAt(record_line, std::string("epoch: ") + error.what());
    }
  }
  eph.af0_s = clockValue(0);
  eph.af1 = clockValue(1);
  eph.af2_per_s = clockValue(2);
  // Broadcast orbit 1: IODE/IODnav, Crs, Delta n, M0.
  orbitValue(1, 1, false);
  eph.crs = orbitValue(1, 2, false);
  eph.delta_n = orbitValue(1, 3, false);
  eph.m0 = orbitValue(1, 4, false);
  // 2: Cuc, e, Cus, sqrt(A).
  eph.cuc = orbitValue(2, 1, false);
  eph.e = orbitValue(2, 2, false);
  eph.cus = orbitValue(2, 3, false);
  eph.sqrt_a = orbitValue(2, 4, false);
  // 3: Toe, Cic, OMEGA0, Cis.
  eph.toe_s = orbitValue(3, 1, false);
  eph.cic = orbitValue(3, 2, false);
  eph.omega0 = orbitValue(3, 3, false);
  eph.cis = orbitValue(3, 4, false);
  // 4: i0, Crc, omega, OMEGA DOT.
  eph.i0 = orbitValue(4, 1, false);
  eph.crc = orbitValue(4, 2, false);
  eph.omega = orbitValue(4, 3, false);
  eph.omega_dot = orbitValue(4, 4, false);
  // 5: IDOT, L2 codes / data sources, week (continuous, goes with toe), spare.
  eph.idot = orbitValue(5, 1, false);
  eph.week = integerValue(5, 3, 0, 9999, "week");
  // 6: URA / SISA (m), health, TGD / BGDs.
  eph.accuracy_m = orbitValue(6, 1, false);
  eph.health = static_cast<int>(integerValue(6, 2, 0, 1e9, "health"));
  // 7: transmission time, fit interval (GPS, hours; 0 = 4 h), spares.
  const double fit_hours = system == 'G' ? orbitValue(7, 2, true) : 0.0;
  if (!(fit_hours >= 0.0 && fit_hours <= 1000.0)) {
    std::ostringstream out;
    out << "broadcast-orbit 7, field 2 (fit interval) = " << fit_hours << " h: accepted [0, 1000] h (0: 4 h)";
    where.failAt(record_line + 7, out.str());
  }
  eph.fit_half_interval_s = (fit_hours > 0.0 ? fit_hours : 4.0) * 1800.0;
  if (system == 'E') {
    // The Galileo SV health word packs data-validity and signal-health bits of
    // E1B, E5a and E5b; any bit set makes the record unusable here.
    eph.health = eph.health != 0 ? 1 : 0;
  }
  try {
    eph.validate();
  } catch (const EphemerisFieldError& error) {
    where.failAt(record_line + orbitLineOf(error.field()), "invalid " + eph.id.str() + " record: " + error.what());
  }
  return eph;
}

/// Skips the broadcast-orbit lines of a record of a system that is not read:
/// its own count, then any further lines that can only be orbit lines
/// (a writer that gives GLONASS the 3.05 fourth line in an older version).
void skipRecord(char system, int count, long record_line, LineReader& reader, const Where& where) {
  std::string next;
  for (int k = 0; k < count; ++k) {
    if (!reader.next(next)) {
      std::ostringstream out;
      out << "truncated " << system << " record started on line " << record_line << ": expected " << count
          << " broadcast-orbit lines, found " << k;
      where.failAt(reader.number(), out.str());
    }
    if (!isOrbitLine(next)) {
      std::ostringstream out;
      out << "expected broadcast-orbit line " << k + 1 << " of " << count << " of the " << system
          << " record started on line " << record_line << ", found " << inQuotes(next);
      where.failAt(reader.number(), out.str());
    }
  }
  while (reader.next(next)) {
    if (!isOrbitLine(next)) {
      reader.putBack(std::move(next));
      break;
    }
  }
}

}  // namespace

std::vector<KeplerEphemeris> parseYumaAlmanac(std::istream& in, const std::string& name, long reference_week) {
  Where where(name);
  std::vector<KeplerEphemeris> almanac;
  std::optional<YumaRecord> record;
  std::string line;
  long line_number = 0;
  while (std::getline(in, line)) {
    where.setLine(++line_number);
    const std::string text = trim(line);
    if (text.empty()) continue;
    if (text.front() == '*') {
      if (record) almanac.push_back(finishYuma(*record, where, line_number, reference_week));
      record = YumaRecord{};
      record->start_line = line_number;
      continue;
    }
    if (!record)
      where.fail("expected a '******** Week N almanac for PRN-NN ********' record header, found " + inQuotes(text));
    const auto colon = text.find(':');
    if (colon == std::string::npos) where.fail("expected 'Key: value', found " + inQuotes(text));
    const std::optional<YumaField> field = yumaField(text.substr(0, colon));
    if (!field) where.fail("unknown YUMA field " + inQuotes(text.substr(0, colon)));
    const std::optional<double> value = parseNumber(text.substr(colon + 1));
    if (!value) {
      where.fail(std::string("field '") + yumaFieldName(static_cast<int>(*field)) + "': cannot read " +
                 inQuotes(text.substr(colon + 1)) + " as a number");
    }
    auto& slot = record->values[static_cast<std::size_t>(*field)];
    if (slot) where.fail(std::string("field '") + yumaFieldName(static_cast<int>(*field)) + "' given twice");
    slot = value;
    record->lines[static_cast<std::size_t>(*field)] = line_number;
  }
  if (record) almanac.push_back(finishYuma(*record, where, line_number, reference_week));
  if (almanac.empty()) where.failAt(line_number, "no YUMA almanac record in the file");
  return almanac;
}

std::vector<KeplerEphemeris> readYumaAlmanac(const std::string& path, long reference_week) {
  std::ifstream in = openOrThrow(path);
  return parseYumaAlmanac(in, path, reference_week);
}

std::vector<KeplerEphemeris> parseRinexNavigation(std::istream& in, const std::string& name) {
  Where where(name);
  LineReader reader(in);
  std::string line;

  // Header: version and type on the first line, then labels in columns 61-80.
  double version = 0.0;
  bool have_version = false, header_done = false;
  while (reader.next(line)) {
    where.setLine(reader.number());
    const std::string label = line.size() > 60 ? trim(line.substr(60)) : std::string();
    if (reader.number() == 1) {
      if (label != "RINEX VERSION / TYPE") where.fail("expected the 'RINEX VERSION / TYPE' header line");
      const std::optional<double> parsed = parseNumber(line.substr(0, 9));
      static constexpr std::array<double, 9> kVersions{3.00, 3.01, 3.02, 3.03, 3.04, 3.05, 4.00, 4.01, 4.02};
      const bool known = parsed && std::any_of(kVersions.begin(), kVersions.end(),
                                               [&](double v) { return std::abs(*parsed - v) < 1e-6; });
      if (!known)
        where.fail("RINEX version " + inQuotes(line.substr(0, 9)) + " not supported: accepted 3.00 to 3.05, 4.00 to 4.02");
      version = *parsed;
      if (line.size() < 21 || line[20] != 'N') where.fail("file type (column 21) is not 'N' (navigation data)");
      have_version = true;
      continue;
    }
    if (label == "END OF HEADER") {
      header_done = true;
      break;
    }
  }
  if (!have_version) where.failAt(reader.number(), "empty file: expected a RINEX navigation header");
  if (!header_done) where.failAt(reader.number(), "truncated header: end of file before 'END OF HEADER'");

  std::vector<KeplerEphemeris> ephemerides;
  const bool rinex4 = version >= 4.0;
  while (reader.next(line)) {
    where.setLine(reader.number());
    if (trim(line).empty()) continue;
    if (rinex4) {
      // "> EPH G01 LNAV": the record type, the satellite and the message.
      if (line[0] != '>')
        where.fail("expected a record line '> EPH|STO|EOP|ION ...' (RINEX 4), found " + inQuotes(line));
      std::istringstream fields(line.substr(1));
      std::string type, satellite, message;
      fields >> type >> satellite >> message;
      const bool kepler = type == "EPH" && ((satellite.size() == 3 && satellite[0] == 'G' && message == "LNAV") ||
                                            (satellite.size() == 3 && satellite[0] == 'E' &&
                                             (message == "INAV" || message == "FNAV")));
      if (!kepler) {
        while (reader.next(line)) {  // skipped to the next record line
          if (!line.empty() && line[0] == '>') {
            reader.putBack(std::move(line));
            break;
          }
        }
        continue;
      }
      const long header_line = reader.number();
      if (!reader.next(line) || line.size() < 3 || line.compare(0, 3, satellite) != 0)
        where.failAt(reader.number(), "expected the epoch line of " + satellite + " after the record line " +
                                          std::to_string(header_line));
      where.setLine(reader.number());
      ephemerides.push_back(readKeplerRecord(line, reader.number(), reader, where));
      continue;
    }
    const char system = line[0];
    const int count = orbitLineCount(system, version);
    if (count < 0)
      where.fail(std::string("unknown satellite system '") + system +
                 "' at the start of a record (accepted: G, R, E, C, J, S, I)");
    if (system == 'G' || system == 'E') {
      ephemerides.push_back(readKeplerRecord(line, reader.number(), reader, where));
    } else {
      skipRecord(system, count, reader.number(), reader, where);
    }
  }
  return ephemerides;
}

std::vector<KeplerEphemeris> readRinexNavigation(const std::string& path) {
  std::ifstream in = openOrThrow(path);
  return parseRinexNavigation(in, path);
}

}  // namespace hybridnav::fusion::gnss
