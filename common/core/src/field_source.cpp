#include "coplan/field_source.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "coplan/invalid.hpp"

namespace coplan {
namespace {
constexpr size_t kWindow = 6;  // snapshots kept for Catmull-Rom in time (needs 4)

}  // namespace

void FieldSource::SampleGrid(const GridGeometry& g, double t, std::vector<double>* out) {
  out->resize(static_cast<size_t>(g.size()));
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) (*out)[static_cast<size_t>(j) * g.nx + i] = Sample(g.x(i), g.y(j), t).z;
}

bool PuffOptions::IsValid(std::string* error) const {
  if (!(sigma_m > 0)) return Invalid(error, "sigma_m must be > 0");
  if (!(diffusivity_m2_s >= 0)) return Invalid(error, "diffusivity_m2_s must be >= 0");
  return true;
}

FieldSample AnalyticPuff::Sample(double x, double y, double t) {
  const double s2 = o_.sigma_m * o_.sigma_m + 2.0 * o_.diffusivity_m2_s * t;
  const double dx = x - o_.x0_m - o_.vx_m_s * t, dy = y - o_.y0_m - o_.vy_m_s * t;
  const double amp = o_.amplitude * (o_.sigma_m * o_.sigma_m / s2) * std::exp(-o_.decay_1_s * t);
  const double g = amp * std::exp(-(dx * dx + dy * dy) / (2.0 * s2));
  FieldSample s;
  s.z = o_.ambient + g;
  s.zx = -g * dx / s2;
  s.zy = -g * dy / s2;
  s.zxx = g * (dx * dx / (s2 * s2) - 1.0 / s2);
  s.zyy = g * (dy * dy / (s2 * s2) - 1.0 / s2);
  s.zxy = g * dx * dy / (s2 * s2);
  return s;
}

bool PdeFieldOptions::IsValid(std::string* error) const {
  if (!(lx_m > 0 && ly_m > 0)) return Invalid(error, "domain size must be > 0");
  if (nx < 4 || ny < 4) return Invalid(error, "nx and ny must be >= 4");
  if (!(diffusivity_m2_s >= 0)) return Invalid(error, "diffusivity_m2_s must be >= 0");
  if (!(output_dt_s > 0)) return Invalid(error, "output_dt_s must be > 0");
  if (!(safety > 0 && safety <= 1)) return Invalid(error, "safety must be in (0,1]");
  if (!(release_sigma_m > 0)) return Invalid(error, "release_sigma_m must be > 0");
  for (const ContinuousSource& q : more_sources)
    if (!(q.sigma_m > 0)) return Invalid(error, "a source's sigma_m must be > 0");
  for (size_t i = 1; i < wind.size(); ++i)
    if (!(wind[i].t_s > wind[i - 1].t_s)) return Invalid(error, "wind changes must come by increasing t_s");
  const double n = SubstepsNeeded();
  if (!(n <= kMaxSubsteps))
    return Invalid(error, "the explicit scheme needs " + std::to_string(n) + " sub-steps per output step (more than " +
                              std::to_string(static_cast<long>(kMaxSubsteps)) +
                              "): lower D, |v|, decay or output_dt, or coarsen the grid");
  return true;
}

namespace {
ModelOperator TruthOperator(const PdeFieldOptions& o, double vx, double vy) {
  ModelOperator op;
  op.terms = {Term::kLap, Term::kZx, Term::kZy, Term::kZ};
  op.theta = {o.diffusivity_m2_s, -vx, -vy, -o.decay_1_s};
  return op;
}
ModelOperator TruthOperator(const PdeFieldOptions& o) { return TruthOperator(o, o.vx_m_s, o.vy_m_s); }
}  // namespace

int PdeFieldOptions::Substeps() const { return static_cast<int>(std::min(SubstepsNeeded(), kMaxSubsteps)); }

double PdeFieldOptions::SubstepsNeeded() const {
  const GridGeometry g = GridGeometry::Spanning(lx_m, ly_m, nx, ny);
  double dt_max = StableExplicitStep(g, TruthOperator(*this), 0.0, 0.0, safety);
  for (const VelocityChange& w : wind)  // the strongest wind of the run sets the step
    dt_max = std::min(dt_max, StableExplicitStep(g, TruthOperator(*this, w.vx_m_s, w.vy_m_s), 0.0, 0.0, safety));
  return std::max(1.0, std::ceil(output_dt_s / dt_max));
}

PdeField::PdeField(const PdeFieldOptions& o) : o_(o) {
  g_ = GridGeometry::Spanning(o.lx_m, o.ly_m, o.nx, o.ny);
  op_ = TruthOperator(o);
  substeps_ = o.Substeps();
  sub_dt_ = o.output_dt_s / substeps_;
  Reset();
}

