// libFuzzer target: the RINEX 3/4 navigation reader on arbitrary bytes. A
// NavigationFileError is the expected answer to bad input; anything else
// (another exception, a sanitizer report, a hang) is a finding.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "hybridnav/fusion/gnss_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    for (const auto& eph : hybridnav::fusion::gnss::parseRinexNavigation(in, "fuzz.rnx")) eph.validate();
  } catch (const hybridnav::fusion::gnss::NavigationFileError&) {
  }
  return 0;
}
