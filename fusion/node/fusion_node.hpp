#pragma once
#include "coplan/node.hpp"

namespace coplan {
int RunFusion(const NodeArgs& a, int formation);
}  // namespace coplan
