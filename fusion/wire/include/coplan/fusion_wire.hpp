// The fusion cores' outputs on the wire and back: the cooperative filter's CenterEstimate, the
// identifier's Parameters and a consensus share's ConsensusMsg (no DDS: the plain wire structs).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "coplan/consensus_fusion.hpp"
#include "coplan/cooperative_kf.hpp"
#include "coplan/messages.hpp"
#include "coplan/rls.hpp"

namespace coplan {

// Core <-> wire.
// step: the mission step (the filter counts its own steps from its first reading), as Parameters.
wire::CenterEstimate ToWire(const CenterEstimate& e, int formation, int step, long long stamp_ns, uint32_t rejected,
                            const std::vector<int32_t>& lost);
// False (out untouched) when the sample says it is not valid or its values are not finite: the
// consumer keeps the estimate it had.
bool FromWire(const wire::CenterEstimate& w, CenterEstimate* out);
// Logs (to stderr, as `who`) when the filter's identifiable() verdict changes at step k;
// *was holds the verdict of the last step (start with true).
void ReportIdentifiability(const std::string& who, const CooperativeKf& kf, int k, bool* was);
wire::Parameters ToWire(const Rls& rls, const std::vector<std::string>& terms, int formation, int step,
                        long long stamp_ns);
// False (and nothing usable) when the sample's sizes do not fit or values are not finite.
// robust, if set, gets cov_robust (the plain covariance when the sample has none).
bool FromWire(const wire::Parameters& w, ThetaVec* theta, ThetaMat* cov, ThetaMat* robust = nullptr);
// A consensus share's payload on the wire and back (the 6x6 omega as its upper triangle).
wire::ConsensusMsg ToWire(const ConsensusPayload& p);
ConsensusPayload FromWire(const wire::ConsensusMsg& w);

}  // namespace coplan
