#include "coplan/map_recorder.hpp"

#include <cmath>
#include <limits>
#include <ncDim.h>
#include <ncFile.h>
#include <ncVar.h>
#include <stdexcept>

namespace coplan {

namespace nc = netCDF;

struct MapRecorder::Impl {
  MapRecorderOptions o;
  nc::NcFile file;
  nc::NcVar time, zbar, ztrue, zerr, zstd, zsrc, step_time, cx, cy, ax, ay, theta;
  size_t snapshots = 0;
  bool open = false;
};

namespace {
constexpr float kFill = std::numeric_limits<float>::quiet_NaN();

void Text(nc::NcVar& v, const std::string& name, const std::string& value) { v.putAtt(name, value); }
}  // namespace

namespace {

struct Dims {
  nc::NcDim t, y, x, step, formation, agent, term;
};

// x, y (their values) and the unlimited time axis of the snapshots.
void AddCoordinates(nc::NcFile& file, const MapRecorderOptions& o, const Dims& d, nc::NcVar* time) {
  nc::NcVar x = file.addVar("x", nc::ncDouble, d.x);
  Text(x, "units", "m");
  Text(x, "standard_name", "projection_x_coordinate");
  Text(x, "long_name", "x (east) in the domain frame");
  Text(x, "axis", "X");
  nc::NcVar y = file.addVar("y", nc::ncDouble, d.y);
  Text(y, "units", "m");
  Text(y, "standard_name", "projection_y_coordinate");
  Text(y, "long_name", "y (north) in the domain frame");
  Text(y, "axis", "Y");
  *time = file.addVar("time", nc::ncDouble, d.t);
  Text(*time, "units", "s");
  Text(*time, "long_name", "time since the start of the run");
  Text(*time, "axis", "T");
  std::vector<double> xs(o.grid.nx), ys(o.grid.ny);
  for (int i = 0; i < o.grid.nx; ++i) xs[i] = o.grid.x(i);
  for (int j = 0; j < o.grid.ny; ++j) ys[j] = o.grid.y(j);
  x.putVar(xs.data());
  y.putVar(ys.data());
}

// A snapshot field (time, y, x), chunked per snapshot and compressed.
nc::NcVar AddField(nc::NcFile& file, const MapRecorderOptions& o, const Dims& d, const std::string& name,
                   const std::string& long_name) {
  nc::NcVar v = file.addVar(name, nc::ncFloat, {d.t, d.y, d.x});
  Text(v, "units", o.units);
  Text(v, "long_name", long_name);
  v.putAtt("_FillValue", nc::ncFloat, kFill);
  std::vector<size_t> chunk = {1, static_cast<size_t>(o.grid.ny), static_cast<size_t>(o.grid.nx)};
  v.setChunking(nc::NcVar::nc_CHUNKED, chunk);
  v.setCompression(true, true, 4);
  return v;
}

// A per-step series (step, d2).
nc::NcVar AddSeries(nc::NcFile& file, const nc::NcDim& step, const nc::NcDim& d2, const std::string& name,
                    const std::string& units, const std::string& long_name) {
  nc::NcVar v = file.addVar(name, nc::ncDouble, {step, d2});
  Text(v, "units", units);
  Text(v, "long_name", long_name);
  Text(v, "coordinates", "step_time");
  v.putAtt("_FillValue", nc::ncDouble, std::numeric_limits<double>::quiet_NaN());
  return v;
}

}  // namespace

MapRecorder::MapRecorder(const MapRecorderOptions& o) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.o = o;
  try {
    m.file.open(o.path, nc::NcFile::replace, nc::NcFile::nc4);
    m.file.putAtt("Conventions", "CF-1.8");
    m.file.putAtt("title", "coplan map of scenario " + o.scenario);
    m.file.putAtt("source", "coplan (sensing-motion co-planning; You & Wu global observer, eq. 10)");
    m.file.putAtt("featureType", "grid");
    const Dims d{m.file.addDim("time"),  // unlimited: map snapshots
                 m.file.addDim("y", static_cast<size_t>(o.grid.ny)),
                 m.file.addDim("x", static_cast<size_t>(o.grid.nx)),
                 m.file.addDim("step", static_cast<size_t>(std::max(o.steps, 1))),
                 m.file.addDim("formation", static_cast<size_t>(std::max(o.formations, 1))),
                 m.file.addDim("agent", static_cast<size_t>(std::max(o.agents, 1))),
                 m.file.addDim("term", std::max<size_t>(o.terms.size(), 1))};
    AddCoordinates(m.file, o, d, &m.time);
    m.zbar = AddField(m.file, o, d, "z_bar", "map estimate z_bar of the field (global observer)");
    if (o.with_truth) {
      m.ztrue = AddField(m.file, o, d, "z_true", "true field");
      m.zerr = AddField(m.file, o, d, "z_error", "map error z_bar - z_true");
    }
    if (o.with_std)
      m.zstd = AddField(m.file, o, d, "z_std", "standard deviation of the map estimate (ensemble spread)");
    if (o.with_source) {
      m.zsrc = AddField(m.file, o, d, "source_density",
                        "probability density of the leak's place (the identifier's fit; uniform before one)");
      Text(m.zsrc, "units", "m-2");
    }
    m.step_time = m.file.addVar("step_time", nc::ncDouble, d.step);
    Text(m.step_time, "units", "s");
    Text(m.step_time, "long_name", "time of each step t_k = k ts");
    m.cx = AddSeries(m.file, d.step, d.formation, "center_x", "m", "formation centre r_c x");
    m.cy = AddSeries(m.file, d.step, d.formation, "center_y", "m", "formation centre r_c y");
    m.ax = AddSeries(m.file, d.step, d.agent, "agent_x", "m", "agent position x");
    m.ay = AddSeries(m.file, d.step, d.agent, "agent_y", "m", "agent position y");
    m.theta = AddSeries(m.file, d.step, d.term, "theta", "1",
                        "identified PDE coefficients theta-hat (fused over formations), per term");
    std::string names;
    for (size_t i = 0; i < o.terms.size(); ++i) names += (i ? " " : "") + o.terms[i];
    m.theta.putAtt("term_names", names);
    m.theta.putAtt("term_units", "lap: m2 s-1; z_x, z_y: m s-1; z: s-1");
    std::vector<double> truth = o.theta_truth;
    truth.resize(o.terms.size(), std::numeric_limits<double>::quiet_NaN());
    if (!truth.empty()) m.theta.putAtt("truth", nc::ncDouble, truth.size(), truth.data());
    m.open = true;
  } catch (const nc::exceptions::NcException& e) {
    throw std::runtime_error(o.path + ": cannot write NetCDF: " + e.what());
  }
}

