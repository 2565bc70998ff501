#include "coplan/sensor_grid_csv.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace coplan {
namespace {

constexpr double kMaxReading = 1e7;          // ppm; the K30 saturates at 1e4
constexpr double kMaxPosition = 1e4;         // m
constexpr double kMinSensorSpacingM = 1e-3;  // two sensors closer than this are one position

[[noreturn]] void Bad(const std::string& file, size_t line, const std::string& why) {
  throw ConfigError(file + ":" + std::to_string(line) + ": " + why);
}

std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> c;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, ',')) {
    while (!x.empty() && (x.back() == '\r' || x.back() == ' ')) x.pop_back();
    c.push_back(x);
  }
  return c;
}

double Number(const std::string& file, size_t line, const std::string& col, const std::string& v) {
  try {
    size_t pos = 0;
    const double d = std::stod(v, &pos);
    if (pos != v.size() || !std::isfinite(d)) throw std::invalid_argument(v);
    return d;
  } catch (const std::exception&) {
    Bad(file, line, "column " + col + ": '" + QuoteValue(v) + "' is not a finite number");
  }
}

// Column indices by header name.
std::map<std::string, size_t> Header(const std::string& file, std::string line, const std::vector<std::string>& need) {
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte-order mark
  const auto cells = Cells(line);
  std::map<std::string, size_t> idx;
  for (size_t i = 0; i < cells.size(); ++i)
    if (!idx.emplace(cells[i], i).second)
      Bad(file, 1, "column '" + QuoteValue(cells[i]) + "' appears twice in the header");
  for (const auto& n : need)
    if (!idx.count(n)) Bad(file, 1, "missing column '" + n + "' in the header");
  return idx;
}

struct Row {
  double t;
  int id;
  double x, y, v;
  size_t line;
};

// The recording's rows, in time order; *max_id the largest sensor id.
std::vector<Row> ReadRows(const std::string& file, int* max_id) {
  RequireReadableFile(file, kMaxCsvBytes, "field.sensor_grid.csv");
  std::ifstream in(file);
  if (!in) throw ConfigError(file + ": cannot open the sensor-grid recording");
  std::string line;
  if (!std::getline(in, line)) Bad(file, 1, "empty file");
  const auto col = Header(file, line, {"time_s", "sensor_id", "x_m", "y_m", "value_ppm"});
  std::vector<Row> rows;
  size_t ln = 1;
  *max_id = -1;
  while (std::getline(in, line)) {
    ++ln;
    if (line.empty() || line == "\r") continue;
    const auto c = Cells(line);
    // Exactly the header's cells: an extra one is a decimal comma ("563,5") or a shifted row.
    if (c.size() != col.size())
      Bad(file, ln,
          "expected " + std::to_string(col.size()) + " cells as in the header, got " + std::to_string(c.size()));
    Row r;
    r.t = Number(file, ln, "time_s", c[col.at("time_s")]);
    const double id = Number(file, ln, "sensor_id", c[col.at("sensor_id")]);
    if (id < 0 || id != std::floor(id) || id > 10000) Bad(file, ln, "sensor_id must be a small non-negative integer");
    r.id = static_cast<int>(id);
    r.x = Number(file, ln, "x_m", c[col.at("x_m")]);
    r.y = Number(file, ln, "y_m", c[col.at("y_m")]);
    r.v = Number(file, ln, "value_ppm", c[col.at("value_ppm")]);
    if (std::abs(r.v) > kMaxReading)
      Bad(file, ln, "value_ppm " + QuoteValue(c[col.at("value_ppm")]) + " is beyond any sensor's range (|v| <= 1e7)");
    if (std::abs(r.x) > kMaxPosition || std::abs(r.y) > kMaxPosition) Bad(file, ln, "sensor position beyond 10 km");
    r.line = ln;
    if (!rows.empty() && r.t < rows.back().t) Bad(file, ln, "time_s goes backwards");
    *max_id = std::max(*max_id, r.id);
    rows.push_back(r);
  }
  if (rows.empty()) Bad(file, ln, "no readings");
  return rows;
}

// Positions: stable per sensor, contiguous ids, no two at one place.
std::vector<Eigen::Vector2d> Positions(const std::string& file, const std::vector<Row>& rows, size_t n) {
  std::vector<Eigen::Vector2d> pos(n, Eigen::Vector2d(NAN, NAN));
  for (const auto& r : rows) {
    Eigen::Vector2d& p = pos[static_cast<size_t>(r.id)];
    if (!p.allFinite()) p = Eigen::Vector2d(r.x, r.y);
    else if ((p - Eigen::Vector2d(r.x, r.y)).norm() > 1e-6)
      Bad(file, r.line, "sensor " + std::to_string(r.id) + " moved");
  }
  for (size_t i = 0; i < n; ++i)
    if (!pos[i].allFinite())
      throw ConfigError(file + ": sensor ids are not contiguous: no reading of sensor " + std::to_string(i));
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      if ((pos[i] - pos[j]).norm() < kMinSensorSpacingM)
        throw ConfigError(file + ": sensors " + std::to_string(i) + " and " + std::to_string(j) +
                          " are at the same position (a reconstruction through both is singular)");
  return pos;
}

using Frames = std::vector<std::pair<double, std::vector<double>>>;

