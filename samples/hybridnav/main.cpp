// hybridnav: vision-aided navigation on approach and landing (see README.md).
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include "hybridnav/app/commands.hpp"
#include "hybridnav/app/process_memory.hpp"
#include "hybridnav_version.hpp"

namespace {

/// An installed program uses the assets installed beside it
/// (<prefix>/share/hybridnav/assets), unless $HYBRIDNAV_ASSETS says otherwise;
/// the program in the build tree has none there and keeps the source tree's.
void useInstalledAssets() {
  if (std::getenv("HYBRIDNAV_ASSETS")) return;
  std::error_code ec;
  const auto program = std::filesystem::canonical("/proc/self/exe", ec);
  if (ec) return;
  const auto assets = (program.parent_path() / HYBRIDNAV_ASSETS_FROM_BIN).lexically_normal();
  if (std::filesystem::is_directory(assets / "scenarios", ec)) setenv("HYBRIDNAV_ASSETS", assets.c_str(), 0);
}

}  // namespace

int main(int argc, char** argv) {
  hybridnav::app::keepFreedFrameMemory();
  useInstalledAssets();
  if (argc >= 2 && (std::string(argv[1]) == "--version" || std::string(argv[1]) == "-V")) {
    std::cout << "hybridnav " << HYBRIDNAV_VERSION << " (commit " << HYBRIDNAV_COMMIT << ")\n";
    return 0;
  }
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::cout << hybridnav::app::programUsage();
    return argc < 2 ? 2 : 0;
  }
  try {
    return hybridnav::app::runCommand(argv[1], std::vector<std::string>(argv + 2, argv + argc));
  } catch (const std::exception& e) {
    std::cerr << "hybridnav " << argv[1] << ": error: " << e.what() << "\n";
    return 1;
  }
}
