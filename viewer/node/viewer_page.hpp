// The page served at "/" (page/index.html, embedded at configure time).
#pragma once
#include <string>

namespace coplan {
const std::string& ViewerPage();
}  // namespace coplan
