#include "coplan/netcdf_field.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <ncDim.h>
#include <ncFile.h>
#include <ncVar.h>
#include <netcdf.h>
#include <sstream>
#include <vector>

namespace coplan {
namespace {

constexpr double kMaxValues = 1 << 27;     // values of z read into memory (1 GiB of doubles)
constexpr size_t kMaxAxisNodes = 1 << 14;  // x or y coordinate values (16384: 10 km at 0.6 m)
constexpr size_t kMaxTimes = 1 << 20;      // time coordinate values (12 days at 1 s)
constexpr double kMaxAbsValue = 1e12;      // a field value beyond this is no concentration
constexpr double kMinSpacingM = 1e-6;      // grid spacing bounds, m
constexpr double kMaxExtentM = 10000;      // the scenario's largest domain side (kMaxDomainM)

std::string num(double v) {
  std::ostringstream os;
  os << std::setprecision(6) << v;
  return os.str();
}

// Bytes of variable data a classic-format file declares (its header's variables at their
// dimensions' current lengths). A file shorter than that was cut: the library would read the
// missing part as zeros.
double DeclaredDataBytes(int ncid) {
  int nvars = 0;
  if (nc_inq_nvars(ncid, &nvars) != NC_NOERR) return 0;
  double total = 0;
  for (int v = 0; v < nvars; ++v) {
    int ndims = 0;
    nc_type type;
    if (nc_inq_varndims(ncid, v, &ndims) != NC_NOERR || nc_inq_vartype(ncid, v, &type) != NC_NOERR) return 0;
    std::vector<int> dims(static_cast<size_t>(std::max(ndims, 0)));
    size_t type_size = 0;
    if ((ndims > 0 && nc_inq_vardimid(ncid, v, dims.data()) != NC_NOERR) ||
        nc_inq_type(ncid, type, nullptr, &type_size) != NC_NOERR)
      return 0;
    double n = static_cast<double>(type_size);
    for (int d : dims) {
      size_t len = 0;
      if (nc_inq_dimlen(ncid, d, &len) != NC_NOERR) return 0;
      n *= static_cast<double>(len);
    }
    total += n;
  }
  return total;
}

// A classic-format header (CDF-1, -2, -5) walked before the library opens the file: every count
// it declares (dimensions, attributes, variables, name lengths, values) must fit in the bytes
// that follow, or the library sizes its tables by the claim (found by fuzz_netcdf: a 720-byte
// file made nc_open ask for 3.5 GB). Empty when the header is consistent or not classic.
class ClassicHeader {
 public:
  explicit ClassicHeader(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    b_.resize(kMaxHeaderBytes);
    in.read(b_.data(), static_cast<std::streamsize>(b_.size()));
    b_.resize(static_cast<size_t>(in.gcount()));
    std::error_code ec;
    file_size_ = static_cast<double>(std::filesystem::file_size(path, ec));
  }
  std::string Problem() {
    if (b_.size() < 4 || b_.compare(0, 3, "CDF") != 0) return "";  // netCDF-4 (HDF5) or not NetCDF: the library says
    const int version = b_[3];
    if (version != 1 && version != 2 && version != 5) return "";
    wide_ = version == 5;
    at_ = 4;
    try {
      Count(1);  // numrecs
      List(kDimension);
      List(kAttribute);
      List(kVariable);
    } catch (const std::string& why) {
      return why;
    }
    return "";
  }

