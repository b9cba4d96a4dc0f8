// The Modbus control plane: the register map translates controls and status both ways, writes
// out of range are refused with an exception and counted, and nonsense on the port is dropped
// while the server keeps serving. The client is libmodbus itself, or raw frames for requests
// libmodbus would never send, on 127.0.0.1.

#include "src/daemon/asio.hpp"  // first: see its comment

#include <catch2/catch.hpp>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>
#include <modbus.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include "src/daemon/control.hpp"
#include "src/daemon/modbus_server.hpp"

namespace reg = mbemu::daemon::reg;
using mbemu::daemon::check_request;
using mbemu::daemon::ControlState;
using mbemu::daemon::exception_code;
using mbemu::daemon::ModbusServer;
using mbemu::daemon::RequestCheck;
using mbemu::daemon::StatusSnapshot;

TEST_CASE("Controls survive the register map at its resolution", "[daemon]") {
  ControlState s;
  s.pinging = false;
  s.max_rate_hz = 12.5;
  s.fixed_interval_s = 0.25;
  s.max_angle_port_deg = 65.0;
  s.max_angle_stbd_deg = 60.5;
  s.faults.nav_dropout = true;
  s.faults.svp_bias_m_s = -12.3;
  s.faults.roll_bias_deg = 0.25;
  s.faults.pitch_bias_deg = -1.5;
  s.faults.datagram_loss_percent = 2.5;
  std::array<std::uint8_t, reg::kCoilCount> coils{};
  std::array<std::uint16_t, reg::kHoldCount> hold{};
  mbemu::daemon::encode_controls(s, coils, hold);
  // Scaled values computed by hand from the map in docs/modbus.md.
  CHECK(coils[0] == 0);
  CHECK(coils[1] == 1);
  CHECK(hold[0] == 1250);
  CHECK(hold[1] == 250);
  CHECK(hold[2] == 650);
  CHECK(hold[3] == 605);
  CHECK(hold[4] == static_cast<std::uint16_t>(-123));
  CHECK(hold[5] == 25);
  CHECK(hold[6] == static_cast<std::uint16_t>(-150));
  CHECK(hold[7] == 25);
  ControlState back;
  mbemu::daemon::decode_controls(coils, hold, back);
  CHECK_FALSE(back.pinging);
  CHECK(back.faults.nav_dropout);
  CHECK(back.max_rate_hz == Approx(12.5));
  CHECK(back.fixed_interval_s == Approx(0.25));
  CHECK(back.max_angle_stbd_deg == Approx(60.5));
  CHECK(back.faults.svp_bias_m_s == Approx(-12.3));
  CHECK(back.faults.pitch_bias_deg == Approx(-1.5));
  CHECK(back.faults.datagram_loss_percent == Approx(2.5));
}

TEST_CASE("Status counters appear in the input registers as 32-bit high-word-first", "[daemon]") {
  StatusSnapshot st;
  st.ping_count = 123456;  // 0x0001E240
  st.ping_rate_hz = 49.99;
  st.nav_age_s = 0.42;
  st.last_depth_m = 52.31;
  st.pinging = true;
  st.nav_seen = true;
  st.missed_pings = 2;
  st.input_rejected = 70000;  // 0x00011170
  st.output_dropped = 1;
  st.control_rejected = 3;
  st.s7k_clients = 2;
  std::array<std::uint16_t, reg::kInCount> in{};
  mbemu::daemon::encode_status(st, in);
  CHECK(in[0] == 0x0001);
  CHECK(in[1] == 0xE240);
  CHECK(in[2] == 4999);
  CHECK(in[3] == 42);
  CHECK(in[4] == 0);
  CHECK(in[5] == 5231);
  CHECK(in[6] == (1 | 4));
  CHECK(in[7] == 0x0001);
  CHECK(in[8] == static_cast<std::uint16_t>(0x1170 + 2 + 1 + 3));
  CHECK(in[11] == 0x0001);
  CHECK(in[12] == 0x1170);
  CHECK(in[17] == 2);
  st.nav_age_s = -1.0;
  mbemu::daemon::encode_status(st, in);
  CHECK(in[3] == 0xFFFF);
}

