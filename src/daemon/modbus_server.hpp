#pragma once
// Modbus TCP control server (libmodbus) on the daemon's io_context: coils and holding registers
// set the run-time controls, input registers report status (map: control.hpp, docs/modbus.md).
// Framing is done here with Asio (MBAP header, then the announced length), so a slow or silent
// client never blocks the io thread; libmodbus answers each complete request (reads, writes,
// nothing else) from a register mapping refreshed from the daemon just before. Every request is
// checked against the map first (control.hpp check_request): an unknown function, a count beyond
// the function's limit, an address outside the map, a value out of range or a truncated PDU is
// answered here with exception 1, 2 or 3 (modbus_reply_exception only frames and sends; it never
// sleeps nor flushes the socket, as modbus_reply's own exception paths do) and counted by reason;
// nothing of a refused request is applied (FC 23 is refused whole when either half is illegal).
// libmodbus's modbus_reply sees only requests it answers without an exception.
// An accept error (EMFILE, ENFILE, ENOBUFS) backs off on a timer, 100 ms doubling to 1 s, counted
// and logged once per run of errors, instead of re-accepting at once.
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
    std::uint64_t writes_refused = 0;   ///< refused writes (FC 5, 6, 15, 16, 23), any reason
    std::uint64_t reads_refused = 0;    ///< refused reads (FC 1, 2, 3, 4) and other functions
    std::uint64_t exceptions = 0;       ///< every exception reply (the sum of the refused_*)
    // Refusals by reason (control.hpp RequestCheck), reads and writes together.
    std::uint64_t refused_function = 0;   ///< unknown function (exception 1)
    std::uint64_t refused_address = 0;    ///< outside the map (exception 2)
    std::uint64_t refused_quantity = 0;   ///< count beyond the function's limit (exception 3)
    std::uint64_t refused_value = 0;      ///< value out of range (exception 3)
    std::uint64_t refused_malformed = 0;  ///< truncated or inconsistent PDU (exception 3)
    std::uint64_t bad_frames = 0;       ///< not Modbus TCP: connection closed
    std::uint64_t clients_accepted = 0;
    std::uint64_t clients_refused = 0;  ///< over max_clients
    std::uint64_t idle_timeouts = 0;
    std::uint64_t send_errors = 0;
    std::uint64_t accept_errors = 0;    ///< failed accepts (each followed by a back-off)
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
  /// Back-off after a failed accept: first_s, doubling up to max_s (defaults 0.1 s and 1 s).
  void set_accept_backoff_s(double first_s, double max_s) noexcept {
    accept_backoff_first_s_ = first_s;
    accept_backoff_max_s_ = max_s;
  }

 private:
  class Session;
  void accept();
  /// Counts a failed accept and accepts again after the back-off.
  void retry_accept_later(const boost::system::error_code& ec);
  /// Counts a refused request by reason and answers it with its exception; the bytes sent or -1.
  int refuse(const std::uint8_t* adu, RequestCheck check);
  /// Answers one complete request (MBAP header included); false to close the connection.
  bool handle(Session& session, const std::uint8_t* adu, std::size_t size);

  boost::asio::io_context& io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer accept_timer_;
  double accept_backoff_first_s_ = 0.1;
  double accept_backoff_max_s_ = 1.0;
  double accept_backoff_s_ = 0.0;  ///< the current run of accept errors' delay; 0 = none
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
