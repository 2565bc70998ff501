#include "coplan/realtime_sched.hpp"

#include <cerrno>
#include <cstring>
#include <pthread.h>
#include <sched.h>
#include <stdexcept>

namespace coplan {

bool SetFifoPriority(int prio, std::string* error) {
  sched_param p{};
  p.sched_priority = prio;
  if (sched_setscheduler(0, SCHED_FIFO, &p) == 0) return true;
  *error = std::strerror(errno);
  return false;
}

OffCriticalPath::OffCriticalPath(int prio) : prio_(prio) {
  if (prio_ <= 0) return;
  sched_param p{};
  sched_setscheduler(0, SCHED_OTHER, &p);  // always allowed: lowering needs no privilege
}

OffCriticalPath::~OffCriticalPath() {
  if (prio_ <= 0) return;
  std::string ignored;
  SetFifoPriority(prio_, &ignored);  // granted at start, so granted again
}

CpuKeepAwake::CpuKeepAwake(bool on) {
  if (!on) return;
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0)
    throw std::runtime_error(std::string("runtime.keep_awake: cannot read this process's CPUs: ") +
                             std::strerror(errno));
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (!CPU_ISSET(cpu, &allowed)) continue;
    threads_.emplace_back([this, cpu] {
      cpu_set_t one;
      CPU_ZERO(&one);
      CPU_SET(cpu, &one);
      sched_param p{};
      int e = pthread_setaffinity_np(pthread_self(), sizeof one, &one);
      if (e == 0) e = pthread_setschedparam(pthread_self(), SCHED_IDLE, &p);
      if (e != 0) failed_errno_.store(e);
      ready_.fetch_add(1);
      if (e != 0) return;
      while (!stop_.load(std::memory_order_relaxed)) {}
    });
  }
  while (ready_.load() < static_cast<int>(threads_.size())) std::this_thread::yield();
  if (const int e = failed_errno_.load()) {
    stop_.store(true);
    for (auto& t : threads_) t.join();
    threads_.clear();
    throw std::runtime_error(std::string("runtime.keep_awake: a spinner could not be pinned at SCHED_IDLE: ") +
                             std::strerror(e));
  }
}

CpuKeepAwake::~CpuKeepAwake() {
  stop_.store(true);
  for (auto& t : threads_) t.join();
}

}  // namespace coplan