 private:
  static constexpr size_t kMaxHeaderBytes = 16u << 20;
  static constexpr uint32_t kDimension = 10, kVariable = 11, kAttribute = 12;
  uint64_t Int(size_t bytes) {
    if (at_ + bytes > b_.size()) throw std::string("the header ends early (at byte " + std::to_string(at_) + ")");
    uint64_t v = 0;
    for (size_t i = 0; i < bytes; ++i) v = v << 8 | static_cast<unsigned char>(b_[at_ + i]);
    at_ += bytes;
    return v;
  }
  // A count of items each at least min_bytes long, which must fit in what is left of the file.
  uint64_t Count(double min_bytes) {
    const uint64_t n = Int(wide_ ? 8 : 4);
    if (static_cast<double>(n) * min_bytes > file_size_ - static_cast<double>(at_))
      throw std::string("the header declares " + std::to_string(n) + " items at byte " + std::to_string(at_) +
                        " of a " + std::to_string(static_cast<long long>(file_size_)) + "-byte file");
    return n;
  }
  void Skip(uint64_t n) {
    const uint64_t padded = (n + 3) / 4 * 4;
    if (at_ + padded > b_.size()) throw std::string("the header ends early (at byte " + std::to_string(at_) + ")");
    at_ += padded;
  }
  void Name() { Skip(Count(1)); }
  size_t TypeSize(uint32_t type) {
    switch (type) {
      case 1:
      case 2:
      case 7:
        return 1;
      case 3:
      case 8:
        return 2;
      case 4:
      case 5:
      case 9:
        return 4;
      case 6:
      case 10:
      case 11:
        return 8;
      default:
        throw std::string("unknown type " + std::to_string(type) + " at byte " + std::to_string(at_));
    }
  }
  void List(uint32_t want) {
    const uint64_t tag = Int(4);
    if (tag == 0) {
      Int(wide_ ? 8 : 4);  // ABSENT: zero count
      return;
    }
    if (tag != want)
      throw std::string("unexpected list tag " + std::to_string(tag) + " at byte " + std::to_string(at_ - 4));
    const uint64_t n = Count(8);
    for (uint64_t i = 0; i < n; ++i) {
      Name();
      if (want == kDimension) {
        Int(wide_ ? 8 : 4);
      } else if (want == kAttribute) {
        const size_t size = TypeSize(static_cast<uint32_t>(Int(4)));
        Skip(Count(static_cast<double>(size)) * size);
      } else {
        const uint64_t ndims = Count(4);
        for (uint64_t d = 0; d < ndims; ++d) Int(wide_ ? 8 : 4);
        List(kAttribute);
        TypeSize(static_cast<uint32_t>(Int(4)));
        Int(wide_ ? 8 : 4);                // vsize
        Int(wide_ || b_[3] == 2 ? 8 : 4);  // begin
      }
    }
  }
  std::string b_;
  double file_size_ = 0;
  size_t at_ = 0;
  bool wide_ = false;
};

ConfigError BadVariable(const std::string& path, const std::string& var, const std::string& why) {
  return ConfigError(path + ": variable '" + var + "': " + why);
}

// A file whose header declares more variable data than it holds is refused before a read.
void RequireNotTruncated(const std::string& path, int ncid) {
  int format = 0;
  if (nc_inq_format(ncid, &format) != NC_NOERR ||
      !(format == NC_FORMAT_CLASSIC || format == NC_FORMAT_64BIT_OFFSET || format == NC_FORMAT_CDF5))
    return;
  std::error_code ec;
  const double have = static_cast<double>(std::filesystem::file_size(path, ec));
  const double declared = DeclaredDataBytes(ncid);
  if (!ec && have < declared)
    throw ConfigError(path + ": truncated: its header declares " + num(declared) +
                      " bytes of variable data, the file has " + num(have) + " bytes in all");
}

netCDF::NcVar VariableOf(const std::string& path, const netCDF::NcFile& f, const std::string& name) {
  netCDF::NcVar v = f.getVar(name);
  if (v.isNull()) throw BadVariable(path, name, "not found");
  return v;
}

// A text attribute of v, empty when there is none (or it is not text).
std::string TextAtt(const netCDF::NcVar& v, const char* name) {
  const auto atts = v.getAtts();
  const auto a = atts.find(name);
  if (a == atts.end() || a->second.getType() != netCDF::ncChar) return "";
  std::string s;
  a->second.getValues(s);
  return s.substr(0, s.find('\0'));
}

// A numeric attribute of v with `n` values, empty when there is none; refused when it has another count.
std::vector<double> NumberAtt(const std::string& path, const std::string& var, const netCDF::NcVar& v, const char* name,
                              size_t n) {
  const auto atts = v.getAtts();
  const auto a = atts.find(name);
  if (a == atts.end()) return {};
  if (a->second.getType() == netCDF::ncChar || a->second.getAttLength() != n)
    throw BadVariable(path, var, std::string("attribute ") + name + ": needs " + std::to_string(n) + " number(s)");
  std::vector<double> x(n);
  a->second.getValues(x.data());
  return x;
}

// The factor to SI of a coordinate's CF units ("" is SI: metres, seconds, as the keys say); a
// unit it does not know is refused, not guessed (a grid in feet read as metres).
double UnitFactor(const std::string& path, const std::string& var, const std::string& units, bool time) {
  std::string u = units.substr(0, units.find(" since "));  // CF time: "<unit> since <date>", offsets from it
  while (!u.empty() && u.back() == ' ') u.pop_back();
  static const std::vector<std::pair<std::vector<std::string>, double>> kLength = {
      {{"", "m", "meter", "meters", "metre", "metres"}, 1.0},
      {{"km", "kilometer", "kilometers", "kilometre", "kilometres"}, 1000.0},
      {{"cm", "centimeter", "centimeters", "centimetre", "centimetres"}, 0.01},
      {{"mm", "millimeter", "millimeters", "millimetre", "millimetres"}, 0.001}};
  static const std::vector<std::pair<std::vector<std::string>, double>> kTime = {
      {{"", "s", "sec", "secs", "second", "seconds"}, 1.0},
      {{"min", "mins", "minute", "minutes"}, 60.0},
      {{"h", "hr", "hrs", "hour", "hours"}, 3600.0},
      {{"d", "day", "days"}, 86400.0}};
  for (const auto& [names, factor] : time ? kTime : kLength)
    if (std::find(names.begin(), names.end(), u) != names.end()) return factor;
  throw BadVariable(
      path, var,
      "units '" + units.substr(0, 80) + "': not " +
          (time ? "a time unit (s, min, h, d, or '<unit> since <date>')" : "a length unit (m, km, cm, mm)"));
}

// A variable's CF packing and valid range, read once from its attributes: Apply turns values as
// stored into values (scale_factor, add_offset), refusing a stored value outside valid_range (or
// valid_min, valid_max) as missing data, as a fill value is.
class Packing {
 public:
  Packing(const std::string& path, const std::string& var, const netCDF::NcVar& v) : path_(path), var_(var) {
    const std::vector<double> range = NumberAtt(path, var, v, "valid_range", 2);
    const std::vector<double> lo = NumberAtt(path, var, v, "valid_min", 1),
                              hi = NumberAtt(path, var, v, "valid_max", 1);
    if (!range.empty()) lo_ = range[0], hi_ = range[1];
    if (range.empty() && !lo.empty()) lo_ = lo[0];
    if (range.empty() && !hi.empty()) hi_ = hi[0];
    bounded_ = !range.empty() || !lo.empty() || !hi.empty();
    const std::vector<double> scale = NumberAtt(path, var, v, "scale_factor", 1),
                              offset = NumberAtt(path, var, v, "add_offset", 1);
    if (!scale.empty()) scale_ = scale[0];
    if (!offset.empty()) offset_ = offset[0];
  }
  void Apply(std::vector<double>* x, const std::string& at = "") const {
    for (double& r : *x) {
      if (bounded_ && !(r >= lo_ && r <= hi_))
        throw BadVariable(
            path_, var_,
            "value " + num(r) + at + " outside its valid_range [" + num(lo_) + ", " + num(hi_) + "] (missing data)");
      r = r * scale_ + offset_;
    }
  }

