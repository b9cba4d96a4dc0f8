// The whole daemon core on simulated time, with test doubles at its edges: pings on the absolute
// schedule carry the navigation that was fed in, stale navigation stops or flags pings, the
// controls start and stop pinging and inject faults, and shutdown completes every output.

#include "src/daemon/asio.hpp"  // first: see its comment

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "src/daemon/clock.hpp"
#include "src/daemon/daemon.hpp"
#include "tests/daemon/doubles.hpp"
#include "tests/daemon/e2e_support.hpp"
#include "tests/skip.hpp"

using mbemu::daemon::Daemon;
using mbemu::daemon::DaemonConfig;
using mbemu::daemon::OnStale;
using mbemu::daemon::SimulatedClock;
using mbemu::model::UtcNs;
using mbemu::test::Captured;

namespace {

constexpr UtcNs kT0 = 1'700'000'000LL * 1'000'000'000LL;
constexpr UtcNs kMs = 1'000'000;

/// A vessel moving north at 2 m/s from (60, 5): position and attitude every 100 ms.
struct Track {
  double lat_at(UtcNs t) const { return 60.0 + 2.0 * static_cast<double>(t - kT0) * 1e-9 / 111'120.0; }
};

struct Rig {
  boost::asio::io_context io;
  SimulatedClock clock{kT0};
  std::shared_ptr<mbemu::sim::NavBuffer> nav = std::make_shared<mbemu::sim::NavBuffer>(4096, 1.0);
  std::shared_ptr<Captured> out = std::make_shared<Captured>();
  std::unique_ptr<Daemon> daemon;
  Track track;
  UtcNs next_nav = kT0;

