// Truth fields that simulated sensors sample: an analytic Gaussian puff and a
// finite-difference advection-diffusion-decay simulator. Both return C2-smooth
// values and derivatives at arbitrary points.
#pragma once
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "coplan/grid.hpp"
#include "coplan/spline.hpp"

namespace coplan {

class FieldSource {
 public:
  virtual ~FieldSource() = default;
  // Truth at position (x, y) m and time t s (derivatives in units/m, units/m^2).
  virtual FieldSample Sample(double x, double y, double t) = 0;
  // Background level the excess is measured against (units).
  virtual double ambient() const = 0;
  // Values at every node of g at time t (row-major); the default samples node by node.
  virtual void SampleGrid(const GridGeometry& g, double t, std::vector<double>* out);
  // Does now the work a later Sample/SampleGrid at t needs (a simulated truth advances to t), so
  // that a real-time caller can do it off its critical path. Changes no result. Default: none.
  virtual void Prepare(double /*t*/) {}
  // Whether a map is scored at (x, y): where the truth is known, not extrapolated (a recording
  // scored inside its sensors' hull). Default: everywhere.
  virtual bool Scored(double /*x*/, double /*y*/) const { return true; }
  // Readings withheld from the truth for cross-validation (field.sensor_grid.holdout): each
  // held-out sensor's position, its recorded excess at t, and the truth's reconstruction there
  // (the static spline of the other sensors). Default: none.
  struct HeldOutReading {
    double x = 0, y = 0;
    double recorded = 0, reconstruction = 0;
  };
  virtual std::vector<HeldOutReading> HeldOut(double /*t*/) const { return {}; }
};

// Gaussian release (instantaneous at t = 0) in free space with uniform drift and decay:
//   c(r,t) = ambient + A s0^2/s(t)^2 exp(-|r - r0 - v t|^2 / (2 s(t)^2)) exp(-lambda t),
//   s(t)^2 = s0^2 + 2 D t.
struct PuffOptions {
  double amplitude = 8000.0;      // peak excess at t = 0, units
  double x0_m = 1.2, y0_m = 2.1;  // release position, m
  double sigma_m = 0.25;          // initial Gaussian sigma, m
  double diffusivity_m2_s = 0.004;
  double vx_m_s = 0.0, vy_m_s = 0.0;
  double decay_1_s = 0.0;
  double ambient = 0.0;
  bool IsValid(std::string* error) const;
};

class AnalyticPuff : public FieldSource {
 public:
  explicit AnalyticPuff(const PuffOptions& o) : o_(o) {}
  FieldSample Sample(double x, double y, double t) override;
  double ambient() const override { return o_.ambient; }