// Frames: consecutive rows sharing time_s, every sensor exactly once.
Frames FramesOf(const std::string& file, const std::vector<Row>& rows, size_t n) {
  Frames frames;
  for (size_t i = 0; i < rows.size();) {
    size_t j = i;
    std::vector<double> v(n, NAN);
    while (j < rows.size() && rows[j].t == rows[i].t) {
      if (!std::isnan(v[rows[j].id]))
        Bad(file, rows[j].line, "sensor " + std::to_string(rows[j].id) + " twice in one frame");
      v[rows[j].id] = rows[j].v;
      ++j;
    }
    for (size_t s = 0; s < n; ++s)
      if (std::isnan(v[s]))
        Bad(file, rows[j - 1].line,
            "frame at t = " + std::to_string(rows[i].t) + " s lacks sensor " + std::to_string(s));
    frames.emplace_back(rows[i].t, v);
    i = j;
  }
  return frames;
}

// The baseline file: one baseline_ppm per sensor.
std::vector<double> ReadBaseline(const std::string& bf, size_t n) {
  std::vector<double> base(n, 0.0);
  RequireReadableFile(bf, kMaxCsvBytes, "field.sensor_grid.baseline_csv");
  std::ifstream b(bf);
  if (!b) throw ConfigError(bf + ": cannot open the baseline file");
  std::string line;
  if (!std::getline(b, line)) Bad(bf, 1, "empty file");
  const auto bc = Header(bf, line, {"sensor_id", "baseline_ppm"});
  std::vector<bool> have(n, false);
  size_t bl = 1;
  while (std::getline(b, line)) {
    ++bl;
    if (line.empty() || line == "\r") continue;
    const auto c = Cells(line);
    if (c.size() != bc.size())
      Bad(bf, bl, "expected " + std::to_string(bc.size()) + " cells as in the header, got " + std::to_string(c.size()));
    const double id = Number(bf, bl, "sensor_id", c[bc.at("sensor_id")]);
    if (id < 0 || id >= static_cast<double>(n) || id != std::floor(id)) Bad(bf, bl, "unknown sensor_id");
    if (have[static_cast<size_t>(id)])
      Bad(bf, bl, "sensor " + QuoteValue(c[bc.at("sensor_id")]) + " has a baseline already");
    base[static_cast<size_t>(id)] = Number(bf, bl, "baseline_ppm", c[bc.at("baseline_ppm")]);
    if (std::abs(base[static_cast<size_t>(id)]) > kMaxReading)
      Bad(bf, bl,
          "baseline_ppm " + QuoteValue(c[bc.at("baseline_ppm")]) + " is beyond any sensor's range (|v| <= 1e7)");
    have[static_cast<size_t>(id)] = true;
  }
  for (size_t s = 0; s < n; ++s)
    if (!have[s]) throw ConfigError(bf + ": no baseline for sensor " + std::to_string(s));
  return base;
}

// Baseline per sensor: the file's, or the mean of the frames of the first baseline_window_s.
std::vector<double> Baseline(const config::SensorGrid& cfg, const Frames& frames, size_t n) {
  if (!cfg.baseline_csv().empty()) return ReadBaseline(cfg.baseline_csv(), n);
  std::vector<double> base(n, 0.0);
  const double t_end = frames.front().first + cfg.baseline_window_s();
  size_t count = 0;
  for (const auto& f : frames) {
    if (f.first > t_end) break;
    for (size_t s = 0; s < n; ++s) base[s] += f.second[s];
    ++count;
  }
  for (auto& v : base) v /= static_cast<double>(count);
  return base;
}

// Held-out sensors (cross-validation): not part of the truth, their readings kept for scoring.
std::vector<bool> HeldOut(const config::SensorGrid& cfg, size_t n) {
  std::vector<bool> held(n, false);
  for (int id : cfg.holdout()) {
    const std::string key = "field.sensor_grid.holdout: ";
    if (id < 0 || static_cast<size_t>(id) >= n)
      throw ConfigError(key + "sensor " + std::to_string(id) + " is not in " + cfg.csv() + " (ids 0.." +
                        std::to_string(n - 1) + ")");
    if (held[static_cast<size_t>(id)]) throw ConfigError(key + "sensor " + std::to_string(id) + " is listed twice");
    held[static_cast<size_t>(id)] = true;
  }
  const size_t kept = n - static_cast<size_t>(cfg.holdout_size());
  if (cfg.holdout_size() > 0 && kept < kMinSensorsLeft)
    throw ConfigError("field.sensor_grid.holdout: " + std::to_string(kept) + " of " + std::to_string(n) +
                      " sensors left; the truth needs at least " + std::to_string(kMinSensorsLeft));
  return held;
}

}  // namespace

SensorGridOptions LoadSensorGrid(const config::SensorGrid& cfg, bool score_hull) {
  const std::string& file = cfg.csv();
  int max_id = -1;
  const std::vector<Row> rows = ReadRows(file, &max_id);
  const size_t n = static_cast<size_t>(max_id + 1);
  const std::vector<Eigen::Vector2d> pos = Positions(file, rows, n);
  const Frames frames = FramesOf(file, rows, n);
  const std::vector<double> base = Baseline(cfg, frames, n);
  const std::vector<bool> held = HeldOut(cfg, n);
  SensorGridOptions o;
  o.smoothing = cfg.smoothing();
  o.score_hull = score_hull;
  const Eigen::Vector2d offset(cfg.offset_x_m(), cfg.offset_y_m());
  for (size_t s = 0; s < n; ++s) (held[s] ? o.holdout_positions : o.positions).push_back(pos[s] + offset);
  const double t0 = cfg.has_t0_s() ? cfg.t0_s() : frames.front().first;
  for (const auto& f : frames) {
    SensorFrame fr;
    fr.t_s = f.first - t0;
    for (size_t s = 0; s < n; ++s) (held[s] ? fr.held_out : fr.excess).push_back(std::max(f.second[s] - base[s], 0.0));
    o.frames.push_back(std::move(fr));
  }
  std::string why;
  if (!o.IsValid(&why)) throw ConfigError(file + ": " + why);
  return o;
}

}  // namespace coplan
