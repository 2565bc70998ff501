#include "coplan/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "coplan/invalid.hpp"

namespace coplan {

bool PlannerOptions::IsValid(std::string* error) const {
  if (!(gain_x >= 0 && gain_y >= 0)) return Invalid(error, "gains must be >= 0");
  if (!(max_step_m > 0)) return Invalid(error, "max_step_m must be > 0");
  if (!(min_step_m >= 0 && min_step_m <= max_step_m)) return Invalid(error, "min_step_m must be in [0, max_step_m]");
  if (!(margin_m >= 0)) return Invalid(error, "margin_m must be >= 0");
  if (!(2 * (formation_radius_m + margin_m) < std::min(lx_m, ly_m)))
    return Invalid(error, "the formation (radius + margin) does not fit in the domain");
  if (!(lawnmower_spacing_m > 0)) return Invalid(error, "lawnmower_spacing_m must be > 0");
  if (!(random_walk_turn_rad >= 0)) return Invalid(error, "random_walk_turn_rad must be >= 0");
  if (!(info_reach_m > 0) || !std::isfinite(info_reach_m)) return Invalid(error, "info_reach_m must be finite and > 0");
  return true;
}

PlannerOptions ForFormation(PlannerOptions o, uint64_t seed, int f) {
  o.seed = seed * 1000003u + static_cast<uint64_t>(f) + 17u;
  return o;
}

Planner::Planner(const PlannerOptions& o) : o_(o), rng_(o.seed) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("planner: " + why);
  if (o.law == MotionLaw::kLawnmower) {
    const Eigen::Vector2d lo = lower(), hi = upper();
    bool right = true;
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += o.lawnmower_spacing_m) {
      path_.emplace_back(right ? lo.x() : hi.x(), y);
      path_.emplace_back(right ? hi.x() : lo.x(), y);
      right = !right;
    }
  }
}

Eigen::Vector2d Planner::lower() const {
  const double m = o_.margin_m + o_.formation_radius_m;
  return {m, m};
}
Eigen::Vector2d Planner::upper() const {
  const double m = o_.margin_m + o_.formation_radius_m;
  return {o_.lx_m - m, o_.ly_m - m};
}

Eigen::Vector2d Planner::ClampToDomain(const Eigen::Vector2d& p) const { return p.cwiseMax(lower()).cwiseMin(upper()); }

PlannerStep Planner::Lawnmower(const PlannerInput& in) {
  PlannerStep out;
  double budget = o_.max_step_m;
  Eigen::Vector2d p = ClampToDomain(in.center);
  while (budget > 1e-12 && !path_.empty()) {
    const Eigen::Vector2d target = path_[leg_ % path_.size()];
    const Eigen::Vector2d d = target - p;
    const double n = d.norm();
    if (n <= budget) {
      p = target;
      budget -= n;
      leg_ = (leg_ + 1) % path_.size();
      if (leg_ == 0) std::reverse(path_.begin(), path_.end());  // sweep back
    } else {
      p += d * (budget / n);
      budget = 0;
    }
  }
  out.next_center = p;
  return out;
}

PlannerStep Planner::RandomWalk(const PlannerInput& in) {
  const double turn = std::normal_distribution<double>(0.0, o_.random_walk_turn_rad)(rng_);
  const double c = std::cos(turn), s = std::sin(turn);
  heading_ = Eigen::Vector2d(c * heading_.x() - s * heading_.y(), s * heading_.x() + c * heading_.y());
  const Eigen::Vector2d next = in.center + o_.max_step_m * heading_;
  const Eigen::Vector2d clamped = ClampToDomain(next);
  if (clamped.x() != next.x()) heading_.x() = -heading_.x();  // reflect off the wall
  if (clamped.y() != next.y()) heading_.y() = -heading_.y();
  PlannerStep out;
  out.next_center = clamped;
  out.clamped = (clamped - next).norm() > 0;
  return out;
}

PlannerStep Planner::Info(const PlannerInput& in) {
  PlannerStep out;
  Eigen::Vector2d step = in.has_info_target && in.info_target.allFinite()
                             ? Eigen::Vector2d(ClampToDomain(in.info_target) - in.center)
                             : Eigen::Vector2d::Zero();
  out.law_step = step;
  double len = step.norm();
  if (len > o_.max_step_m) {
    step *= o_.max_step_m / len;
    out.clamped = true;
  } else if (len < o_.min_step_m) {
    step = heading_.normalized() * o_.min_step_m;  // never stall
    out.stall_rule = true;
  }
  if (step.norm() > 0) heading_ = step.normalized();
  const Eigen::Vector2d next = in.center + step;
  out.next_center = ClampToDomain(next);
  if ((out.next_center - next).norm() > 0) {
    out.clamped = true;
    const Eigen::Vector2d back = out.next_center - in.center;  // a wall: turn along it
    if (back.norm() > 0) heading_ = back.normalized();
    else heading_ = -heading_;
  }
  return out;
}

