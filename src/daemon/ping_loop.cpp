#include "src/daemon/ping_loop.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "src/daemon/log.hpp"

namespace mbemu::daemon {

PingLoop::PingLoop(Clock& clock, std::unique_ptr<Timer> timer, PingWorker& worker,
                   const sim::NavBuffer& nav, const ControlModel& controls,
                   DaemonCounters& counters, TimingStats& timing, Prepare prepare)
    : clock_(clock), timer_(std::move(timer)), worker_(worker), nav_(nav), controls_(controls),
      counters_(counters), timing_(timing), prepare_(std::move(prepare)) {}

void PingLoop::set_physics_interval_s(double s) noexcept {
  if (std::isfinite(s) && s > 0.0) physics_interval_s_ = s;
}

double PingLoop::interval_s() const noexcept {
  const ControlState& c = controls_.state();
  return choose_interval_s(IntervalPolicy{c.fixed_interval_s, c.max_rate_hz}, physics_interval_s_);
}

void PingLoop::start() {
  if (scheduler_.running()) return;
  constexpr model::UtcNs kMs = 1'000'000;
  const model::UtcNs first = (clock_.now_utc_ns() / kMs + 1) * kMs;
  scheduler_.start(first);
  timer_->wait_until(first, [this] { on_deadline(); });
}

void PingLoop::stop() noexcept {
  timer_->cancel();
  scheduler_.stop();
}

void PingLoop::realign() {
  if (!scheduler_.running()) return;
  scheduler_.realign(clock_.now_utc_ns(), interval_s());
  timer_->wait_until(scheduler_.deadline_utc_ns(), [this] { on_deadline(); });
}

void PingLoop::on_deadline() {
  const model::UtcNs now = clock_.now_utc_ns();
  const ScheduleTick tick = scheduler_.fire(now, interval_s());
  ++counters_.deadlines;
  counters_.missed += tick.missed;
  timing_.wake_jitter.add(tick.lateness_ns);
  timer_->wait_until(scheduler_.deadline_utc_ns(), [this] { on_deadline(); });

  const sim::NavCheck nav = nav_.check(tick.ping_utc_ns);
  const double age_s = nav.age_s;
  const bool stale = navigation_stale(nav);
  if (stale != nav_stale_ || counters_.deadlines == 1) {
    // Logged on transitions only (and at the first deadline), never per ping.
    if (stale)
      MBEMU_LOG(LogLevel::warning,
                "navigation stale (" << (age_s < 0.0 ? std::string("no samples yet")
                                                     : "age " + std::to_string(age_s) + " s")
                                     << "): "
                                     << (on_stale_ == OnStale::stop ? "pinging paused"
                                                                    : "pinging with flagged quality"));
    else if (counters_.deadlines > 1)
      MBEMU_LOG(LogLevel::info, "navigation back (age " << age_s << " s)");
  }
  nav_stale_ = stale;
  if (nav_stale_ && on_stale_ == OnStale::stop) {
    ++counters_.skipped_stale;
    return;
  }
  PingJob* job = worker_.acquire();
  if (job == nullptr) {
    ++counters_.overruns;
    return;
  }
  job->request.sequence = sequence_++;
  job->request.t_utc_ns = tick.ping_utc_ns;
  job->request.deadline_utc_ns = tick.ping_utc_ns;
  job->request.controls = controls_.state();
  job->request.nav_stale = nav_stale_;
  if (prepare_) prepare_(job->request);
  worker_.submit(job);
  ++counters_.pings_submitted;
}

}  // namespace mbemu::daemon
