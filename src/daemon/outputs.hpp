#pragma once
// The daemon's outputs over the protocols library: KMALL over UDP (unicast or multicast),
// .all over UDP, the 7k TCP server, and recording to rotating files in any of the three formats.
// Each encodes into buffers it keeps (steady state does not allocate) and never blocks: UDP sends
// are non-blocking and drop on a full socket, the 7k server queues per client and drops slow
// clients. Recording writes through stdio buffers, flushes once a second and completes the file
// (the codec's finish: closing records, catalogue) on rotation and on close.
// Thread safety: io thread only.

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
/// The 7k server: 7000/7004/7027 per ping, 1003 per position, 1016 per attitude batch, 1010
/// per profile, 7001/7030 at start; the latest of each answers 1050 requests.
/// Throws model::ConfigError (outputs.s7k_server.*) when it cannot listen.
[[nodiscard]] std::unique_ptr<Output> make_s7k_server_output(boost::asio::io_context& io,
                                                             const S7kServerConfig& config,
                                                             Clock& clock,
                                                             const std::string& config_file);
/// The 7k server's bound port (for tests with port 0); 0 when `output` is not a 7k server.
[[nodiscard]] std::uint16_t s7k_server_port(const Output& output) noexcept;

/// Recording of one format to `directory` with vendor file naming:
/// <line 4 digits>_<YYYYMMDD>_<hhmmss>_<ship><extension>, e.g. 0000_20240512_083001_MBEMU.kmall;
/// the line number counts up with each rotation. Throws model::ConfigError when the directory
/// cannot be made.
[[nodiscard]] std::unique_ptr<Output> make_recording_output(const protocols::Codec& codec,
                                                            const RecordingConfig& config,
                                                            const std::string& ship_name,
                                                            Clock& clock,
                                                            const std::string& config_file);
/// The vendor file name of a recording started at t_utc_ns.
[[nodiscard]] std::string recording_file_name(int line_number, model::UtcNs t_utc_ns,
                                              const std::string& ship_name,
                                              std::string_view extension);

}  // namespace mbemu::daemon
