#pragma once
// The daemon's navigation inputs over the drivers library: serial port, UDP (unicast or
// multicast), TCP client, file replay (with the log's timing, moved to start now and optionally
// to another place) and the built-in navigation source (survey lines with vessel motion, sampled
// on absolute deadlines of the daemon clock). Byte inputs go through a drivers::NavDecoder, so
// every frame is counted by status; the rejected ones are dropped and reported by reason
// (parser statuses plus the lexer's garbage, oversize and broken binary frames).
// Thread safety: io thread only.

#include <memory>

#include "src/daemon/asio.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/config.hpp"
#include "src/daemon/ports.hpp"

namespace mbemu::daemon {

/// Makes and starts one input delivering into `sink`. Throws model::ConfigError naming the
/// input's key (navigation.inputs[i]) when the device, port or file cannot be opened.
[[nodiscard]] std::unique_ptr<NavInput> make_input(boost::asio::io_context& io, Clock& clock,
                                                   const InputConfig& config, NavSink& sink,
                                                   const std::string& config_file,
                                                   std::size_t index);

/// The local UDP port a UDP input is bound to; 0 for other inputs.
[[nodiscard]] std::uint16_t udp_input_port(const NavInput& input) noexcept;

}  // namespace mbemu::daemon
