// The JSON schemas of MissionView's derived channels (private to the view).
#pragma once
#include <string>

namespace coplan {
std::string GridSchema();
std::string SceneUpdateSchema();
std::string ThetaSchema();
std::string HealthSchema();
std::string MapStatsSchema();
}  // namespace coplan