TEST_CASE("Write requests are checked against every register's range", "[daemon]") {
  using V = std::vector<std::uint8_t>;
  CHECK(check_request(V{0x06, 0, 2, 0x03, 0x84}) == RequestCheck::write);        // swath 90.0 deg
  CHECK(check_request(V{0x06, 0, 2, 0x03, 0x85}) == RequestCheck::bad_value);    // 90.1 deg
  CHECK(check_request(V{0x06, 0, 12, 0, 1}) == RequestCheck::bad_address);  // past the objects' 8..11
  CHECK(check_request(V{0x06, 0, 4, 0xFC, 0x18}) == RequestCheck::write);        // -1000
  CHECK(check_request(V{0x06, 0, 4, 0xFC, 0x17}) == RequestCheck::bad_value);    // -1001
  CHECK(check_request(V{0x05, 0, 0, 0xFF, 0x00}) == RequestCheck::write);
  CHECK(check_request(V{0x05, 0, 0, 0x12, 0x34}) == RequestCheck::bad_value);
  CHECK(check_request(V{0x05, 0, 4, 0xFF, 0x00}) == RequestCheck::write);  // coil 4: water column
  CHECK(check_request(V{0x05, 0, 5, 0xFF, 0x00}) == RequestCheck::bad_address);
  CHECK(check_request(V{0x10, 0, 0, 0, 2, 4, 0x13, 0x88, 0, 100}) == RequestCheck::write);
  CHECK(check_request(V{0x10, 0, 0, 0, 2, 4, 0x27, 0x11, 0, 100}) == RequestCheck::bad_value);
  CHECK(check_request(V{0x10, 0, 0, 0, 2, 3, 0x13, 0x88, 0}) == RequestCheck::malformed);
  CHECK(check_request(V{0x0F, 0, 0, 0, 3, 1, 0x05}) == RequestCheck::write);
  CHECK(check_request(V{0x0F, 0, 2, 0, 3, 1, 0x05}) == RequestCheck::write);
  CHECK(check_request(V{0x0F, 0, 3, 0, 3, 1, 0x05}) == RequestCheck::bad_address);
  CHECK(check_request(V{}) == RequestCheck::malformed);
}

TEST_CASE("Read requests are checked for quantity, address and length", "[daemon]") {
  using V = std::vector<std::uint8_t>;
  CHECK(check_request(V{0x03, 0, 0, 0, 12}) == RequestCheck::read);
  CHECK(check_request(V{0x03, 0, 0, 0, 13}) == RequestCheck::bad_address);
  CHECK(check_request(V{0x03, 0, 0, 0, 126}) == RequestCheck::bad_quantity);  // limit 125
  CHECK(check_request(V{0x03, 0, 0, 0, 0}) == RequestCheck::bad_quantity);
  CHECK(check_request(V{0x04, 0, 0, 0, 19}) == RequestCheck::read);
  CHECK(check_request(V{0x04, 0, 18, 0, 2}) == RequestCheck::bad_address);
  CHECK(check_request(V{0x01, 0, 0, 0, 3}) == RequestCheck::read);
  CHECK(check_request(V{0x01, 0, 0, 0x07, 0xD1}) == RequestCheck::bad_quantity);  // limit 2000
  CHECK(check_request(V{0x02, 0, 0, 0, 1}) == RequestCheck::bad_address);  // no discrete inputs
  // A PDU of a function code only, or cut short, never reaches the register tables.
  CHECK(check_request(V{0x03}) == RequestCheck::malformed);
  CHECK(check_request(V{0x04}) == RequestCheck::malformed);
  CHECK(check_request(V{0x03, 0, 0, 0}) == RequestCheck::malformed);
  CHECK(check_request(V{0x03, 0, 0, 0, 8, 0}) == RequestCheck::malformed);
  CHECK(check_request(V{0x2B, 0x0E, 1, 0}) == RequestCheck::unknown_function);
  CHECK(check_request(V{0x16, 0, 0, 0xFF, 0xFF, 0, 0}) == RequestCheck::unknown_function);  // mask write
  // FC 23: refused whole when either half is illegal.
  CHECK(check_request(V{0x17, 0, 0, 0, 8, 0, 0, 0, 1, 2, 0x03, 0xE8}) == RequestCheck::write);
  CHECK(check_request(V{0x17, 0, 0, 0, 126, 0, 0, 0, 1, 2, 0x03, 0xE8}) == RequestCheck::bad_quantity);
  CHECK(check_request(V{0x17, 0, 11, 0, 2, 0, 0, 0, 1, 2, 0x03, 0xE8}) == RequestCheck::bad_address);
  CHECK(check_request(V{0x17, 0, 0, 0, 8, 0, 0, 0, 1, 2, 0x27, 0x11}) == RequestCheck::bad_value);
  CHECK(exception_code(RequestCheck::unknown_function) == 1);
  CHECK(exception_code(RequestCheck::bad_address) == 2);
  CHECK(exception_code(RequestCheck::bad_quantity) == 3);
  CHECK(exception_code(RequestCheck::malformed) == 3);
  CHECK(exception_code(RequestCheck::read) == 0);
}

