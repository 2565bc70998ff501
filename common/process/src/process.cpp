#include "coplan/process.hpp"

#include <iostream>

#include <CLI/CLI.hpp>

#include "coplan/line_output.hpp"

namespace coplan {

int RunMain(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  const ScopedLineOutput whole_lines;  // processes sharing a terminal never split each other's lines
  app.set_version_flag("--version", std::string(app.get_name()) + " " + COPLAN_VERSION);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return kExitOk;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return kExitOk;
  } catch (const CLI::CallForVersion& e) {
    std::cout << e.what() << "\n";
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    std::cerr << app.get_name() << ": " << e.what() << "\n";
    return kExitConfig;
  }
  try {
    return body();
  } catch (const ConfigError& e) {
    std::cerr << app.get_name() << ": config error: " << e.what() << "\n";
    return kExitConfig;
  } catch (const InputError& e) {
    std::cerr << app.get_name() << ": " << e.what() << "\n";
    return kExitConfig;
  } catch (const std::exception& e) {
    std::cerr << app.get_name() << ": error: " << e.what() << "\n";
    return kExitRuntime;
  }
}

}  // namespace coplan
