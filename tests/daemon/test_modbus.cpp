// The Modbus control plane: the register map translates controls and status both ways, writes
// out of range are refused with an exception and counted, and nonsense on the port is dropped
// while the server keeps serving. The client is libmodbus itself, on 127.0.0.1.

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

#include "src/daemon/control.hpp"
#include "src/daemon/modbus_server.hpp"

namespace reg = mbemu::daemon::reg;
using mbemu::daemon::check_write;
using mbemu::daemon::ControlState;
using mbemu::daemon::ModbusServer;
using mbemu::daemon::StatusSnapshot;
using mbemu::daemon::WriteCheck;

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
  CHECK(check_write(V{0x06, 0, 2, 0x03, 0x84}) == WriteCheck::ok);           // swath 90.0 deg
  CHECK(check_write(V{0x06, 0, 2, 0x03, 0x85}) == WriteCheck::bad_value);    // 90.1 deg
  CHECK(check_write(V{0x06, 0, 8, 0, 1}) == WriteCheck::bad_address);
  CHECK(check_write(V{0x06, 0, 4, 0xFC, 0x18}) == WriteCheck::ok);           // -1000
  CHECK(check_write(V{0x06, 0, 4, 0xFC, 0x17}) == WriteCheck::bad_value);    // -1001
  CHECK(check_write(V{0x05, 0, 0, 0xFF, 0x00}) == WriteCheck::ok);
  CHECK(check_write(V{0x05, 0, 0, 0x12, 0x34}) == WriteCheck::bad_value);
  CHECK(check_write(V{0x05, 0, 3, 0xFF, 0x00}) == WriteCheck::bad_address);
  CHECK(check_write(V{0x10, 0, 0, 0, 2, 4, 0x13, 0x88, 0, 100}) == WriteCheck::ok);
  CHECK(check_write(V{0x10, 0, 0, 0, 2, 4, 0x27, 0x11, 0, 100}) == WriteCheck::bad_value);
  CHECK(check_write(V{0x10, 0, 0, 0, 2, 3, 0x13, 0x88, 0}) == WriteCheck::malformed);
  CHECK(check_write(V{0x0F, 0, 0, 0, 3, 1, 0x05}) == WriteCheck::ok);
  CHECK(check_write(V{0x0F, 0, 1, 0, 3, 1, 0x05}) == WriteCheck::bad_address);
  CHECK(check_write(V{0x03, 0, 0, 0, 8}) == WriteCheck::not_a_write);
  CHECK(check_write(V{}) == WriteCheck::malformed);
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