  explicit Rig(DaemonConfig cfg) {
    cfg.status.log_interval_s = 1.0;
    mbemu::model::SoundVelocityProfile svp;
    svp.points = {{0.0, 1490.0, 0, 0}, {100.0, 1480.0, 0, 0}};
    daemon = std::make_unique<Daemon>(io, clock, cfg, std::make_unique<mbemu::test::FlatEngine>(nav),
                                      nav, mbemu::model::Installation{}, svp);
    daemon->add_output(std::make_unique<mbemu::test::CaptureOutput>("capture", out));
  }
  /// Feeds navigation up to t (inclusive) and advances the clock there.
  void run_to(UtcNs t, bool feed = true) {
    while (next_nav <= t) {
      const UtcNs step_to = next_nav;
      clock.advance_to(step_to, [&] { mbemu::test::settle(io, *daemon); });
      if (feed) {
        mbemu::model::PositionSample f;
        f.t_utc_ns = step_to;
        f.lat_deg = track.lat_at(step_to);
        f.lon_deg = 5.0;
        daemon->position(f);
        mbemu::model::AttitudeSample a;
        a.t_utc_ns = step_to;
        a.heading_deg = 0.0;
        a.roll_deg = 1.0;
        daemon->attitude(a);
      }
      next_nav += 100 * kMs;
    }
    clock.advance_to(t, [&] { mbemu::test::settle(io, *daemon); });
    mbemu::test::settle(io, *daemon);
  }
};

DaemonConfig base_config() {
  DaemonConfig c;
  c.ping.interval_s = 0.05;  // fixed 20 Hz
  c.navigation.stale_after_s = 0.5;
  c.navigation.on_stale = OnStale::stop;
  return c;
}

}  // namespace

TEST_CASE("Pings follow the absolute schedule and carry the navigation fed in", "[daemon]") {
  Rig rig(base_config());
  rig.run_to(kT0 + 100 * kMs);  // two fixes before the first deadline
  rig.daemon->start();
  rig.run_to(kT0 + 10'100 * kMs);
  const auto& pings = rig.out->pings;
  // Deadlines every 50 ms from kT0 + 101 ms: 200 in 10 s (the last at 10.051 s).
  REQUIRE(pings.size() == 200);
  for (std::size_t k = 0; k < pings.size(); ++k) {
    REQUIRE(pings[k].t_utc_ns == kT0 + 101 * kMs + static_cast<UtcNs>(k) * 50 * kMs);
    // Linear motion: the interpolated latitude equals the track's at the ping time.
    REQUIRE(pings[k].lat_deg == Approx(rig.track.lat_at(pings[k].t_utc_ns)).epsilon(1e-12));
    REQUIRE(pings[k].position_status == 0);
  }
  CHECK(rig.daemon->counters().missed == 0);
  CHECK(rig.daemon->counters().skipped_stale == 0);
  CHECK(rig.out->positions.size() == 102);
  CHECK(rig.out->attitudes == 101);  // the sample at 10.1 s waits for the next ping
  CHECK(rig.out->installations == 1);
  REQUIRE(rig.out->svps.size() == 1);
  CHECK(rig.daemon->status().last_depth_m == Approx(50.0));
  CHECK(rig.daemon->status().ping_rate_hz == Approx(20.0));
}

TEST_CASE("Stale navigation stops pinging until it comes back", "[daemon]") {
  Rig rig(base_config());
  rig.run_to(kT0 + 100 * kMs);  // two samples of each before the first deadline
  rig.daemon->start();
  rig.run_to(kT0 + 2'000 * kMs);
  const std::size_t before = rig.out->pings.size();
  rig.run_to(kT0 + 4'000 * kMs, /*feed=*/false);  // the input goes silent for 2 s
  const std::size_t during = rig.out->pings.size() - before;
  // Pings continue until the newest sample (2.0 s) is 0.5 s old, then stop: 2.0..2.5 s.
  CHECK(during == 10);
  CHECK(rig.daemon->counters().skipped_stale == 30);
  CHECK(rig.daemon->status().nav_stale);
  rig.run_to(kT0 + 5'000 * kMs);  // it comes back with the sample at 4.1 s
  CHECK(rig.out->pings.size() - before - during == 18);  // 4.101 .. 4.951 s
  CHECK_FALSE(rig.daemon->status().nav_stale);
}

TEST_CASE("Stale navigation with on_stale flag pings with flagged quality", "[daemon]") {
  DaemonConfig cfg = base_config();
  cfg.navigation.on_stale = OnStale::flag;
  Rig rig(cfg);
  rig.run_to(kT0 + 100 * kMs);  // two samples of each before the first deadline
  rig.daemon->start();
  rig.run_to(kT0 + 1'000 * kMs);
  rig.run_to(kT0 + 3'000 * kMs, false);
  std::size_t flagged = 0;
  for (const auto& p : rig.out->pings) flagged += p.position_status != 0 ? 1 : 0;
  CHECK(rig.out->pings.size() == 58);  // 0.101 .. 2.951 s
  CHECK(flagged == 30);  // 1.501 .. 2.951 s
  CHECK(rig.daemon->counters().flagged_stale == 30);
}

TEST_CASE("Controls stop and restart pinging and inject faults", "[daemon]") {
  Rig rig(base_config());
  rig.run_to(kT0 + 100 * kMs);  // two samples of each before the first deadline
  rig.daemon->start();
  rig.run_to(kT0 + 1'000 * kMs);
  CHECK(rig.out->pings.size() == 18);  // 0.101 .. 0.951 s
  auto c = rig.daemon->controls();
  c.pinging = false;
  mbemu::test::set_controls(*rig.daemon, c);
  rig.run_to(kT0 + 2'000 * kMs);
  CHECK(rig.out->pings.size() == 18);
  c.pinging = true;
  c.faults.roll_bias_deg = 0.5;
  c.faults.datagram_loss_percent = 50.0;
  mbemu::test::set_controls(*rig.daemon, c);
  rig.run_to(kT0 + 22'000 * kMs);
  const std::size_t sent = rig.out->pings.size() - 18;
  const std::uint64_t lost = rig.out->losses;
  CHECK(sent + lost == 400);  // 20 s at 20 Hz after the restart
  CHECK(lost > 150);
  CHECK(lost < 250);
  CHECK(rig.out->pings.back().roll_deg == Approx(1.5));
  // Restarted grid: from the restart time rounded up to the next millisecond.
  CHECK((rig.out->pings[18].t_utc_ns - (kT0 + 2'001 * kMs)) % (50 * kMs) == 0);
  // Navigation dropout: samples are refused, navigation goes stale, pinging stops.
  c.faults.datagram_loss_percent = 0.0;
  c.faults.nav_dropout = true;
  mbemu::test::set_controls(*rig.daemon, c);
  const std::size_t n = rig.out->pings.size();
  rig.run_to(kT0 + 25'000 * kMs);
  CHECK(rig.out->pings.size() - n == 10);  // 0.5 s until stale
  CHECK(rig.daemon->counters().nav_dropped_fault == 60);
}

TEST_CASE("A new sound velocity profile reaches the outputs and the next pings", "[daemon]") {
  Rig rig(base_config());
  rig.run_to(kT0 + 100 * kMs);  // two samples of each before the first deadline
  rig.daemon->start();
  rig.run_to(kT0 + 1'000 * kMs);
  CHECK(rig.out->pings.back().sound_speed_at_tx_m_s == Approx(1490.0));
  mbemu::model::SoundVelocityProfile p;
  p.points = {{0.0, 1510.0, 0, 0}, {60.0, 1500.0, 0, 0}};
  rig.daemon->push_svp(p, mbemu::daemon::ControlSource::api, "test");
  rig.run_to(kT0 + 1'100 * kMs);
  CHECK(rig.out->pings.back().sound_speed_at_tx_m_s == Approx(1510.0));
  REQUIRE(rig.out->svps.size() == 2);
  CHECK(rig.out->svps.back().points.size() == 2);
  // Profiles without a time of their own are dated when the sonar takes them into use.
  CHECK(rig.out->svps.front().t_utc_ns == kT0 + 100 * kMs);
  CHECK(rig.out->svps.back().t_utc_ns == kT0 + 1'000 * kMs);
}

TEST_CASE("Shutdown waits for pings in flight and closes every output", "[daemon]") {
  Rig rig(base_config());
  rig.run_to(kT0 + 100 * kMs);  // two samples of each before the first deadline
  rig.daemon->start();
  rig.run_to(kT0 + 500 * kMs);
  bool done = false;
  rig.daemon->shutdown([&] { done = true; });
  mbemu::test::settle(rig.io, *rig.daemon);
  rig.io.poll();
  CHECK(done);
  CHECK(rig.out->closed);
  CHECK(rig.daemon->shut_down());
  const std::size_t n = rig.out->pings.size();
  rig.run_to(kT0 + 2'000 * kMs);
  CHECK(rig.out->pings.size() == n);
}

namespace {

/// Runs a daemon with status.console_status for 3 s of simulated time (three status ticks, then
/// shutdown) with its stdout on `fd`; stdout is restored afterwards.
void run_console_daemon_with_stdout_on(int fd) {
  std::fflush(stdout);
  const int saved = ::dup(STDOUT_FILENO);
  ::dup2(fd, STDOUT_FILENO);
  {
    DaemonConfig c = base_config();
    c.status.console_status = true;
    Rig rig(c);
    rig.run_to(kT0 + 100 * kMs);
    rig.daemon->start();
    rig.run_to(kT0 + 3'000 * kMs);
    rig.daemon->shutdown(nullptr);
    mbemu::test::settle(rig.io, *rig.daemon);
  }
  std::fflush(stdout);
  ::dup2(saved, STDOUT_FILENO);
  ::close(saved);
}

}  // namespace

TEST_CASE("The console status line is not written when stdout is not a terminal", "[daemon]") {
  // A service's journal, or a redirected file: no carriage-return status lines in it.
  const auto dir = mbemu::test::temp_dir("mbemu-console");
  const auto file = dir / "stdout.txt";
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  REQUIRE(fd >= 0);
  run_console_daemon_with_stdout_on(fd);
  ::close(fd);
  const auto bytes = mbemu::test::read_file(file);
  const std::string text(bytes.begin(), bytes.end());
  CHECK(text.find("pings") == std::string::npos);
  CHECK(text.find('\r') == std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("The console status line is written when stdout is a terminal", "[daemon]") {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) {
    if (master >= 0) ::close(master);
    MBEMU_SKIP("no pseudo-terminal here (posix_openpt)");
  }
  const int terminal = ::open(::ptsname(master), O_RDWR | O_NOCTTY);
  REQUIRE(terminal >= 0);
  run_console_daemon_with_stdout_on(terminal);
  ::close(terminal);
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  std::string text;
  char buf[4096];
  for (int i = 0; i < 64; ++i) {  // what the daemon wrote is already in the terminal's buffer
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n <= 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(master);
  CHECK(text.find("\r\033[Kpinging | pings") != std::string::npos);
}
