#pragma once
#include "coplan/node.hpp"

namespace coplan {
// Runs agent `id` (global id, formations counted in order); rejoin = take up a running mission.
int RunAgent(const NodeArgs& a, int id, bool rejoin);
}  // namespace coplan
