#pragma once
// The daemon's outputs over the protocols library: KMALL over UDP (unicast or multicast),
// .all over UDP, the 7k TCP server, and recording to rotating files in any of the three formats.
// Each encodes into buffers it keeps (steady state does not allocate) and never blocks: UDP sends
// are non-blocking and drop on a full socket, the 7k server queues per client and drops slow
// clients. Recording hands each record to a RecordingWriter (recording_writer.hpp): a bounded ring
// (full: dropped and counted) drained by a writer thread that writes, flushes once a second,
// rotates at ping boundaries and completes the file (closing records, catalogue) on rotation and
// on close.
// Thread safety: io thread only.

#include <limits>
#include <memory>
#include <string>

#include "src/daemon/asio.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/config.hpp"
#include "src/daemon/ports.hpp"
#include "protocols/codec.hpp"

namespace mbemu::daemon {

/// KMALL over UDP: #MRZ per ping, #SPO per position, #SKM per attitude batch, #SVP per profile;
/// #IIP at start and on every installation() call (start, K-Controller 454), each followed by
/// #IOP once a ping has given the runtime settings; both again with the first ping, whenever a
/// runtime setting changes (swath limits, depth range, depth mode, frequency) and every
/// config.installation_interval_s (0 = never) on `clock`.
/// Throws model::ConfigError (outputs.kmall_udp.*) for a bad address.
[[nodiscard]] std::unique_ptr<Output> make_kmall_udp_output(boost::asio::io_context& io,
                                                            const UdpOutputConfig& config,
                                                            Clock& clock,
                                                            const std::string& config_file);
/// .all over UDP through the .all record encoder (installation, runtime, X/N/Y ..., P, A, U).
[[nodiscard]] std::unique_ptr<Output> make_all_udp_output(boost::asio::io_context& io,
                                                          const UdpOutputConfig& config,
                                                          const model::Installation& installation,
                                                          const std::string& config_file);
/// What the 7k server says about the sonar beyond its installation (from the preset and the
/// simulation's water).
struct S7kSonarFacts {
  double frequency_hz = 300'000.0;  ///< 7030 frequency: the preset's centre frequency (Hz)
  /// 7610 temperature where the current profile has none at the transducer (deg C; NaN: none)
  double water_temperature_c = std::numeric_limits<double>::quiet_NaN();
};
/// The 7k server: 7000/7004/7027, 7610 and 1008 (1006 when `config.altitude`) per ping, 1003/1015
/// per position, 1016 (1012/1013) per attitude batch, 1009 and 1010 per profile, 7001/7030 at
/// start; the latest of each answers 1050 requests. Replies and records carry the sonar's 7k
/// device id and `clock`'s time (the sonar clock).
/// Throws model::ConfigError (outputs.s7k_server.*) when it cannot listen.
[[nodiscard]] std::unique_ptr<Output> make_s7k_server_output(boost::asio::io_context& io,
                                                             const S7kServerConfig& config,
                                                             const S7kSonarFacts& sonar,
                                                             Clock& clock,
                                                             const std::string& config_file);
/// The 7k server's bound port (for tests with port 0); 0 when `output` is not a 7k server.
[[nodiscard]] std::uint16_t s7k_server_port(const Output& output) noexcept;

class RecordingWriter;

/// Recording of one format to `directory` with vendor file naming:
/// <line 4 digits>_<YYYYMMDD>_<hhmmss>_<ship><extension>, e.g. 0000_20240512_083001_MBEMU.kmall;
/// the line number counts up with each rotation. `queue_records`: the writer's ring (records;
/// 0 = RecordingWriter::kDefaultQueueRecords). counters().dropped counts ring-full drops, write
/// errors and injected loss. `water_temperature_c`: the .s7k 7610's temperature where the
/// profile has none (as the 7k server's, S7kSonarFacts; NaN = unknown). set_recording(false)
/// completes and closes the file, set_recording(true) starts the next one. Throws
/// model::ConfigError when the directory cannot be made.
[[nodiscard]] std::unique_ptr<Output> make_recording_output(
    const protocols::Codec& codec, const RecordingConfig& config, const std::string& ship_name,
    Clock& clock, const std::string& config_file, std::size_t queue_records = 0,
    double water_temperature_c = std::numeric_limits<double>::quiet_NaN());
/// The recording's writer (for tests: pause, sync); nullptr when `output` is not a recording.
[[nodiscard]] RecordingWriter* recording_writer(Output& output) noexcept;
/// The vendor file name of a recording started at t_utc_ns.
[[nodiscard]] std::string recording_file_name(int line_number, model::UtcNs t_utc_ns,
                                              const std::string& ship_name,
                                              std::string_view extension);

}  // namespace mbemu::daemon
