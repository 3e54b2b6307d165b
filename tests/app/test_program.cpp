// The hybridnav program itself: --help lists every subcommand, each answers
// --help, and --version names the version and the commit.
#include <catch2/catch.hpp>
#include <cstdio>
#include <regex>
#include <string>

#include "hybridnav/app/commands.hpp"

namespace {
const std::string kProgram = std::string(HYBRIDNAV_BINARY_DIR) + "/bin/hybridnav";

/// Standard output and exit status of the program with `args`.
std::pair<std::string, int> runProgram(const std::string& args) {
  std::FILE* pipe = popen((kProgram + " " + args + " 2>/dev/null").c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string out;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) out += buffer;
  const int status = pclose(pipe);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}
}  // namespace

TEST_CASE("hybridnav --help lists every subcommand with a line, and each has --help", "[app][program]") {
  const auto [usage, code] = runProgram("--help");
  REQUIRE(code == 0);
  CHECK(usage == hybridnav::app::programUsage());
  for (const char* command :
       {"simulate", "run", "montecarlo", "render", "detect", "eval-detector", "tune", "export"}) {
    INFO(command);
    CHECK(std::regex_search(usage, std::regex(std::string("\n  ") + command + " +[a-zA-Z]")));
    const auto [help, help_code] = runProgram(std::string(command) + " --help");
    CHECK(help_code == 0);
    CHECK(help.rfind(std::string("usage: hybridnav ") + command, 0) == 0);
  }
  CHECK(runProgram("no-such-command").second == 2);
}

TEST_CASE("hybridnav --version prints the version and the commit", "[app][program]") {
  const auto [text, code] = runProgram("--version");
  CHECK(code == 0);
  // A 12-digit commit (with -dirty for local changes), or unknown outside git.
  CHECK(std::regex_match(text, std::regex("hybridnav [0-9]+\\.[0-9]+\\.[0-9]+ \\(commit ([0-9a-f]{12}(-dirty)?|unknown)\\)\n")));
}
