// One formation's fusion stage (what coplan-fusion runs and coplan-sim runs in-process):
// cooperative KF step on the readings of step k, then the RLS update from the smoothed pair.
#pragma once
#include <memory>
#include <utility>
#include <vector>

#include "coplan/cooperative_kf.hpp"
#include "coplan/formation_shape.hpp"
#include "coplan/rls.hpp"

namespace coplan {

// What the rest of the loop needs from a formation's fusion, central or distributed.
class FusionStage {
 public:
  virtual ~FusionStage() = default;
  // Readings in slot order (agent i of the formation at index i); NaN = missing.
  virtual void Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings) = 0;
  virtual const CenterEstimate& estimate() const = 0;
  virtual const CooperativeKf& kf() const = 0;
  virtual const Rls& rls() const = 0;
  // A copy of the whole stage (a replica's checkpoint, mission_pipeline.hpp); and the same into
  // this one (false when o is of another kind).
  virtual std::unique_ptr<FusionStage> Clone() const = 0;
  virtual bool CopyFrom(const FusionStage& o) = 0;
};

class FormationFusion : public FusionStage {
 public:
  // spin_rad_per_step: the formation's pattern's (FormationSpec), for the shape filter.
  FormationFusion(const CooperativeKfOptions& kf, const std::vector<Term>& terms, const RlsOptions& rls,
                  double spin_rad_per_step = 0.0)
      : kf_(kf),
        shape_(kf.shape_q_m, spin_rad_per_step),
        rls_(terms, rls),
        ts_s_(kf.ts_s),
        centre_std_(static_cast<size_t>(kf.smoother_lag) + 2, {-1, 0.0}) {}
  void Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings) override {
    Step(positions, readings, {});
  }
  // position_std: each position's reported 1-sigma (a robot's pose), m; empty: all exact. The
  // formation's shape is then filtered (ShapeFilter) before the filter takes the positions, and
  // the identifier's held-still test allows the centre's shift its noise (kHeldStillSigmas).
  void Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings,
            const std::vector<double>& position_std);

  const CenterEstimate& estimate() const override { return kf_.estimate(); }
  const CooperativeKf& kf() const override { return kf_; }
  const Rls& rls() const override { return rls_; }
  std::unique_ptr<FusionStage> Clone() const override { return std::make_unique<FormationFusion>(*this); }
  bool CopyFrom(const FusionStage& o) override {
    const auto* f = dynamic_cast<const FormationFusion*>(&o);
    if (f) *this = *f;
    return f != nullptr;
  }

 private:
  CooperativeKf kf_;
  ShapeFilter shape_;
  std::vector<Eigen::Vector2d> shaped_;  // this step's positions and stds after shape_ (capacity reused)
  std::vector<double> shaped_std_;
  Rls rls_;
  double ts_s_;
  // The centre's per-axis std of the last smoother_lag + 2 filter steps, at step % size: (step, std).
  std::vector<std::pair<int, double>> centre_std_;
};

}  // namespace coplan
