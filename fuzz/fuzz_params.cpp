// libFuzzer target: a detector parameter file (`--params F`, best_params.yaml);
// a ConfigError is the expected answer to bad input.
#include <cstddef>
#include <cstdint>
#include <string>

#include "hybridnav/app/config.hpp"
#include "hybridnav/app/detector_params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    hybridnav::app::parseDetectorParams(std::string(reinterpret_cast<const char*>(data), size), "fuzz_params.yaml");
  } catch (const hybridnav::app::ConfigError&) {
  }
  return 0;
}