 private:
  std::string path_, var_;
  bool bounded_ = false;
  double lo_ = -INFINITY, hi_ = INFINITY, scale_ = 1, offset_ = 0;
};

std::vector<double> Coordinate(const std::string& path, const netCDF::NcFile& f, const std::string& name,
                               size_t max_values, bool time) {
  netCDF::NcVar v = VariableOf(path, f, name);
  if (v.getDimCount() != 1) throw BadVariable(path, name, "must be one-dimensional");
  if (v.getDim(0).getSize() > max_values)
    throw BadVariable(path, name,
                      std::to_string(v.getDim(0).getSize()) + " values: more than the " + std::to_string(max_values) +
                          " a truth's " + (time ? "time" : "grid axis") + " may have");
  std::vector<double> c(v.getDim(0).getSize());
  v.getVar(c.data());
  Packing(path, name, v).Apply(&c);
  const double factor = UnitFactor(path, name, TextAtt(v, "units"), time);
  for (double& x : c) x *= factor;
  return c;
}

// z's dimensions are the coordinates' own, in the order (time, y, x): a z(time, x, y) or
// z(y, x, time) whose sizes happen to match would be read transposed.
void RequireDimensions(const std::string& path, const config::NetcdfField& cfg, const netCDF::NcFile& f,
                       const netCDF::NcVar& z) {
  const std::vector<std::string> want = {cfg.time_variable(), cfg.y_variable(), cfg.x_variable()};
  std::string have;
  bool ok = z.getDimCount() == 3;
  for (int i = 0; i < z.getDimCount(); ++i) {
    have += (i ? ", " : "") + z.getDim(i).getName();
    if (ok) {
      const netCDF::NcVar c = VariableOf(path, f, want[static_cast<size_t>(i)]);
      ok = c.getDimCount() == 1 && c.getDim(0).getId() == z.getDim(i).getId();
    }
  }
  if (!ok)
    throw BadVariable(path, cfg.variable(),
                      "must have the dimensions of " + want[0] + ", " + want[1] + " and " + want[2] +
                          ", in this order; it has (" + have.substr(0, 80) + ")");
}

// The spacing of a uniform, increasing coordinate of at least 4 values.
double UniformSpacing(const std::string& path, const std::vector<double>& c, const std::string& name) {
  if (c.size() < 4) throw BadVariable(path, name, "needs at least 4 values");
  for (size_t i = 0; i < c.size(); ++i)
    if (!std::isfinite(c[i])) throw BadVariable(path, name, "non-finite value at index " + std::to_string(i));
  const double h = c[1] - c[0];
  if (!(h > 0)) throw BadVariable(path, name, "must increase");
  if (h < kMinSpacingM || h * static_cast<double>(c.size() - 1) > kMaxExtentM)
    throw BadVariable(
        path, name,
        "spacing " + std::to_string(h) + " m: the grid must have a spacing of at least 1 um and span at most 10 km");
  for (size_t i = 1; i < c.size(); ++i)
    if (std::abs((c[i] - c[i - 1]) - h) > 1e-6 * std::abs(h))
      throw BadVariable(path, name, "spacing is not uniform at index " + std::to_string(i));
  return h;
}

// The snapshots' times: finite and strictly increasing.
void RequireIncreasing(const std::string& path, const std::string& name, const std::vector<double>& t) {
  for (size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) throw BadVariable(path, name, "non-finite value at index " + std::to_string(i));
    if (i > 0 && !(t[i] > t[i - 1]))
      throw BadVariable(path, name, "must increase (index " + std::to_string(i) + ": " + num(t[i]) + ")");
  }
}

// Values never written read as the fill value (the attribute's, else netCDF's default for the
// type): missing data, not a field.
std::vector<double> FillValues(const netCDF::NcVar& z) {
  std::vector<double> fills = {z.getType() == netCDF::ncFloat ? static_cast<double>(NC_FILL_FLOAT) : NC_FILL_DOUBLE};
  const auto atts = z.getAtts();
  for (const char* name : {"_FillValue", "missing_value"}) {
    const auto a = atts.find(name);
    if (a == atts.end() || a->second.getAttLength() != 1) continue;
    double v = 0;
    a->second.getValues(&v);
    fills.push_back(v);
  }
  return fills;
}

// z(time, y, x), one snapshot per time, each value finite, written and of a plausible size.
void ReadSnapshots(const std::string& path, const config::NetcdfField& cfg, const netCDF::NcVar& z,
                   GriddedFieldOptions* o) {
  const size_t nt = z.getDim(0).getSize(), ny = z.getDim(1).getSize(), nx = z.getDim(2).getSize();
  const size_t n = nx * ny;
  const std::vector<double> fills = FillValues(z);
  const Packing packing(path, cfg.variable(), z);
  for (size_t k = 0; k < nt; ++k) {
    std::vector<double> s(n);
    z.getVar({k, 0, 0}, {1, ny, nx}, s.data());
    const std::string at = " at time index " + std::to_string(k);
    for (double v : s) {  // as stored (the fill value is in the packed units)
      if (!std::isfinite(v)) throw BadVariable(path, cfg.variable(), "non-finite value" + at);
      if (std::find(fills.begin(), fills.end(), v) != fills.end())
        throw BadVariable(path, cfg.variable(), "fill value " + num(v) + at + " (never written: missing data)");
    }
    packing.Apply(&s, at);
    for (double v : s)
      if (!(std::abs(v) <= kMaxAbsValue))
        throw BadVariable(path, cfg.variable(), "value " + num(v) + at + " beyond +-1e12");
    o->snapshots.push_back(std::move(s));
  }
}

}  // namespace

