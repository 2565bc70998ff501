#include "coplan/realtime_sched.hpp"

#include <sched.h>

#include <cerrno>
#include <cstring>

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

}  // namespace coplan
