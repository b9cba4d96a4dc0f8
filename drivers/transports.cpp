#include "drivers/transports.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>
#include <utility>

// GCC 12 at -O3 reports -Wnull-dereference false positives in code inlined from Asio's
// scheduler; the pragma stays for this file (GCC checks at the inlined location).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/multicast.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>

#include "src/model/config_error.hpp"

namespace mbemu::drivers {
namespace {

namespace asio = boost::asio;
using boost::system::error_code;

constexpr std::size_t kReadBufferBytes = 4096;
constexpr std::size_t kDatagramBytes = 65536;

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(std::max(0.0, s) * 1e9));
}

std::span<const std::uint8_t> bytes_of(const std::uint8_t* p, std::size_t n) { return {p, n}; }

asio::ip::address parse_address(const std::string& text, const std::string& what) {
  error_code ec;
  const auto a = asio::ip::make_address(text, ec);
  if (ec) throw model::ConfigError(text, 0, what, "not an IP address: " + ec.message());
  return a;
}

/// Opens and configures a serial port (shared by input and output).
void open_serial(asio::serial_port& port, const SerialOptions& o) {
  error_code ec;
  port.open(o.device, ec);
  if (ec) throw model::ConfigError(o.device, 0, "device", "cannot open serial port: " + ec.message());
  using sp = asio::serial_port_base;
  const auto parity = o.parity == Parity::odd    ? sp::parity::odd
                      : o.parity == Parity::even ? sp::parity::even
                                                 : sp::parity::none;
  const auto stop = o.stop_bits == StopBits::two ? sp::stop_bits::two : sp::stop_bits::one;
  if (o.char_size != 7 && o.char_size != 8)
    throw model::ConfigError(o.device, 0, "char_size", "must be 7 or 8");
  port.set_option(sp::baud_rate(o.baud), ec);
  if (ec) throw model::ConfigError(o.device, 0, "baud", "cannot set " + std::to_string(o.baud) + ": " + ec.message());
  port.set_option(sp::parity(parity), ec);
  if (!ec) port.set_option(sp::stop_bits(stop), ec);
  if (!ec) port.set_option(sp::character_size(o.char_size), ec);
  if (!ec) port.set_option(sp::flow_control(sp::flow_control::none), ec);
  if (ec) throw model::ConfigError(o.device, 0, "parity/stop_bits", "cannot configure: " + ec.message());
}

}  // namespace

ArrivalStamp system_stamp() noexcept {
  const auto utc = std::chrono::system_clock::now().time_since_epoch();
  const auto steady = std::chrono::steady_clock::now().time_since_epoch();
  return ArrivalStamp{std::chrono::duration_cast<std::chrono::nanoseconds>(utc).count(),
                      std::chrono::duration_cast<std::chrono::nanoseconds>(steady).count()};
}

// ---------------------------------------------------------------------------------------------
// Serial input: read_some loop; on error close, count, reopen after a delay.

struct SerialInput::Impl : std::enable_shared_from_this<SerialInput::Impl> {
  Impl(asio::io_context& io, SerialOptions o, NavDecoder& d, StampClock c)
      : port(io), timer(io), options(std::move(o)), decoder(d), clock(std::move(c)) {}
  asio::serial_port port;
  asio::steady_timer timer;
  SerialOptions options;
  NavDecoder& decoder;
  StampClock clock;
  TransportCounters counters;
  std::array<std::uint8_t, kReadBufferBytes> buf{};
  bool running = false;

  void read() {
    port.async_read_some(asio::buffer(buf), [self = shared_from_this()](error_code ec, std::size_t n) {
      if (!self->running) return;
      if (ec) {
        ++self->counters.errors;
        error_code ignore;
        self->port.close(ignore);
        self->decoder.reset_stream();
        self->reopen_later();
        return;
      }
      ++self->counters.reads;
      self->counters.bytes += n;
      self->decoder.feed(bytes_of(self->buf.data(), n), self->clock());
      self->read();
    });
  }
  void reopen_later() {
    timer.expires_after(seconds(options.reopen_delay_s));
    timer.async_wait([self = shared_from_this()](error_code ec) {
      if (ec || !self->running) return;
      try {
        open_serial(self->port, self->options);
        ++self->counters.connects;
        self->read();
      } catch (const model::ConfigError&) {
        ++self->counters.errors;
        error_code ignore;
        self->port.close(ignore);
        self->reopen_later();
      }
    });
  }
  void stop() {
    running = false;
    error_code ignore;
    timer.cancel();
    port.close(ignore);
  }
};

