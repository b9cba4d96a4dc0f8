// KMALL over multicast, as K-Controller sends it (group 225.1.20.40, port 6020), received by a
// listener that joined the group. Runs only inside a network namespace the test makes itself
// (unshare(CLONE_NEWNET) in a child process, loopback up, a multicast route on lo), never on the
// host's network; skipped where namespaces are not allowed. .all and KMALL both follow their
// multicast_ttl and multicast_interface_address (one helper, protocols/udp_destination.hpp).

#include "src/daemon/asio.hpp"  // first: see its comment

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive, see test_svp_sources
#endif

#include <catch2/catch.hpp>

#include <boost/asio/ip/multicast.hpp>

#include <netinet/in.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <memory>

#include "protocols/codec.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/daemon.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/outputs.hpp"
#include "tests/daemon/doubles.hpp"
#include "tests/daemon/e2e_support.hpp"
#include "tests/skip.hpp"

namespace {

constexpr int kSkip = 77;
namespace asio = boost::asio;

/// Moves this (child) process into a new network namespace and runs `ip_setup` there; false
/// when that is not allowed here. Logging is switched off.
bool enter_private_network(const char* ip_setup) {
  if (::unshare(CLONE_NEWNET) != 0 || std::system(ip_setup) != 0) return false;
  mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::off);
  return true;
}

/// A UDP socket on `port` that joined `group` on 127.0.0.1 and reports each datagram's TTL.
std::unique_ptr<asio::ip::udp::socket> joined_listener(asio::io_context& io, const char* group,
                                                       std::uint16_t port) {
  auto rx = std::make_unique<asio::ip::udp::socket>(io, asio::ip::udp::v4());
  rx->set_option(asio::ip::udp::socket::reuse_address(true));
  rx->bind({asio::ip::address_v4::any(), port});
  rx->set_option(asio::ip::multicast::join_group(asio::ip::make_address_v4(group),
                                                 asio::ip::make_address_v4("127.0.0.1")));
  const int on = 1;
  ::setsockopt(rx->native_handle(), IPPROTO_IP, IP_RECVTTL, &on, sizeof on);
  return rx;
}

/// Runs in the child, inside its own network namespace: 0 when the multicast datagrams arrived.
int multicast_child() {
  if (!enter_private_network("ip link set lo up && ip route add 224.0.0.0/4 dev lo")) return kSkip;
  asio::io_context io;
  const auto rx_socket = joined_listener(io, "225.1.20.40", 6020);
  asio::ip::udp::socket& rx = *rx_socket;

  constexpr mbemu::model::UtcNs kT0 = 1'700'000'000LL * 1'000'000'000LL;
  mbemu::daemon::SimulatedClock clock(kT0);
  mbemu::daemon::DaemonConfig cfg;
  cfg.ping.interval_s = 0.1;
  mbemu::daemon::UdpOutputConfig out;
  out.enabled = true;
  out.destination = {"225.1.20.40", 6020};
  out.multicast_ttl = 1;
  out.multicast_interface_address = "127.0.0.1";
  auto nav = std::make_shared<mbemu::sim::NavBuffer>();
  mbemu::model::SoundVelocityProfile svp;
  svp.points = {{0.0, 1480.0, 0, 0}, {100.0, 1470.0, 0, 0}};
  mbemu::daemon::Daemon daemon(io, clock, cfg, std::make_unique<mbemu::test::FlatEngine>(nav, 0.1),
                               nav, mbemu::model::Installation{}, svp);
  daemon.add_output(mbemu::daemon::make_kmall_udp_output(io, out, clock, "mc.yaml"));
  for (int k = 0; k <= 20; ++k) {
    const mbemu::model::UtcNs t = kT0 + k * 100'000'000LL;
    clock.advance_to(t, [&] { mbemu::test::settle(io, daemon); });
    mbemu::test::feed_fix(daemon, t);
    if (k == 1) daemon.start();
  }
  daemon.shutdown({});
  mbemu::test::settle(io, daemon);

  int mrz = 0;
  int spo = 0;
  std::array<std::uint8_t, 65536> buf{};
  rx.non_blocking(true);
  for (;;) {
    boost::system::error_code ec;
    const std::size_t n = rx.receive(asio::buffer(buf), 0, ec);
    if (ec) break;
    for (const auto& d : mbemu::test::decode_all(mbemu::protocols::kmall_codec(),
                                                 std::span<const std::uint8_t>(buf.data(), n))) {
      if (d.info.status != mbemu::protocols::DecodeStatus::ok) continue;
      mrz += d.info.type == "#MRZ" ? 1 : 0;
      spo += d.info.type == "#SPO" ? 1 : 0;
    }
  }
  // Pings at 0.101 .. 1.901 s: 19; positions 21.
  return mrz == 19 && spo == 21 ? 0 : 10 + std::min(mrz, 50);
}

