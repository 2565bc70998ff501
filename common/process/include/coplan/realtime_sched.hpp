// Real-time scheduling of a process's time-critical work (runtime.rt_priority): the
// measurement -> waypoint path crosses four processes each step, and on a busy machine a woken
// process waits behind whatever holds the core; under SCHED_FIFO it preempts everything that is not.
#pragma once
#include <atomic>
#include <string>
#include <thread>
#include <vector>

namespace coplan {

// The calling thread, and the threads it creates after (they inherit it), to SCHED_FIFO at
// priority prio (1..99). False, with the reason in *error, when the system refuses (it needs
// root, CAP_SYS_NICE or an rtprio limit: ulimit -r).
bool SetFifoPriority(int prio, std::string* error);

// Work off the critical path (the mapper's scoring and recording after its probe): the calling
// thread runs at SCHED_OTHER inside the scope and back at prio after it. Nothing when prio is 0.
class OffCriticalPath {
 public:
  explicit OffCriticalPath(int prio);
  ~OffCriticalPath();
  OffCriticalPath(const OffCriticalPath&) = delete;
  OffCriticalPath& operator=(const OffCriticalPath&) = delete;

 private:
  int prio_;
};

// runtime.keep_awake: one thread per CPU this process may run on, pinned there at SCHED_IDLE and
// spinning until destroyed, so no CPU of the mission ever halts. On a virtual machine a halted
// virtual CPU is woken by the host, which here took up to ~10-15 ms at times: a message to a
// process on the other, idle CPU waited that long (bench/bare_chain.py: a 4-hop chain of plain
// UDP, p99 15 ms over both CPUs, 0.7 ms with them kept awake). SCHED_IDLE runs only when
// nothing else wants the CPU, so any other thread preempts a spinner at once; the cost is a
// busy CPU (power), hence off by default. No pause instruction in the loop: on a VM a
// pause loop can make the host deschedule the virtual CPU, the very thing this prevents.
class CpuKeepAwake {
 public:
  // Nothing when on is false. Throws std::runtime_error naming what the system refused.
  explicit CpuKeepAwake(bool on);
  ~CpuKeepAwake();
  CpuKeepAwake(const CpuKeepAwake&) = delete;
  CpuKeepAwake& operator=(const CpuKeepAwake&) = delete;
  int threads() const { return static_cast<int>(threads_.size()); }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<int> failed_errno_{0};
  std::atomic<int> ready_{0};
  std::vector<std::thread> threads_;
};

}  // namespace coplan