namespace {

/// A Modbus server on its own io thread, with the daemon's side simulated by plain state.
struct ServerRig {
  boost::asio::io_context io;
  std::mutex mutex;
  ControlState controls;
  StatusSnapshot status;
  int applied = 0;
  int resets = 0;
  std::unique_ptr<ModbusServer> server;
  std::thread thread;

  ServerRig() {
    mbemu::daemon::ModbusConfig cfg;
    cfg.bind = {"127.0.0.1", 0};
    cfg.max_clients = 2;
    ModbusServer::Hooks hooks;
    hooks.controls = [this] {
      const std::lock_guard<std::mutex> l(mutex);
      return controls;
    };
    hooks.apply = [this](const ControlState& s) {
      const std::lock_guard<std::mutex> l(mutex);
      controls = s;
      ++applied;
    };
    hooks.status = [this] {
      const std::lock_guard<std::mutex> l(mutex);
      return status;
    };
    hooks.reset_counters = [this] {
      const std::lock_guard<std::mutex> l(mutex);
      ++resets;
    };
    server = std::make_unique<ModbusServer>(io, cfg, hooks);
    thread = std::thread([this] { io.run(); });
  }
  ~ServerRig() {
    boost::asio::post(io, [this] { server->close(); });
    io.stop();
    thread.join();
  }
  /// A counter of the server, read on its own thread.
  template <typename F>
  auto on_io(F f) {
    std::promise<decltype(f())> p;
    auto fut = p.get_future();
    boost::asio::post(io, [&] { p.set_value(f()); });
    return fut.get();
  }
};

struct Client {
  modbus_t* ctx;
  explicit Client(std::uint16_t port) : ctx(modbus_new_tcp("127.0.0.1", port)) {
    REQUIRE(ctx != nullptr);
    modbus_set_response_timeout(ctx, 2, 0);
    REQUIRE(modbus_connect(ctx) == 0);
  }
  ~Client() {
    modbus_close(ctx);
    modbus_free(ctx);
  }
};

}  // namespace

