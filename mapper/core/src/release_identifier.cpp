#include "coplan/release_identifier.hpp"

#include <cmath>
#include <cstdio>

#include "coplan/invalid.hpp"

namespace coplan {
namespace {
SourceOptions Shaped(SourceOptions s, SourceShape shape, int modes) {
  s.shape = shape;
  s.modes = modes;
  return s;
}
}  // namespace

bool IdentifierOptions::IsValid(std::string* error) const {
  if (!enabled) return true;
  std::string e;
  if (!source.IsValid(&e)) return Invalid(error, "identifier: " + e);
  if (leak_modes < 4 || leak_modes > 1024) return Invalid(error, "identifier: leak_modes must be in [4, 1024]");
  if (!(trust_chi2 > 0) || !std::isfinite(trust_chi2)) return Invalid(error, "identifier: trust_chi2 must be > 0");
  return true;
}

ReleaseIdentifier::ReleaseIdentifier(const IdentifierOptions& o)
    : o_(o),
      puff_(Shaped(o.source, SourceShape::kPuff, o.source.modes)),
      leak_(Shaped(o.source, SourceShape::kLeak, o.leak_modes)),
      switching_(Shaped(o.source, SourceShape::kSwitchingLeak, o.leak_modes)) {}

bool ReleaseIdentifier::Trusted(const SourceEstimator& f) const {
  const SourceEstimator::Status& s = f.status();
  return s.fitted && s.predicted >= SourceEstimator::kPredictiveWindow && s.chi2_per_reading <= o_.trust_chi2 &&
         s.predictive_chi2 <= o_.trust_chi2;
}

void ReleaseIdentifier::Analyse(const std::vector<RawReading>& readings) {
  puff_.Analyse(readings);
  leak_.Store(readings);
  switching_.Store(readings);
  const bool puff = Trusted(puff_);
  if (!puff) {
    leak_.Fit(!readings.empty());
    switching_.Fit(!readings.empty());
  }
  // Of the two leaks, both trusted, the one of lower BIC (chi^2 + ln n per parameter): the leak is
  // the switching leak without a pause, and two parameters more must buy their fit.
  const auto bic = [](const SourceEstimator& f) {
    const double n = static_cast<double>(f.stored());
    return n * f.status().chi2_per_reading + std::log(std::max(n, 1.0)) * f.parameters();
  };
  const bool leak = Trusted(leak_), sw = Trusted(switching_);
  const Model now = puff                                             ? Model::kPuff
                    : leak && (!sw || bic(leak_) <= bic(switching_)) ? Model::kLeak
                    : sw                                             ? Model::kSwitchingLeak
                                                                     : Model::kNone;
  // A verdict held for kSwitchSteps steps in a row changes the model: an early fit's chi^2 hovers
  // about the bound for a while, and each switch to the leak redraws the members' theta.
  held_ = now == verdict_ ? held_ + 1 : 1;
  verdict_ = now;
  if (held_ >= kSwitchSteps) model_ = now;
}

void ReleaseIdentifier::Forecast() {
  puff_.Forecast();
  leak_.Forecast();
  switching_.Forecast();
}

const SourceEstimator* ReleaseIdentifier::chosen() const { return model_ == Model::kPuff ? &puff_ : leaky(); }

std::string ReleaseIdentifier::Problem() const {
  if (!o_.enabled || model_ != Model::kNone || !puff_.status().fitted) return "";
  auto of = [](const SourceEstimator& f) {
    char b[120];
    std::snprintf(b, sizeof b, "chi^2 per reading %.3g, out of sample %.3g", f.status().chi2_per_reading,
                  f.status().predictive_chi2);
    return std::string(b);
  };
  char t[40];
  std::snprintf(t, sizeof t, "%g", o_.trust_chi2);
  return "the readings fit neither one release at t = 0 (" + of(puff_) + ") nor one leak (" + of(leak_) +
         "), nor one that stops and starts again (" + of(switching_) + "; trusted at most " + t +
         "): theta is the members' own, which a source outside these biases";
}

}  // namespace coplan
