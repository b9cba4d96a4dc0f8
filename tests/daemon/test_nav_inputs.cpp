// Navigation inputs into the daemon: a real 1 Hz Seapath feed on simulated time keeps the sonar
// pinging at its physical rate with usable navigation (one rule of usable navigation for the
// scheduler and the sonar); real UDP inputs on loopback count every frame in one bucket, rate
// limit a flood, reject implausible times and recover from a confirmed time jump; a multicast
// input joins on a chosen interface (in a network namespace of the test's own).

#include "src/daemon/asio.hpp"  // first: see its comment

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive, see test_svp_sources
#endif

#include <catch2/catch.hpp>

#include <boost/asio/ip/multicast.hpp>

#include <sched.h>

#include <cstdlib>
#include <memory>

#include "drivers/nav_decoder.hpp"
#include "drivers/nav_log.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/config.hpp"
#include "src/daemon/daemon.hpp"
#include "src/daemon/inputs.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/sim_engine.hpp"
#include "src/model/config_error.hpp"
#include "tests/child_process.hpp"
#include "tests/daemon/doubles.hpp"
#include "tests/daemon/e2e_support.hpp"
#include "tests/sim/sim_fixtures.hpp"
#include "tests/test_data.hpp"

using namespace mbemu;
using daemon::Daemon;
using daemon::DaemonConfig;
using daemon::OnStale;
using daemon::SimulatedClock;
using model::UtcNs;

namespace {

/// The daemon with the real sonar over a flat 50 m seabed placed under the log's first fix.
struct SonarRig {
  boost::asio::io_context io;
  std::unique_ptr<SimulatedClock> clock;
  std::shared_ptr<sim::NavBuffer> nav;
  std::shared_ptr<test::Captured> out = std::make_shared<test::Captured>();
  std::unique_ptr<Daemon> daemon;

  SonarRig(DaemonConfig cfg, UtcNs t0, double lat_deg, double lon_deg) {
    clock = std::make_unique<SimulatedClock>(t0);
    // As mbemud builds it: the limits from navigation.stale_after_s.
    nav = std::make_shared<sim::NavBuffer>(8192, sim::NavLimits{cfg.navigation.stale_after_s});
    auto field = test::flat_field(50.0, 4000.0, 20.0);
    auto terrain = std::make_shared<geo::Terrain>(geo::place_terrain(field, lat_deg, lon_deg, "flat"));
    sim::SonarConfig sc;
    sc.preset = test::test_preset(61, 45.0, 1);
    sc.preset.max_range_m = 1200.0;
    sc.installation = test::plain_installation();
    sc.installation.waterline_z_m = -5.0;  // the transducers 5 m deep: heave never lifts them out
    auto tracer = std::make_shared<test::FlatTracer>(50.0, field);
    auto engine = std::make_unique<daemon::SimEngine>(sc, tracer, terrain,
                                                      core::SvpLayers::constant(1500.0), nav);
    model::SoundVelocityProfile svp;
    svp.points = {{0.0, 1500.0, 0, 0}, {100.0, 1500.0, 0, 0}};
    daemon = std::make_unique<Daemon>(io, *clock, cfg, std::move(engine), nav,
                                      sc.installation, svp);
    daemon->add_output(std::make_unique<test::CaptureOutput>("capture", out));
  }
  void run_to(UtcNs t) {
    clock->advance_to(t, [&] { test::settle(io, *daemon); });
    test::settle(io, *daemon);
  }
};

/// The daemon core on the real clock with one real UDP input on loopback.
struct UdpRig {
  boost::asio::io_context io;
  daemon::RealClock real;
  std::shared_ptr<sim::NavBuffer> nav = std::make_shared<sim::NavBuffer>(4096, 1.0);
  std::unique_ptr<Daemon> daemon;
  std::unique_ptr<daemon::NavInput> input;
  boost::asio::ip::udp::socket tx{io, boost::asio::ip::udp::v4()};
  boost::asio::ip::udp::endpoint to;

