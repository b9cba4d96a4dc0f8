#pragma once
// Status and counters of the daemon: the counters every part increments (one struct, owned by
// the Daemon, handed to the parts by reference), the measured ping rate, and the two status
// texts — the short status line (console, Modbus-equivalent figures) and the full status log
// line the 1 Hz status timer writes. Nothing here is on the per-ping path: the texts are
// formatted by the status timer only. Thread safety: the io thread only.

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "src/daemon/control.hpp"
#include "src/daemon/ports.hpp"
#include "src/model/time.hpp"

namespace mbemu::daemon {

class ClockDiscipline;
class ControlModel;
class KongsbergCommands;
class ModbusServer;

struct DaemonCounters {
  std::uint64_t deadlines = 0;       ///< scheduler firings while pinging
  std::uint64_t pings_submitted = 0;
  std::uint64_t pings_out = 0;       ///< pings handed to the outputs
  std::uint64_t missed = 0;          ///< deadlines skipped because the loop woke too late
  std::uint64_t overruns = 0;        ///< deadlines with every job still in flight
  std::uint64_t skipped_stale = 0;   ///< deadlines not pinged: navigation stale (on_stale stop)
  std::uint64_t flagged_stale = 0;   ///< pings sent with flagged navigation (on_stale flag)
  std::uint64_t nav_invalid = 0;     ///< pings the engine computed without usable navigation
  std::uint64_t nav_dropped_fault = 0;  ///< samples dropped by the nav_dropout fault
  std::uint64_t nav_out_of_order = 0;   ///< samples not newer than the newest held
  std::uint64_t nav_restarts = 0;       ///< navigation buffer cleared: an input's time jumped
  std::uint64_t positions = 0;
  std::uint64_t attitudes = 0;
  std::uint64_t headings = 0;
  std::uint64_t positions_coalesced = 0;  ///< fixes replaced by a newer one before going out
  std::uint64_t attitudes_coalesced = 0;  ///< attitude samples dropped from a full batch (oldest)
  std::uint64_t svp_loads = 0;
  std::uint64_t svp_rejected = 0;
  std::uint64_t injected_losses = 0;
  std::uint64_t reloads = 0;
  std::uint64_t zda_ignored = 0;     ///< clock messages not used (source system, other input)
  std::uint64_t water_column_out = 0;   ///< water-column fans handed to the outputs
  std::uint64_t water_column_late = 0;  ///< fans dropped: their ping was computed late (its
                                        ///< bathymetry still went out)
};

/// Pings per second between two status ticks.
class RateMeter {
 public:
  void reset(model::UtcNs now_utc_ns, std::uint64_t count) noexcept {
    last_utc_ns_ = now_utc_ns;
    last_count_ = count;
  }
  /// Updates the rate from the count at now; returns it (Hz).
  double update(model::UtcNs now_utc_ns, std::uint64_t count) noexcept;
  /// The clock was stepped by delta_ns: keeps the interval measured on the new time.
  void shift(std::int64_t delta_ns) noexcept { last_utc_ns_ += delta_ns; }
  [[nodiscard]] double rate_hz() const noexcept { return rate_hz_; }

 private:
  model::UtcNs last_utc_ns_ = 0;
  std::uint64_t last_count_ = 0;
  double rate_hz_ = 0.0;
};

[[nodiscard]] bool any_fault(const FaultConfig& f) noexcept;

/// Adds the inputs' rejections, the outputs' drops and clients and the Modbus refusals to s.
void add_io_totals(StatusSnapshot& s, std::span<const std::unique_ptr<NavInput>> inputs,
                   std::span<const std::unique_ptr<Output>> outputs, const ModbusServer* modbus);

/// What the status texts show.
struct StatusView {
  StatusSnapshot snapshot;
  const DaemonCounters* counters = nullptr;
  const ClockDiscipline* clock = nullptr;  ///< nullptr: clock.source system
  bool pps_configured = false;
  double clock_offset_s = 0.0;
  std::span<const std::unique_ptr<NavInput>> inputs;
  std::span<const std::unique_ptr<Output>> outputs;
  const ModbusServer* modbus = nullptr;
  const KongsbergCommands* kongsberg = nullptr;  ///< nullptr: no K-Controller text handler
  const ControlModel* control = nullptr;         ///< profiles pushed, by source
};

/// The short line: state, pings and rate, navigation age, depth, clock, errors, outputs, FAULT.
[[nodiscard]] std::string format_status_line(const StatusView& v);
/// The status log line: the short line, then every counter (navigation out of order and
/// fault-dropped included), the clock filter, each input, output, Modbus (refusals by reason),
/// the K-Controller text commands (by rejection reason) and the profiles pushed by source.
[[nodiscard]] std::string format_status_log(const StatusView& v);

}  // namespace mbemu::daemon
