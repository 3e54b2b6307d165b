#pragma once
// Runs the hybridnav program itself (exit codes and stderr are the program's
// interface: main() turns uncaught exceptions into exit code 1).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace hybridnav_test {

struct ProgramResult {
  int exit_code = -1;
  std::string err;  ///< stderr
  std::string out;  ///< stdout
  /// Lines of stderr (a bad input must give exactly one).
  int errLines() const {
    int n = 0;
    for (char c : err) n += c == '\n';
    return n;
  }
};

inline std::string shellQuote(const std::string& s) {
  std::string out(1, '\'');  // built piecewise: GCC 12 warns (-Wrestrict) on "'" + std::string
  for (char c : s) {
    if (c == '\'') out.append("'\\''");
    else out.push_back(c);
  }
  out.push_back('\'');
  return out;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Runs `hybridnav ARGS...` with the working directory `cwd`.
inline ProgramResult runProgram(const std::vector<std::string>& args, const std::filesystem::path& cwd) {
  std::filesystem::create_directories(cwd);
  std::string command = "cd ";
  command.append(shellQuote(cwd.string())).append(" && ").append(shellQuote(HYBRIDNAV_PROGRAM));
  for (const auto& a : args) command.append(" ").append(shellQuote(a));
  const auto out_file = cwd / ".stdout", err_file = cwd / ".stderr";
  command.append(" >").append(shellQuote(out_file.string())).append(" 2>").append(shellQuote(err_file.string()));
  const int status = std::system(command.c_str());
  ProgramResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err_file);
  r.out = slurp(out_file);
  std::filesystem::remove(out_file);
  std::filesystem::remove(err_file);
  return r;
}

}  // namespace hybridnav_test
