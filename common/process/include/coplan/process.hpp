// Process conventions shared by every coplan program:
//   exit 0 success (and --help/--version), 1 runtime failure, 2 bad configuration or input.
#pragma once
#include <functional>
#include <stdexcept>
#include <string>

// CLI11 is declared, not included: it costs about 10 s of compile per translation unit at -O2,
// and most includers (everything that reads a scenario) never parse a command line. Files that
// build a CLI::App include <CLI/CLI.hpp> themselves.
namespace CLI {
class App;
}  // namespace CLI

namespace coplan {

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitConfig = 2;

// A configuration error: the message names the file and key; programs exit 2 on it.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An input error found after parsing (bad value of an option, bad sample): exit 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses argv with CLI11 (--help/--version print and exit 0; parse errors exit 2 with a
// one-line message), then runs body; ConfigError/InputError -> 2, other exceptions -> 1.
int RunMain(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

}  // namespace coplan
