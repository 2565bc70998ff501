// Real-time scheduling of a process's time-critical work (runtime.rt_priority): the
// measurement -> waypoint path crosses four processes each step, and on a busy machine a woken
// process waits behind whatever holds the core; under SCHED_FIFO it preempts everything that is not.
#pragma once
#include <string>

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

}  // namespace coplan
