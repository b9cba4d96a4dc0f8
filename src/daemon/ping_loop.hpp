#pragma once
// The ping loop: one part of the daemon with one job — turning deadlines into ping jobs.
// At each deadline of the PingScheduler (absolute, on the sonar clock) it chooses the interval
// (controls and the sonar's physics), decides whether navigation is stale (one rule:
// navigation_stale below), and either skips the ping (on_stale stop, counted), or acquires a
// preallocated job (none free: an overrun, counted), fills its request and submits it to the
// worker. The finished job goes back to the daemon's on_done (not here). After a clock step the
// grid is kept: realign() moves the next deadline to the first grid point on the new time.
// Units: UTC ns on the sonar clock, s. Thread safety: the io thread only.

#include <cstdint>
#include <functional>
#include <memory>

#include "src/daemon/clock.hpp"
#include "src/daemon/config.hpp"
#include "src/daemon/control_model.hpp"
#include "src/daemon/ping_worker.hpp"
#include "src/daemon/scheduler.hpp"
#include "src/daemon/status.hpp"
#include "src/daemon/timing.hpp"
#include "src/sim/nav_buffer.hpp"

namespace mbemu::daemon {

/// The stale rule of the daemon: the navigation buffer's one rule of usable navigation
/// (sim::nav_usability, the same the sonar applies), at the ping's time.
[[nodiscard]] inline bool navigation_stale(const sim::NavCheck& check) noexcept {
  return check.usability != sim::NavUsability::usable;
}

class PingLoop {
 public:
  /// Fills what the loop does not own into a request (the sound velocity profile).
  using Prepare = std::function<void(PingRequest&)>;
  PingLoop(Clock& clock, std::unique_ptr<Timer> timer, PingWorker& worker,
           const sim::NavBuffer& nav, const ControlModel& controls, DaemonCounters& counters,
           TimingStats& timing, Prepare prepare);

  /// What a stale deadline does (SIGHUP may change it); staleness itself is the navigation
  /// buffer's rule, with the limits the daemon sets on the buffer.
  void set_on_stale(OnStale on_stale) noexcept { on_stale_ = on_stale; }
  /// The sonar's physical interval after the last ping (s): ignored unless finite and > 0.
  void set_physics_interval_s(double s) noexcept;
  /// Starts the grid at now rounded up to the next whole millisecond. No-op while running.
  void start();
  void stop() noexcept;
  [[nodiscard]] bool running() const noexcept { return scheduler_.running(); }
  /// After a step of the clock: keep the grid, continuing at its first point not before now.
  void realign();
  [[nodiscard]] bool nav_stale() const noexcept { return nav_stale_; }
  [[nodiscard]] const PingScheduler& scheduler() const noexcept { return scheduler_; }

 private:
  void on_deadline();
  [[nodiscard]] double interval_s() const noexcept;

  Clock& clock_;
  std::unique_ptr<Timer> timer_;
  PingWorker& worker_;
  const sim::NavBuffer& nav_;
  const ControlModel& controls_;
  DaemonCounters& counters_;
  TimingStats& timing_;
  Prepare prepare_;
  PingScheduler scheduler_;
  double physics_interval_s_ = 1.0;
  OnStale on_stale_ = OnStale::stop;
  bool nav_stale_ = false;
  std::uint64_t sequence_ = 0;
};

}  // namespace mbemu::daemon