SerialInput::SerialInput(asio::io_context& io, SerialOptions options, NavDecoder& decoder,
                         StampClock clock)
    : impl_(std::make_shared<Impl>(io, std::move(options), decoder, std::move(clock))) {}
SerialInput::~SerialInput() { impl_->stop(); }
void SerialInput::start() {
  open_serial(impl_->port, impl_->options);
  ++impl_->counters.connects;
  impl_->running = true;
  impl_->read();
}
void SerialInput::stop() { impl_->stop(); }
const TransportCounters& SerialInput::counters() const noexcept { return impl_->counters; }

// ---------------------------------------------------------------------------------------------
// UDP input: one datagram = one feed_datagram (a sentence without CR LF still ends).

struct UdpInput::Impl : std::enable_shared_from_this<UdpInput::Impl> {
  Impl(asio::io_context& io, UdpInputOptions o, NavDecoder& d, StampClock c)
      : socket(io), options(std::move(o)), decoder(d), clock(std::move(c)), buf(kDatagramBytes) {}
  asio::ip::udp::socket socket;
  UdpInputOptions options;
  NavDecoder& decoder;
  StampClock clock;
  TransportCounters counters;
  std::vector<std::uint8_t> buf;
  asio::ip::udp::endpoint sender;
  bool running = false;

  void receive() {
    socket.async_receive_from(asio::buffer(buf), sender,
                              [self = shared_from_this()](error_code ec, std::size_t n) {
      if (!self->running) return;
      if (ec) {
        ++self->counters.errors;
      } else {
        ++self->counters.reads;
        self->counters.bytes += n;
        self->decoder.feed_datagram(bytes_of(self->buf.data(), n), self->clock());
      }
      self->receive();
    });
  }
  void stop() {
    running = false;
    error_code ignore;
    socket.close(ignore);
  }
};

UdpInput::UdpInput(asio::io_context& io, UdpInputOptions options, NavDecoder& decoder,
                   StampClock clock)
    : impl_(std::make_shared<Impl>(io, std::move(options), decoder, std::move(clock))) {}
UdpInput::~UdpInput() { impl_->stop(); }

void UdpInput::start() {
  Impl& m = *impl_;
  const auto bind_addr = parse_address(m.options.bind_address, "bind_address");
  const std::string where = m.options.bind_address + ":" + std::to_string(m.options.port);
  error_code ec;
  m.socket.open(bind_addr.is_v6() ? asio::ip::udp::v6() : asio::ip::udp::v4(), ec);
  if (!ec) m.socket.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) m.socket.bind(asio::ip::udp::endpoint(bind_addr, m.options.port), ec);
  if (ec) throw model::ConfigError(where, 0, "port", "cannot bind UDP socket: " + ec.message());
  if (!m.options.multicast_group.empty()) {
    const auto group = parse_address(m.options.multicast_group, "multicast_group");
    if (!group.is_v4() || !group.is_multicast())
      throw model::ConfigError(m.options.multicast_group, 0, "multicast_group",
                               "not an IPv4 multicast address");
    if (m.options.multicast_interface.empty()) {
      m.socket.set_option(asio::ip::multicast::join_group(group.to_v4()), ec);
    } else {
      const auto itf = parse_address(m.options.multicast_interface, "multicast_interface");
      m.socket.set_option(asio::ip::multicast::join_group(group.to_v4(), itf.to_v4()), ec);
    }
    if (ec)
      throw model::ConfigError(m.options.multicast_group, 0, "multicast_group",
                               "cannot join: " + ec.message());
  }
  m.running = true;
  m.receive();
}
void UdpInput::stop() { impl_->stop(); }
std::uint16_t UdpInput::local_port() const {
  error_code ec;
  const auto ep = impl_->socket.local_endpoint(ec);
  return ec ? std::uint16_t{0} : ep.port();
}
const TransportCounters& UdpInput::counters() const noexcept { return impl_->counters; }

