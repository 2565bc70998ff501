#include "replica_link.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>

#include <nlohmann/json.hpp>

#include "coplan/mission_config.hpp"

namespace coplan {

ReplicaLink::ReplicaLink(Node& node, int agent_id, const std::string& out_dir, FieldSource* truth)
    : node_(node),
      lo_(node.layout()),
      id_(agent_id),
      me_(AgentSlot(node.layout(), agent_id)),
      options_(ToLoopOptions(node.scenario())),
      layout_(AgentLayout(node.layout())),
      pipeline_(options_),
      truth_(truth),
      meas_(node.dds().CreateReader<wire::Measurement>()),
      watch_(static_cast<int>(layout_.size())),
      agents_(layout_.size()),
      have_(layout_.size(), 0) {
  for (const auto& f : lo_.formations) {
    pos_.emplace_back(f.offsets.size());
    val_.emplace_back(f.offsets.size());
  }
  if (!out_dir.empty())
    rec_ = std::make_unique<PipelineRecorder>(node.scenario(), options_, out_dir,
                                              "coplan-agent " + std::to_string(agent_id), true);
}

std::vector<PeerNeed> ReplicaLink::Needs(int agents) {
  // A writer may or may not match its own participant's reader: the others, at least.
  return {Need("Measurement writers (the other agents)", *meas_, agents - 1)};
}

void ReplicaLink::Put(const wire::Measurement& m) {
  const AgentRef& r = layout_[static_cast<size_t>(m.agent_id)];
  have_[static_cast<size_t>(m.agent_id)] = 1;
  pos_[r.formation][r.slot] = agents_[m.agent_id] = Eigen::Vector2d(m.x_m, m.y_m);
  val_[r.formation][r.slot] = m.valid ? m.value : std::numeric_limits<double>::quiet_NaN();
}

std::chrono::milliseconds ReplicaLink::ReadingWait(int k) const {
  if (node_.realtime()) return node_.WaitFor(k, step_budget::kReplicaReadingsDue);
  std::vector<int> missing;
  for (size_t i = 0; i < have_.size(); ++i)
    if (!have_[i]) missing.push_back(static_cast<int>(i));
  // Steps 0 and 1 follow every agent's start-up wait; a live agent may itself be waiting out a
  // silent one before it publishes (step_budget::kReplicaTimeouts).
  const auto heard = step_budget::kReplicaTimeouts * node_.agent_timeout();
  if (k <= 1) return watch_.WaitAny(missing, node_.FirstLoopWait(node_.WaitFor(k, 0)), node_.FirstLoopWait(heard));
  return watch_.WaitAny(missing, node_.WaitFor(k, 0), heard);
}

void ReplicaLink::Collect(int k, const wire::Measurement* own, bool wait) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t f = 0; f < pos_.size(); ++f) {
    std::fill(pos_[f].begin(), pos_[f].end(), Eigen::Vector2d(nan, nan));
    std::fill(val_[f].begin(), val_[f].end(), nan);
  }
  std::fill(agents_.begin(), agents_.end(), Eigen::Vector2d(nan, nan));
  std::fill(have_.begin(), have_.end(), 0);
  if (own) Put(*own);
  const int n = static_cast<int>(layout_.size());
  auto want = [&](const wire::Measurement& m) {
    return m.step == k && m.agent_id >= 0 && m.agent_id < n && !have_[static_cast<size_t>(m.agent_id)];
  };
  for (size_t got = own ? 1 : 0; got < layout_.size(); ++got) {
    wire::Measurement m;
    if (!meas_->TakeIf(&m, wait ? ReadingWait(k) : std::chrono::milliseconds(0), want)) break;
    Put(m);
    if (watch_.Heard(m.agent_id) == PeerWatch::Change::kBack)
      std::cerr << "coplan-agent " << id_ << ": agent " << m.agent_id << " is back (step " << k << ")\n";
  }
  // Its own reading comes back when its reader matches its own writer: not a late one.
  meas_->Discard([&](const wire::Measurement& m) { return m.agent_id == id_; });
  late_ += static_cast<long long>(meas_->Discard([&](const wire::Measurement& m) { return m.step <= k; }));
  for (int i = 0; i < n; ++i) {
    if (have_[static_cast<size_t>(i)]) continue;
    ++missing_;
    if (wait && !node_.realtime() && watch_.Silent(i) == PeerWatch::Change::kLost)
      std::cerr << "coplan-agent " << id_ << ": agent " << i << " silent at step " << k
                << ", the replica goes on without it\n";
  }
}

void ReplicaLink::Run(int k) {
  pipeline_.Step(k, pos_, val_, truth_, [&](int step, double t) {
    if (rec_) rec_->Map(pipeline_, step, t, agents_);
  });
  if (rec_)
    for (const TraceRow& r : pipeline_.rows()) rec_->Row(r);
  ++steps_;
}

Eigen::Vector2d ReplicaLink::Step(int k, const wire::Measurement& own) {
  Collect(k, &own, true);
  Run(k);
  return pipeline_.waypoints()[static_cast<size_t>(me_.formation)][static_cast<size_t>(me_.slot)];
}

void ReplicaLink::Skip(int k) {
  Collect(k, nullptr, false);
  Run(k);
  ++skipped_;
}

void ReplicaLink::WriteShare(const std::string& path) const {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  ThetaMat cov;
  const ThetaVec th = pipeline_.FusedTheta(&cov);
  const std::vector<std::string> terms = TermList(node_.scenario());
  nlohmann::ordered_json j = {{"agent_id", id_},          {"formation", me_.formation}, {"replica", true},
                              {"steps", steps_},          {"missing_readings", missing_}, {"late_readings", late_},
                              {"skipped_steps", skipped_}};
  nlohmann::ordered_json theta = nlohmann::ordered_json::object(), sd = nlohmann::ordered_json::object();
  for (size_t i = 0; i < terms.size(); ++i) {
    const auto e = static_cast<Eigen::Index>(i);
    theta[terms[i]] = th(e);
    sd[terms[i]] = std::sqrt(std::max(0.0, cov(e, e)));
  }
  j["theta"] = theta;
  j["theta_std"] = sd;
  f << j.dump() << "\n";
}

int ReplicaLink::Finish(const std::string& share_out, bool figures) {
  if (!share_out.empty()) WriteShare(share_out);
  if (!rec_) return kExitOk;
  return rec_->Finish(pipeline_,
                      {{"replica_agent", static_cast<double>(id_)},
                       {"replica_missing_readings", static_cast<double>(missing_)},
                       {"replica_late_readings", static_cast<double>(late_)},
                       {"replica_skipped_steps", static_cast<double>(skipped_)}},
                      figures);
}

}  // namespace coplan
