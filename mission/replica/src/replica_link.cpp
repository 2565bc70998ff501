#include "coplan/replica_link.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>

#include <nlohmann/json.hpp>

#include "coplan/map_wire.hpp"
#include "coplan/mission_config.hpp"

namespace coplan {
namespace {

// A peer whose latest digest is older than this many steps is not the reference (a digest lost
// on a link is repaired within a few steps; a dead reference is replaced in half a window).
constexpr int kReferenceFreshSteps = ReplicaLink::kWindow / 2;
// At the end: how long the last steps' digests of the others are waited for (they finish
// within a step of each other).
constexpr std::chrono::seconds kFinalDigestsWait{2};

bool Bit(const wire::ReplicaDigest& d, int j, int words, int a) {
  const size_t w = static_cast<size_t>(j - d.first_step) * static_cast<size_t>(words) + static_cast<size_t>(a / 64);
  return (d.used[w] >> (a % 64)) & 1u;
}

bool Covers(const wire::ReplicaDigest& d, int j) { return j >= d.first_step && j <= d.step; }

}  // namespace

ReplicaLink::ReplicaLink(Node& node, int agent_id, const std::string& out_dir, FieldSource* truth)
    : history_w_(agent_id == kRecorder ? nullptr : node.dds().CreateWriter<wire::ReplicaHistory>()),
      history_r_(agent_id == kRecorder ? nullptr : node.dds().CreateReader<wire::ReplicaHistory>()),
      node_(node),
      lo_(node.layout()),
      id_(agent_id),
      who_(agent_id == kRecorder ? "coplan-mapper (recorder)" : "coplan-agent " + std::to_string(agent_id)),
      me_(agent_id == kRecorder ? AgentRef{} : AgentSlot(node.layout(), agent_id)),
      options_(ToLoopOptions(node.scenario())),
      layout_(AgentLayout(node.layout())),
      pipeline_(options_),
      truth_(truth),
      meas_(node.dds().CreateReader<wire::Measurement>()),
      // The recorder writes its map only (under DDS Security its grant is the mapper's).
      digest_w_(agent_id == kRecorder ? nullptr : node.dds().CreateWriter<wire::ReplicaDigest>()),
      digest_r_(node.dds().CreateReader<wire::ReplicaDigest>()),
      map_w_(node.dds().CreateWriter<wire::FieldMap>()),
      watch_(static_cast<int>(layout_.size())),
      words_(static_cast<int>((layout_.size() + 63) / 64)),
      relay_w_(agent_id == kRecorder ? nullptr : node.dds().CreateWriter<wire::Measurement>()) {
  for (const auto& f : lo_.formations) {
    pos_.emplace_back(f.offsets.size());
    val_.emplace_back(f.offsets.size());
  }
  if (!out_dir.empty())
    rec_ = std::make_unique<PipelineRecorder>(node.scenario(), options_, out_dir, who_, agent_id != kRecorder);
}

std::vector<PeerNeed> ReplicaLink::Needs(int agents) {
  if (id_ == kRecorder)
    return {Need("Measurement writers (the agents)", *meas_, agents),
            Need("ReplicaDigest writers (the agents)", *digest_r_, agents)};
  // A writer may or may not match its own participant's reader: the others, at least.
  return {Need("Measurement writers (the other agents)", *meas_, agents - 1),
          Need("ReplicaDigest writers (the other agents)", *digest_r_, agents - 1),
          Need("ReplicaDigest readers (the other agents)", *digest_w_, agents - 1)};
}

void ReplicaLink::Put(Held* h, const wire::Measurement& m) {
  const auto a = static_cast<size_t>(m.agent_id);
  h->have[a] = 1;
  h->pos[a] = Eigen::Vector2d(m.x_m, m.y_m);
  h->val[a] = m.valid ? m.value : std::numeric_limits<double>::quiet_NaN();
  h->noise[a] = m.noise_std;
}

std::chrono::milliseconds ReplicaLink::ReadingWait(int k, const Held& h) const {
  if (node_.realtime()) return node_.WaitFor(k, step_budget::kReplicaReadingsDue);
  std::vector<int> missing;
  for (size_t i = 0; i < h.have.size(); ++i)
    if (!h.have[i]) missing.push_back(static_cast<int>(i));
  // Steps 0 and 1 follow every agent's start-up wait; a live agent may itself be waiting out a
  // silent one before it publishes (step_budget::kReplicaTimeouts).
  const auto heard = step_budget::kReplicaTimeouts * node_.agent_timeout();
  if (k <= 1) return watch_.WaitAny(missing, node_.FirstLoopWait(node_.WaitFor(k, 0)), node_.FirstLoopWait(heard));
  return watch_.WaitAny(missing, node_.WaitFor(k, 0), heard);
}

ReplicaLink::Held& ReplicaLink::Fresh(int k) {
  const size_t n = layout_.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Held& h = held_[k];
  h.pos.assign(n, Eigen::Vector2d(nan, nan));
  h.val.assign(n, nan);
  h.noise.assign(n, nan);
  h.have.assign(n, 0);
  h.used.assign(n, 0);
  return h;
}

void ReplicaLink::Collect(int k, const wire::Measurement* own, bool wait) {
  const size_t n = layout_.size();
  Held& h = Fresh(k);
  if (own) Put(&h, *own);
  const int agents = static_cast<int>(n);
  auto want = [&](const wire::Measurement& m) {
    return m.step == k && m.agent_id >= 0 && m.agent_id < agents && !h.have[static_cast<size_t>(m.agent_id)];
  };
  for (size_t got = own ? 1 : 0; got < n; ++got) {
    wire::Measurement m;
    if (!meas_->TakeIf(&m, wait ? ReadingWait(k, h) : std::chrono::milliseconds(0), want)) break;
    Put(&h, m);
    if (watch_.Heard(m.agent_id) == PeerWatch::Change::kBack)
      std::cerr << who_ << ": agent " << m.agent_id << " is back (step " << k << ")\n";
  }
  TakeLate(k);
  meas_->Discard([&](const wire::Measurement& x) { return x.step == k; });  // second copies
  for (int i = 0; i < agents; ++i) {
    if (h.have[static_cast<size_t>(i)]) continue;
    ++missing_;
    if (wait && !node_.realtime() && watch_.Silent(i) == PeerWatch::Change::kLost)
      std::cerr << who_ << ": agent " << i << " silent at step " << k << ", the replica goes on without it\n";
  }
}

void ReplicaLink::TakeLate(int k) {
  // Its own reading comes back when its reader matches its own writer (and relayed): not a late
  // one. A late reading of the window's earlier steps still counts (Resync); older ones are too late.
  meas_->Discard([&](const wire::Measurement& m) { return m.agent_id == id_; });
  const int agents = static_cast<int>(layout_.size());
  wire::Measurement m;
  while (meas_->TakeIf(&m, std::chrono::milliseconds(0), [&](const wire::Measurement& x) { return x.step < k; })) {
    const auto it = held_.find(m.step);
    if (it == held_.end() || m.agent_id < 0 || m.agent_id >= agents) {
      ++too_late_;
    } else if (!it->second.have[static_cast<size_t>(m.agent_id)]) {
      Put(&it->second, m);
      ++late_counted_;
    }
  }
}

void ReplicaLink::ReadDigests() {
  wire::ReplicaDigest d;
  while (digest_r_->Take(&d, std::chrono::milliseconds(0))) {
    if (d.agent_id == id_) continue;
    // A restarted agent asks (answered once); back with a window of its own, it may ask again
    // after a later restart.
    if (!d.wants_history) history_asked_.erase(d.agent_id);
    else if (!history_asked_.count(d.agent_id)) history_asked_[d.agent_id] = -1;
    auto it = peers_.find(d.agent_id);
    if (it == peers_.end() || d.step >= it->second.step) peers_[d.agent_id] = std::move(d);
  }
}

int ReplicaLink::Reference(int k) const {
  int r = id_ == kRecorder ? std::numeric_limits<int>::max() : id_;  // the recorder never is
  for (const auto& [a, d] : peers_)
    if (a < r && d.step >= k - kReferenceFreshSteps) r = a;
  return r;
}

bool ReplicaLink::CanonicalSet(int j, std::vector<char>* set) const {
  const Held& h = held_.at(j);
  *set = h.have;
  if (last_reference_ == id_) return true;
  const auto it = peers_.find(last_reference_);
  if (it == peers_.end() || !Covers(it->second, j)) return true;
  for (size_t a = 0; a < set->size(); ++a) {
    (*set)[a] = Bit(it->second, j, words_, static_cast<int>(a)) ? 1 : 0;
    if ((*set)[a] && !h.have[a]) {
      *set = h.have;  // until it comes: what this agent has
      return false;
    }
  }
  return true;
}

void ReplicaLink::Resync(int k) {
  ReadDigests();
  const int ref = Reference(k);
  if (ref > last_reference_ && last_reference_ >= 0)  // the reference was lost (a lower one is only found)
    std::cerr << who_ << ": the replicas' reference is agent " << ref << " from step " << k << "\n";
  last_reference_ = ref;
  // A reading relayed is admitted from the reference's writers only (qos.hpp, SenderNamed).
  node_.dds().TrustRelaysFrom(ref < static_cast<int>(layout_.size()) ? ref : -1);
  Relay(k);
  if (ref == id_)
    for (auto& [a, answered] : history_asked_)
      if (answered < 0 && !held_.empty()) {
        SendHistory(a, k - 1);
        answered = k;
      }
  // A restarted agent back: its first step whose digest equals the reference's.
  if (rejoined_at_ >= 0 && back_in_agreement_s_ < 0 && ref != id_ && peers_.count(ref))
    for (const auto& [j, h] : held_)
      if (j >= rejoined_at_ && Covers(peers_.at(ref), j) &&
          peers_.at(ref).digests[static_cast<size_t>(j - peers_.at(ref).first_step)] == h.digest) {
        back_in_agreement_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
        std::cerr << who_ << ": its replica agrees with the reference's from step " << j << ", " << back_in_agreement_s_
                  << " s after its start\n";
        break;
      }
  int earliest = -1;
  std::vector<char> set;
  wanted_.clear();
  for (const auto& [j, h] : held_) {
    if (j >= k) break;
    if (!CanonicalSet(j, &set)) {
      ++conform_waits_;
      const wire::ReplicaDigest& d = peers_.at(last_reference_);
      for (size_t a = 0; a < h.have.size(); ++a)
        if (!h.have[a] && Bit(d, j, words_, static_cast<int>(a)))
          wanted_.insert(wanted_.end(), {j, static_cast<int>(a)});
      continue;
    }
    if (set != h.used && earliest < 0) earliest = j;  // and on: what else it lacks is asked for
  }
  if (earliest < 0) return;
  const auto before = after_.find(earliest - 1);
  if (earliest > 0 && before == after_.end()) return;  // beyond the window: stays as it is
  const HoldoutTally live = pipeline_.mapper().holdout();
  pipeline_ = earliest > 0 ? before->second : MissionPipeline(options_);
  for (int j = earliest; j < k; ++j) {
    CanonicalSet(j, &set);
    Run(j, set, false);
  }
  pipeline_.KeepHoldout(live);
  ++replays_;
  replayed_steps_ += k - earliest;
}

void ReplicaLink::Relay(int k) {
  // The reference sends again what it used and another lacks (each pair again after kRelayAgain
  // steps while it is still asked for): the reading as its agent wrote it.
  if (last_reference_ != id_) return;
  for (const auto& [a, d] : peers_)
    for (size_t i = 0; i + 1 < d.wanted.size(); i += 2) {
      const int j = d.wanted[i], from = d.wanted[i + 1];
      const auto h = held_.find(j);
      if (h == held_.end() || !h->second.have[static_cast<size_t>(from)]) continue;
      const auto sent = relayed_.find({j, from});
      if (sent != relayed_.end() && k - sent->second < kRelayAgain) continue;
      const auto f = static_cast<size_t>(from);
      wire::Measurement m;
      m.agent_id = from;
      m.formation_id = layout_[f].formation;
      m.step = j;
      m.stamp_ns = node_.Stamp(j);
      m.x_m = h->second.pos[f].x();
      m.y_m = h->second.pos[f].y();
      m.valid = !std::isnan(h->second.val[f]);
      m.value = m.valid ? h->second.val[f] : 0.0;
      m.noise_std = h->second.noise[f];
      relay_w_->Write(m);
      relayed_[{j, from}] = k;
      ++relayed_count_;
    }
  while (!relayed_.empty() && relayed_.begin()->first.first <= k - kWindow) relayed_.erase(relayed_.begin());
}

void ReplicaLink::Run(int j, const std::vector<char>& set, bool record) {
  Held& h = held_.at(j);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector2d> agents(layout_.size(), Eigen::Vector2d(nan, nan));
  for (size_t a = 0; a < layout_.size(); ++a) {
    const AgentRef& r = layout_[a];
    const bool in = set[a] != 0;
    pos_[r.formation][r.slot] = in ? h.pos[a] : Eigen::Vector2d(nan, nan);
    val_[r.formation][r.slot] = in ? h.val[a] : nan;
    if (in) agents[a] = h.pos[a];
  }
  // Scored live only: a replayed step's score was the live map's (its holdout tally is kept).
  pipeline_.Step(j, pos_, val_, record ? truth_ : nullptr, [&](int step, double t) {
    if (record && rec_) rec_->Map(pipeline_, step, t, agents);
  });
  if (record && rec_)
    for (const TraceRow& r : pipeline_.rows()) rec_->Row(r);
  h.used = set;
  h.digest = pipeline_.Digest();
  Keep(j);
}

void ReplicaLink::Keep(int j) {
  // Into the checkpoint of step j if there is one (a replay), else into the oldest one once it is
  // out of the window (its storage reused: no allocation per step), else a new one.
  if (const auto it = after_.find(j); it != after_.end()) {
    it->second = pipeline_;
  } else if (!after_.empty() && after_.begin()->first < j - kWindow) {
    auto node = after_.extract(after_.begin());
    node.key() = j;
    node.mapped() = pipeline_;
    after_.insert(std::move(node));
  } else {
    after_.emplace(j, pipeline_);
  }
}

void ReplicaLink::Publish(int k) {
  if (id_ == kRecorder) return;
  wire::ReplicaDigest d;
  d.agent_id = id_;
  d.step = k;
  d.stamp_ns = node_.Stamp(k);
  d.first_step = std::max(held_.begin()->first, k - kWindow + 1);
  d.words_per_step = static_cast<uint32_t>(words_);
  for (size_t i = 0; i + 1 < wanted_.size(); i += 2)
    if (wanted_[i] >= k - kWindow + 1) d.wanted.insert(d.wanted.end(), {wanted_[i], wanted_[i + 1]});
  for (int j = d.first_step; j <= k; ++j) {
    const Held& h = held_.at(j);
    d.digests.push_back(h.digest);
    for (int w = 0; w < words_; ++w) {
      uint64_t word = 0;
      for (int b = 0; b < 64 && 64 * w + b < static_cast<int>(h.used.size()); ++b)
        if (h.used[static_cast<size_t>(64 * w + b)]) word |= uint64_t{1} << b;
      d.used.push_back(word);
    }
  }
  if (!digest_w_->Write(d)) std::cerr << who_ << ": the middleware refused the replica digest of step " << k << "\n";
}

void ReplicaLink::Judge(int j) {
  const auto it = held_.find(j);
  if (it == held_.end()) return;
  int compared = 0;
  std::vector<int> differ;
  for (const auto& [a, d] : peers_) {
    if (!Covers(d, j)) continue;
    ++compared;
    if (d.digests[static_cast<size_t>(j - d.first_step)] != it->second.digest) differ.push_back(a);
  }
  if (compared == 0) {
    ++unjudged_;
  } else if (differ.empty()) {
    ++agreed_;
  } else if (++disagreed_ == 1) {
    std::cerr << who_ << ": its replica differs from agent " << differ.front() << "'s at step " << j
              << " (counted: replica_disagreed_steps)\n";
  }
}

void ReplicaLink::Advance(int k, const wire::Measurement* own, bool wait) {
  Collect(k, own, wait);
  Resync(k);
  std::vector<char> set;
  CanonicalSet(k, &set);
  Run(k, set, true);
  Publish(k);
  if (k - kJudgeAge >= 0) Judge(k - kJudgeAge);
  while (!held_.empty() && held_.begin()->first <= k - kWindow) {
    Freeze(held_.begin()->first, held_.begin()->second);
    held_.erase(held_.begin());
  }
  if (MapDue(k, lo_.steps, node_.scenario().runtime().map_every()))
    map_w_->Write(ToWireMap(pipeline_.mapper(), node_.scenario().output().units(), 1 + id_, k + 1, node_.Stamp(k + 1)));
  ++steps_;
}

Eigen::Vector2d ReplicaLink::Step(int k, const wire::Measurement& own) {
  Advance(k, &own, true);
  return pipeline_.waypoints()[static_cast<size_t>(me_.formation)][static_cast<size_t>(me_.slot)];
}

void ReplicaLink::Skip(int k) {
  Advance(k, nullptr, false);
  ++skipped_;
}

void ReplicaLink::WriteShare(const std::string& path) const {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  ThetaMat cov;
  const ThetaVec th = pipeline_.FusedTheta(&cov);
  const std::vector<std::string> terms = TermList(node_.scenario());
  nlohmann::ordered_json j = {{"agent_id", id_},
                              {"formation", me_.formation},
                              {"replica", true},
                              {"steps", steps_},
                              {"missing_readings", missing_},
                              {"late_readings_counted", late_counted_},
                              {"readings_too_late", too_late_},
                              {"readings_refused", meas_->refused()},
                              {"readings_relayed", relayed_count_},
                              {"replays", replays_},
                              {"steps_waiting_for_a_reading", conform_waits_},
                              {"replayed_steps", replayed_steps_},
                              {"agreed_steps", agreed_},
                              {"disagreed_steps", disagreed_},
                              {"unjudged_steps", unjudged_},
                              {"skipped_steps", skipped_},
                              {"histories_sent", histories_sent_},
                              {"rejoined_at_step", rejoined_at_},
                              {"back_in_agreement_s", back_in_agreement_s_}};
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

bool ReplicaLink::AgreesWithEveryLivePeer(int last) const {
  for (const auto& [a, d] : peers_) {
    if (d.step < last - kWindow) continue;  // gone (killed, or left): not waited for
    if (d.step < last) return false;
    for (const auto& [j, h] : held_)
      if (Covers(d, j) && d.digests[static_cast<size_t>(j - d.first_step)] != h.digest) return false;
  }
  return true;
}

int ReplicaLink::Finish(const std::string& share_out, bool figures) {
  // The last steps: readings still late and the others' final digests, replayed and published
  // until every live replica agrees on the window (or kFinalDigestsWait), then judged.
  const int last = lo_.steps - 1;
  if (!held_.empty() && held_.rbegin()->first == last) {
    const auto until = std::chrono::steady_clock::now() + kFinalDigestsWait;
    for (;;) {
      TakeLate(last + 1);
      Resync(last + 1);
      Publish(last);
      if (AgreesWithEveryLivePeer(last) || std::chrono::steady_clock::now() >= until) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    for (int j = std::max(0, last - kJudgeAge + 1); j <= last; ++j) Judge(j);
  }
  if (digest_w_) digest_w_->WaitForAcks(std::chrono::seconds(2));
  map_w_->WaitForAcks(std::chrono::seconds(2));
  if (!share_out.empty()) WriteShare(share_out);
  if (!rec_) return kExitOk;
  return rec_->Finish(pipeline_,
                      {{"replica_agent", static_cast<double>(id_)},
                       {"replica_missing_readings", static_cast<double>(missing_)},
                       {"replica_late_readings_counted", static_cast<double>(late_counted_)},
                       {"replica_readings_too_late", static_cast<double>(too_late_)},
                       {"replica_readings_refused", static_cast<double>(meas_->refused())},
                       {"replica_readings_relayed", static_cast<double>(relayed_count_)},
                       {"replica_replays", static_cast<double>(replays_)},
                       {"replica_replayed_steps", static_cast<double>(replayed_steps_)},
                       {"replica_agreed_steps", static_cast<double>(agreed_)},
                       {"replica_disagreed_steps", static_cast<double>(disagreed_)},
                       {"replica_unjudged_steps", static_cast<double>(unjudged_)},
                       {"replica_skipped_steps", static_cast<double>(skipped_)}},
                      figures);
}

}  // namespace coplan
