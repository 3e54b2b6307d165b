// libFuzzer target: the YUMA almanac reader on arbitrary bytes (reference week
// 2297, 2024); NavigationFileError is the expected answer to bad input.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "hybridnav/fusion/gnss_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    for (const auto& eph : hybridnav::fusion::gnss::parseYumaAlmanac(in, "fuzz.alm", 2297)) eph.validate();
  } catch (const hybridnav::fusion::gnss::NavigationFileError&) {
  }
  return 0;
}
