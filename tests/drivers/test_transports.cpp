// Transports on loopback only (127.0.0.1), a pseudo-terminal pair made by socat for the serial
// port, and file replay. Every loop is bounded by an io_context deadline.

#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/multicast.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/write.hpp>

#include "drivers/transports.hpp"
#include "tests/test_data.hpp"
#include "tests/socat_pair.hpp"

using namespace mbemu::drivers;
namespace asio = boost::asio;


namespace {

const std::string kHdt = "$INHDT,218.26,T*1A";
const std::string kGga =
    "$INGGA,000000.16,2200.110899,S,01756.359432,W,1,12,0.7,-2.76,M,4.67,M,,*6C";

std::span<const std::uint8_t> bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

/// Runs the io_context until pred() holds or the time is up; true when pred() held.
template <typename Pred>
bool run_until(asio::io_context& io, Pred pred, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  io.restart();
  while (!pred() && std::chrono::steady_clock::now() < end) io.run_for(std::chrono::milliseconds(5));
  return pred();
}

/// A fixed clock so that arrival stamps are known.
ArrivalStamp fixed_stamp() { return ArrivalStamp{1406851200LL * 1'000'000'000LL, 42}; }

}  // namespace

TEST_CASE("UDP datagrams on 127.0.0.1 are decoded, with or without CR LF", "[driver]") {
  asio::io_context io;
  std::vector<double> headings;
  std::vector<std::int64_t> stamps;
  NavHandlers h;
  h.heading = [&](const HeadingSample& s) {
    headings.push_back(s.heading_deg);
    stamps.push_back(s.t_utc_ns);
  };
  NavDecoder dec({}, h);
  UdpInputOptions uo;
  uo.bind_address = "127.0.0.1";
  UdpInput in(io, uo, dec, fixed_stamp);
  in.start();
  REQUIRE(in.local_port() != 0);
  UdpOutput out(io, "127.0.0.1", in.local_port());
  CHECK(out.send(bytes(kHdt)));                        // one sentence, no line end
  CHECK(out.send(bytes(kHdt + "\r\n" + kHdt + "\r\n")));  // two in one datagram
  CHECK(out.send(bytes(std::string("\x01\x02garbage"))));
  CHECK(run_until(io, [&] { return in.counters().reads >= 3; }, std::chrono::seconds(5)));
  CHECK(headings == std::vector<double>{218.26, 218.26, 218.26});
  for (auto t : stamps) CHECK(t == fixed_stamp().utc_ns);
  CHECK(dec.lexer_counters().garbage_bytes > 0);
  in.stop();
}

TEST_CASE("A UDP port already in use is a start-up error naming the address", "[driver]") {
  asio::io_context io;
  NavDecoder dec;
  UdpInputOptions uo;
  uo.bind_address = "127.0.0.1";
  UdpInput a(io, uo, dec);
  a.start();
  // A second socket on the same port without SO_REUSEADDR on the first would fail; with reuse
  // it binds, so use an invalid address to exercise the error path instead.
  UdpInputOptions bad;
  bad.bind_address = "127.0.0.300";
  UdpInput b(io, bad, dec);
  CHECK_THROWS_WITH(b.start(), Catch::Contains("127.0.0.300"));
  UdpInputOptions bad_group = uo;
  bad_group.multicast_group = "10.0.0.1";
  UdpInput c(io, bad_group, dec);
  CHECK_THROWS_WITH(c.start(), Catch::Contains("multicast"));
}

TEST_CASE("The TCP client reads a stream, reconnects after the server drops it, and backs off",
          "[driver]") {
  asio::io_context io;
  asio::ip::tcp::acceptor acceptor(io, asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  const auto port = acceptor.local_endpoint().port();
  std::size_t headings = 0;
  NavHandlers h;
  h.heading = [&](const HeadingSample&) { ++headings; };
  NavDecoder dec({}, h);
  TcpClientOptions to;
  to.port = port;
  to.backoff_initial_s = 0.02;
  to.backoff_max_s = 0.08;
  TcpClientInput client(io, to, dec);
  client.start();

  // Accept, send two sentences and half of a third, then close: the half is dropped.
  for (int round = 0; round < 2; ++round) {
    asio::ip::tcp::socket peer(io);
    bool accepted = false;
    acceptor.async_accept(peer, [&](boost::system::error_code ec) { accepted = !ec; });
    REQUIRE(run_until(io, [&] { return accepted; }, std::chrono::seconds(5)));
    const std::string data = kHdt + "\r\n" + kHdt + "\r\n" + kHdt.substr(0, 8);
    asio::write(peer, asio::buffer(data));
    const std::size_t want = 2 * static_cast<std::size_t>(round + 1);
    REQUIRE(run_until(io, [&] { return headings >= want; }, std::chrono::seconds(5)));
    peer.close();
    REQUIRE(run_until(io, [&] { return client.counters().disconnects >= static_cast<std::uint64_t>(round + 1); },
                      std::chrono::seconds(5)));
  }
  CHECK(headings == 4);
  CHECK(client.counters().connects >= 2);
  CHECK(dec.counters().rejected() == 0);  // the cut sentences were dropped, not misparsed

  // With no server at all the retries back off, doubling up to the maximum.
  acceptor.close();
  REQUIRE(run_until(io, [&] { return client.counters().errors >= 8; }, std::chrono::seconds(5)));
  CHECK(client.current_backoff_s() == Approx(0.08));
  CHECK_FALSE(client.connected());
  client.stop();
}

TEST_CASE("File replay feeds a real log with its timing scaled and the log's times", "[driver]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/rst39.log");
  const NavLog log = read_nav_log(path);
  asio::io_context io;
  std::vector<mbemu::model::AttitudeSample> att;
  NavHandlers h;
  h.attitude = [&](const mbemu::model::AttitudeSample& a) { att.push_back(a); };
  NavDecoder dec({}, h);
  ReplayOptions ro;
  ro.rate = 20.0;  // 3.96 s of log in about 0.2 s
  FileReplayInput replay(io, log, ro, dec);
  bool done = false;
  const auto t0 = std::chrono::steady_clock::now();
  replay.start([&] { done = true; });
  REQUIRE(run_until(io, [&] { return done; }, std::chrono::seconds(10)));
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(took_s >= 3.96 / 20.0 * 0.9);  // not faster than the schedule
  CHECK(replay.frames_sent() == log.entries.size());
  // The same 100 attitudes with the same times as reading the log directly.
  REQUIRE(att.size() == log.attitudes.size());
  for (std::size_t i = 0; i < att.size(); ++i) CHECK(att[i].t_utc_ns == log.attitudes[i].t_utc_ns);
}

TEST_CASE("A serial port through a socat pty pair carries NMEA and EM3000 binary", "[driver]") {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mbemu-pty-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const mbemu::test::SocatPair pty(dir);
  if (!pty.installed()) {
    MBEMU_SKIP("/usr/bin/socat is not installed");
  }
  const std::string& a = pty.a();
  const std::string& b = pty.b();
  const bool ready = pty.ok();

  if (ready) {
    asio::io_context io;
    std::size_t positions = 0, attitudes = 0;
    NavHandlers h;
    h.position = [&](const mbemu::model::PositionSample&) { ++positions; };
    h.attitude = [&](const mbemu::model::AttitudeSample& s) {
      ++attitudes;
      CHECK(s.roll_deg == Approx(4.29));
    };
    NavDecoderOptions opt;
    opt.lexer.em3000 = true;
    NavDecoder dec(opt, h);
    SerialOptions so;
    so.device = b;
    so.baud = 115200;
    so.parity = Parity::none;
    so.stop_bits = StopBits::one;
    SerialInput in(io, so, dec, fixed_stamp);
    in.start();
    SerialOptions wo = so;
    wo.device = a;
    SerialOutput out(io, wo);
    const std::string em("\x90\x90\xAD\x01\x58\xFD\xF0\xFF\x42\x55", 10);
    for (int i = 0; i < 10; ++i) {
      CHECK(out.send(bytes(kGga + "\r\n")));
      CHECK(out.send(bytes(em)));
    }
    CHECK(run_until(io, [&] { return positions == 10 && attitudes == 10; }, std::chrono::seconds(5)));
    CHECK(positions == 10);
    CHECK(attitudes == 10);
    in.stop();
  }
  std::filesystem::remove_all(dir);
  REQUIRE(ready);
}

TEST_CASE("Opening a serial device that does not exist names it", "[driver]") {
  asio::io_context io;
  NavDecoder dec;
  SerialOptions so;
  so.device = "/dev/mbemu-no-such-tty";
  SerialInput in(io, so, dec);
  CHECK_THROWS_WITH(in.start(), Catch::Contains("/dev/mbemu-no-such-tty"));
}

namespace {

/// In a child process with its own network namespace (so the host's network is never touched):
/// lo up with multicast, a UdpInput joined to 239.255.0.1 on 127.0.0.1, a sender on the same
/// interface. Exit 0 when the sentence arrived, 1 when not, 77 when a namespace is not possible.
[[noreturn]] void multicast_child() {
  if (unshare(CLONE_NEWNET) != 0) _exit(77);
  if (std::system("/usr/sbin/ip link set lo up && /usr/sbin/ip link set lo multicast on && "
                  "/usr/sbin/ip route add 239.0.0.0/8 dev lo") != 0)
    _exit(77);
  try {
    asio::io_context io;
    int got = 0;
    NavHandlers h;
    h.heading = [&](const HeadingSample& x) { got += x.heading_deg > 218.0 ? 1 : 0; };
    NavDecoder dec({}, h);
    UdpInputOptions uo;
    uo.bind_address = "0.0.0.0";
    uo.port = 30123;
    uo.multicast_group = "239.255.0.1";
    uo.multicast_interface = "127.0.0.1";
    UdpInput in(io, uo, dec);
    in.start();
    asio::ip::udp::socket tx(io, asio::ip::udp::v4());
    tx.set_option(asio::ip::multicast::outbound_interface(asio::ip::make_address_v4("127.0.0.1")));
    const asio::ip::udp::endpoint group(asio::ip::make_address("239.255.0.1"), 30123);
    for (int i = 0; i < 3; ++i) tx.send_to(asio::buffer(kHdt), group);
    run_until(io, [&] { return got >= 3; }, std::chrono::seconds(3));
    _exit(got >= 3 ? 0 : 1);
  } catch (...) {
    _exit(1);
  }
}

}  // namespace

TEST_CASE("A multicast UDP input receives its group (inside a private network namespace)",
          "[driver]") {
  if (access("/usr/sbin/ip", X_OK) != 0) {
    MBEMU_SKIP("/usr/sbin/ip is not installed");
  }
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) multicast_child();
  int status = 0;
  REQUIRE(waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 77) {
    MBEMU_SKIP("no permission to create a network namespace");
  }
  CHECK(WEXITSTATUS(status) == 0);
}

TEST_CASE("A looping replay as fast as possible leaves the io_context free for other work",
          "[driver]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/rst39.log");
  const NavLog log = read_nav_log(path);
  asio::io_context io;
  NavDecoder dec;
  ReplayOptions ro;
  ro.rate = 0.0;
  ro.loop = true;
  FileReplayInput replay(io, log, ro, dec);
  replay.start();
  // Another handler must get to run while the endless replay goes on.
  bool other_ran = false;
  asio::post(io, [&] { other_ran = true; });
  CHECK(run_until(io, [&] { return other_ran && replay.frames_sent() > 3 * log.entries.size(); },
                  std::chrono::seconds(5)));
  replay.stop();
  CHECK(dec.counters().rejected() == 0);
}
