#include "shared_truth.hpp"

#include <chrono>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <unistd.h>

#include <sys/stat.h>

#include "coplan/field_config.hpp"
#include "coplan/truth_file.hpp"

#include "processes.hpp"

namespace coplan {

SharedTruth::SharedTruth(const config::Scenario& sc, bool wanted) {
  if (!wanted || !FiniteDifferenceTruth(sc)) return;  // an exact truth costs each process less than a file
  const int steps = sc.time().steps();
  RemoveOrphans(std::filesystem::temp_directory_path());  // left by launchers before the memfd
  const auto t0 = std::chrono::steady_clock::now();
  // Catmull-Rom in time reads two snapshots past a sample's; the processes simulate on past the
  // file if a run goes beyond it (same bits). SIGINT / SIGTERM stop the writing. The truth lives
  // in a memfd, never on a file system: no kill of the launcher leaves it behind.
  fd_ = WriteTruthMemfd(sc, steps + 3, [] { return LaunchSignal() != 0; });
  path_ = "/proc/self/fd/" + std::to_string(fd_);  // each child reads its inherited descriptor
  struct stat st {};
  const double mib = fstat(fd_, &st) == 0 ? static_cast<double>(st.st_size) / (1 << 20) : 0.0;
  std::cerr << "coplan-launch: truth simulated once (" << steps + 3 << " snapshots, " << static_cast<long long>(mib)
            << " MiB, " << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
            << " s) in memory, shared with the agents and the mapper\n";
}

void SharedTruth::Remove() {
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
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
