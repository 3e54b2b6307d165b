// Navigation files of every constellation mix and version (RINEX 3.00-3.05,
// 4.00-4.02), field range checks with the file and line, YUMA eras and the
// usable span of a set of orbits (fusion/include/hybridnav/fusion/gnss_files.hpp).
#include <catch2/catch.hpp>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "hybridnav/fusion/earth.hpp"
#include "hybridnav/fusion/gnss_files.hpp"
#include "hybridnav/geometry/rotation.hpp"

using namespace hybridnav::fusion;
using namespace hybridnav::fusion::gnss;
using hybridnav::geometry::kDegToRad;

namespace {

const std::string kDataDir = std::string(HYBRIDNAV_SOURCE_DIR) + "/tests/data/gnss/";

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const NavigationFileError& e) {
    return e.what();
  }
  return "(no error)";
}

// The geometry every reader must agree on: ranges and elevations of the
// satellites visible from Toulouse-Blagnac at 02:30 GPS time on 2024-01-15.
std::vector<SatelliteGeometry> geometryOf(const std::vector<KeplerEphemeris>& records) {
  const Eigen::Vector3d receiver_e = earth::geodeticToEcef({43.629 * kDegToRad, 1.364 * kDegToRad, 200.0});
  return visibleSatellites(records, GpsTime::fromCalendar(2024, 1, 15, 2, 30, 0.0), receiver_e, -90.0 * kDegToRad);
}

}  // namespace

TEST_CASE("Mixed RINEX 3.04, 3.05 and 4.00 files give the GPS and Galileo geometry of a GPS+Galileo file",
          "[gnss][files]") {
  const auto reference = readRinexNavigation(kDataDir + "gps_gal_nav_304.rnx");
  REQUIRE(reference.size() == 3);
  const auto expected = geometryOf(reference);
  REQUIRE(expected.size() == 2);  // G05 and E11; G09 is unhealthy
  for (const char* file : {"mixed_nav_304.rnx", "mixed_nav_305.rnx", "mixed_nav_400.rnx"}) {
    INFO(file);
    const auto records = readRinexNavigation(kDataDir + file);
    // GLONASS, BeiDou, QZSS and SBAS records (and in RINEX 4 the GPS CNAV,
    // STO and ION records) are skipped; the GPS and Galileo ones are read.
    REQUIRE(records.size() == reference.size());
    const auto geometry = geometryOf(records);
    REQUIRE(geometry.size() == expected.size());
    for (std::size_t i = 0; i < geometry.size(); ++i) {
      CHECK(geometry[i].id == expected[i].id);
      CHECK(geometry[i].range_m == expected[i].range_m);
      CHECK(geometry[i].elevation_rad == expected[i].elevation_rad);
      CHECK((geometry[i].r_sat_e - expected[i].r_sat_e).norm() == 0.0);
    }
  }
}

TEST_CASE("RINEX 3.05 GLONASS records need their fourth broadcast-orbit line", "[gnss][files]") {
  // The same GLONASS record laid out as in 3.04 (three lines) under a 3.05
  // header: the next record's epoch line stands where the fourth should be.
  const std::string error = errorOf([] { readRinexNavigation(kDataDir + "mislabelled_nav_305.rnx"); });
  CHECK_THAT(error, Catch::Contains("mislabelled_nav_305.rnx:23:"));
  CHECK_THAT(error, Catch::Contains("expected broadcast-orbit line 4 of 4 of the R record started on line 19"));
}

TEST_CASE("RINEX fields out of range name the navigation file and the line", "[gnss][files]") {
  // sqrt(A) = 1e99 in G05's broadcast orbit 2 (line 13 of the file).
  const std::string error = errorOf([] { readRinexNavigation(kDataDir + "absurd_sqrta_nav.rnx"); });
  CHECK_THAT(error, Catch::StartsWith(kDataDir + "absurd_sqrta_nav.rnx:13: invalid G05 record"));
  CHECK_THAT(error, Catch::Contains("'sqrt_a'"));
  CHECK_THAT(error, Catch::Contains("accepted [2000, 8000] m^0.5"));

  // Each field of a valid record pushed out of its range in turn: the error names its line.
  std::ifstream in(kDataDir + "gps_gal_nav_304.rnx");
  std::stringstream text;
  text << in.rdbuf();
  const std::string original = text.str();
  struct Case {
    int orbit_line;  // 0: the epoch line
    int field;       // 1..4 (0..2 on the epoch line)
    const char* value;
    const char* field_name;
  };
  const Case cases[] = {{2, 2, " 9.000000000000E-01", "'e'"},         {4, 1, " 4.000000000000E+00", "'i0'"},
                        {1, 3, " 1.000000000000E-03", "'delta_n'"},   {4, 4, "-1.000000000000E-03", "'omega_dot'"},
                        {1, 2, " 1.000000000000E+05", "'crs'"},       {2, 1, " 1.000000000000E-01", "'cuc'"},
                        {3, 1, " 7.000000000000E+05", "'toe'"},       {0, 0, " 5.000000000000E+00", "'af0'"},
                        {0, 1, " 1.000000000000E-03", "'af1'"},       {3, 3, " 9.000000000000E+01", "'omega0'"},
                        {5, 3, " 2.296000000000E+03", "the clock epoch toc"}};
  const long first_record_line = 11;  // G05's epoch line in gps_gal_nav_304.rnx
  for (const Case& c : cases) {
    INFO(c.field_name);
    std::istringstream lines(original);
    std::string out, line;
    for (long n = 1; std::getline(lines, line); ++n) {
      if (n == first_record_line + c.orbit_line) {
        const std::size_t at = c.orbit_line == 0 ? 23 + 19 * static_cast<std::size_t>(c.field)
                                                 : 4 + 19 * static_cast<std::size_t>(c.field - 1);
        line.replace(at, 19, c.value);
      }
      out += line + "\n";
    }
    std::istringstream edited(out);
    const std::string error_text = errorOf([&] { parseRinexNavigation(edited, "edited.rnx"); });
    CHECK_THAT(error_text,
               Catch::StartsWith("edited.rnx:" + std::to_string(first_record_line + c.orbit_line) + ": invalid G05"));
    CHECK_THAT(error_text, Catch::Contains(c.field_name));
  }
}

