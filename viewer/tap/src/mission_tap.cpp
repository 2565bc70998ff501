#include "coplan/mission_tap.hpp"

#include <atomic>
#include <chrono>
#include <fstream>
#include <mutex>
#include <thread>
#include <type_traits>

namespace coplan {

std::vector<std::string> ReadPartitionsOf(wire::TopicKind k) {
  if (k == wire::TopicKind::kWaypoint) return AllFormationPartitions();
  if (k == wire::TopicKind::kSensorReading || k == wire::TopicKind::kPose || k == wire::TopicKind::kMotionGoal)
    return ListedAgentPartitions();
  return {};
}

struct MissionTap::Impl {
  std::mutex m;
  std::atomic<int64_t> last_ns{0};  // steady clock of the latest sample
  Callback f;
  std::vector<std::function<int()>> matched;
  std::vector<std::shared_ptr<void>> readers;
};

MissionTap::MissionTap(Participant& p, Callback f, bool reliable, const std::vector<wire::TopicKind>& kinds)
    : impl_(std::make_unique<Impl>()) {
  impl_->f = std::move(f);
  std::vector<wire::TopicKind> all = kinds;
  if (all.empty())
    for (int i = 0; i < wire::kTopicKinds; ++i) all.push_back(static_cast<wire::TopicKind>(i));
  Impl* impl = impl_.get();
  for (wire::TopicKind k : all) {
    wire::VisitKind(k, [&](auto tag) {
      using T = decltype(tag);
      auto cb = [impl, k](const T& s) {
        const int64_t now =
            std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
                .count();
        std::lock_guard<std::mutex> g(impl->m);
        impl->f(k, &s, now);
        impl->last_ns = std::chrono::steady_clock::now().time_since_epoch().count();
      };
      std::shared_ptr<Reader<T>> r = p.CreateReader<T>(cb, ReadPartitionsOf(k), 0, !reliable);
      impl->matched.push_back([r] { return r->Matched(); });
      impl->readers.push_back(r);
    });
  }
}

MissionTap::~MissionTap() = default;

int MissionTap::Matched() {
  int n = 0;
  for (auto& m : impl_->matched) n += m();
  return n;
}

void MissionTap::Drain(std::chrono::milliseconds quiet, std::chrono::milliseconds most) {
  using clock = std::chrono::steady_clock;
  const auto end = clock::now() + most;
  constexpr std::chrono::milliseconds kPoll{20};
  // A poll, not a Signal wait: the stop that brought us here cuts every Signal wait short.
  while (clock::now() < end && clock::now().time_since_epoch() - clock::duration(impl_->last_ns.load()) < quiet)
    std::this_thread::sleep_for(kPoll);
}

void TouchReadyFile(const std::string& path) {
  if (path.empty()) return;
  std::ofstream f(path);
  if (!f) throw std::runtime_error("--ready-file " + path + ": cannot create it");
}

}  // namespace coplan
