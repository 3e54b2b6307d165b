#pragma once
// Runs a subcommand in-process with std::cout and std::cerr captured (the
// app tests' view of what a user sees).
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "hybridnav/app/commands.hpp"

namespace hybridnav::test {

struct Captured {
  int code = 0;
  std::string out, err;
};

inline Captured runCaptured(const std::string& command, const std::vector<std::string>& args) {
  std::ostringstream out, err;
  auto* old_out = std::cout.rdbuf(out.rdbuf());
  auto* old_err = std::cerr.rdbuf(err.rdbuf());
  Captured c;
  try {
    c.code = app::runCommand(command, args);
  } catch (...) {
    std::cout.rdbuf(old_out);
    std::cerr.rdbuf(old_err);
    throw;
  }
  std::cout.rdbuf(old_out);
  std::cerr.rdbuf(old_err);
  c.out = out.str();
  c.err = err.str();
  return c;
}

}  // namespace hybridnav::test
