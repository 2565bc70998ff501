#include "shared_truth.hpp"

#include <chrono>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <unistd.h>

#include "coplan/truth_file.hpp"

#include "processes.hpp"

namespace coplan {

SharedTruth::SharedTruth(const config::Scenario& sc, bool wanted) {
  if (!wanted || sc.field().kind() != "pde") return;
  const int steps = sc.time().steps();
  const std::filesystem::path tmp = std::filesystem::temp_directory_path();
  RemoveOrphans(tmp);
  std::string tmpl = (tmp / ("coplan-truth-" + std::to_string(getpid()) + "-XXXXXX")).string();
  if (mkdtemp(tmpl.data()) == nullptr)
    throw std::runtime_error("coplan-launch: cannot create a directory for the shared truth in " + tmpl);
  dir_ = tmpl;
  path_ = dir_ + "/truth.bin";
  const auto t0 = std::chrono::steady_clock::now();
  // Catmull-Rom in time reads two snapshots past a sample's; the processes simulate on past the
  // file if a run goes beyond it (same bits). SIGINT / SIGTERM stop the writing (then nothing
  // was started and the directory goes: a constructor that throws runs no destructor).
  try {
    WriteTruthFile(sc, steps + 3, path_, [] { return LaunchSignal() != 0; });
  } catch (...) {
    Remove();
    throw;
  }
  std::cerr << "coplan-launch: truth simulated once (" << steps + 3 << " snapshots, "
            << std::filesystem::file_size(path_) / (1 << 20) << " MiB, "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s) in " << path_
            << "\n";
}

void SharedTruth::Remove() {
  std::error_code ignored;
  if (!dir_.empty()) std::filesystem::remove_all(dir_, ignored);
}

void SharedTruth::RemoveOrphans(const std::filesystem::path& tmp) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(tmp, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("coplan-truth-", 0) != 0) continue;
    const std::string pid = name.substr(13, name.find('-', 13) - 13);
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream comm("/proc/" + pid + "/comm");
    std::string running;
    if (comm >> running && running == "coplan-launch") continue;  // a launch under way
    std::filesystem::remove_all(e.path(), ec);
  }
}

}  // namespace coplan
