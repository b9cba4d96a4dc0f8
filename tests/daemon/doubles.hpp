#pragma once
// Test doubles of the daemon's edges (tests only): an engine that reports the navigation it is
// given as a one-beam ping over a flat 50 m seabed, and an output that keeps what it receives.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "src/daemon/daemon.hpp"
#include "src/daemon/log.hpp"
#include "src/sim/nav_buffer.hpp"

namespace mbemu::test {

class FlatEngine final : public daemon::PingEngine {
 public:
  explicit FlatEngine(std::shared_ptr<sim::NavBuffer> nav, double interval_s = 0.05)
      : nav_(std::move(nav)), interval_s_(interval_s) {}
  void compute(daemon::PingJob& job) noexcept override {
    model::Ping& p = job.ping;
    p.clear();
    p.t_utc_ns = job.request.t_utc_ns;
    p.ping_counter = static_cast<std::uint32_t>(job.request.sequence);
    const sim::NavPosition pos = nav_->position_at(p.t_utc_ns);
    const sim::NavAttitude att = nav_->attitude_at(p.t_utc_ns);
    job.nav_valid = pos.usable() && att.usable();
    p.lat_deg = pos.lat_deg;
    p.lon_deg = pos.lon_deg;
    p.heading_deg = static_cast<float>(att.heading_deg);
    p.roll_deg = static_cast<float>(att.roll_deg + job.request.controls.faults.roll_bias_deg);
    p.sound_speed_at_tx_m_s = job.request.svp && !job.request.svp->points.empty()
                                  ? static_cast<float>(job.request.svp->points.front().speed_m_s)
                                  : 0.0F;
    model::Sounding s;
    s.z_m = 50.0F;
    s.invalid_reason = job.nav_valid ? model::InvalidReason::none : model::InvalidReason::nav_invalid;
    p.soundings.push_back(s);
    job.next_interval_s = interval_s_;
    // Water column when the controls ask for it: one beam, its bottom at 50 m.
    job.water_column.clear();
    job.has_water_column = job.request.controls.water_column;
    if (job.has_water_column) {
      model::WaterColumn& wc = job.water_column;
      wc.ping_counter = p.ping_counter;
      wc.t_utc_ns = p.t_utc_ns;
      wc.sample_rate_hz = 10'000.0F;
      model::WaterColumnBeam b;
      b.num_samples = 700;
      b.detected_range_samples = 667;
      wc.beams.push_back(b);
      wc.amplitude_cdb.assign(b.num_samples, -3000);
    }
  }
  [[nodiscard]] double initial_interval_s() const noexcept override { return interval_s_; }

 private:
  std::shared_ptr<sim::NavBuffer> nav_;
  double interval_s_;
};

/// What a CaptureOutput saw; shared so a test keeps it after the daemon owns the output.
struct Captured {
  std::vector<model::Ping> pings;
  std::vector<model::PositionSample> positions;
  std::size_t attitudes = 0;
  std::vector<model::SoundVelocityProfile> svps;
  int installations = 0;
  bool closed = false;
  std::uint64_t losses = 0;
  std::vector<model::WaterColumn> water_columns;
};

class CaptureOutput final : public daemon::Output {
 public:
  CaptureOutput(std::string name, std::shared_ptr<Captured> c) : name_(std::move(name)), c_(std::move(c)) {}
  [[nodiscard]] const std::string& name() const noexcept override { return name_; }
  void installation(const model::Installation&) override { ++c_->installations; }
  void ping(const model::Ping& p) override { c_->pings.push_back(p); }
  void position(const model::PositionSample& f) override { c_->positions.push_back(f); }
  void attitude(std::span<const model::AttitudeSample> s) override { c_->attitudes += s.size(); }
  void svp(const model::SoundVelocityProfile& s) override { c_->svps.push_back(s); }
  void water_column(const model::WaterColumn& w) override { c_->water_columns.push_back(w); }
  void count_injected_loss() noexcept override { ++c_->losses; }
  [[nodiscard]] daemon::OutputCounters counters() const override {
    daemon::OutputCounters oc;
    oc.sent = c_->pings.size();
    oc.dropped = c_->losses;
    return oc;
  }
  void close() noexcept override { c_->closed = true; }

 private:
  std::string name_;
  std::shared_ptr<Captured> c_;
};

/// Log lines at info level and above, captured for the test's lifetime.
struct LogCapture {
  std::vector<std::string> lines;
  LogCapture() {
    daemon::set_log_level(daemon::LogLevel::info);
    daemon::set_log_sink([this](daemon::LogLevel, std::string_view l) { lines.emplace_back(l); });
  }
  ~LogCapture() {
    daemon::set_log_sink({});
    daemon::set_log_level(daemon::LogLevel::warning);
  }
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;
  /// Lines that contain `what`.
  [[nodiscard]] std::size_t count(const std::string& what) const {
    return static_cast<std::size_t>(std::count_if(lines.begin(), lines.end(), [&](const auto& l) {
      return l.find(what) != std::string::npos;
    }));
  }
  /// The newest line that contains `what` ("" when none).
  [[nodiscard]] std::string last_with(const std::string& what) const {
    for (auto it = lines.rbegin(); it != lines.rend(); ++it)
      if (it->find(what) != std::string::npos) return *it;
    return {};
  }
};

/// Applies `c` as a direct control call would: the fields that differ from the state in force.
inline void set_controls(daemon::Daemon& d, const daemon::ControlState& c,
                         daemon::ControlSource source = daemon::ControlSource::api) {
  d.control().apply(daemon::control_diff(d.controls(), c), source);
}

/// Polls the io_context until the daemon has no job in flight (bounded: 10 s of real time).
inline void settle(boost::asio::io_context& io, const daemon::Daemon& d) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (;;) {
    io.poll();
    io.restart();
    if (d.idle() || std::chrono::steady_clock::now() > give_up) return;
    std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
}

/// A navigation fix at 60 N 5 E and a level attitude, both stamped t_utc_ns, into the daemon
/// (the steady navigation of the daemon-level tests).
inline void feed_fix(daemon::Daemon& d, model::UtcNs t_utc_ns) {
  model::PositionSample f;
  f.t_utc_ns = t_utc_ns;
  f.lat_deg = 60.0;
  f.lon_deg = 5.0;
  d.position(f);
  model::AttitudeSample a;
  a.t_utc_ns = t_utc_ns;
  d.attitude(a);
}

/// A FlatEngine whose computation waits until the test opens the gate (bounded: 10 s).
class GateEngine final : public daemon::PingEngine {
 public:
  explicit GateEngine(std::shared_ptr<sim::NavBuffer> nav) : flat_(std::move(nav)) {}
  void compute(daemon::PingJob& job) noexcept override {
    started.store(true);
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!open.load() && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    flat_.compute(job);
  }
  [[nodiscard]] double initial_interval_s() const noexcept override { return 0.05; }
  std::atomic<bool> open{true};
  std::atomic<bool> started{false};

 private:
  FlatEngine flat_;
};

}  // namespace mbemu::test