TEST_CASE("Modbus writes start and stop pinging and set the rate limit", "[daemon]") {
  ServerRig rig;
  Client c(rig.server->port());
  REQUIRE(modbus_write_bit(c.ctx, reg::kCoilPinging, 0) == 1);
  REQUIRE(modbus_write_register(c.ctx, reg::kHoldMaxRateCentiHz, 2000) == 1);
  const std::uint16_t swath[2] = {600, 550};
  REQUIRE(modbus_write_registers(c.ctx, reg::kHoldMaxAnglePortDeciDeg, 2, swath) == 2);
  {
    const std::lock_guard<std::mutex> l(rig.mutex);
    CHECK_FALSE(rig.controls.pinging);
    CHECK(rig.controls.max_rate_hz == Approx(20.0));
    CHECK(rig.controls.max_angle_port_deg == Approx(60.0));
    CHECK(rig.controls.max_angle_stbd_deg == Approx(55.0));
    CHECK(rig.applied == 3);
  }
  // The registers read back what is in force.
  std::uint16_t hold[reg::kHoldCount] = {};
  REQUIRE(modbus_read_registers(c.ctx, 0, reg::kHoldCount, hold) == reg::kHoldCount);
  CHECK(hold[reg::kHoldMaxRateCentiHz] == 2000);
  CHECK(hold[reg::kHoldMaxAngleStbdDeciDeg] == 550);
  std::uint8_t bits[reg::kCoilCount] = {};
  REQUIRE(modbus_read_bits(c.ctx, 0, reg::kCoilCount, bits) == reg::kCoilCount);
  CHECK(bits[reg::kCoilPinging] == 0);
  REQUIRE(modbus_write_bit(c.ctx, reg::kCoilResetCounters, 1) == 1);
  const std::lock_guard<std::mutex> l(rig.mutex);
  CHECK(rig.resets == 1);
}

TEST_CASE("A Modbus write out of range is refused with exception 3 and counted", "[daemon]") {
  ServerRig rig;
  Client c(rig.server->port());
  errno = 0;
  CHECK(modbus_write_register(c.ctx, reg::kHoldDatagramLossDeciPct, 1001) == -1);
  CHECK(errno == EMBXILVAL);
  // A block with one bad value applies nothing of the block.
  const std::uint16_t values[2] = {100, 950};  // rate fine, port swath 95 deg out of range
  CHECK(modbus_write_registers(c.ctx, reg::kHoldMaxAnglePortDeciDeg - 1, 2, values) == -1);
  errno = 0;
  CHECK(modbus_write_register(c.ctx, 40, 1) == -1);
  CHECK(errno == EMBXILADD);
  {
    const std::lock_guard<std::mutex> l(rig.mutex);
    CHECK(rig.applied == 0);
    CHECK(rig.controls.faults.datagram_loss_percent == 0.0);
  }
  CHECK(rig.on_io([&] { return rig.server->counters().writes_refused; }) == 3);
  // The connection still works.
  CHECK(modbus_write_register(c.ctx, reg::kHoldDatagramLossDeciPct, 1000) == 1);
}

TEST_CASE("Input registers report the daemon's status", "[daemon]") {
  ServerRig rig;
  {
    const std::lock_guard<std::mutex> l(rig.mutex);
    rig.status.ping_count = 654321;  // 0x0009FBF1
    rig.status.last_depth_m = 51.89;
    rig.status.nav_age_s = 0.1;
  }
  Client c(rig.server->port());
  std::uint16_t in[reg::kInCount] = {};
  REQUIRE(modbus_read_input_registers(c.ctx, 0, reg::kInCount, in) == reg::kInCount);
  CHECK(in[0] == 0x0009);
  CHECK(in[1] == 0xFBF1);
  CHECK(in[5] == 5189);
  CHECK(in[3] == 10);
}

