#pragma once
/// \file
/// The `hybridnav` subcommands. Each returns the process exit code: 0 on
/// success, 2 on bad input of any kind (after printing one line naming the
/// file, key or value and what is accepted); any other exception is an
/// internal failure that main() reports with exit code 1.
#include <exception>
#include <string>
#include <vector>

namespace hybridnav::app {

/// Whether `e` reports bad input (exit code 2): ConfigError,
/// std::invalid_argument, a navigation-file or an image-file error.
bool isInputError(const std::exception& e);

int runCommand(const std::string& command, const std::vector<std::string>& args);
/// Usage of the whole program.
std::string programUsage();

}  // namespace hybridnav::app
