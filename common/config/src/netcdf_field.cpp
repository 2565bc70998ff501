#include "coplan/netcdf_field.hpp"

#include <ncDim.h>
#include <ncFile.h>
#include <ncVar.h>
#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace coplan {
namespace {

constexpr double kMaxValues = 1 << 27;    // values of z read into memory (1 GiB of doubles)
constexpr double kMaxAbsValue = 1e12;     // a field value beyond this is no concentration
constexpr double kMinSpacingM = 1e-6;     // grid spacing bounds, m
constexpr double kMaxExtentM = 10000;     // the scenario's largest domain side (kMaxDomainM)

}  // namespace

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
      if (static_cast<double>(v.getDim(0).getSize()) > kMaxValues) throw bad(name, "declares more values than can be read");
      std::vector<double> c(v.getDim(0).getSize());
      v.getVar(c.data());
      return c;
    };
    const std::vector<double> t = coord(cfg.time_variable()), x = coord(cfg.x_variable()), y = coord(cfg.y_variable());
    auto uniform = [&](const std::vector<double>& c, const std::string& name) {
      if (c.size() < 4) throw bad(name, "needs at least 4 values");
      for (size_t i = 0; i < c.size(); ++i)
        if (!std::isfinite(c[i])) throw bad(name, "non-finite value at index " + std::to_string(i));
      const double h = c[1] - c[0];
      if (!(h > 0)) throw bad(name, "must increase");
      if (h < kMinSpacingM || h * static_cast<double>(c.size() - 1) > kMaxExtentM)
        throw bad(name, "spacing " + std::to_string(h) + " m: the grid must have a spacing of at least 1 um and span at most 10 km");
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
    if (static_cast<double>(n) * static_cast<double>(t.size()) > kMaxValues)
      throw bad(cfg.variable(), std::to_string(t.size()) + " x " + std::to_string(y.size()) + " x " + std::to_string(x.size()) +
                                    " values: more than the " + std::to_string(static_cast<long long>(kMaxValues)) + " a truth may hold");
    // Values never written read as the fill value (the attribute's, else netCDF's default for
    // the type): missing data, not a field.
    std::vector<double> fills = {z.getType() == nc::ncFloat ? static_cast<double>(NC_FILL_FLOAT) : NC_FILL_DOUBLE};
    const auto atts = z.getAtts();
    for (const char* name : {"_FillValue", "missing_value"}) {
      const auto a = atts.find(name);
      if (a == atts.end() || a->second.getAttLength() != 1) continue;
      double v = 0;
      a->second.getValues(&v);
      fills.push_back(v);
    }
    for (size_t k = 0; k < t.size(); ++k) {
      std::vector<double> s(n);
      z.getVar({k, 0, 0}, {1, y.size(), x.size()}, s.data());
      const std::string at = " at time index " + std::to_string(k);
      auto num = [](double v) {
        std::ostringstream os;
        os << std::setprecision(6) << v;
        return os.str();
      };
      for (double v : s) {
        if (!std::isfinite(v)) throw bad(cfg.variable(), "non-finite value" + at);
        if (std::find(fills.begin(), fills.end(), v) != fills.end())
          throw bad(cfg.variable(), "fill value " + num(v) + at + " (never written: missing data)");
        if (std::abs(v) > kMaxAbsValue) throw bad(cfg.variable(), "value " + num(v) + at + " beyond +-1e12");
      }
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
