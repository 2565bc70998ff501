#include "coplan/mission_tap.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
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
  // Gathering (TapGather.window > 0): samples held until the tap's thread hands them over.
  struct Held {
    wire::TopicKind k;
    std::shared_ptr<const void> s;
    int64_t t;
  };
  TapGather gather;
  std::mutex qm;
  std::condition_variable cv, handed;
  std::vector<Held> queue;
  bool stop = false, busy = false;
  std::thread worker;

  void Take(wire::TopicKind k, const void* s, int64_t t) {
    std::lock_guard<std::mutex> g(m);
    f(k, s, t);
  }
  void Hold(Held h) {
    bool first;
    {
      std::lock_guard<std::mutex> g(qm);
      first = queue.empty();
      queue.push_back(std::move(h));
    }
    if (first) cv.notify_one();
  }
  void Gather() {
    std::unique_lock<std::mutex> l(qm);
    for (;;) {
      cv.wait(l, [&] { return stop || !queue.empty(); });
      if (queue.empty()) return;                            // stopped, nothing left
      cv.wait_for(l, gather.window, [&] { return stop; });  // the rest of the burst
      std::vector<Held> batch;
      batch.swap(queue);
      busy = true;
      l.unlock();
      for (const Held& h : batch) Take(h.k, h.s.get(), h.t);
      if (gather.after) gather.after();
      l.lock();
      busy = false;
      handed.notify_all();
    }
  }
  // Until every held sample was handed over, or `end`.
  void AwaitHanded(std::chrono::steady_clock::time_point end) {
    std::unique_lock<std::mutex> l(qm);
    handed.wait_until(l, end, [&] { return queue.empty() && !busy; });
  }
};

MissionTap::MissionTap(Participant& p, Callback f, bool reliable, const std::vector<wire::TopicKind>& kinds,
                       TapGather gather)
    : impl_(std::make_unique<Impl>()) {
  impl_->f = std::move(f);
  impl_->gather = std::move(gather);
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
        if (impl->gather.window.count() > 0) impl->Hold({k, std::make_shared<const T>(s), now});
        else impl->Take(k, &s, now);
        impl->last_ns = std::chrono::steady_clock::now().time_since_epoch().count();
      };
      std::shared_ptr<Reader<T>> r = p.CreateReader<T>(cb, ReadPartitionsOf(k), 0, !reliable);
      impl->matched.push_back([r] { return r->Matched(); });
      impl->readers.push_back(r);
    });
  }
  if (impl_->gather.window.count() > 0) impl_->worker = std::thread([impl] { impl->Gather(); });
}

MissionTap::~MissionTap() {
  impl_->readers.clear();  // no sample comes after this
  {
    std::lock_guard<std::mutex> g(impl_->qm);
    impl_->stop = true;
  }
  impl_->cv.notify_one();
  if (impl_->worker.joinable()) impl_->worker.join();  // hands over what it still holds
}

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
  impl_->AwaitHanded(end);
}

void TouchReadyFile(const std::string& path) {
  if (path.empty()) return;
  std::ofstream f(path);
  if (!f) throw std::runtime_error("--ready-file " + path + ": cannot create it");
}

}  // namespace coplan
