// Fuzz target: a NetCDF file (classic or netCDF-4) as a gridded truth z(time, y, x).
// Documented failure: ConfigError naming the file and variable. Invariant: a loaded field has
// valid options and samples finite numbers over its grid and time span.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "coplan/netcdf_field.hpp"

#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace coplan;
  config::NetcdfField cfg;
  cfg.set_path(fuzz::WriteFile("truth.nc", data, size));
  GriddedFieldOptions o;
  try {
    o = LoadNetcdfField(cfg, 400.0);
  } catch (const ConfigError&) {
    return 0;
  }
  std::string why;
  if (!o.IsValid(&why)) {
    std::fprintf(stderr, "a loaded NetCDF truth gave invalid options: %s\n", why.c_str());
    std::abort();
  }
  const GridGeometry g = o.grid;
  const double t1 = o.times.back() - o.times.front();
  GriddedField field(std::move(o));
  fuzz::ProbeField(&field, g.x0, g.x(g.nx - 1), g.y0, g.y(g.ny - 1), t1);
  return 0;
}
