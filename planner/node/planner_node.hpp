#pragma once
#include "coplan/node.hpp"

namespace coplan {
int RunPlanner(const NodeArgs& a, int formation);
}  // namespace coplan
