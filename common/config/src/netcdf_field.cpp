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

constexpr double kMaxValues = 1 << 27;  // values of z read into memory (1 GiB of doubles)
constexpr double kMaxAbsValue = 1e12;   // a field value beyond this is no concentration
constexpr double kMinSpacingM = 1e-6;   // grid spacing bounds, m
constexpr double kMaxExtentM = 10000;   // the scenario's largest domain side (kMaxDomainM)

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

std::vector<double> Coordinate(const std::string& path, const netCDF::NcFile& f, const std::string& name) {
  netCDF::NcVar v = VariableOf(path, f, name);
  if (v.getDimCount() != 1) throw BadVariable(path, name, "must be one-dimensional");
  if (static_cast<double>(v.getDim(0).getSize()) > kMaxValues)
    throw BadVariable(path, name, "declares more values than can be read");
  std::vector<double> c(v.getDim(0).getSize());
  v.getVar(c.data());
  return c;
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
void ReadSnapshots(const std::string& path, const config::NetcdfField& cfg, const netCDF::NcVar& z, size_t nt,
                   size_t ny, size_t nx, GriddedFieldOptions* o) {
  if (z.getDimCount() != 3 || z.getDim(0).getSize() != nt || z.getDim(1).getSize() != ny || z.getDim(2).getSize() != nx)
    throw BadVariable(
        path, cfg.variable(),
        "must have dimensions (" + cfg.time_variable() + ", " + cfg.y_variable() + ", " + cfg.x_variable() + ")");
  const size_t n = nx * ny;
  if (static_cast<double>(n) * static_cast<double>(nt) > kMaxValues)
    throw BadVariable(path, cfg.variable(),
                      std::to_string(nt) + " x " + std::to_string(ny) + " x " + std::to_string(nx) +
                          " values: more than the " + std::to_string(static_cast<long long>(kMaxValues)) +
                          " a truth may hold");
  const std::vector<double> fills = FillValues(z);
  for (size_t k = 0; k < nt; ++k) {
    std::vector<double> s(n);
    z.getVar({k, 0, 0}, {1, ny, nx}, s.data());
    const std::string at = " at time index " + std::to_string(k);
    for (double v : s) {
      if (!std::isfinite(v)) throw BadVariable(path, cfg.variable(), "non-finite value" + at);
      if (std::find(fills.begin(), fills.end(), v) != fills.end())
        throw BadVariable(path, cfg.variable(), "fill value " + num(v) + at + " (never written: missing data)");
      if (std::abs(v) > kMaxAbsValue)
        throw BadVariable(path, cfg.variable(), "value " + num(v) + at + " beyond +-1e12");
    }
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
    const std::vector<double> t = Coordinate(path, f, cfg.time_variable()), x = Coordinate(path, f, cfg.x_variable()),
                              y = Coordinate(path, f, cfg.y_variable());
    GriddedFieldOptions o;
    o.ambient = ambient;
    o.grid.nx = static_cast<int>(x.size());
    o.grid.ny = static_cast<int>(y.size());
    o.grid.x0 = x[0];
    o.grid.y0 = y[0];
    o.grid.dx = UniformSpacing(path, x, cfg.x_variable());
    o.grid.dy = UniformSpacing(path, y, cfg.y_variable());
    o.times = t;
    ReadSnapshots(path, cfg, VariableOf(path, f, cfg.variable()), t.size(), y.size(), x.size(), &o);
    std::string why;
    if (!o.IsValid(&why)) throw ConfigError(path + ": " + why);
    return o;
  } catch (const nc::exceptions::NcException& e) {
    throw ConfigError(path + ": cannot read NetCDF: " + std::string(e.what()));
  }
}

}  // namespace coplan