 private:
  PuffOptions o_;
};

// Continuous Gaussian source term s(r,t) = rate exp(-|r-rs|^2/(2 sigma^2)) for t in [t_start, t_end).
struct ContinuousSource {
  double rate_per_s = 0.0;  // units/s at the source centre; 0 = no source
  double x_m = 0, y_m = 0, sigma_m = 0.1;
  double t_start_s = 0, t_end_s = 1e300;
};

// From t_s on, the advection velocity is (vx, vy) (a wind that turns; the finite differences only).
struct VelocityChange {
  double t_s = 0;
  double vx_m_s = 0, vy_m_s = 0;
};

// dz/dt = D lap z - v . grad z - lambda z + s(r,t) on [0,Lx]x[0,Ly], Dirichlet boundary
// held at ambient, initial field ambient + Gaussian release; explicit central differences
// with automatic sub-stepping; snapshots every output_dt, cubic B-spline in space and
// Catmull-Rom in time between snapshots.
struct PdeFieldOptions {
  double lx_m = 3.5, ly_m = 3.5;
  int nx = 141, ny = 141;  // simulation nodes (finer than the map by default)
  double diffusivity_m2_s = 0.004;
  double vx_m_s = 0.0, vy_m_s = 0.0, decay_1_s = 0.0;
  double ambient = 0.0;
  double release_amplitude = 8000.0;  // 0 = no instantaneous release
  double release_x_m = 1.2, release_y_m = 2.1, release_sigma_m = 0.25;
  ContinuousSource source;
  std::vector<ContinuousSource> more_sources;  // further sources, each on in its own window
  std::vector<VelocityChange> wind;            // v's changes, by increasing t_s (v before the first)
  double output_dt_s = 1.0;                    // snapshot interval (normally the scenario's ts)
  double safety = 0.9;                         // fraction of the explicit stability limit used
  // Explicit sub-steps the scheme needs per output step (a double: huge D or ts overflow int).
  double SubstepsNeeded() const;
  // The sub-steps PdeField takes: SubstepsNeeded, at most kMaxSubsteps.
  int Substeps() const;
  // The most sub-steps per output step accepted: 1e5 sub-steps of a 141 x 141 grid take about
  // 10 s per step on one core.
  static constexpr double kMaxSubsteps = 1e5;
  bool IsValid(std::string* error) const;
};

// Snapshots of one PdeField simulation computed once and shared by every process of a mission
// (each would otherwise simulate the same truth): frame n, for 0 <= n < count, holds snapshot n's
// node values (nx * ny) followed by its spline coefficients ((nx+2) x (ny+2)), exactly the bits
// PdeField computes. `data` keeps the storage alive (a mapped file, or a vector).
struct PdeFrames {
  std::shared_ptr<const double> data;
  int count = 0;
  static size_t FrameSize(int nx, int ny);
};

class PdeField : public FieldSource {
 public:
  explicit PdeField(const PdeFieldOptions& o);
  // Reads snapshots 0..frames.count-1 from frames instead of simulating them (simulation goes on
  // from the last frame past them): the same samples, bit for bit. The frames must have been
  // written by a PdeField of the same options (the shell that maps them checks that).
  void UseFrames(PdeFrames frames);
  // Writes frame n (FrameSize doubles) of this simulation to out, advancing it as needed.
  void WriteFrame(int n, double* out);
  FieldSample Sample(double x, double y, double t) override;
  double ambient() const override { return o_.ambient; }
  // Reads node values directly when g's nodes are simulation nodes and t is a snapshot time.
  void SampleGrid(const GridGeometry& g, double t, std::vector<double>* out) override;
  // Advances to the snapshot at or before t and fits its spline.
  void Prepare(double t) override;
  // Raw simulation state at snapshot n, g_.size() node values (advancing the simulation as
  // needed); valid until the simulation moves on.
  const double* Snapshot(int n);
  const GridGeometry& geometry() const { return g_; }
  int substeps_per_output() const { return substeps_; }

 private:
  void Reset();
  void AdvanceTo(int n);
  const BSpline2D& Spline(int n);

  // Pushes snapshot current_ (held in z_) into the window; from frames_ when they hold it.
  void PushSnapshot();

  PdeFieldOptions o_;
  GridGeometry g_;
  ModelOperator op_;
  PdeFrames frames_;
  int substeps_ = 1;
  double sub_dt_ = 0;
  int current_ = 0;  // snapshot index held in z_
  std::vector<double> z_, scratch_, src_;
  // Every source's node values (source, then more_sources), the sum of those on (src_) and which
  // they are; the operator of the wind in effect (op_) and its index (-1: v before any change).
  std::vector<std::vector<double>> each_src_;
  std::vector<bool> on_;
  int wind_at_ = -1;
  // Points src_ at the sources on at time t (nullptr: none) and op_ at the wind in effect.
  const std::vector<double>* SourcesAt(double t);
  void WindAt(double t);
  // A snapshot: simulated (its own z) or a shared frame's (frame points into the mapped file: a
  // real-time agent reads one per step, and copying its 2 x 160 KB cost page faults each time).
  struct Snap {
    int n;
    std::vector<double> z;
    const double* frame = nullptr;
    BSpline2D spline;
    bool fitted = false;
    const double* values() const { return frame ? frame : z.data(); }
  };
  const double* Frame(int n) const;
  std::deque<Snap> window_;  // recent snapshots, oldest first
};

}  // namespace coplan
