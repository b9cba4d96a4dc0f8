#pragma once
// Input transports on a caller-owned Boost.Asio io_context (they start no threads): serial port,
// UDP receiver (unicast or multicast), TCP client with reconnect and back-off, and file replay
// with the log's timing. Each feeds the bytes it receives, stamped on arrival, into a NavDecoder
// (which cuts, parses, counts and calls the sample handlers). Also two small outputs used by
// `mbemu navgen`/`mbemu replay`: UDP sender and serial writer. And a 1PPS edge source on a serial
// line's DCD (DcdPpsSource), the one transport here with a thread of its own (the ioctl that waits
// for a modem-line change blocks); it hands each edge to the io_context's thread.
//
// Start-up errors (a device that cannot be opened, a port already bound, a bad address) throw
// model::ConfigError naming the device/address and the option; run-time I/O errors are counted
// and retried. All objects must be used from the io_context's thread only; stop() or destruction
// cancels outstanding operations (destroy a transport before its io_context).

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "drivers/nav_decoder.hpp"
#include "drivers/nav_log.hpp"

namespace boost::asio {
class io_context;
}  // namespace boost::asio

namespace mbemu::drivers {

/// The clocks read when bytes arrive; injectable so tests and simulated-time runs control it.
using StampClock = std::function<ArrivalStamp()>;
/// std::chrono::system_clock and steady_clock, read together.
[[nodiscard]] ArrivalStamp system_stamp() noexcept;

/// Per-transport counters (monotonic).
struct TransportCounters {
  std::uint64_t bytes = 0;
  std::uint64_t reads = 0;        ///< reads or datagrams
  std::uint64_t errors = 0;       ///< I/O errors (each followed by a retry)
  std::uint64_t connects = 0;     ///< TCP connections made / serial opens
  std::uint64_t disconnects = 0;  ///< TCP connections lost
};

enum class Parity : std::uint8_t { none, odd, even };
enum class StopBits : std::uint8_t { one, two };

struct SerialOptions {
  std::string device;            ///< e.g. /dev/ttyUSB0, or a pty made by socat
  unsigned baud = 9600;          ///< a standard rate: 4800 .. 921600
  Parity parity = Parity::none;
  StopBits stop_bits = StopBits::one;
  unsigned char_size = 8;        ///< 7 or 8
  double reopen_delay_s = 1.0;   ///< after a read error the port is closed and reopened
};

class SerialInput {
 public:
  SerialInput(boost::asio::io_context& io, SerialOptions options, NavDecoder& decoder,
              StampClock clock = system_stamp);
  ~SerialInput();
  SerialInput(const SerialInput&) = delete;
  SerialInput& operator=(const SerialInput&) = delete;
  /// Opens and configures the port and starts reading; throws ConfigError when it cannot.
  void start();
  void stop();
  [[nodiscard]] const TransportCounters& counters() const noexcept;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

struct UdpInputOptions {
  std::string bind_address = "127.0.0.1";  ///< local address (IPv4); like every listener, loopback by default
  std::uint16_t port = 0;                ///< 0 = any free port (see local_port())
  std::string multicast_group;           ///< joined when not empty (e.g. 239.1.1.1)
  std::string multicast_interface;       ///< local interface address for the join; empty = any
};

class UdpInput {
 public:
  UdpInput(boost::asio::io_context& io, UdpInputOptions options, NavDecoder& decoder,
           StampClock clock = system_stamp);
  ~UdpInput();
  UdpInput(const UdpInput&) = delete;
  UdpInput& operator=(const UdpInput&) = delete;
  /// Binds (and joins the group); throws ConfigError when it cannot.
  void start();
  void stop();
  [[nodiscard]] std::uint16_t local_port() const;
  [[nodiscard]] const TransportCounters& counters() const noexcept;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

struct TcpClientOptions {
  std::string host = "127.0.0.1";  ///< address or name
  std::uint16_t port = 0;
  double connect_timeout_s = 5.0;
  double backoff_initial_s = 0.25;  ///< first retry delay; doubles per failure ...
  double backoff_max_s = 10.0;      ///< ... up to this; a successful connection resets it
};

class TcpClientInput {
 public:
  TcpClientInput(boost::asio::io_context& io, TcpClientOptions options, NavDecoder& decoder,
                 StampClock clock = system_stamp);
  ~TcpClientInput();
  TcpClientInput(const TcpClientInput&) = delete;
  TcpClientInput& operator=(const TcpClientInput&) = delete;
  /// Starts connecting (failures are retried with back-off, never thrown).
  void start();
  void stop();
  [[nodiscard]] bool connected() const noexcept;
  /// The delay before the next reconnection attempt (s), for status and tests.
  [[nodiscard]] double current_backoff_s() const noexcept;
  [[nodiscard]] const TransportCounters& counters() const noexcept;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

/// Replays a NavLog into a decoder with the log's timing (NavReplay), as if it arrived live.
/// Arrival stamps are the log's times (moved by ReplayOptions::start_utc_ns) when
/// `stamp_with_log_time` (the default: samples keep the
/// times the log states) or the clock's otherwise. Timers run on absolute deadlines.
class FileReplayInput {
 public:
  FileReplayInput(boost::asio::io_context& io, const NavLog& log, ReplayOptions options,
                  NavDecoder& decoder, bool stamp_with_log_time = true,
                  StampClock clock = system_stamp);
  ~FileReplayInput();
  FileReplayInput(const FileReplayInput&) = delete;
  FileReplayInput& operator=(const FileReplayInput&) = delete;
  /// Starts replaying; `on_done` (optional) is called after the last frame.
  void start(std::function<void()> on_done = {});
  void stop();
  [[nodiscard]] std::uint64_t frames_sent() const noexcept;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

/// A source of 1PPS edges, injectable so tests drive the clock discipline without hardware.
/// Each rising edge (the start of a UTC second at the reference) is reported with a time stamp
/// read as soon as the edge was seen, on the clock the source was given.
/// Thread safety: start() and stop() on the io thread; the handlers run on the io thread.
class PpsEdgeSource {
 public:
  struct Handlers {
    std::function<void(std::int64_t t_ns)> edge;  ///< one rising edge, stamped
    std::function<void(const std::string&)> note;  ///< a one-off change of state, for the log
  };
  virtual ~PpsEdgeSource() = default;
  /// Starts watching. False, with the reason in `why`, when the line cannot be watched (then no
  /// handler is ever called).
  virtual bool start(Handlers handlers, std::string& why) = 0;
  /// Stops watching; no handler runs after it returns. Idempotent.
  virtual void stop() noexcept = 0;
};

/// Rising edges of DCD (carrier detect, where GNSS receivers put 1PPS) on a serial device
/// (Linux). The device is opened a second time, for the modem-line ioctls only. A thread waits
/// in ioctl(TIOCMIWAIT, TIOCM_CD) and, on each change, stamps it (`stamp` is called on that
/// thread and must be thread safe) and reads TIOCMGET: DCD now asserted and before not is a
/// rising edge. Where the driver has no TIOCMIWAIT, the thread polls TIOCMGET every 1 ms
/// instead (edges stamped to about 1 ms; reported once through Handlers::note). Where TIOCMGET
/// itself fails (a pty: ENOTTY) start() returns false. stop() interrupts the wait with a signal
/// to the thread (a real-time signal whose handler does nothing) and joins it.
class DcdPpsSource final : public PpsEdgeSource {
 public:
  DcdPpsSource(boost::asio::io_context& io, std::string device, std::function<std::int64_t()> stamp);
  ~DcdPpsSource() override;
  DcdPpsSource(const DcdPpsSource&) = delete;
  DcdPpsSource& operator=(const DcdPpsSource&) = delete;
  bool start(Handlers handlers, std::string& why) override;
  void stop() noexcept override;
  /// The thread did not leave within 2 s of stop() and was left behind (holding only its own
  /// state, posting nothing more). For tests; not expected on Linux.
  [[nodiscard]] bool detached() const noexcept;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

/// Sends datagrams to one UDP destination (synchronous; for tools).
class UdpOutput {
 public:
  /// Throws ConfigError for a bad address.
  UdpOutput(boost::asio::io_context& io, const std::string& host, std::uint16_t port);
  ~UdpOutput();
  UdpOutput(const UdpOutput&) = delete;
  UdpOutput& operator=(const UdpOutput&) = delete;
  /// Sends one datagram; false (and counted) on error.
  bool send(std::span<const std::uint8_t> bytes) noexcept;
  [[nodiscard]] const TransportCounters& counters() const noexcept;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

/// Writes bytes to a serial port (synchronous; for tools).
class SerialOutput {
 public:
  /// Opens and configures the port; throws ConfigError when it cannot.
  SerialOutput(boost::asio::io_context& io, const SerialOptions& options);
  ~SerialOutput();
  SerialOutput(const SerialOutput&) = delete;
  SerialOutput& operator=(const SerialOutput&) = delete;
  bool send(std::span<const std::uint8_t> bytes) noexcept;
  [[nodiscard]] const TransportCounters& counters() const noexcept;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace mbemu::drivers
