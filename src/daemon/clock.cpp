#include "src/daemon/clock.hpp"

#include <algorithm>
#include <chrono>

namespace mbemu::daemon {
namespace {

std::int64_t steady_now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class SteadyTimer final : public Timer {
 public:
  SteadyTimer(boost::asio::io_context& io, const RealClock& clock) : timer_(io), clock_(clock) {}
  void wait_until(model::UtcNs deadline_utc_ns, Handler handler) override {
    const std::chrono::steady_clock::time_point at{
        std::chrono::nanoseconds(clock_.steady_ns_of(deadline_utc_ns))};
    timer_.expires_at(at);
    // The handler travels inside the asio operation: a cancelled or destroyed timer drops it
    // without touching this object.
    timer_.async_wait([h = std::move(handler)](const boost::system::error_code& ec) {
      if (!ec) h();
    });
  }
  void cancel() noexcept override { timer_.cancel(); }

 private:
  boost::asio::steady_timer timer_;
  const RealClock& clock_;
};

/// A base-clock timer armed at the sonar deadline moved back by the offset.
class OffsetTimer final : public Timer {
 public:
  OffsetTimer(std::unique_ptr<Timer> base, const SonarClock& clock)
      : base_(std::move(base)), clock_(clock) {}
  void wait_until(model::UtcNs deadline_utc_ns, Handler handler) override {
    base_->wait_until(deadline_utc_ns - clock_.offset_ns(), std::move(handler));
  }
  void cancel() noexcept override { base_->cancel(); }

 private:
  std::unique_ptr<Timer> base_;
  const SonarClock& clock_;
};

}  // namespace

std::unique_ptr<Timer> SonarClock::make_timer(boost::asio::io_context& io) {
  return std::make_unique<OffsetTimer>(base_.make_timer(io), *this);
}

RealClock::RealClock() {
  const std::int64_t steady = steady_now_ns();
  const std::int64_t utc = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
  offset_ns_ = utc - steady;
}

model::UtcNs RealClock::now_utc_ns() const noexcept { return steady_now_ns() + offset_ns_; }

std::unique_ptr<Timer> RealClock::make_timer(boost::asio::io_context& io) {
  return std::make_unique<SteadyTimer>(io, *this);
}

class SimulatedClock::SimTimer final : public Timer {
 public:
  explicit SimTimer(SimulatedClock& clock) : clock_(&clock) { clock_->timers_.push_back(this); }
  ~SimTimer() override {
    if (clock_ != nullptr) std::erase(clock_->timers_, this);
  }
  SimTimer(const SimTimer&) = delete;
  SimTimer& operator=(const SimTimer&) = delete;
  void wait_until(model::UtcNs deadline_utc_ns, Handler handler) override {
    deadline_utc_ns_ = deadline_utc_ns;
    handler_ = std::move(handler);
    armed_ = true;
  }
  void cancel() noexcept override {
    armed_ = false;
    handler_ = nullptr;
  }
  void detach() noexcept { clock_ = nullptr; }
  bool armed_ = false;
  model::UtcNs deadline_utc_ns_ = 0;
  Handler handler_;

 private:
  SimulatedClock* clock_;
};

SimulatedClock::~SimulatedClock() {
  for (SimTimer* t : timers_) t->detach();
}

std::unique_ptr<Timer> SimulatedClock::make_timer(boost::asio::io_context& /*io*/) {
  return std::make_unique<SimTimer>(*this);
}

bool SimulatedClock::next_deadline(model::UtcNs& out) const noexcept {
  bool any = false;
  for (const SimTimer* t : timers_) {
    if (t->armed_ && (!any || t->deadline_utc_ns_ < out)) {
      out = t->deadline_utc_ns_;
      any = true;
    }
  }
  return any;
}

void SimulatedClock::advance_to(model::UtcNs t_utc_ns, const std::function<void()>& settle) {
  for (;;) {
    if (settle) settle();
    SimTimer* due = nullptr;
    for (SimTimer* t : timers_) {
      if (t->armed_ && t->deadline_utc_ns_ <= t_utc_ns &&
          (due == nullptr || t->deadline_utc_ns_ < due->deadline_utc_ns_))
        due = t;
    }
    if (due == nullptr) break;
    now_utc_ns_.store(std::max(now_utc_ns(), due->deadline_utc_ns_), std::memory_order_release);
    due->armed_ = false;
    Timer::Handler h = std::move(due->handler_);
    due->handler_ = nullptr;
    if (h) h();  // may re-arm `due` or destroy timers: nothing below uses `due`
  }
  now_utc_ns_.store(std::max(now_utc_ns(), t_utc_ns), std::memory_order_release);
}

}  // namespace mbemu::daemon
