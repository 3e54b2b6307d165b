// libFuzzer target: the `detect --prior F` file (YAML or JSON corners); a
// ConfigError is the expected answer to bad input.
#include <cstddef>
#include <cstdint>
#include <string>

#include "hybridnav/app/config.hpp"
#include "hybridnav/app/detector_commands.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    hybridnav::app::parseCornerPriors(std::string(reinterpret_cast<const char*>(data), size), "fuzz_prior.yaml");
  } catch (const hybridnav::app::ConfigError&) {
  }
  return 0;
}
