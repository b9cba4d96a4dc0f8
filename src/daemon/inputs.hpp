#pragma once
// The daemon's navigation inputs over the drivers library: serial port, UDP (unicast or
// multicast), TCP client, file replay (with the log's timing, moved to start now and optionally
// to another place) and the built-in navigation source (survey lines with vessel motion, sampled
// on absolute deadlines of the daemon clock). Byte inputs go through a drivers::NavDecoder, so
// every frame is counted by status; the rejected ones are dropped and reported by reason
// (parser statuses plus the lexer's garbage, oversize and broken binary frames). A serial input
// with `pps: dcd` also watches its DCD line for 1PPS edges (drivers::DcdPpsSource through a
// PpsWatch), stamped on the local clock; where the line cannot be watched (a pty) it says so once
// in the log and the clock runs on ZDA alone.
// Thread safety: io thread only.

#include <memory>
#include <string>

#include "drivers/transports.hpp"
#include "src/daemon/asio.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/config.hpp"
#include "src/daemon/ports.hpp"

namespace mbemu::daemon {

/// Hands the edges of a 1PPS source to `sink` as edges of the input `input_name`. When the
/// source cannot start it logs why, once, and stays inert (the sonar clock runs on ZDA alone).
/// The edge source is injectable: tests give a fake one, inputs a drivers::DcdPpsSource.
class PpsWatch {
 public:
  PpsWatch(std::unique_ptr<drivers::PpsEdgeSource> source, NavSink& sink, std::string input_name);
  ~PpsWatch() { close(); }
  PpsWatch(const PpsWatch&) = delete;
  PpsWatch& operator=(const PpsWatch&) = delete;
  /// Starts the source; false (logged) when it is unavailable.
  bool start();
  void close() noexcept;
  [[nodiscard]] bool available() const noexcept { return available_; }

 private:
  std::unique_ptr<drivers::PpsEdgeSource> source_;
  NavSink& sink_;
  std::string input_name_;
  bool available_ = false;
};

/// Makes and starts one input delivering into `sink`. Arrival stamps are on `clock` (the sonar
/// clock), 1PPS edges on its base (the local clock). Throws model::ConfigError naming the
/// input's key (navigation.inputs[i]) when the device, port or file cannot be opened.
[[nodiscard]] std::unique_ptr<NavInput> make_input(boost::asio::io_context& io, SonarClock& clock,
                                                   const InputConfig& config, NavSink& sink,
                                                   const std::string& config_file,
                                                   std::size_t index);

/// The local UDP port a UDP input is bound to; 0 for other inputs.
[[nodiscard]] std::uint16_t udp_input_port(const NavInput& input) noexcept;

}  // namespace mbemu::daemon