  explicit UdpRig(double max_frames_per_s = 0.0) {
    daemon::set_log_level(daemon::LogLevel::off);
    DaemonConfig cfg;
    daemon = std::make_unique<Daemon>(io, real, cfg, std::make_unique<test::FlatEngine>(nav), nav,
                                      model::Installation{}, model::SoundVelocityProfile{});
    daemon::InputConfig in;
    in.name = "gnss";
    in.type = daemon::InputType::udp;
    in.listen = {"127.0.0.1", 0};
    in.max_frames_per_s = max_frames_per_s;
    in.max_time_offset_s = 5.0;
    input = daemon::make_input(io, daemon->sonar_clock(), in, *daemon, "nav.yaml", 0);
    to = {boost::asio::ip::make_address("127.0.0.1"), daemon::udp_input_port(*input)};
  }
  ~UdpRig() {
    input->close();
    daemon::set_log_level(daemon::LogLevel::info);
  }
  void send(const std::string& datagram) { tx.send_to(boost::asio::buffer(datagram), to); }
  /// Runs the io_context until the input has counted `frames` frames (bounded: 5 s).
  daemon::InputCounters wait_for(std::uint64_t frames) {
    daemon::InputCounters ic;
    for (int i = 0; i < 500; ++i) {
      io.run_for(std::chrono::milliseconds(10));
      ic = input->counters();
      if (ic.accepted + ic.rejected + ic.ignored >= frames) break;
    }
    return ic;
  }
};

std::uint64_t reason(const std::vector<daemon::NamedCount>& v, std::string_view name) {
  for (const daemon::NamedCount& r : v)
    if (r.name == name) return r.count;
  return 0;
}

std::string gga_at(UtcNs t, int quality = 1) {
  return test::nmea("GPGGA," + test::nmea_time(t) + ",6000.0000,N,00500.0000,E," +
                    std::to_string(quality) + ",12,0.7,10.0,M,40.0,M,,");
}

}  // namespace

TEST_CASE("A real 1 Hz Seapath feed keeps pinging at the physical rate with usable navigation",
          "[daemon]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/NBP1406_s330-2014-08-01");
  const drivers::NavLog log = drivers::read_nav_log(path);
  REQUIRE(log.positions.size() > 100);
  REQUIRE(log.entries.front().t_logged_utc_ns != 0);

  DaemonConfig cfg;
  cfg.ping.interval_s = 0.0;       // the sonar's physical interval
  cfg.ping.max_rate_hz = 10.0;
  cfg.navigation.stale_after_s = 1.5;  // a 1 Hz feed: a fix is up to 1.13 s old at a ping
  cfg.navigation.on_stale = OnStale::stop;
  cfg.status.log_interval_s = 1.0;
  const UtcNs t0 = log.entries.front().t_logged_utc_ns;
  SonarRig rig(cfg, t0, log.positions.front().lat_deg, log.positions.front().lon_deg);

  // Every frame at its logger stamp, decoded as an input does (arrival on the sonar clock).
  drivers::NavHandlers h;
  h.position = [&](const model::PositionSample& p) { rig.daemon->position(p); };
  h.attitude = [&](const model::AttitudeSample& a) { rig.daemon->attitude(a); };
  h.heading = [&](const drivers::HeadingSample& s) { rig.daemon->heading(s.t_utc_ns, s.heading_deg); };
  drivers::NavDecoder decoder({}, std::move(h));
  bool started = false;
  const UtcNs t_end = t0 + 120 * model::kNsPerSecond;  // two minutes of the log
  for (const drivers::LogEntry& e : log.entries) {
    if (e.t_logged_utc_ns > t_end) break;
    rig.run_to(e.t_logged_utc_ns);
    drivers::Frame f;
    f.kind = e.kind;
    f.bytes = {reinterpret_cast<const std::uint8_t*>(e.frame.data()), e.frame.size()};
    f.arrival = drivers::ArrivalStamp{rig.clock->now_utc_ns(), 0};
    (void)decoder.decode(f);
    if (!started && rig.nav->check(rig.clock->now_utc_ns()).usability == sim::NavUsability::usable) {
      rig.daemon->start();
      started = true;
    }
  }
  REQUIRE(started);
  rig.run_to(t_end);

  const Daemon::Counters& c = rig.daemon->counters();
  CHECK(c.nav_invalid == 0);
  CHECK(c.skipped_stale == 0);
  // 50 m flat seabed, +-45 deg: 71 m slant range, a physical interval of 0.1 s, so about 10
  // pings a second over the whole run (the first ping waits for the maximum range's interval,
  // 1.6 s). Without the one rule a third of them were nav-invalid and the rate fell to ~3 Hz.
  const double run_s = model::seconds_between(rig.out->pings.front().t_utc_ns,
                                              rig.out->pings.back().t_utc_ns);
  REQUIRE(run_s > 100.0);
  CHECK(static_cast<double>(rig.out->pings.size()) / run_s > 9.5);
  // Every ping is predicted within the horizon (status 0) and finds the seabed: no rate from
  // an HDT stand-in 6 ms before a $PSXN,23 tilts the vessel (once pitch -73 deg at 00:00:58.7).
  for (const model::Ping& p : rig.out->pings) {
    INFO("ping " << p.ping_counter << " at " << model::to_iso8601(p.t_utc_ns));
    REQUIRE(p.position_status == 0);
    REQUIRE(p.attitude_status == 0);
    REQUIRE(p.valid_soundings() == p.soundings.size());
  }
}

