#pragma once
#include <string>

#include "coplan/node.hpp"

namespace coplan {
int RunMapper(const NodeArgs& a, const std::string& out_dir, bool no_figures);
}  // namespace coplan
