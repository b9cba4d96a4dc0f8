#pragma once
// The daemon's clock and timers, injectable so that whole-daemon tests run on simulated time.
// Time is UTC nanoseconds since the Unix epoch (model::UtcNs). Timers fire on absolute UTC
// deadlines; periodic work computes its next deadline from the previous one, never from "now".
//
// RealClock: UTC = steady clock + an offset fixed when the clock is made, so timers run on the
// monotonic clock (no jumps when the system clock is stepped) and every stamp is consistent with
// the deadlines. SimulatedClock: time moves only when a test advances it; due timers fire on the
// thread that advances it, which must also be the thread running the io_context.
// Thread safety: now_utc_ns() may be called from any thread; timers belong to the io thread.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "src/daemon/asio.hpp"
#include "src/model/time.hpp"

namespace mbemu::daemon {

/// A one-shot timer. At most one wait is outstanding; a new wait_until replaces the previous one.
/// The handler runs on the io thread at or after the deadline, never when the wait was cancelled.
class Timer {
 public:
  using Handler = std::function<void()>;
  virtual ~Timer() = default;
  virtual void wait_until(model::UtcNs deadline_utc_ns, Handler handler) = 0;
  virtual void cancel() noexcept = 0;
};

class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual model::UtcNs now_utc_ns() const noexcept = 0;
  /// A timer whose handlers run on `io`'s thread.
  [[nodiscard]] virtual std::unique_ptr<Timer> make_timer(boost::asio::io_context& io) = 0;
};

/// The system clock's UTC at construction carried forward by the steady clock.
class RealClock final : public Clock {
 public:
  RealClock();
  [[nodiscard]] model::UtcNs now_utc_ns() const noexcept override;
  [[nodiscard]] std::unique_ptr<Timer> make_timer(boost::asio::io_context& io) override;
  /// The steady-clock reading (ns) that corresponds to a UTC time.
  [[nodiscard]] std::int64_t steady_ns_of(model::UtcNs t_utc_ns) const noexcept {
    return t_utc_ns - offset_ns_;
  }

 private:
  std::int64_t offset_ns_ = 0;  ///< UTC minus steady (ns)
};

/// Time that moves only when advanced. Not thread safe except now_utc_ns().
class SimulatedClock final : public Clock {
 public:
  explicit SimulatedClock(model::UtcNs start_utc_ns) : now_utc_ns_(start_utc_ns) {}
  ~SimulatedClock() override;
  SimulatedClock(const SimulatedClock&) = delete;
  SimulatedClock& operator=(const SimulatedClock&) = delete;

  [[nodiscard]] model::UtcNs now_utc_ns() const noexcept override {
    return now_utc_ns_.load(std::memory_order_acquire);
  }
  [[nodiscard]] std::unique_ptr<Timer> make_timer(boost::asio::io_context& io) override;

  /// The earliest armed deadline, or false when no timer is armed.
  [[nodiscard]] bool next_deadline(model::UtcNs& out) const noexcept;
  /// Fires every timer due up to t_utc_ns in deadline order, setting now to each deadline, then
  /// sets now to t_utc_ns. Before each firing `settle` runs (e.g. polls the io_context until the
  /// worker's results are in); it returns when the system is quiescent.
  void advance_to(model::UtcNs t_utc_ns, const std::function<void()>& settle = {});
  /// Number of timers created and not yet destroyed (for tests).
  [[nodiscard]] std::size_t timer_count() const noexcept { return timers_.size(); }

 private:
  class SimTimer;
  friend class SimTimer;
  std::atomic<model::UtcNs> now_utc_ns_;
  std::vector<SimTimer*> timers_;
};

/// The sonar's time: a base clock (RealClock or SimulatedClock) plus an adjustable offset, the
/// clock the daemon stamps pings, datagrams and recordings with. Its timers take deadlines in
/// sonar time and arm the base clock's timer at deadline - offset (the offset when armed: a
/// later step does not move a timer already armed; the daemon re-arms its own after a step).
/// Thread safety: now_utc_ns() and offset_ns() from any thread; set_offset_ns() on the io thread.
class SonarClock final : public Clock {
 public:
  explicit SonarClock(Clock& base) : base_(base) {}
  [[nodiscard]] model::UtcNs now_utc_ns() const noexcept override {
    return base_.now_utc_ns() + offset_ns();
  }
  [[nodiscard]] std::unique_ptr<Timer> make_timer(boost::asio::io_context& io) override;
  /// Sonar time minus base time (ns).
  [[nodiscard]] std::int64_t offset_ns() const noexcept {
    return offset_ns_.load(std::memory_order_acquire);
  }
  void set_offset_ns(std::int64_t offset_ns) noexcept {
    offset_ns_.store(offset_ns, std::memory_order_release);
  }
  [[nodiscard]] Clock& base() const noexcept { return base_; }

 private:
  Clock& base_;
  std::atomic<std::int64_t> offset_ns_{0};
};

}  // namespace mbemu::daemon