void PdeField::Reset() {
  z_.assign(static_cast<size_t>(g_.size()), o_.ambient);
  std::vector<ContinuousSource> all = {o_.source};
  all.insert(all.end(), o_.more_sources.begin(), o_.more_sources.end());
  each_src_.assign(all.size(), std::vector<double>(static_cast<size_t>(g_.size()), 0.0));
  for (int j = 0; j < g_.ny; ++j) {
    for (int i = 0; i < g_.nx; ++i) {
      if (i == 0 || j == 0 || i == g_.nx - 1 || j == g_.ny - 1) continue;  // Dirichlet boundary
      const double dx = g_.x(i) - o_.release_x_m, dy = g_.y(j) - o_.release_y_m;
      const double s2 = o_.release_sigma_m * o_.release_sigma_m;
      z_[j * g_.nx + i] += o_.release_amplitude * std::exp(-(dx * dx + dy * dy) / (2 * s2));
      for (size_t s = 0; s < all.size(); ++s) {
        const double ex = g_.x(i) - all[s].x_m, ey = g_.y(j) - all[s].y_m;
        const double q2 = all[s].sigma_m * all[s].sigma_m;
        each_src_[s][j * g_.nx + i] = all[s].rate_per_s * std::exp(-(ex * ex + ey * ey) / (2 * q2));
      }
    }
  }
  on_.assign(all.size(), false);
  src_ = each_src_[0];
  wind_at_ = -1;
  op_ = TruthOperator(o_);
  current_ = 0;
  window_.clear();
  PushSnapshot();
}

size_t PdeFrames::FrameSize(int nx, int ny) {
  return static_cast<size_t>(nx) * ny + BSpline2D::CoefficientCount(nx, ny);
}

void PdeField::UseFrames(PdeFrames frames) {
  frames_ = std::move(frames);
  Reset();
}

const double* PdeField::Frame(int n) const {
  return frames_.data.get() + static_cast<size_t>(n) * PdeFrames::FrameSize(g_.nx, g_.ny);
}

void PdeField::PushSnapshot() {
  Snap snap{current_, {}, nullptr, BSpline2D(), false};
  if (current_ < frames_.count) {  // read in place: z_ takes it only if the simulation goes on from it
    snap.frame = Frame(current_);
    snap.spline.View(g_, frames_.data, snap.frame + g_.size());
    snap.fitted = true;
  } else {
    snap.z = z_;
  }
  window_.push_back(std::move(snap));
  if (window_.size() > kWindow) window_.pop_front();
}

void PdeField::WriteFrame(int n, double* out) {
  const double* z = Snapshot(n);
  const double* c = Spline(n).coefficients();
  std::copy(z, z + g_.size(), out);
  std::copy(c, c + BSpline2D::CoefficientCount(g_.nx, g_.ny), out + g_.size());
}

void PdeField::AdvanceTo(int n) {
  if (n < window_.front().n) Reset();  // asked for the past: replay deterministically
  while (current_ < n) {
    if (current_ + 1 < frames_.count) {  // a shared frame: read, not simulated
      ++current_;
      PushSnapshot();
      continue;
    }
    if (current_ < frames_.count) {  // past the shared frames: simulate on from the last one
      const double* f = Frame(current_);
      z_.assign(f, f + g_.size());
    }
    const double t0 = current_ * o_.output_dt_s;
    // Sources on/off and the wind are decided per sub-step at the sub-step's start time.
    std::vector<double>* zp = &z_;
    for (int s = 0; s < substeps_; ++s) {
      const double ts = t0 + s * sub_dt_;
      WindAt(ts);
      ExplicitSteps(g_, op_, sub_dt_, 1, SourcesAt(ts), zp, &scratch_);
    }
    ++current_;
    PushSnapshot();
  }
}

const std::vector<double>* PdeField::SourcesAt(double t) {
  bool any = false, changed = false;  // each_src_: source, then more_sources
  for (size_t s = 0; s < each_src_.size(); ++s) {
    const ContinuousSource& q = s == 0 ? o_.source : o_.more_sources[s - 1];
    const bool on = q.rate_per_s != 0.0 && t >= q.t_start_s && t < q.t_end_s;
    changed |= on != on_[s];
    on_[s] = on;
    any |= on;
  }
  if (changed && each_src_.size() > 1) {  // one source alone: src_ is its array, as it always was
    std::fill(src_.begin(), src_.end(), 0.0);
    for (size_t s = 0; s < each_src_.size(); ++s)
      if (on_[s])
        for (size_t i = 0; i < src_.size(); ++i) src_[i] += each_src_[s][i];
  }
  return any ? &src_ : nullptr;
}