GriddedFieldOptions LoadNetcdfField(const config::NetcdfField& cfg, double ambient) {
  namespace nc = netCDF;
  const std::string& path = cfg.path();
  {
    RequireReadableFile(path, kMaxNetcdfBytes, "field.netcdf.path");
    const std::string problem = ClassicHeader(path).Problem();
    if (!problem.empty()) throw ConfigError(path + ": not a readable NetCDF file: " + problem);
  }
  try {
    nc::NcFile f(path, nc::NcFile::read);
    RequireNotTruncated(path, f.getId());
    // The dimensions and the sizes they declare, before any value is read.
    const nc::NcVar z = VariableOf(path, f, cfg.variable());
    RequireDimensions(path, cfg, f, z);
    const size_t nt = z.getDim(0).getSize(), ny = z.getDim(1).getSize(), nx = z.getDim(2).getSize();
    if (static_cast<double>(nt) * static_cast<double>(ny) * static_cast<double>(nx) > kMaxValues)
      throw BadVariable(path, cfg.variable(),
                        std::to_string(nt) + " x " + std::to_string(ny) + " x " + std::to_string(nx) +
                            " values: more than the " + std::to_string(static_cast<long long>(kMaxValues)) +
                            " a truth may hold");
    const std::vector<double> t = Coordinate(path, f, cfg.time_variable(), kMaxTimes, true),
                              x = Coordinate(path, f, cfg.x_variable(), kMaxAxisNodes, false),
                              y = Coordinate(path, f, cfg.y_variable(), kMaxAxisNodes, false);
    RequireIncreasing(path, cfg.time_variable(), t);
    GriddedFieldOptions o;
    o.ambient = ambient;
    o.grid.nx = static_cast<int>(x.size());
    o.grid.ny = static_cast<int>(y.size());
    o.grid.x0 = x[0];
    o.grid.y0 = y[0];
    o.grid.dx = UniformSpacing(path, x, cfg.x_variable());
    o.grid.dy = UniformSpacing(path, y, cfg.y_variable());
    o.times = t;
    ReadSnapshots(path, cfg, z, &o);
    std::string why;
    if (!o.IsValid(&why)) throw ConfigError(path + ": " + why);
    return o;
  } catch (const nc::exceptions::NcException& e) {
    throw ConfigError(path + ": cannot read NetCDF: " + std::string(e.what()));
  }
}

}  // namespace coplan
