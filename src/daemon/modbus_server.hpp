#pragma once
// Modbus TCP control server (libmodbus) on the daemon's io_context: coils and holding registers
// set the run-time controls, input registers report status (map: control.hpp, docs/modbus.md).
// Framing is done here with Asio (MBAP header, then the announced length), so a slow or silent
// client never blocks the io thread; libmodbus answers each complete request (reads, writes,
// exceptions for unknown functions and unmapped addresses) from a register mapping refreshed
// from the daemon just before. Writes are checked first: a value out of range is refused with
// exception 3 (illegal data value) and counted, and nothing of that request is applied.
// A frame that is not Modbus TCP (protocol id not 0, impossible length) closes the connection.
// Thread safety: everything runs on the io thread.

#include <cstdint>
#include <functional>
#include <list>
#include <memory>

#include "src/daemon/asio.hpp"
#include "src/daemon/config.hpp"
#include "src/daemon/control.hpp"

namespace mbemu::daemon {

class ModbusServer {
 public:
  /// Callbacks into the daemon, all run on the io thread.
  struct Hooks {
    std::function<ControlState()> controls;              ///< the controls in force
    std::function<void(const ControlState&)> apply;      ///< after an accepted write
    std::function<StatusSnapshot()> status;              ///< before every reply
    std::function<void()> reset_counters;                ///< coil kCoilResetCounters written 1
  };
  struct Counters {
    std::uint64_t requests = 0;         ///< complete requests received
    std::uint64_t writes_applied = 0;
    std::uint64_t writes_refused = 0;   ///< out of range, unmapped or malformed writes
    std::uint64_t exceptions = 0;       ///< every exception reply (refused writes included)
    std::uint64_t bad_frames = 0;       ///< not Modbus TCP: connection closed
    std::uint64_t clients_accepted = 0;
    std::uint64_t clients_refused = 0;  ///< over max_clients
    std::uint64_t idle_timeouts = 0;
    std::uint64_t send_errors = 0;
  };

  /// Binds and listens (port 0 picks a free port: see port()). Throws model::ConfigError
  /// (key modbus.bind_address) when the address cannot be bound.
  ModbusServer(boost::asio::io_context& io, const ModbusConfig& config, Hooks hooks,
               const std::string& config_file = "");
  ~ModbusServer();
  ModbusServer(const ModbusServer&) = delete;
  ModbusServer& operator=(const ModbusServer&) = delete;

  [[nodiscard]] std::uint16_t port() const noexcept { return port_; }
  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::size_t clients() const noexcept;
  /// Stops accepting and closes every connection.
  void close() noexcept;
  /// Seconds without a complete request after which a client is dropped (default 60).
  void set_idle_timeout_s(double s) noexcept { idle_timeout_s_ = s; }

 private:
  class Session;
  void accept();
  /// Answers one complete request (MBAP header included); false to close the connection.
  bool handle(Session& session, const std::uint8_t* adu, std::size_t size);

  boost::asio::io_context& io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  Hooks hooks_;
  int max_clients_ = 4;
  double idle_timeout_s_ = 60.0;
  std::uint16_t port_ = 0;
  struct Lib;  // libmodbus context and mapping
  std::unique_ptr<Lib> lib_;
  std::list<std::shared_ptr<Session>> sessions_;
  Counters counters_;
};

}  // namespace mbemu::daemon
