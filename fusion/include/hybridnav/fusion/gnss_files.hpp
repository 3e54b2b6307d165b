#pragma once
/// \file
/// Readers of GNSS orbit files into KeplerEphemeris records:
/// - YUMA almanacs (the text almanac format published by the US Coast Guard
///   navigation center for GPS),
/// - RINEX navigation files, versions 3.00 to 3.05 and 4.00 to 4.02, of any
///   constellation mix: GPS ('G') and Galileo ('E') records are read, records
///   of the other systems are skipped by their own length (RINEX 3.05 Table
///   A-series: GLONASS 'R' and SBAS 'S' 3 broadcast-orbit lines, GLONASS 4 from
///   version 3.05 on, BeiDou 'C', QZSS 'J' and IRNSS/NavIC 'I' 7; in RINEX 4
///   every record starts with a '> ' line naming its message, and every record
///   but GPS LNAV and Galileo INAV/FNAV ephemerides is skipped to the next one).
///
/// Every orbit and clock field is range-checked (KeplerEphemeris::validate).
/// Every error is a NavigationFileError whose message starts "FILE:LINE: " and
/// says what was expected there (a truncated record names the line where the
/// file ended, an out-of-range field the line it is on).
#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hybridnav/fusion/gnss_ephemeris.hpp"

namespace hybridnav::fusion::gnss {

/// Bad content (or no access) in a navigation file: the file's fault, not the program's.
class NavigationFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads a YUMA almanac. YUMA weeks are modulo 1024; each is resolved to the
/// full week within +-512 weeks of `reference_week` (for example the week of
/// the scenario's start epoch). Unhealthy satellites are kept with their
/// health code (selectEphemeris skips them); every orbit is used within
/// kAlmanacHalfInterval_s of its time of applicability. Throws
/// NavigationFileError on a file that cannot be opened, an unknown or missing
/// field, a malformed or out-of-range value or a truncated record.
std::vector<KeplerEphemeris> readYumaAlmanac(const std::string& path, long reference_week);
/// Same from a stream; `name` is used in the error messages.
std::vector<KeplerEphemeris> parseYumaAlmanac(std::istream& in, const std::string& name, long reference_week);

/// Reads a RINEX 3 or 4 navigation file (header up to END OF HEADER, then records).
/// GPS orbits are usable for half their fit interval around toe (2 h when the
/// fit interval field is 0 or blank), Galileo orbits for 2 h.
std::vector<KeplerEphemeris> readRinexNavigation(const std::string& path);
/// Same from a stream; `name` is used in the error messages.
std::vector<KeplerEphemeris> parseRinexNavigation(std::istream& in, const std::string& name);

}  // namespace hybridnav::fusion::gnss
