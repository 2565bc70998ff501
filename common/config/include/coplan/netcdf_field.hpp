// Reading a gridded truth z(time, y, x) from NetCDF into the core's GriddedField options.
#pragma once
#include "coplan/gridded_field.hpp"
#include "coplan/scenario.hpp"

namespace coplan {
// Throws ConfigError naming the file and the variable.
GriddedFieldOptions LoadNetcdfField(const config::NetcdfField& cfg, double ambient);
}  // namespace coplan