// ---------------------------------------------------------------------------------------------
// TCP client: resolve, connect with a timeout, read; on any failure close and retry after a
// back-off that doubles up to a maximum and resets on a successful connection.

struct TcpClientInput::Impl : std::enable_shared_from_this<TcpClientInput::Impl> {
  Impl(asio::io_context& io, TcpClientOptions o, NavDecoder& d, StampClock c)
      : resolver(io), socket(io), timer(io), options(std::move(o)), decoder(d),
        clock(std::move(c)), backoff_s(options.backoff_initial_s) {}
  asio::ip::tcp::resolver resolver;
  asio::ip::tcp::socket socket;
  asio::steady_timer timer;  ///< connect timeout, then back-off
  TcpClientOptions options;
  NavDecoder& decoder;
  StampClock clock;
  TransportCounters counters;
  std::array<std::uint8_t, kReadBufferBytes> buf{};
  double backoff_s;
  bool running = false;
  bool is_connected = false;
  std::uint64_t attempt = 0;  ///< guards against a stale timeout closing a newer attempt

  void connect() {
    const std::uint64_t my_attempt = ++attempt;
    resolver.async_resolve(
        options.host, std::to_string(options.port),
        [self = shared_from_this(), my_attempt](error_code ec,
                                                asio::ip::tcp::resolver::results_type results) {
          if (!self->running || my_attempt != self->attempt) return;
          if (ec) return self->retry();
          self->timer.expires_after(seconds(self->options.connect_timeout_s));
          self->timer.async_wait([self, my_attempt](error_code tec) {
            if (tec || !self->running || my_attempt != self->attempt || self->is_connected) return;
            error_code ignore;
            self->socket.close(ignore);  // the pending connect completes with an error
          });
          asio::async_connect(self->socket, results,
                              [self, my_attempt](error_code cec, const asio::ip::tcp::endpoint&) {
            if (!self->running || my_attempt != self->attempt) return;
            self->timer.cancel();
            if (cec) return self->retry();
            self->is_connected = true;
            ++self->counters.connects;
            self->backoff_s = self->options.backoff_initial_s;
            self->read();
          });
        });
  }
  void read() {
    socket.async_read_some(asio::buffer(buf), [self = shared_from_this()](error_code ec, std::size_t n) {
      if (!self->running) return;
      if (ec) {
        ++self->counters.disconnects;
        self->decoder.reset_stream();  // a sentence cut by the disconnect is dropped
        self->is_connected = false;
        return self->retry();
      }
      ++self->counters.reads;
      self->counters.bytes += n;
      self->decoder.feed(bytes_of(self->buf.data(), n), self->clock());
      self->read();
    });
  }
  void retry() {
    ++counters.errors;
    error_code ignore;
    socket.close(ignore);
    is_connected = false;
    const double wait_s = backoff_s;
    backoff_s = std::min(options.backoff_max_s, backoff_s * 2.0);
    timer.expires_after(seconds(wait_s));
    timer.async_wait([self = shared_from_this()](error_code ec) {
      if (ec || !self->running) return;
      self->connect();
    });
  }
  void stop() {
    running = false;
    is_connected = false;
    error_code ignore;
    resolver.cancel();
    timer.cancel();
    socket.close(ignore);
  }
};

TcpClientInput::TcpClientInput(asio::io_context& io, TcpClientOptions options, NavDecoder& decoder,
                               StampClock clock)
    : impl_(std::make_shared<Impl>(io, std::move(options), decoder, std::move(clock))) {}
