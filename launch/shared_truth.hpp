// The mission's simulated truth, simulated once into an anonymous memory file (a memfd,
// truth_file.hpp) that every agent and the mapper inherit and map, freed with the last of them. Nothing for a truth
// that is not simulated (a recording, an analytic puff, a NetCDF grid: reading those costs little).
#pragma once
#include <filesystem>
#include <string>

#include "scenario.pb.h"

namespace coplan {

class SharedTruth {
 public:
  SharedTruth(const config::Scenario& sc, bool wanted);
  ~SharedTruth() { Remove(); }
  SharedTruth(const SharedTruth&) = delete;
  SharedTruth& operator=(const SharedTruth&) = delete;
  const std::string& path() const { return path_; }

 private:
  void Remove();
  // Launchers before the memfd wrote coplan-truth-<pid>-* directories in /tmp, and one killed by
  // SIGKILL left its behind: removed by the next launch once no coplan-launch of that pid runs.
  static void RemoveOrphans(const std::filesystem::path& tmp);
  int fd_ = -1;
  std::string path_;
};

}  // namespace coplan