PlannerStep Planner::Plan(const PlannerInput& in) {
  if (o_.dwell && (calls_++ % 2) == 0) {
    // Held where it was sent: a robot that acts on a waypoint late is still on its way when it is
    // measured, and a hold at the measured centre would call it back there. A formation measured
    // at its waypoint (simulated agents: the same point to rounding) holds where it is measured.
    PlannerStep hold;
    hold.next_center = has_target_ && (in.center - target_).norm() > kAtTargetM ? target_ : in.center;
    return hold;
  }
  PlannerStep out = Move(in);
  has_target_ = true;
  target_ = out.next_center;
  return out;
}

PlannerStep Planner::Move(const PlannerInput& in) {
  if (o_.law == MotionLaw::kLawnmower) return Lawnmower(in);
  if (o_.law == MotionLaw::kRandomWalk) return RandomWalk(in);
  if (o_.law == MotionLaw::kInfo) return Info(in);
  PlannerStep out;
  const double e = in.z_hat - in.z_bar;
  const Eigen::Vector2d er = in.grad_hat - in.grad_bar;
  const double s = o_.law == MotionLaw::kDescend ? 1.0 : -1.0;
  Eigen::Vector2d step(-s * o_.gain_x * e * er.x(), -s * o_.gain_y * e * er.y());
  if (!step.allFinite()) step.setZero();
  out.law_step = step;
  double len = step.norm();
  if (len > o_.max_step_m) {
    step *= o_.max_step_m / len;
    len = o_.max_step_m;
    out.clamped = true;
  }
  if (len < o_.min_step_m) {
    // Never stall: toward higher estimated field if the gradient says anything, else keep heading.
    Eigen::Vector2d dir = in.grad_hat;
    if (!dir.allFinite() || dir.norm() <= std::numeric_limits<double>::epsilon() * (1.0 + std::abs(in.z_hat)))
      dir = heading_;
    if (o_.law == MotionLaw::kDescend && len > 0) dir = step;  // keep the law's direction when it has one
    step = dir.normalized() * o_.min_step_m;
    out.stall_rule = true;
  }
  Eigen::Vector2d next = in.center + step;
  const Eigen::Vector2d clamped = ClampToDomain(next);
  if ((clamped - next).norm() > 0) {
    out.clamped = true;
    // Reflect the heading off the wall so the stall rule does not pin the formation there.
    if (clamped.x() != next.x()) step.x() = -step.x();
    if (clamped.y() != next.y()) step.y() = -step.y();
  }
  if (step.norm() > 0) heading_ = step.normalized();
  out.next_center = clamped;
  return out;
}

void FormationController::Assign(const std::vector<Eigen::Vector2d>& positions, const Eigen::Vector2d& center) {
  const size_t n = std::min(positions.size(), offsets_.size());
  slot_.assign(n, 0);
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  auto cost = [&](const std::vector<int>& p) {
    double c = 0;
    for (size_t i = 0; i < n; ++i) c += (positions[i] - center - offsets_[p[i]]).squaredNorm();
    return c;
  };
  if (n <= 8) {
    double best = std::numeric_limits<double>::infinity();
    do {
      const double c = cost(perm);
      if (c < best) {
        best = c;
        slot_ = perm;
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
    return;
  }
  std::vector<bool> used(offsets_.size(), false);
  for (size_t i = 0; i < n; ++i) {
    int best = -1;
    double bc = std::numeric_limits<double>::infinity();
    for (size_t s = 0; s < offsets_.size(); ++s) {
      if (used[s]) continue;
      const double c = (positions[i] - center - offsets_[s]).squaredNorm();
      if (c < bc) {
        bc = c;
        best = static_cast<int>(s);
      }
    }
    used[best] = true;
    slot_[i] = best;
  }
}

double FormationController::radius() const {
  double r = 0;
  for (const auto& o : offsets_) r = std::max(r, o.norm());
  return r;
}

Eigen::Vector2d MoveToward(const Eigen::Vector2d& from, const Eigen::Vector2d& to, double vmax, double ts) {
  const Eigen::Vector2d d = to - from;
  const double n = d.norm();
  const double reach = vmax * ts;
  if (n <= reach) return to;
  return from + d * (reach / n);
}

}  // namespace coplan