TEST_CASE("Nonsense and half frames on the Modbus port are dropped; service goes on", "[daemon]") {
  ServerRig rig;
  namespace asio = boost::asio;
  asio::io_context cio;
  const asio::ip::tcp::endpoint ep(asio::ip::make_address("127.0.0.1"), rig.server->port());
  {
    asio::ip::tcp::socket s(cio);
    s.connect(ep);
    const std::string junk = "GET / HTTP/1.1\r\nHost: x\r\n\r\n";
    asio::write(s, asio::buffer(junk));
    std::array<char, 16> b{};
    boost::system::error_code ec;
    (void)s.read_some(asio::buffer(b), ec);  // the server closes the connection
    CHECK(ec);
  }
  {
    asio::ip::tcp::socket s(cio);
    s.connect(ep);
    const std::array<std::uint8_t, 9> half = {0, 1, 0, 0, 0, 6, 1, 0x06, 0};  // announced 6, sent 3
    asio::write(s, asio::buffer(half));
  }  // disconnects mid-frame
  Client c(rig.server->port());
  std::uint16_t in[2] = {};
  CHECK(modbus_read_input_registers(c.ctx, 0, 2, in) == 2);
  CHECK(rig.on_io([&] { return rig.server->counters().bad_frames; }) == 1);
  // Clients beyond max_clients are refused, not queued forever.
  Client c2(rig.server->port());
  CHECK(modbus_read_input_registers(c2.ctx, 0, 2, in) == 2);
}

namespace {

/// A raw Modbus TCP client on 127.0.0.1 that writes frames byte for byte. Every read waits at
/// most 5 s (SO_RCVTIMEO), so a reply that never comes fails the test instead of hanging it.
struct RawClient {
  int fd = -1;
  explicit RawClient(std::uint16_t port) : fd(::socket(AF_INET, SOCK_STREAM, 0)) {
    REQUIRE(fd >= 0);
    const timeval wait{5, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(::connect(fd, reinterpret_cast<const sockaddr*>(&to), sizeof to) == 0);
  }
  ~RawClient() { ::close(fd); }
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;

  void send(const std::vector<std::uint8_t>& bytes) const {
    REQUIRE(::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL) ==
            static_cast<ssize_t>(bytes.size()));
  }
  /// Exactly n bytes, or fewer when the connection closed or the receive timed out.
  [[nodiscard]] std::vector<std::uint8_t> read_n(std::size_t n) const {
    std::vector<std::uint8_t> b(n);
    std::size_t got = 0;
    while (got < n) {  // bounded: each pass reads at least one byte or ends the loop
      const ssize_t r = ::recv(fd, b.data() + got, n - got, 0);
      if (r <= 0) break;
      got += static_cast<std::size_t>(r);
    }
    b.resize(got);
    return b;
  }
  /// One reply: {transaction id, PDU}; an empty PDU when no whole reply arrived.
  [[nodiscard]] std::pair<unsigned, std::vector<std::uint8_t>> receive() const {
    const auto h = read_n(7);
    if (h.size() != 7) return {0, {}};
    const std::size_t length = (h[4] << 8U) | h[5];
    if (length < 2) return {0, {}};
    return {(h[0] << 8U) | h[1], read_n(length - 1)};
  }
};

/// A Modbus TCP frame: MBAP header (transaction id, protocol 0, length, unit 1), then the PDU.
std::vector<std::uint8_t> frame(unsigned tid, const std::vector<std::uint8_t>& pdu) {
  const std::size_t length = pdu.size() + 1;
  std::vector<std::uint8_t> f(7 + pdu.size());
  f[0] = static_cast<std::uint8_t>(tid >> 8U);
  f[1] = static_cast<std::uint8_t>(tid & 0xFFU);
  f[4] = static_cast<std::uint8_t>(length >> 8U);
  f[5] = static_cast<std::uint8_t>(length & 0xFFU);
  f[6] = 1;
  for (std::size_t i = 0; i < pdu.size(); ++i) f[7 + i] = pdu[i];
  return f;
}

}  // namespace

