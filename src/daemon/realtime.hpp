#pragma once
// Real-time scheduling for the threads that keep the ping grid: the io thread (timers, sends)
// and the ping worker. A late wake-up of either on a shared machine misses a deadline; under
// SCHED_FIFO they run before every ordinary process. Needs CAP_SYS_NICE (or root, or an
// RLIMIT_RTPRIO allowance); without it the call fails and the daemon runs at normal priority.
// Thread safe (acts on the thread given).

#include <pthread.h>

#include <string>

namespace mbemu::daemon {

/// Puts `thread` under SCHED_FIFO with `priority` (1..99). Returns an empty string on success,
/// otherwise why not (the system's error text); the thread's policy is then unchanged.
[[nodiscard]] std::string set_realtime_priority(pthread_t thread, int priority);

}  // namespace mbemu::daemon
