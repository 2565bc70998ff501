// The mission's simulated truth, simulated once into a temporary file (truth_file.hpp) that every
// agent and the mapper map, removed with this object. Nothing for a truth that is not simulated
// (a recording, an analytic puff, a NetCDF grid: reading those costs little).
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
  // A launcher killed by SIGKILL leaves its directory: coplan-truth-<pid>-*, removed by the next
  // launch once no coplan-launch of that pid runs.
  static void RemoveOrphans(const std::filesystem::path& tmp);
  std::string dir_, path_;
};

}  // namespace coplan
