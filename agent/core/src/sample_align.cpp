#include "coplan/sample_align.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace coplan {

const char* VerdictName(SampleVerdict v) {
  switch (v) {
    case SampleVerdict::kOk:
      return "ok";
    case SampleVerdict::kNoSample:
      return "no sample";
    case SampleVerdict::kStale:
      return "stale";
  }
  return "?";
}

SampleAligner::SampleAligner(double max_age_s, double keep_s) : max_age_s_(max_age_s), keep_s_(keep_s) {
  if (!(max_age_s > 0) || !std::isfinite(max_age_s))
    throw std::invalid_argument("sample aligner: max_age_s must be finite and > 0");
  if (!(keep_s >= max_age_s) || !std::isfinite(keep_s))
    throw std::invalid_argument("sample aligner: keep_s must be finite and >= max_age_s");
}

template <class T>
void SampleAligner::Insert(std::deque<T>* q, const T& s) {
  if (!std::isfinite(s.t_s)) return;
  const auto at = std::upper_bound(q->begin(), q->end(), s.t_s, [](double t, const T& x) { return t < x.t_s; });
  q->insert(at, s);
  while (!q->empty() && q->front().t_s < q->back().t_s - keep_s_) q->pop_front();
}

void SampleAligner::AddReading(const StampedValue& r) { Insert(&readings_, r); }
void SampleAligner::AddPose(const StampedPose& p) { Insert(&poses_, p); }

namespace {
// The last sample stamped at or before t (end() when none).
template <class Q>
auto AtOrBefore(const Q& q, double t) {
  auto it = std::upper_bound(q.begin(), q.end(), t, [](double tt, const auto& x) { return tt < x.t_s; });
  return it == q.begin() ? q.end() : std::prev(it);
}
}  // namespace

SampleVerdict SampleAligner::ReadingAt(double t_s, double* value, double* stamp_s) const {
  const auto it = AtOrBefore(readings_, t_s);
  if (it == readings_.end()) return SampleVerdict::kNoSample;
  if (t_s - it->t_s > max_age_s_) return SampleVerdict::kStale;
  *value = it->value;
  if (stamp_s) *stamp_s = it->t_s;
  return SampleVerdict::kOk;
}

bool SampleAligner::LatestPose(double* x_m, double* y_m) const {
  if (poses_.empty()) return false;
  *x_m = poses_.back().x_m;
  *y_m = poses_.back().y_m;
  return true;
}

double PoseStdM(double cov_xx, double cov_xy, double cov_yy) {
  if (!(cov_xx >= 0 && cov_yy >= 0 && std::isfinite(cov_xx) && std::isfinite(cov_yy) && std::isfinite(cov_xy)) ||
      cov_xy * cov_xy > cov_xx * cov_yy)
    return std::numeric_limits<double>::quiet_NaN();
  const double mid = 0.5 * (cov_xx + cov_yy), half = std::hypot(0.5 * (cov_xx - cov_yy), cov_xy);
  return std::sqrt(mid + half);
}

SampleVerdict SampleAligner::PoseAt(double t_s, double* x_m, double* y_m, double* std_m) const {
  const auto before = AtOrBefore(poses_, t_s);
  if (before == poses_.end()) return SampleVerdict::kNoSample;
  if (t_s - before->t_s > max_age_s_) return SampleVerdict::kStale;
  const auto after = std::next(before);
  if (after != poses_.end() && after->t_s - t_s <= max_age_s_ && after->t_s > before->t_s) {
    const double w = (t_s - before->t_s) / (after->t_s - before->t_s);
    *x_m = before->x_m + w * (after->x_m - before->x_m);
    *y_m = before->y_m + w * (after->y_m - before->y_m);
    if (std_m) *std_m = std::max(before->std_m, after->std_m);
  } else {
    *x_m = before->x_m;
    *y_m = before->y_m;
    if (std_m) *std_m = before->std_m;
  }
  return SampleVerdict::kOk;
}

}  // namespace coplan
