// The fusion role's options from a scenario (fusion.*, rls.*, model.prior_*): the cooperative
// filter and the identifier, as coplan-fusion, a consensus share and coplan-sim run them.
#pragma once
#include "coplan/cooperative_kf.hpp"
#include "coplan/rls.hpp"

#include "scenario.pb.h"

namespace coplan {

// The role's options, its keys checked once (throws ConfigError naming the key, ValidateFusionKeys).
struct FusionOptions {
  CooperativeKfOptions kf;
  RlsOptions rls;
};
FusionOptions FusionOptionsFor(const config::Scenario& s);
// Each of them alone (the same check).
CooperativeKfOptions KfOptionsFor(const config::Scenario& s);
RlsOptions RlsOptionsFor(const config::Scenario& s);
void ValidateFusionKeys(const config::Scenario& s);

}  // namespace coplan
