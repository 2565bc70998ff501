// The ensemble's identifier: which release the readings show, by two parametric fits to every
// reading (source_model.hpp), one release at t = 0 (a puff), one continuous source of constant
// rate from an unknown start (a leak), and the same leak with one pause (it stops and starts again). The ensemble's
// members carry the field and theta by state augmentation, which reaches the readings' limit on a puff but not on a
// leak: near a steady source a smaller D with a smaller rate looks alike from one step to the next, and the members'
// field rows absorb each step's misfit, so the ensemble slid along that ridge (D 60-90 % low, its
// std 2 %) while the readings, fitted whole, tell D to about 1 % (coplan-bound). A fit over the
// whole record does not forget.
//
// A fit is trusted when it fits the readings in sample and out of sample: its chi^2 per reading
// and the running chi^2 of the last SourceEstimator::kPredictiveWindow readings as the fit before
// each predicted it both at most trust_chi2. The puff's trusted: the ensemble is left as it is.
// Else the leak's (fitted only on steps the puff is not trusted: its double sum costs modes^2 per
// reading; the switching leak's alongside), the leak or the switching leak, whichever is trusted
// (both: the lower BIC): theta, its covariance and the map are that fit's, and the members' theta
// rows are drawn from it. None: the members' own theta, and Problem() says why.
#pragma once
#include <string>
#include <vector>

#include "coplan/reading_estimator.hpp"
#include "coplan/source_model.hpp"

namespace coplan {

struct IdentifierOptions {
  bool enabled = true;
  // The fits' shared options; domain, ts, ambient and terms are the ensemble's own.
  SourceOptions source;
  // Sine modes per axis of the leak's double sum: 40 leaves 1.6 % of the narrowest leak's (0.08 m)
  // peak out (exp(-(40 pi / 3.5 x 0.08)^2 / 2)), far from where most readings are; 64 cost twice
  // as long for the same D on 16 leak draws (seeds 2301.., 3301..).
  int leak_modes = 40;
  double trust_chi2 = 2.0;
  bool IsValid(std::string* error) const;
};

class ReleaseIdentifier {
 public:
  enum class Model { kNone, kPuff, kLeak, kSwitchingLeak };
  explicit ReleaseIdentifier(const IdentifierOptions& o);
  // The step's readings: the puff fitted, the leaks stored, and fitted while the puff is not trusted.
  void Analyse(const std::vector<RawReading>& readings);
  void Forecast();
  Model model() const { return model_; }
  const SourceEstimator& puff() const { return puff_; }
  const SourceEstimator& leak() const { return leak_; }
  const SourceEstimator& switching() const { return switching_; }
  // The fit of a leak the readings show (the leak or the switching leak), or null.
  const SourceEstimator* leaky() const {
    return model_ == Model::kLeak ? &leak_ : model_ == Model::kSwitchingLeak ? &switching_ : nullptr;
  }
  // The fit of model() (null for kNone).
  const SourceEstimator* chosen() const;
  bool Trusted(const SourceEstimator& f) const;
  // Steps a verdict is held before the model changes to it.
  static constexpr int kSwitchSteps = 10;
  // Empty unless neither fit is trusted once the puff has been fitted; then why, in a sentence.
  std::string Problem() const;

 private:
  IdentifierOptions o_;
  SourceEstimator puff_, leak_, switching_;
  Model model_ = Model::kNone;
  Model verdict_ = Model::kNone;  // this step's, held for held_ steps in a row
  int held_ = 0;
};

}  // namespace coplan
