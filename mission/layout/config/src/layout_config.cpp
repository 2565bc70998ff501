#include "coplan/layout_config.hpp"

#include <algorithm>

#include "coplan/comm_graph.hpp"
#include "coplan/field_config.hpp"
#include "coplan/scenario.hpp"
#include "coplan/scenario_defaults.hpp"

namespace coplan {

MissionLayout ToMissionLayout(const config::Scenario& s) {
  MissionLayout o;
  o.ts_s = s.time().ts_s();
  o.steps = s.time().steps();
  o.seed = s.seed();
  o.agent_speed_m_s = s.agent().speed_m_s();
  o.terms.clear();
  for (const auto& n : TermList(s)) {
    Term t = Term::kLap;
    ParseTerm(n, &t);
    o.terms.push_back(t);
  }
  o.theta_truth = TruthTheta(s);
  std::vector<config::Formation> forms(s.formations().begin(), s.formations().end());
  if (forms.empty()) forms.emplace_back();
  for (const auto& f : forms) {
    FormationSpec fs;
    fs.start_center = Eigen::Vector2d(f.center_x_m(), f.center_y_m());
    fs.offsets = FormationOffsets(f);
    fs.spin_rad_per_step = f.spin_rad_per_step();
    o.formations.push_back(fs);
  }
  const auto& fu = s.fusion();
  const std::string& kind = s.estimator().kind();
  o.estimator = kind == "ensemble" ? EstimatorKind::kEnsemble
                : kind == "source" ? EstimatorKind::kSource
                                   : EstimatorKind::kPaper;
  // No central node with the ensemble: every agent carries a replica of the whole estimator
  // (the consensus shares feed the paper pipeline only).
  o.replicated = fu.mode() == "consensus" && o.estimator == EstimatorKind::kEnsemble;
  o.consensus = fu.mode() == "consensus" && !o.replicated;
  o.graph = fu.graph();
  o.consensus_iterations = fu.consensus_iterations();
  return o;
}

namespace {

void ValidateTerms(const config::Scenario& s) {
  const auto terms = TermList(s);
  if (terms.size() > static_cast<size_t>(kMaxTerms)) FailKey("model.terms", "at most 8 terms");
  for (size_t i = 0; i < terms.size(); ++i) {
    Term t;
    if (!ParseTerm(terms[i], &t)) {
      std::string known;
      for (const auto& n : TermNames()) known += (known.empty() ? "" : ", ") + n;
      FailKey("model.terms[" + std::to_string(i) + "]", "unknown term '" + terms[i] + "' (known: " + known + ")");
    }
    for (size_t j = 0; j < i; ++j)
      if (terms[i] == terms[j])
        FailKey("model.terms[" + std::to_string(i) + "]",
                "'" + terms[i] + "' is listed twice (its coefficient would be split between the copies)");
  }
}

// Central fusion has no graph, nor has the replicated ensemble (every agent reads every
// agent); the source model runs on the central stream.
void ValidateFusionMode(const config::Scenario& s) {
  const bool consensus = s.fusion().mode() == "consensus";
  if (!consensus && s.fusion().has_graph())
    FailKey("fusion.graph",
            "is the consensus communication graph: needs fusion.mode = consensus (central fusion has no graph)");
  const std::string& kind = s.estimator().kind();
  if (consensus && kind == "source")
    FailKey("estimator.kind",
            "source runs with fusion.mode = central (the consensus shares feed the paper pipeline; the ensemble "
            "runs replicated in every agent)");
  if (consensus && kind == "ensemble" && s.fusion().has_graph())
    FailKey("fusion.graph",
            "the replicated ensemble (estimator.kind = ensemble, fusion.mode = consensus) has no graph: every agent "
            "reads every agent's readings");
}

void ValidateFormations(const config::Scenario& s, const MissionLayout& lo) {
  for (int f = 0; f < s.formations_size(); ++f)
    if (s.formations(f).has_radius_m() && !(s.formations(f).radius_m() > 0))
      FailKey("formations[" + std::to_string(f) + "].radius_m",
              "must be > 0, got " + std::to_string(s.formations(f).radius_m()));
  if (lo.formations.size() > static_cast<size_t>(kMaxScenarioFormations))
    FailKey("formations", "at most " + std::to_string(kMaxScenarioFormations) +
                              " formations (each has its own Waypoint partition), got " +
                              std::to_string(lo.formations.size()));
  size_t agents = 0;
  for (size_t i = 0; i < lo.formations.size(); ++i) {
    const size_t n = lo.formations[i].offsets.size();
    agents += n;
    if (n > static_cast<size_t>(kMaxFormationAgents))
      FailKey("formations[" + std::to_string(i) + "].offsets", std::to_string(n) + " agents: at most " +
                                                                   std::to_string(kMaxFormationAgents) +
                                                                   " per formation (a larger team is more formations)");
  }
  if (agents > static_cast<size_t>(kMaxMissionAgents))
    FailKey("formations", std::to_string(agents) + " agents in all: at most " + std::to_string(kMaxMissionAgents) +
                              " per mission (one process each)");
  for (size_t i = 0; i < lo.formations.size(); ++i) {
    const Eigen::Vector2d c = lo.formations[i].start_center;
    const bool x_in = c.x() >= 0 && c.x() <= s.domain().lx_m(), y_in = c.y() >= 0 && c.y() <= s.domain().ly_m();
    if (!x_in || !y_in)
      FailKey("formations[" + std::to_string(i) + (x_in ? "].center_y_m" : "].center_x_m"),
              "initial centre outside the domain (domain.lx_m, domain.ly_m)");
  }
  // The graph over each formation as resolved (a scenario without formations gets the default
  // one: an unchecked graph there once reached the filter).
  for (size_t f = 0; lo.consensus && f < lo.formations.size(); ++f) {
    const int n = static_cast<int>(lo.formations[f].offsets.size());
    CommGraph g;
    std::string why;
    if (!CommGraph::Parse(lo.graph, n, &g, &why))
      FailKey("fusion.graph", why + " (formation " + std::to_string(f) + ", agents 0.." + std::to_string(n - 1) + ")");
  }
}

}  // namespace

void ValidateLayoutKeys(const config::Scenario& s) {
  CheckSchema(s);
  ValidateField(s);
  ValidateTerms(s);
  ValidateFusionMode(s);
  const MissionLayout lo = ToMissionLayout(s);
  ValidateFormations(s, lo);
  std::string why;
  if (!lo.IsValid(&why)) FailKey("scenario", why);
}

config::Scenario LoadMissionScenario(const std::string& path, const std::vector<std::string>& overrides) {
  config::Scenario s = LoadScenarioChecked(path, overrides);
  ValidateLayoutKeys(s);
  return s;
}

}  // namespace coplan
