#include "src/daemon/realtime.hpp"

#include <sched.h>

#include <cstring>

namespace mbemu::daemon {

std::string set_realtime_priority(pthread_t thread, int priority) {
  if (priority < sched_get_priority_min(SCHED_FIFO) || priority > sched_get_priority_max(SCHED_FIFO))
    return "priority " + std::to_string(priority) + " outside SCHED_FIFO's range";
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(thread, SCHED_FIFO, &param);
  return rc == 0 ? std::string() : std::string(std::strerror(rc));
}

}  // namespace mbemu::daemon
