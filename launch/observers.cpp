#include "observers.hpp"

#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <thread>

#include <sys/wait.h>

#include "launcher.hpp"
#include "processes.hpp"

namespace coplan {
namespace {

constexpr std::chrono::seconds kReadyWait{20};  // a participant and its readers: well under a second here
constexpr std::chrono::seconds kStopWait{10};   // closing an MCAP file (summary, index) or the connections
constexpr std::chrono::milliseconds kPoll{20};

bool Exited(pid_t pid, int* status) { return waitpid(pid, status, WNOHANG) == pid; }

std::string How(int st) {
  return WIFEXITED(st) ? "exit " + std::to_string(WEXITSTATUS(st)) : "signal " + std::to_string(WTERMSIG(st));
}

}  // namespace

Observers::Observers(const LaunchArgs& a, bool realtime, std::vector<std::string> dds, int netns_fd)
    : netns_fd_(netns_fd) {
  const std::string bin = SelfDir();
  if (a.foxglove_port >= 0) {
    Watcher v{"coplan-foxglove",
              {bin + "/coplan-foxglove", "--port", std::to_string(a.foxglove_port)},
              a.out + "/.ready_foxglove"};
    // In real time the view adds no send to the measurement -> waypoint path's writers: best
    // effort, and only the kinds written off the path (docs/GUIDE.md "Watching a mission").
    if (realtime) v.argv.insert(v.argv.end(), {"--best-effort", "--off-path"});
    w_.push_back(v);
  }
  if (!a.record.empty()) {
    Watcher r{"coplan-topic record", {bin + "/coplan-topic", "record", a.record}, a.out + "/.ready_record", true};
    w_.push_back(r);
  }
  for (Watcher& w : w_) {
    w.argv.insert(w.argv.end(), dds.begin(), dds.end());
    w.argv.insert(w.argv.end(), {"--ready-file", w.ready});
  }
}

void Observers::Start() {
  for (Watcher& w : w_) {
    std::filesystem::remove(w.ready);
    w.pid = Spawn(w.argv, netns_fd_);
    const auto until = std::chrono::steady_clock::now() + kReadyWait;
    while (!std::filesystem::exists(w.ready)) {
      if (Exited(w.pid, &w.status)) {
        w.done = true;
        throw std::runtime_error(w.name + " exited before the mission started (" + How(w.status) + ")");
      }
      if (LaunchSignal() || std::chrono::steady_clock::now() > until)
        throw std::runtime_error(w.name + " was not ready within " + std::to_string(kReadyWait.count()) + " s");
      std::this_thread::sleep_for(kPoll);
    }
    std::filesystem::remove(w.ready);
  }
}

void Observers::Reap() {
  for (Watcher& w : w_)
    if (!w.done && w.pid > 0 && Exited(w.pid, &w.status)) {
      w.done = true;
      std::cerr << "coplan-launch: " << w.name << " exited during the mission (" << How(w.status)
                << "); the mission goes on\n";
    }
}

bool Observers::Stop() {
  bool ok = true;
  for (Watcher& w : w_)
    if (!w.done && w.pid > 0) kill(w.pid, SIGINT);
  for (Watcher& w : w_) {
    if (w.pid <= 0) continue;
    const auto until = std::chrono::steady_clock::now() + kStopWait;
    while (!w.done && !(w.done = Exited(w.pid, &w.status))) {
      if (std::chrono::steady_clock::now() > until) {
        kill(w.pid, SIGKILL);
        waitpid(w.pid, &w.status, 0);
        w.done = true;
        std::cerr << "coplan-launch: " << w.name << " did not stop within " << kStopWait.count() << " s: killed\n";
      }
      std::this_thread::sleep_for(kPoll);
    }
    const bool fine = WIFEXITED(w.status) && WEXITSTATUS(w.status) == 0;
    if (!fine && w.must_succeed) {
      std::cerr << "coplan-launch: " << w.name << " failed (" << How(w.status) << "): the recording is incomplete\n";
      ok = false;
    }
  }
  return ok;
}

}  // namespace coplan