TcpClientInput::~TcpClientInput() { impl_->stop(); }
void TcpClientInput::start() {
  impl_->running = true;
  impl_->connect();
}
void TcpClientInput::stop() { impl_->stop(); }
bool TcpClientInput::connected() const noexcept { return impl_->is_connected; }
double TcpClientInput::current_backoff_s() const noexcept { return impl_->backoff_s; }
const TransportCounters& TcpClientInput::counters() const noexcept { return impl_->counters; }

// ---------------------------------------------------------------------------------------------
// File replay: every frame at start + offset (absolute deadlines on the steady clock).

struct FileReplayInput::Impl : std::enable_shared_from_this<FileReplayInput::Impl> {
  Impl(asio::io_context& io, const NavLog& log, ReplayOptions o, NavDecoder& d, bool log_time,
       StampClock c)
      : timer(io), replay(log, o), decoder(d), stamp_with_log_time(log_time), clock(std::move(c)) {}
  asio::steady_timer timer;
  NavReplay replay;
  NavDecoder& decoder;
  bool stamp_with_log_time;
  StampClock clock;
  std::function<void()> on_done;
  std::chrono::steady_clock::time_point start;
  std::optional<ReplayItem> pending;
  std::uint64_t sent = 0;
  bool running = false;
  std::string line;

  void deliver(const ReplayItem& item) {
    ArrivalStamp t = clock();
    if (stamp_with_log_time) t.utc_ns = item.t_utc_ns;
    line.assign(item.bytes);
    if (item.entry->kind == FrameKind::nmea || item.entry->kind == FrameKind::tss1) line += "\r\n";
    decoder.feed(bytes_of(reinterpret_cast<const std::uint8_t*>(line.data()), line.size()), t);
    ++sent;
  }
  void step() {
    // Send everything that is due, then wait for the next deadline. At most kBurst frames per
    // handler, so that a fast (or looping) replay never starves the io_context.
    constexpr int kBurst = 256;
    int burst = 0;
    while (running) {
      if (++burst > kBurst) {
        asio::post(timer.get_executor(), [self = shared_from_this()]() {
          if (self->running) self->step();
        });
        return;
      }
      if (!pending) pending = replay.next();
      if (!pending) {
        running = false;
        decoder.flush();
        if (on_done) on_done();
        return;
      }
      const auto due = start + std::chrono::nanoseconds(pending->offset_ns);
      if (due > std::chrono::steady_clock::now()) {
        timer.expires_at(due);
        timer.async_wait([self = shared_from_this()](error_code ec) {
          if (ec || !self->running) return;
          self->step();
        });
        return;
      }
      deliver(*pending);
      pending.reset();
    }
  }
};

FileReplayInput::FileReplayInput(asio::io_context& io, const NavLog& log, ReplayOptions options,
                                 NavDecoder& decoder, bool stamp_with_log_time, StampClock clock)
    : impl_(std::make_shared<Impl>(io, log, options, decoder, stamp_with_log_time,
                                   std::move(clock))) {}
FileReplayInput::~FileReplayInput() { stop(); }
void FileReplayInput::start(std::function<void()> on_done) {
  impl_->on_done = std::move(on_done);
  impl_->start = std::chrono::steady_clock::now();
  impl_->running = true;
  // Begin from the io_context, not inside start(): handlers run on its thread.
  asio::post(impl_->timer.get_executor(), [self = impl_]() { self->step(); });
}
void FileReplayInput::stop() {
  impl_->running = false;
  impl_->timer.cancel();
}
std::uint64_t FileReplayInput::frames_sent() const noexcept { return impl_->sent; }

// ---------------------------------------------------------------------------------------------
// 1PPS on DCD: a thread blocked in TIOCMIWAIT (or polling TIOCMGET), edges posted to the io
// thread. The thread holds the shared state, so a thread that never answers (see stop()) can be
// left behind without touching freed memory.