TEST_CASE("A heading alone stands in for attitude only until a full attitude stream arrives",
          "[daemon]") {
  // A Seapath burst: HDT, then $PSXN,23 at the same stamp (or 6 ms later).
  boost::asio::io_context io;
  const UtcNs t0 = 1'700'000'000LL * model::kNsPerSecond;
  SimulatedClock clock(t0);
  auto nav = std::make_shared<sim::NavBuffer>(64, 1.5);
  Daemon d(io, clock, DaemonConfig{}, std::make_unique<test::FlatEngine>(nav), nav,
           model::Installation{}, model::SoundVelocityProfile{});
  const auto full = [](UtcNs t, double pitch_deg) {
    model::AttitudeSample a;
    a.t_utc_ns = t;
    a.roll_deg = 1.0;
    a.pitch_deg = pitch_deg;
    a.heading_deg = 218.0;
    return a;
  };
  d.heading(t0, 218.0);  // before any full sample: stands in (level, heading only)
  d.attitude(full(t0, -1.74));  // same stamp: lost, the stream is not
  for (int k = 1; k <= 3; ++k) {
    const UtcNs t = t0 + k * model::kNsPerSecond;
    d.heading(t, 218.0);
    d.attitude(full(t + (k == 3 ? 6'000'000 : 0), -2.0 - k));
  }
  CHECK(nav->attitude_count() == 4);  // the first stand-in and three full samples
  const sim::NavAttitude a = nav->attitude_at(t0 + 2 * model::kNsPerSecond);
  CHECK(a.pitch_deg == Approx(-4.0));
  CHECK(a.roll_deg == Approx(1.0));
  // 0.2 s past the last burst: the rate of the full samples, not of 6 ms from a stand-in.
  CHECK(nav->attitude_at(t0 + 3 * model::kNsPerSecond + 206'000'000).pitch_deg ==
        Approx(-5.0 - 0.2 / 1.006).margin(1e-6));
}

