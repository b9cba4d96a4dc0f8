// KMALL over multicast, as K-Controller sends it (group 225.1.20.40, port 6020), received by a
// listener that joined the group. Runs only inside a network namespace the test makes itself
// (unshare(CLONE_NEWNET) in a child process, loopback up, a multicast route on lo), never on the
// host's network; skipped where namespaces are not allowed.

#include "src/daemon/asio.hpp"  // first: see its comment

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive, see test_svp_sources
#endif

#include <catch2/catch.hpp>

#include <boost/asio/ip/multicast.hpp>

#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <memory>

#include "protocols/codec.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/daemon.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/outputs.hpp"
#include "tests/daemon/doubles.hpp"
#include "tests/daemon/e2e_support.hpp"

namespace {

constexpr int kSkip = 77;

/// Runs in the child, inside its own network namespace: 0 when the multicast datagrams arrived.
int multicast_child() {
  if (::unshare(CLONE_NEWNET) != 0) return kSkip;
  if (std::system("ip link set lo up && ip route add 224.0.0.0/4 dev lo") != 0) return kSkip;
  namespace asio = boost::asio;
  mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::off);
  asio::io_context io;
  asio::ip::udp::socket rx(io, asio::ip::udp::v4());
  rx.set_option(asio::ip::udp::socket::reuse_address(true));
  rx.bind({asio::ip::address_v4::any(), 6020});
  rx.set_option(asio::ip::multicast::join_group(asio::ip::make_address_v4("225.1.20.40"),
                                                asio::ip::make_address_v4("127.0.0.1")));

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
    WARN("skipped: network namespaces are not available here");
    return;
  }
  CHECK(WEXITSTATUS(status) == 0);
}