namespace {

void on_wake_signal(int /*signal*/) {}  // only interrupts the ioctl or the sleep (EINTR)

int wake_signal() noexcept { return SIGRTMIN + 2; }

/// Installs the do-nothing handler once, without SA_RESTART, so a blocked ioctl returns EINTR.
void install_wake_handler() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa {};
    sa.sa_handler = on_wake_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    (void)::sigaction(wake_signal(), &sa, nullptr);
  });
}

std::string errno_text(int e) { return std::error_code(e, std::generic_category()).message(); }

}  // namespace

struct DcdPpsSource::Impl : std::enable_shared_from_this<DcdPpsSource::Impl> {
  Impl(asio::io_context& i, std::string d, std::function<std::int64_t()> s)
      : io(i), device(std::move(d)), stamp(std::move(s)) {}
  asio::io_context& io;
  std::string device;
  std::function<std::int64_t()> stamp;  ///< called on the watcher thread
  Handlers handlers;                    ///< io thread
  bool active = false;                  ///< io thread: handlers may run
  std::atomic<bool> stopping{false};
  std::atomic<bool> exited{false};
  int fd = -1;  ///< the watcher thread's once started
  std::thread thread;
  bool left_behind = false;  ///< io thread: stop() gave up waiting and detached the thread

  void post_edge(std::int64_t t_ns) {
    if (stopping.load(std::memory_order_acquire)) return;
    asio::post(io, [self = shared_from_this(), t_ns] {
      if (self->active && self->handlers.edge) self->handlers.edge(t_ns);
    });
  }
  void post_note(std::string text) {
    if (stopping.load(std::memory_order_acquire)) return;
    asio::post(io, [self = shared_from_this(), text = std::move(text)] {
      if (self->active && self->handlers.note) self->handlers.note(text);
    });
  }
  static void sleep_ns(long ns) noexcept {
    timespec ts{ns / 1'000'000'000L, ns % 1'000'000'000L};
    (void)::nanosleep(&ts, nullptr);  // a wake signal cuts it short: the loop re-checks
  }
  /// DCD asserted now; false and errno set on failure.
  bool read_dcd(bool& dcd) const noexcept {
    int bits = 0;
    if (::ioctl(fd, TIOCMGET, &bits) != 0) return false;
    dcd = (bits & TIOCM_CD) != 0;
    return true;
  }