/// Datagrams waiting on `fd` (non-blocking) and how many of them arrived with IP TTL `ttl`.
struct TtlCount {
  int datagrams = 0;
  int with_ttl = 0;
};
TtlCount receive_with_ttl(int fd, int ttl) {
  TtlCount c;
  std::array<std::uint8_t, 65536> buf{};
  alignas(cmsghdr) std::array<char, 256> control{};
  for (int k = 0; k < 1000; ++k) {  // bounded: far more than any output sends here
    iovec iov{buf.data(), buf.size()};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control.data();
    msg.msg_controllen = control.size();
    if (::recvmsg(fd, &msg, MSG_DONTWAIT) < 0) break;
    ++c.datagrams;
    for (cmsghdr* h = CMSG_FIRSTHDR(&msg); h != nullptr; h = CMSG_NXTHDR(&msg, h)) {
      int got = -1;
      if (h->cmsg_level == IPPROTO_IP && h->cmsg_type == IP_TTL) std::memcpy(&got, CMSG_DATA(h), sizeof got);
      if (got == ttl) ++c.with_ttl;
    }
  }
  return c;
}

/// In the child, inside its own network namespace with no multicast route: a group is reachable
/// only through the configured outgoing interface (127.0.0.1), and the listener sees the
/// configured TTL on every datagram. 0 when both the .all and the KMALL output did that.
int ttl_and_interface_child() {
  if (!enter_private_network("ip link set lo up")) return kSkip;  // no multicast route
  asio::io_context io;
  constexpr int kTtl = 5;
  auto rx_all = joined_listener(io, "225.1.20.41", 16103);
  auto rx_kmall = joined_listener(io, "225.1.20.40", 6020);
  mbemu::daemon::UdpOutputConfig cfg;
  cfg.enabled = true;
  cfg.multicast_ttl = kTtl;
  cfg.multicast_interface_address = "127.0.0.1";
  constexpr mbemu::model::UtcNs kT0 = 1'700'000'000LL * 1'000'000'000LL;
  mbemu::daemon::SimulatedClock clock(kT0);
  cfg.destination = {"225.1.20.41", 16103};
  auto all = mbemu::daemon::make_all_udp_output(io, cfg, mbemu::model::Installation{}, "mc.yaml");
  cfg.destination = {"225.1.20.40", 6020};
  auto kmall = mbemu::daemon::make_kmall_udp_output(io, cfg, clock, "mc.yaml");
  mbemu::model::PositionSample fix;  // a timed record: .all sends 'I' before the first one
  fix.t_utc_ns = kT0;
  fix.lat_deg = 60.0;
  fix.lon_deg = 5.0;
  fix.raw_sentence = "$GPGGA,1";
  for (auto* out : {all.get(), kmall.get()}) {
    out->installation(mbemu::model::Installation{});
    out->position(fix);
    out->close();
  }
  const TtlCount a = receive_with_ttl(rx_all->native_handle(), kTtl);
  const TtlCount k = receive_with_ttl(rx_kmall->native_handle(), kTtl);
  if (a.datagrams == 0) return 20;          // .all did not leave through the interface
  if (a.with_ttl != a.datagrams) return 21;  // .all ignored its TTL
  if (k.datagrams == 0 || k.with_ttl != k.datagrams) return 22;
  return 0;
}

/// Runs `child` in a forked process: its exit status, or kSkip.
int run_child(int (*child)()) {
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) ::_exit(child());
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

}  // namespace

TEST_CASE("KMALL reaches a multicast group listener, inside a private network namespace",
          "[daemon]") {
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) ::_exit(multicast_child());
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  if (WEXITSTATUS(status) == kSkip) {
    MBEMU_SKIP("network namespaces are not available here");
  }
  CHECK(WEXITSTATUS(status) == 0);
}

TEST_CASE(".all and KMALL multicast follow their TTL and outgoing interface", "[daemon]") {
  const int status = run_child(ttl_and_interface_child);
  if (status == kSkip) MBEMU_SKIP("network namespaces are not available here");
  CHECK(status == 0);
}
