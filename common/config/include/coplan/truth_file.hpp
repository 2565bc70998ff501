// One simulated truth per mission (field.kind = pde): coplan-launch simulates the scenario's
// truth once and writes its snapshots to a file; every agent and the mapper map it read-only
// (--truth-file) instead of each simulating the same PDE. Readings are the same bits.
//
// File layout (native byte order, this machine's doubles; the file lives for one run on one host):
//   header (kTruthHeaderBytes): "CPLTRUTH", version, nx, ny, frame count, sub-steps, then the
//   PdeFieldOptions that made it (so a file from another scenario is refused, naming what differs);
//   then `count` frames of PdeFrames::FrameSize(nx, ny) doubles (node values, spline coefficients).
#pragma once
#include <functional>
#include <memory>
#include <string>

#include "coplan/field_source.hpp"

#include "scenario.pb.h"

namespace coplan {

constexpr size_t kTruthHeaderBytes = 512;

// Writes frames 0..count-1 of the scenario's simulated truth to path (through path + ".part" and
// a rename, so no reader sees half a file). Throws ConfigError when the field is not simulated,
// std::runtime_error naming the path when it cannot be written or when `cancelled` (asked between
// frames) says so; the part written is removed.
void WriteTruthFile(const config::Scenario& s, int count, const std::string& path,
                    const std::function<bool()>& cancelled = {});
// The same into an anonymous memory file (memfd) with no path at all: returns its descriptor,
// inherited by the children the caller starts (not close-on-exec), who read it as
// "/proc/self/fd/<fd>". Nothing is left behind however the caller ends: the kernel frees it with
// the last process that holds it. Throws std::runtime_error as WriteTruthFile does.
int WriteTruthMemfd(const config::Scenario& s, int count, const std::function<bool()>& cancelled = {});

// Maps path read-only; throws InputError naming the file and the reason when it is not a truth
// file, is cut short, or was written for another truth (naming the first option that differs).
PdeFrames MapTruthFile(const config::Scenario& s, const std::string& path);

// --truth-file for a process's truth: attaches the file's frames to truth (which must be the
// scenario's simulated truth; InputError otherwise). An empty path does nothing.
void UseTruthFile(FieldSource* truth, const config::Scenario& s, const std::string& path);

// MakeFieldSource with the truth file (if any) attached.
std::unique_ptr<FieldSource> MakeFieldSource(const config::Scenario& s, const std::string& truth_file);

}  // namespace coplan
