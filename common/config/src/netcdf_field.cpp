#include "coplan/netcdf_field.hpp"

#include <ncDim.h>
#include <ncFile.h>
#include <ncVar.h>

#include <cmath>

namespace coplan {

GriddedFieldOptions LoadNetcdfField(const config::NetcdfField& cfg, double ambient) {
  namespace nc = netCDF;
  const std::string& path = cfg.path();
  auto bad = [&](const std::string& var, const std::string& why) -> ConfigError {
    return ConfigError(path + ": variable '" + var + "': " + why);
  };
  try {
    nc::NcFile f(path, nc::NcFile::read);
    auto var = [&](const std::string& name) {
      nc::NcVar v = f.getVar(name);
      if (v.isNull()) throw bad(name, "not found");
      return v;
    };
    auto coord = [&](const std::string& name) {
      nc::NcVar v = var(name);
      if (v.getDimCount() != 1) throw bad(name, "must be one-dimensional");
      std::vector<double> c(v.getDim(0).getSize());
      v.getVar(c.data());
      return c;
    };
    const std::vector<double> t = coord(cfg.time_variable()), x = coord(cfg.x_variable()), y = coord(cfg.y_variable());
    auto uniform = [&](const std::vector<double>& c, const std::string& name) {
      if (c.size() < 4) throw bad(name, "needs at least 4 values");
      const double h = c[1] - c[0];
      if (!(h > 0)) throw bad(name, "must increase");
      for (size_t i = 1; i < c.size(); ++i)
        if (std::abs((c[i] - c[i - 1]) - h) > 1e-6 * std::abs(h)) throw bad(name, "spacing is not uniform at index " + std::to_string(i));
      return h;
    };
    GriddedFieldOptions o;
    o.ambient = ambient;
    o.grid.nx = static_cast<int>(x.size());
    o.grid.ny = static_cast<int>(y.size());
    o.grid.x0 = x[0];
    o.grid.y0 = y[0];
    o.grid.dx = uniform(x, cfg.x_variable());
    o.grid.dy = uniform(y, cfg.y_variable());
    o.times = t;
    nc::NcVar z = var(cfg.variable());
    if (z.getDimCount() != 3 || z.getDim(0).getSize() != t.size() || z.getDim(1).getSize() != y.size() ||
        z.getDim(2).getSize() != x.size())
      throw bad(cfg.variable(), "must have dimensions (" + cfg.time_variable() + ", " + cfg.y_variable() + ", " + cfg.x_variable() + ")");
    const size_t n = x.size() * y.size();
    for (size_t k = 0; k < t.size(); ++k) {
      std::vector<double> s(n);
      z.getVar({k, 0, 0}, {1, y.size(), x.size()}, s.data());
      for (double v : s)
        if (!std::isfinite(v)) throw bad(cfg.variable(), "non-finite value at time index " + std::to_string(k));
      o.snapshots.push_back(std::move(s));
    }
    std::string why;
    if (!o.IsValid(&why)) throw ConfigError(path + ": " + why);
    return o;
  } catch (const nc::exceptions::NcException& e) {
    throw ConfigError(path + ": cannot read NetCDF: " + std::string(e.what()));
  }
}

}  // namespace coplan
