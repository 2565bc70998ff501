// A replica's history: the readings it used, kept as steps leave the window, sent to a
// restarted agent that asks (the reference's), and replayed by it (replica_link.hpp).
#include <cmath>
#include <iostream>

#include "coplan/replica_link.hpp"

namespace coplan {

void ReplicaLink::Freeze(int j, const Held& h) {
  for (size_t a = 0; a < h.used.size(); ++a)
    if (h.used[a])
      frozen_.push_back({j, static_cast<int>(a), h.pos[a].x(), h.pos[a].y(), std::isnan(h.val[a]) ? 0.0 : h.val[a],
                         h.noise[a], !std::isnan(h.val[a])});
}

void ReplicaLink::SendHistory(int to, int last) {
  wire::ReplicaHistory m;
  m.for_agent = to;
  m.from_agent = id_;
  m.step = last;
  m.stamp_ns = node_.Stamp(std::max(0, last));
  auto add = [&](const Used& u) {
    m.steps.push_back(u.step);
    m.agents.push_back(u.agent);
    m.x_m.push_back(u.x);
    m.y_m.push_back(u.y);
    m.value.push_back(u.value);
    m.noise_std.push_back(u.noise);
    m.valid.push_back(u.valid ? 1 : 0);
  };
  for (const Used& u : frozen_) add(u);
  for (const auto& [j, h] : held_) {
    if (j > last) break;
    for (size_t a = 0; a < h.used.size(); ++a)
      if (h.used[a])
        add({j, static_cast<int>(a), h.pos[a].x(), h.pos[a].y(), std::isnan(h.val[a]) ? 0.0 : h.val[a], h.noise[a],
             !std::isnan(h.val[a])});
  }
  std::cerr << who_ << ": sent agent " << to << " the readings of steps 0.." << last << " (" << m.steps.size()
            << " readings)\n";
  history_w_->Write(m);
  ++histories_sent_;
}

int ReplicaLink::Rejoin(std::chrono::milliseconds wait, Eigen::Vector2d* pos) {
  // Asks (an empty window that wants the history) until the reference answers.
  const auto until = std::chrono::steady_clock::now() + wait;
  wire::ReplicaHistory h;
  for (;;) {
    wire::ReplicaDigest ask;
    ask.agent_id = id_;
    ask.step = std::max(0, node_.NextStep() - 1);
    ask.first_step = ask.step + 1;
    ask.stamp_ns = node_.Stamp(ask.step);
    ask.words_per_step = static_cast<uint32_t>(words_);
    ask.wants_history = true;
    digest_w_->Write(ask);
    if (history_r_->TakeIf(&h, std::chrono::milliseconds(100),
                           [&](const wire::ReplicaHistory& x) { return x.for_agent == id_; }))
      break;
    if (std::chrono::steady_clock::now() >= until)
      throw std::runtime_error("rejoin: no replica history for agent " + std::to_string(id_) + " arrived");
  }
  // Replays steps 0..h.step on the readings the reference used, as a live step would have run.
  pipeline_ = MissionPipeline(options_);
  size_t i = 0;
  for (int j = 0; j <= h.step; ++j) {
    wire::Measurement m;
    Held& held = Fresh(j);
    for (; i < h.steps.size() && h.steps[i] == j; ++i) {
      m.agent_id = h.agents[i];
      m.step = j;
      m.x_m = h.x_m[i];
      m.y_m = h.y_m[i];
      m.value = h.value[i];
      m.noise_std = h.noise_std[i];
      m.valid = h.valid[i] != 0;
      Put(&held, m);
      if (m.agent_id == id_) *pos = Eigen::Vector2d(m.x_m, m.y_m);
    }
    Run(j, held.have, true);
    while (!held_.empty() && held_.begin()->first <= j - kWindow) {
      Freeze(held_.begin()->first, held_.begin()->second);
      held_.erase(held_.begin());
    }
    ++steps_;
  }
  rejoined_at_ = h.step + 1;
  std::cerr << who_ << ": replayed the readings of steps 0.." << h.step << " from agent " << h.from_agent << " ("
            << h.steps.size() << " readings)\n";
  return rejoined_at_;
}

}  // namespace coplan