TEST_CASE("Every frame an input reads is accepted, rejected or ignored, by reason", "[daemon]") {
  UdpRig rig;
  const UtcNs now = rig.real.now_utc_ns();
  rig.send(gga_at(now));                                   // accepted
  rig.send(gga_at(now, 0));                                // no fix: ignored, no_data
  rig.send(test::nmea("GPHDT,,T"));                        // empty heading: ignored, no_data
  rig.send(test::nmea("GPGSV,1,1,01,05,40,083,46"));      // not decoded: ignored, unsupported
  std::string broken = gga_at(now);
  broken[broken.size() - 3] = broken[broken.size() - 3] == '0' ? '1' : '0';
  rig.send(broken);                                        // rejected, bad_checksum
  rig.send(test::nmea("GPRMC," + test::nmea_time(now) +    // dated 2099: rejected
                      ",A,6000.0000,N,00500.0000,E,9.1,215.1,010899,,,A"));
  const daemon::InputCounters ic = rig.wait_for(6);
  CHECK(ic.accepted == 1);
  CHECK(ic.ignored == 3);
  CHECK(reason(ic.ignored_by_reason, "no_data") == 2);
  CHECK(reason(ic.ignored_by_reason, "unsupported") == 1);
  CHECK(ic.rejected == 2);
  CHECK(reason(ic.rejected_by_reason, "bad_checksum") == 1);
  CHECK(reason(ic.rejected_by_reason, "implausible_time") == 1);
  CHECK(rig.daemon->counters().positions == 1);
}

TEST_CASE("A navigation flood over an input's frame rate is dropped as rate_limited", "[daemon]") {
  UdpRig rig(20.0);
  const UtcNs now = rig.real.now_utc_ns();
  // 100 datagrams at once (well within a socket's buffer): one second's worth (20) passes.
  for (int k = 0; k < 100; ++k) rig.send(gga_at(now + k * 1'000'000LL));
  const daemon::InputCounters ic = rig.wait_for(100);
  CHECK(ic.accepted + ic.rejected == 100);
  CHECK(ic.accepted >= 20);
  CHECK(ic.accepted < 100);
  CHECK(reason(ic.rejected_by_reason, "rate_limited") == ic.rejected);
  CHECK(ic.rejected > 0);
}