TEST_CASE("RINEX versions, record lines and RINEX 4 record headers", "[gnss][files]") {
  auto parse = [](const std::string& text) {
    return errorOf([&] {
      std::istringstream in(text);
      parseRinexNavigation(in, "inline.rnx");
    });
  };
  const std::string end = "                                                            END OF HEADER\n";
  auto header = [](const char* version) {
    return std::string("     ") + version + "           N: GNSS NAV DATA    M: MIXED            RINEX VERSION / TYPE\n";
  };
  CHECK_THAT(parse(header("3.06") + end), Catch::Contains("inline.rnx:1: RINEX version '3.06' not supported"));
  CHECK(parse(header("3.00") + end) == "(no error)");
  CHECK(parse(header("4.02") + end) == "(no error)");
  // RINEX 4 records start with '> '; anything else is named.
  CHECK_THAT(parse(header("4.00") + end + "G05 2024 01 15 02 00 00\n"),
             Catch::Contains("inline.rnx:3: expected a record line '> EPH"));
  // A GPS LNAV record line must be followed by that satellite's epoch line.
  CHECK_THAT(parse(header("4.00") + end + "> EPH G05 LNAV\nE11 2024 01 15 02 10 00\n"),
             Catch::Contains("inline.rnx:4: expected the epoch line of G05 after the record line 3"));
  // A truncated skipped record (BeiDou, 7 lines) is named too.
  CHECK_THAT(parse(header("3.04") + end + "C20 2024 01 15 02 00 00\n     1.0E+00\n"),
             Catch::Contains("inline.rnx:4: truncated C record started on line 3: expected 7"));
}

TEST_CASE("YUMA weeks resolve in the era nearest the reference; almanacs have a usable span", "[gnss][files]") {
  // Week 249 of the file: 249 + 2 * 1024 = 2297 near 2024, 249 + 1024 = 1273 near 2004, 249 near 1984.
  CHECK(readYumaAlmanac(kDataDir + "sample_almanac.alm", 2297).front().week == 2297);
  CHECK(readYumaAlmanac(kDataDir + "sample_almanac.alm", 2297 + 511).front().week == 2297);
  CHECK(readYumaAlmanac(kDataDir + "sample_almanac.alm", 2297 + 513).front().week == 2297 + 1024);
  CHECK(readYumaAlmanac(kDataDir + "sample_almanac.alm", 0).front().week == 249);
  const auto almanac = readYumaAlmanac(kDataDir + "sample_almanac.alm", 2297);
  const GpsTime toa{2297, 405504.0};
  const UsableSpan span = usableSpan(almanac, false, toa);
  CHECK(span.first_s == -kAlmanacHalfInterval_s);
  CHECK(span.last_s == kAlmanacHalfInterval_s);
  CHECK(usableSatellites(almanac, false, toa) == 2);  // PRN 3 is unhealthy
  CHECK(usableSatellites(almanac, false, toa.plus(kAlmanacHalfInterval_s + 1.0)) == 0);

  // RINEX: G05 (2 h fit interval around 02:00) and E11 (around 02:10) on 2024-01-15.
  const auto records = readRinexNavigation(kDataDir + "gps_gal_nav_304.rnx");
  const GpsTime day = GpsTime::fromCalendar(2024, 1, 15, 0, 0, 0.0);
  const UsableSpan gps = usableSpan(records, false, day);
  CHECK(gps.first_s == Approx(0.0));      // 02:00 - 2 h
  CHECK(gps.last_s == Approx(4 * 3600.0));
  const UsableSpan both = usableSpan(records, true, day);
  CHECK(both.last_s == Approx(4 * 3600.0 + 600.0));
  CHECK(usableSatellites(records, true, day.plus(4 * 3600.0 + 300.0)) == 1);
  CHECK(usableSpan({}, true, day).empty());
}