void PdeField::WindAt(double t) {
  int at = -1;
  while (at + 1 < static_cast<int>(o_.wind.size()) && o_.wind[static_cast<size_t>(at + 1)].t_s <= t) ++at;
  if (at == wind_at_) return;
  wind_at_ = at;
  op_ = at < 0 ? TruthOperator(o_)
               : TruthOperator(o_, o_.wind[static_cast<size_t>(at)].vx_m_s, o_.wind[static_cast<size_t>(at)].vy_m_s);
}

const double* PdeField::Snapshot(int n) {
  if (n < 0) n = 0;
  AdvanceTo(n);
  for (auto& s : window_)
    if (s.n == n) return s.values();
  Reset();
  AdvanceTo(n);
  return window_.back().values();
}

const BSpline2D& PdeField::Spline(int n) {
  Snapshot(n);
  for (auto& s : window_) {
    if (s.n == n) {
      if (!s.fitted) {
        s.spline.Fit(g_, s.z);
        s.fitted = true;
      }
      return s.spline;
    }
  }
  return window_.back().spline;  // unreachable: Snapshot(n) leaves n in the window
}

void PdeField::SampleGrid(const GridGeometry& g, double t, std::vector<double>* out) {
  const double s = std::max(t, 0.0) / o_.output_dt_s;
  const int n = static_cast<int>(std::floor(s + 1e-9));
  // Integer refinement with coincident origins: node (i, j) of g is node (ri, rj) of the simulation.
  const double rx = g.dx / g_.dx, ry = g.dy / g_.dy;
  const int ix = static_cast<int>(std::lround(rx)), iy = static_cast<int>(std::lround(ry));
  const bool aligned = std::abs(s - n) < 1e-9 && ix >= 1 && iy >= 1 && std::abs(rx - ix) < 1e-9 &&
                       std::abs(ry - iy) < 1e-9 && std::abs(g.x0 - g_.x0) < 1e-12 && std::abs(g.y0 - g_.y0) < 1e-12 &&
                       (g.nx - 1) * ix <= g_.nx - 1 && (g.ny - 1) * iy <= g_.ny - 1;
  if (!aligned) {
    FieldSource::SampleGrid(g, t, out);
    return;
  }
  const double* z = Snapshot(n);
  out->resize(static_cast<size_t>(g.size()));
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      (*out)[static_cast<size_t>(j) * g.nx + i] = z[static_cast<size_t>(j * iy) * g_.nx + i * ix];
}

void PdeField::Prepare(double t) { Spline(static_cast<int>(std::floor(std::max(t, 0.0) / o_.output_dt_s + 1e-9))); }

FieldSample PdeField::Sample(double x, double y, double t) {
  const double s = std::max(t, 0.0) / o_.output_dt_s;
  const int n = static_cast<int>(std::floor(s + 1e-9));
  const double u = s - n;
  if (std::abs(u) < 1e-9) return Spline(n).Eval(x, y);
  // Catmull-Rom in time over snapshots n-1..n+2 (one-sided at the start).
  AdvanceTo(n + 2);
  const FieldSample p0 = Spline(std::max(n - 1, 0)).Eval(x, y);
  const FieldSample p1 = Spline(n).Eval(x, y);
  const FieldSample p2 = Spline(n + 1).Eval(x, y);
  const FieldSample p3 = Spline(n + 2).Eval(x, y);
  const double u2 = u * u, u3 = u2 * u;
  const double w0 = 0.5 * (-u3 + 2 * u2 - u), w1 = 0.5 * (3 * u3 - 5 * u2 + 2);
  const double w2 = 0.5 * (-3 * u3 + 4 * u2 + u), w3 = 0.5 * (u3 - u2);
  FieldSample r;
  r.z = w0 * p0.z + w1 * p1.z + w2 * p2.z + w3 * p3.z;
  r.zx = w0 * p0.zx + w1 * p1.zx + w2 * p2.zx + w3 * p3.zx;
  r.zy = w0 * p0.zy + w1 * p1.zy + w2 * p2.zy + w3 * p3.zy;
  r.zxx = w0 * p0.zxx + w1 * p1.zxx + w2 * p2.zxx + w3 * p3.zxx;
  r.zxy = w0 * p0.zxy + w1 * p1.zxy + w2 * p2.zxy + w3 * p3.zxy;
  r.zyy = w0 * p0.zyy + w1 * p1.zyy + w2 * p2.zyy + w3 * p3.zyy;
  return r;
}

}  // namespace coplan