TEST_CASE("An input whose time jumps back restarts the navigation once the jump is confirmed",
          "[daemon]") {
  UdpRig rig;
  const UtcNs now = rig.real.now_utc_ns();
  rig.send(gga_at(now - 2'000'000'000LL));
  rig.send(gga_at(now - 1'000'000'000LL));
  REQUIRE(rig.wait_for(2).accepted == 2);
  // The source's time goes back by an hour: four rejected, the fifth confirms the jump.
  constexpr UtcNs kHour = 3600LL * 1'000'000'000LL;
  for (int k = 0; k < 7; ++k) rig.send(gga_at(now - kHour + k * 100'000'000LL));
  const daemon::InputCounters ic = rig.wait_for(9);
  CHECK(reason(ic.rejected_by_reason, "implausible_time") == 4);
  CHECK(ic.accepted == 5);
  CHECK(ic.time_jumps == 1);
  CHECK(rig.daemon->counters().nav_restarts == 1);
  CHECK(rig.daemon->counters().nav_out_of_order == 0);
  CHECK(rig.nav->position_count() == 3);  // the jumped source's samples, in order
  CHECK(rig.nav->position_newest_utc_ns() / 10'000'000 == (now - kHour + 600'000'000LL) / 10'000'000);
}

TEST_CASE("navigation.max_time_offset_s and an input's max_frames_per_s and multicast interface "
          "parse, with their defaults",
          "[daemon]") {
  const std::string base = R"(terrain:
  file: t.tif
navigation:
  inputs:
    - name: gnss
      type: udp
      listen_port: 5602
)";
  const DaemonConfig d = daemon::parse_config(base, "nav.yaml", ".");
  CHECK(d.navigation.max_time_offset_s == 5.0);
  CHECK(d.navigation.inputs[0].max_time_offset_s == 5.0);
  CHECK(d.navigation.inputs[0].max_frames_per_s == 2000.0);
  CHECK(d.navigation.inputs[0].multicast_interface_address.empty());

  std::string text = base;
  text.replace(text.find("navigation:\n") + 12, 0, "  max_time_offset_s: 30\n");
  text += "      max_frames_per_s: 0\n      multicast_group: 239.1.1.1\n"
          "      multicast_interface_address: 10.0.0.5\n";
  const DaemonConfig c = daemon::parse_config(text, "nav.yaml", ".");
  CHECK(c.navigation.max_time_offset_s == 30.0);
  CHECK(c.navigation.inputs[0].max_time_offset_s == 30.0);
  CHECK(c.navigation.inputs[0].max_frames_per_s == 0.0);
  CHECK(c.navigation.inputs[0].multicast_interface_address == "10.0.0.5");

  // An interface without a group is an error naming the key.
  std::string bad = base + "      multicast_interface_address: 10.0.0.5\n";
  CHECK_THROWS_WITH(daemon::parse_config(bad, "nav.yaml", "."),
                    Catch::Contains("nav.yaml") &&
                        Catch::Contains("navigation.inputs[0].multicast_interface_address"));
}

namespace {

constexpr int kSkipExit = 77;

/// In a child process, inside a network namespace of its own with a veth pair (v0 10.200.0.1,
/// v1 10.200.0.2) and the multicast route on lo: a UDP input joins 239.1.2.3 on v0 and a
/// sender on v1 sends it a GGA. 0 when it arrived.
int multicast_interface_child() {
  if (::unshare(CLONE_NEWNET) != 0) return kSkipExit;
  if (std::system("ip link set lo up && ip link add v0 type veth peer name v1 && "
                  "ip addr add 10.200.0.1/24 dev v0 && ip addr add 10.200.0.2/24 dev v1 && "
                  "ip link set v0 up && ip link set v1 up && "
                  "ip route add 224.0.0.0/4 dev lo && "
                  // v1's datagrams arrive on v0 from an address of this host: let them in.
                  "sysctl -qw net.ipv4.conf.v0.accept_local=1 net.ipv4.conf.all.rp_filter=0 "
                  "net.ipv4.conf.v0.rp_filter=0") != 0)
    return kSkipExit;
  daemon::set_log_level(daemon::LogLevel::off);
  boost::asio::io_context io;
  daemon::RealClock real;
  auto nav = std::make_shared<sim::NavBuffer>(4096, 1.0);
  Daemon d(io, real, DaemonConfig{}, std::make_unique<test::FlatEngine>(nav), nav,
           model::Installation{}, model::SoundVelocityProfile{});
  daemon::InputConfig in;
  in.name = "mc";
  in.type = daemon::InputType::udp;
  in.listen = {"0.0.0.0", 0};
  in.multicast_group = "239.1.2.3";
  in.multicast_interface_address = "10.200.0.1";  // v0; the route alone would pick lo
  auto input = daemon::make_input(io, d.sonar_clock(), in, d, "mc.yaml", 0);
  namespace ip = boost::asio::ip;
  ip::udp::socket tx(io, ip::udp::v4());
  tx.set_option(ip::multicast::outbound_interface(ip::make_address_v4("10.200.0.2")));
  tx.set_option(ip::multicast::enable_loopback(false));
  const ip::udp::endpoint group{ip::make_address("239.1.2.3"), daemon::udp_input_port(*input)};
  const std::string fix = gga_at(real.now_utc_ns());
  std::uint64_t accepted = 0;
  for (int i = 0; i < 100 && accepted == 0; ++i) {
    tx.send_to(boost::asio::buffer(fix), group);
    io.run_for(std::chrono::milliseconds(20));
    accepted = input->counters().accepted;
  }
  input->close();
  return accepted > 0 ? 0 : 10;
}

}  // namespace

TEST_CASE("A UDP input joins its multicast group on the chosen interface", "[daemon]") {
  const int status = test::exit_status_in_child(multicast_interface_child);
  if (status == kSkipExit) {
    MBEMU_SKIP("network namespaces or veth pairs are not available here");
  }
  CHECK(status == 0);
}
