#pragma once
// The daemon's two edges as interfaces: navigation inputs (drivers' transports and parsers, the
// built-in navigation source, log replay) and outputs (KMALL/.all UDP, the 7k server, recording).
// The daemon core (daemon.hpp) works only with these, so it is tested end to end with small test
// doubles and wired to the real pieces by make_daemon_parts (wiring.hpp).
// Thread safety: everything is called on the io thread.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "src/model/installation.hpp"
#include "src/model/nav.hpp"
#include "src/model/ping.hpp"
#include "src/model/svp.hpp"
#include "src/model/water_column.hpp"

namespace mbemu::daemon {

/// Where inputs deliver their samples (the daemon).
class NavSink {
 public:
  virtual ~NavSink() = default;
  virtual void position(const model::PositionSample& fix) = 0;
  virtual void attitude(const model::AttitudeSample& att) = 0;
  /// A heading alone (HDT): merged into the attitude stream by the daemon.
  virtual void heading(model::UtcNs t_utc_ns, double heading_deg) = 0;
  /// A clock message (ZDA) from the input named `input_name`; t_received_utc_ns is stamped on
  /// the clock the input was given (the daemon's sonar clock).
  virtual void clock(const model::ClockSample& clock, const std::string& input_name) = 0;
  /// A rising 1PPS edge on the input named `input_name`, stamped on the local clock (the sonar
  /// clock's base, without its offset) when the edge was seen.
  virtual void pps_edge(model::UtcNs t_local_utc_ns, const std::string& input_name) = 0;
  /// The input named `input_name` confirmed a jump of its source's time: the samples held from
  /// before it no longer order with the new ones (the navigation buffer starts again).
  virtual void time_jump(const std::string& /*input_name*/) {}
};

/// One named count ("bad_checksum": 3).
struct NamedCount {
  std::string_view name;
  std::uint64_t count = 0;
};

/// Every frame an input reads ends in exactly one of accepted, rejected or ignored.
struct InputCounters {
  std::uint64_t accepted = 0;                ///< frames decoded into samples
  std::uint64_t rejected = 0;                ///< frames dropped (sum of the reasons)
  std::vector<NamedCount> rejected_by_reason;  ///< nonzero reasons only (garbage_bytes: bytes,
                                               ///< listed but not in `rejected`)
  std::uint64_t ignored = 0;                 ///< intact frames without use: no_data, unsupported
  std::vector<NamedCount> ignored_by_reason;   ///< nonzero reasons only
  std::uint64_t time_jumps = 0;              ///< confirmed jumps of the source's time
  bool connected = true;                     ///< TCP: connected now; others: open
};

class NavInput {
 public:
  virtual ~NavInput() = default;
  [[nodiscard]] virtual const std::string& name() const noexcept = 0;
  [[nodiscard]] virtual InputCounters counters() const = 0;
  virtual void close() noexcept = 0;
};

struct OutputCounters {
  std::uint64_t sent = 0;       ///< datagrams (or records) out
  std::uint64_t dropped = 0;    ///< not sent: send errors, full client queues, injected loss
  std::uint64_t bytes = 0;
  std::uint32_t clients = 0;    ///< TCP server: clients connected
  std::string detail;           ///< e.g. the recording's current file
};

class Output {
 public:
  virtual ~Output() = default;
  [[nodiscard]] virtual const std::string& name() const noexcept = 0;
  virtual void installation(const model::Installation& installation) = 0;
  virtual void ping(const model::Ping& ping) = 0;
  virtual void position(const model::PositionSample& fix) = 0;
  virtual void attitude(std::span<const model::AttitudeSample> samples) = 0;
  virtual void svp(const model::SoundVelocityProfile& profile) = 0;
  /// A clock message the sonar clock used (KMALL #SCL, .all 'C'; 7k has none: ignored).
  virtual void clock(const model::ClockSample& /*clock*/) {}
  /// One receive fan's water column of the ping just handed to ping() (one call per fan, only
  /// while ControlState::water_column is on and the ping was not late): KMALL #MWC, .all 'k',
  /// 7k 7018 / 7042, and the recordings' water-column files. Outputs without water column ignore
  /// it (the default); the daemon counts every fan it hands over (DaemonCounters::water_column_out).
  virtual void water_column(const model::WaterColumn& /*wc*/) {}
  /// The recording control (ControlState::recording): a recording closes its file complete when
  /// switched off and records nothing until switched on, then starts a new file. Others ignore it.
  virtual void set_recording(bool /*on*/) {}
  /// Counts a datagram the daemon chose not to send (the datagram-loss fault).
  virtual void count_injected_loss() noexcept = 0;
  [[nodiscard]] virtual OutputCounters counters() const = 0;
  /// Flushes and completes (recordings) and closes sockets. No calls after it.
  virtual void close() noexcept = 0;
};

}  // namespace mbemu::daemon