MapRecorder::~MapRecorder() { Close(); }

void MapRecorder::Snapshot(double t, const std::vector<double>& map, const std::vector<double>* truth,
                           const std::vector<double>* stdev, const std::vector<double>* source) {
  Impl& m = *impl_;
  if (!m.open) return;
  const size_t n = static_cast<size_t>(m.o.grid.size());
  std::vector<size_t> start = {m.snapshots, 0, 0};
  std::vector<size_t> count = {1, static_cast<size_t>(m.o.grid.ny), static_cast<size_t>(m.o.grid.nx)};
  std::vector<float> buf(n);
  for (size_t c = 0; c < n; ++c) buf[c] = static_cast<float>(map[c]);
  m.time.putVar({m.snapshots}, t);
  m.zbar.putVar(start, count, buf.data());
  if (m.o.with_truth && truth) {
    std::vector<float> tb(n), eb(n);
    for (size_t c = 0; c < n; ++c) {
      tb[c] = static_cast<float>((*truth)[c]);
      eb[c] = static_cast<float>(map[c] - (*truth)[c]);
    }
    m.ztrue.putVar(start, count, tb.data());
    m.zerr.putVar(start, count, eb.data());
  }
  if (m.o.with_std && stdev && stdev->size() == n) {
    for (size_t c = 0; c < n; ++c) buf[c] = static_cast<float>((*stdev)[c]);
    m.zstd.putVar(start, count, buf.data());
  }
  if (m.o.with_source && source && source->size() == n) {
    for (size_t c = 0; c < n; ++c) buf[c] = static_cast<float>((*source)[c]);
    m.zsrc.putVar(start, count, buf.data());
  }
  ++m.snapshots;
  // On disk now: a run killed later leaves every snapshot up to here readable.
  m.file.sync();
}

void MapRecorder::Step(int k, double t, const std::vector<Eigen::Vector2d>& centers,
                       const std::vector<Eigen::Vector2d>& agents, const std::vector<double>& theta) {
  Impl& m = *impl_;
  if (!m.open || k < 0 || k >= m.o.steps) return;
  const size_t s = static_cast<size_t>(k);
  m.step_time.putVar({s}, t);
  for (size_t f = 0; f < centers.size() && f < static_cast<size_t>(m.o.formations); ++f) {
    m.cx.putVar({s, f}, centers[f].x());
    m.cy.putVar({s, f}, centers[f].y());
  }
  for (size_t a = 0; a < agents.size() && a < static_cast<size_t>(m.o.agents); ++a) {
    m.ax.putVar({s, a}, agents[a].x());
    m.ay.putVar({s, a}, agents[a].y());
  }
  for (size_t i = 0; i < theta.size() && i < m.o.terms.size(); ++i) m.theta.putVar({s, i}, theta[i]);
}

void MapRecorder::Close() {
  Impl& m = *impl_;
  if (!m.open) return;
  m.file.close();
  m.open = false;
}

}  // namespace coplan
