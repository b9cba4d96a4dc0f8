#pragma once
// Navigation to the outputs at a bounded rate (what a processing unit sends: #SPO at its
// configured position rate, attitude in batches), however fast the inputs deliver. Pings never
// depend on this: they read the NavBuffer. Positions: a fix goes out at once when the previous
// one went out at least 1/position_rate_hz ago; otherwise it is held, a newer fix replaces it
// (newest wins, counted) and the held one goes out when its turn comes. Attitude: samples gather
// in a preallocated batch that goes out before each ping and otherwise at attitude_rate_hz
// (batches per second), whether or not the sonar pings or navigation is stale; a full batch
// drops its oldest sample (counted). Units: UTC ns on the sonar clock, Hz.
// Thread safety: the io thread only.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "src/daemon/clock.hpp"
#include "src/daemon/ports.hpp"
#include "src/daemon/status.hpp"

namespace mbemu::daemon {

class NavFanout {
 public:
  static constexpr std::size_t kAttitudeBatch = 1024;
  /// Rates > 0 (config: outputs.position_rate_hz, outputs.attitude_rate_hz).
  NavFanout(Clock& clock, std::unique_ptr<Timer> timer,
            const std::vector<std::unique_ptr<Output>>& outputs, DaemonCounters& counters,
            double position_rate_hz, double attitude_rate_hz);

  void position(const model::PositionSample& fix);
  void attitude(const model::AttitudeSample& att);
  /// The attitude gathered so far to every output (before a ping, at shutdown).
  void flush_attitude();
  /// Sends what is held and stops the timer (shutdown).
  void close();
  /// After a clock step: re-arms the timer on the new time.
  void rearm();

 private:
  void send_position(const model::PositionSample& fix, model::UtcNs now_utc_ns);
  void arm();
  void on_timer();

  Clock& clock_;
  std::unique_ptr<Timer> timer_;
  const std::vector<std::unique_ptr<Output>>& outputs_;
  DaemonCounters& counters_;
  std::int64_t position_period_ns_;
  std::int64_t attitude_period_ns_;
  model::PositionSample held_fix_;
  bool have_held_fix_ = false;
  bool sent_any_fix_ = false;
  model::UtcNs last_fix_out_utc_ns_ = 0;
  model::UtcNs last_attitude_out_utc_ns_ = 0;
  std::vector<model::AttitudeSample> batch_;  ///< ring of kAttitudeBatch (fixed size)
  std::size_t batch_head_ = 0;                 ///< oldest sample
  std::size_t batch_count_ = 0;
  bool armed_ = false;
  model::UtcNs armed_utc_ns_ = 0;
  bool closed_ = false;
};

}  // namespace mbemu::daemon