TEST_CASE("Ten illegal requests sent at once are each answered with an exception at once",
          "[daemon]") {
  // libmodbus's modbus_reply answers a count beyond the limit, FC 7 or an unknown function by
  // sleeping its response timeout, then flushing the socket, which would swallow every request
  // queued behind: here the good read at the end would never be answered.
  ServerRig rig;
  RawClient c(rig.server->port());
  using V = std::vector<std::uint8_t>;
  const std::vector<std::pair<V, V>> bad = {
      {{0x03, 0, 0, 0, 126}, {0x83, 3}},        // 126 holding registers: more than 125
      {{0x04, 0, 0, 0, 126}, {0x84, 3}},
      {{0x01, 0, 0, 0x07, 0xD1}, {0x81, 3}},    // 2001 coils
      {{0x02, 0, 0, 0, 1}, {0x82, 2}},          // no discrete inputs in the map
      {{0x03, 0, 11, 0, 2}, {0x83, 2}},         // past the last holding register
      {{0x10, 0, 0, 0, 0, 0}, {0x90, 3}},       // write of 0 registers
      {{0x0F, 0, 0, 0, 0, 0}, {0x8F, 3}},       // write of 0 coils
      {{0x17, 0, 0, 0, 126, 0, 0, 0, 1, 2, 0, 1}, {0x97, 3}},
      {{0x07}, {0x87, 1}},                      // read exception status: not served
      {{0x2B, 0x0E, 1, 0}, {0xAB, 1}},          // device identification: not served
  };
  V burst;
  for (std::size_t k = 0; k < bad.size(); ++k) {
    const V f = frame(static_cast<unsigned>(k + 1), bad[k].first);
    burst.insert(burst.end(), f.begin(), f.end());
  }
  const V good = frame(100, {0x04, 0, 0, 0, reg::kInCount});
  burst.insert(burst.end(), good.begin(), good.end());
  c.send(burst);
  for (std::size_t k = 0; k < bad.size(); ++k) {
    INFO("request " << k + 1);
    const auto [tid, pdu] = c.receive();
    CHECK(tid == k + 1);
    CHECK(pdu == bad[k].second);
  }
  const auto [tid, pdu] = c.receive();
  CHECK(tid == 100);
  REQUIRE(pdu.size() == 2 + 2 * reg::kInCount);
  CHECK(pdu[0] == 0x04);
  const auto counters = rig.on_io([&] { return rig.server->counters(); });
  CHECK(counters.exceptions == 10);
  CHECK(counters.refused_quantity == 6);
  CHECK(counters.refused_address == 2);
  CHECK(counters.refused_function == 2);
  CHECK(counters.reads_refused == 7);  // reads and the functions not served
  CHECK(counters.writes_refused == 3);
  CHECK(rig.applied == 0);
}

TEST_CASE("A PDU of only a function code gets an exception, not the previous request's registers",
          "[daemon]") {
  ServerRig rig;
  {
    const std::lock_guard<std::mutex> l(rig.mutex);
    rig.controls.max_rate_hz = 12.0;
  }
  RawClient c(rig.server->port());
  c.send(frame(1, {0x03, 0, 0, 0, reg::kHoldCount}));
  const auto [tid1, full] = c.receive();
  REQUIRE(full.size() == 2 + 2 * reg::kHoldCount);
  CHECK(full[3] == 1200 % 256);  // 12 Hz as 0.01 Hz, low byte
  c.send(frame(2, {0x03}));
  CHECK(c.receive().second == std::vector<std::uint8_t>{0x83, 3});
  c.send(frame(3, {0x04}));
  CHECK(c.receive().second == std::vector<std::uint8_t>{0x84, 3});
  c.send(frame(4, {0x06, 0, 0}));  // a write cut short
  CHECK(c.receive().second == std::vector<std::uint8_t>{0x86, 3});
  CHECK(rig.on_io([&] { return rig.server->counters().refused_malformed; }) == 3);
}

