// libFuzzer target: a scenario YAML through hybridnav::app::loadScenario, as
// `hybridnav run --scenario F` reads it (from a file, so that relative asset
// paths resolve as for a user). Input errors (app::isInputError: exit code 2)
// are the expected answers; any other exception is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "hybridnav/app/commands.hpp"
#include "hybridnav/app/scenario_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = [] {
    const auto dir = std::filesystem::temp_directory_path() / ("hybridnav_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return (dir / "scenario.yaml").string();
  }();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    hybridnav::app::loadScenario(path, {});
  } catch (const std::exception& e) {
    if (!hybridnav::app::isInputError(e)) throw;
  }
  return 0;
}