  void run() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, wake_signal());
    (void)::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
    bool polling = false;
    bool waited_once = false;   // TIOCMIWAIT has worked at least once
    bool failing = false;       // reported the current run of errors
    bool dcd_before = false;
    (void)read_dcd(dcd_before);
    while (!stopping.load(std::memory_order_acquire)) {
      if (!polling) {
        if (::ioctl(fd, TIOCMIWAIT, TIOCM_CD) != 0) {
          const int e = errno;
          if (e == EINTR) continue;
          if (!waited_once) {
            polling = true;
            post_note("TIOCMIWAIT unsupported (" + errno_text(e) + "): polling DCD every 1 ms");
            continue;
          }
          if (!failing) post_note("waiting for DCD failed (" + errno_text(e) + "): retrying every second");
          failing = true;
          sleep_ns(1'000'000'000L);
          continue;
        }
        waited_once = true;
      } else {
        sleep_ns(1'000'000L);
      }
      const std::int64_t t_ns = stamp();  // as close to the edge as this thread gets
      bool dcd = false;
      if (!read_dcd(dcd)) {
        const int e = errno;
        if (e == EINTR) continue;
        if (!failing) post_note("reading DCD failed (" + errno_text(e) + "): retrying every second");
        failing = true;
        sleep_ns(1'000'000'000L);
        continue;
      }
      if (failing) post_note("reading DCD again");
      failing = false;
      if (dcd && !dcd_before) post_edge(t_ns);
      dcd_before = dcd;
    }
    ::close(fd);
    fd = -1;
    exited.store(true, std::memory_order_release);
  }

  void stop() noexcept {
    active = false;
    if (!thread.joinable()) return;
    stopping.store(true, std::memory_order_release);
    // A signal sent just before the thread enters the ioctl is lost: repeat until it has left
    // (bounded: 2 s).
    for (int i = 0; i < 2000 && !exited.load(std::memory_order_acquire); ++i) {
      (void)::pthread_kill(thread.native_handle(), wake_signal());
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (exited.load(std::memory_order_acquire)) {
      thread.join();
    } else {
      thread.detach();  // it holds its own reference to this state and posts nothing more
      left_behind = true;
    }
  }
};

DcdPpsSource::DcdPpsSource(asio::io_context& io, std::string device,
                           std::function<std::int64_t()> stamp)
    : impl_(std::make_shared<Impl>(io, std::move(device), std::move(stamp))) {}
DcdPpsSource::~DcdPpsSource() { impl_->stop(); }

bool DcdPpsSource::start(Handlers handlers, std::string& why) {
  Impl& m = *impl_;
  if (m.thread.joinable() || m.stopping.load()) {
    why = "already started";
    return false;
  }
  m.fd = ::open(m.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (m.fd < 0) {
    why = "cannot open " + m.device + ": " + errno_text(errno);
    return false;
  }
  int bits = 0;
  if (::ioctl(m.fd, TIOCMGET, &bits) != 0) {
    why = "cannot read the modem lines of " + m.device + " (TIOCMGET: " + errno_text(errno) + ")";
    ::close(m.fd);
    m.fd = -1;
    return false;
  }
  install_wake_handler();
  m.handlers = std::move(handlers);
  m.active = true;
  m.thread = std::thread([self = impl_] { self->run(); });
  return true;
}

void DcdPpsSource::stop() noexcept { impl_->stop(); }
bool DcdPpsSource::detached() const noexcept { return impl_->left_behind; }

// ---------------------------------------------------------------------------------------------
// Outputs for the tools.

struct UdpOutput::Impl {
  explicit Impl(asio::io_context& io) : socket(io) {}
  asio::ip::udp::socket socket;
  asio::ip::udp::endpoint to;
  TransportCounters counters;
};

UdpOutput::UdpOutput(asio::io_context& io, const std::string& host, std::uint16_t port)
    : impl_(std::make_shared<Impl>(io)) {
  const auto addr = parse_address(host, "host");
  impl_->to = asio::ip::udp::endpoint(addr, port);
  error_code ec;
  impl_->socket.open(addr.is_v6() ? asio::ip::udp::v6() : asio::ip::udp::v4(), ec);
  if (ec) throw model::ConfigError(host, 0, "host", "cannot open UDP socket: " + ec.message());
}
UdpOutput::~UdpOutput() {
  error_code ignore;
  impl_->socket.close(ignore);
}
bool UdpOutput::send(std::span<const std::uint8_t> bytes) noexcept {
  error_code ec;
  impl_->socket.send_to(asio::buffer(bytes.data(), bytes.size()), impl_->to, 0, ec);
  if (ec) {
    ++impl_->counters.errors;
    return false;
  }
  ++impl_->counters.reads;
  impl_->counters.bytes += bytes.size();
  return true;
}
const TransportCounters& UdpOutput::counters() const noexcept { return impl_->counters; }

struct SerialOutput::Impl {
  explicit Impl(asio::io_context& io) : port(io) {}
  asio::serial_port port;
  TransportCounters counters;
};

SerialOutput::SerialOutput(asio::io_context& io, const SerialOptions& options)
    : impl_(std::make_shared<Impl>(io)) {
  open_serial(impl_->port, options);
  ++impl_->counters.connects;
}
SerialOutput::~SerialOutput() {
  error_code ignore;
  impl_->port.close(ignore);
}
bool SerialOutput::send(std::span<const std::uint8_t> bytes) noexcept {
  error_code ec;
  asio::write(impl_->port, asio::buffer(bytes.data(), bytes.size()), ec);
  if (ec) {
    ++impl_->counters.errors;
    return false;
  }
  ++impl_->counters.reads;
  impl_->counters.bytes += bytes.size();
  return true;
}
const TransportCounters& SerialOutput::counters() const noexcept { return impl_->counters; }

}  // namespace mbemu::drivers
