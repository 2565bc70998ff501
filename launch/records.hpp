// What a launch leaves beside the mission's outputs: the cause of a run that did not complete
// (in summary.json) and each process's exit and resources (processes.json).
#pragma once
#include <string>
#include <vector>

#include "processes.hpp"

namespace coplan {

// A run that did not complete says why in DIR/summary.json (the mapper's partial summary, or a
// summary of the cause alone).
void RecordCause(const std::string& dir, const std::string& process, const std::string& cause);
// DIR/processes.json.
void WriteProcesses(const std::string& out, const std::vector<Child>& children, bool truth_shared);

}  // namespace coplan