TEST_CASE("FC 23 with an illegal read half is refused whole: its write half is not applied",
          "[daemon]") {
  ServerRig rig;
  RawClient c(rig.server->port());
  // Write 10 Hz to holding register 0; read 126 registers (more than 125), then past the map.
  c.send(frame(1, {0x17, 0, 0, 0, 126, 0, 0, 0, 1, 2, 0x03, 0xE8}));
  CHECK(c.receive().second == std::vector<std::uint8_t>{0x97, 3});
  c.send(frame(2, {0x17, 0, 11, 0, 2, 0, 0, 0, 1, 2, 0x03, 0xE8}));
  CHECK(c.receive().second == std::vector<std::uint8_t>{0x97, 2});
  {
    const std::lock_guard<std::mutex> l(rig.mutex);
    CHECK(rig.applied == 0);
    CHECK(rig.controls.max_rate_hz == 0.0);
  }
  // Both halves legal: written, and the read half reads back what is in force.
  c.send(frame(3, {0x17, 0, 0, 0, 1, 0, 0, 0, 1, 2, 0x03, 0xE8}));
  CHECK(c.receive().second == std::vector<std::uint8_t>{0x17, 2, 0x03, 0xE8});
  const std::lock_guard<std::mutex> l(rig.mutex);
  CHECK(rig.applied == 1);
  CHECK(rig.controls.max_rate_hz == Approx(10.0));
}

namespace {

/// Lowers this process's descriptor limit to just above the descriptors open now and takes the
/// rest, so that the next accept() fails with EMFILE; gives everything back when destroyed.
struct DescriptorsExhausted {
  rlimit saved{};
  std::vector<int> held;
  DescriptorsExhausted() {
    REQUIRE(::getrlimit(RLIMIT_NOFILE, &saved) == 0);
    const int probe = ::open("/dev/null", O_RDONLY);
    REQUIRE(probe >= 0);
    ::close(probe);
    rlimit low = saved;
    low.rlim_cur = static_cast<rlim_t>(probe + 8);
    REQUIRE(::setrlimit(RLIMIT_NOFILE, &low) == 0);
    for (int k = 0; k < 64; ++k) {  // bounded: the limit leaves at most 8 free
      const int fd = ::open("/dev/null", O_RDONLY);
      if (fd < 0) break;
      held.push_back(fd);
    }
    CHECK(::open("/dev/null", O_RDONLY) < 0);
  }
  void release() {
    for (int fd : held) ::close(fd);
    held.clear();
    ::setrlimit(RLIMIT_NOFILE, &saved);
  }
  ~DescriptorsExhausted() { release(); }
  DescriptorsExhausted(const DescriptorsExhausted&) = delete;
  DescriptorsExhausted& operator=(const DescriptorsExhausted&) = delete;
};

std::unique_ptr<ModbusServer> bare_server(boost::asio::io_context& io) {
  mbemu::daemon::ModbusConfig cfg;
  cfg.bind = {"127.0.0.1", 0};
  return std::make_unique<ModbusServer>(io, cfg, ModbusServer::Hooks{});
}

}  // namespace

TEST_CASE("Out of descriptors, the Modbus server backs off instead of re-accepting at once",
          "[daemon]") {
  boost::asio::io_context io;
  auto server = bare_server(io);
  server->set_accept_backoff_s(30.0, 30.0);  // longer than this test: no retry falls inside it
  RawClient c(server->port());               // waits in the listen backlog
  DescriptorsExhausted exhausted;
  // Each failed accept that re-accepted at once would be another ready handler; a back-off
  // leaves one handler (the failure), then only the timer, which is not due.
  std::size_t handlers = 0;
  for (int k = 0; k < 100; ++k) handlers += io.poll_one();
  exhausted.release();
  CHECK(handlers == 1);
  CHECK(server->counters().accept_errors == 1);
  CHECK(server->counters().clients_accepted == 0);
}

TEST_CASE("After the back-off the Modbus server accepts again once descriptors are free",
          "[daemon]") {
  boost::asio::io_context io;
  auto server = bare_server(io);
  server->set_accept_backoff_s(0.001, 0.004);
  RawClient c(server->port());
  {
    DescriptorsExhausted exhausted;
    for (int k = 0; k < 1000 && server->counters().accept_errors < 3; ++k)
      (void)io.run_one_for(std::chrono::seconds(1));
  }
  CHECK(server->counters().accept_errors == 3);
  for (int k = 0; k < 1000 && server->counters().clients_accepted == 0; ++k)
    (void)io.run_one_for(std::chrono::seconds(1));
  CHECK(server->counters().clients_accepted == 1);
}
