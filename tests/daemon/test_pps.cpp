// 1PPS with ZDA for the sonar clock: on simulated time, with a fake edge source behind the
// PpsEdgeSource interface, edges at the reference's whole seconds make the offset exact where the
// ZDA's own arrival is 150 ms late; edges that stop fall back to ZDA alone; a ZDA without its
// edge, an edge without its ZDA and a stray edge leave the clock alone; the clock records the
// outputs write (decoded with the codecs) say whether 1PPS is in use. The pps key is checked like
// every other key, and on a pty (no modem lines) pps: dcd is reported unavailable, never fatal.

#include "src/daemon/asio.hpp"  // first: see its comment

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive, see test_svp_sources
#endif

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "drivers/transports.hpp"
#include "protocols/codec.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/config.hpp"
#include "tests/daemon/config_support.hpp"
#include "src/daemon/daemon.hpp"
#include "src/daemon/inputs.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/outputs.hpp"
#include "src/model/config_error.hpp"
#include "tests/daemon/doubles.hpp"
#include "tests/daemon/e2e_support.hpp"
#include "tests/skip.hpp"

using mbemu::daemon::ClockSource;
using mbemu::daemon::Daemon;
using mbemu::daemon::DaemonConfig;
using mbemu::daemon::SimulatedClock;
using mbemu::model::ConfigError;
using mbemu::model::UtcNs;
namespace test = mbemu::test;

namespace {

constexpr UtcNs kT0 = 1'700'000'000LL * 1'000'000'000LL;
constexpr UtcNs kMs = 1'000'000;
constexpr UtcNs kSecond = 1'000 * kMs;
constexpr UtcNs kAheadNs = 2'500 * kMs;   // the reference (true time) is local + 2.5 s
constexpr UtcNs kZdaLateNs = 150 * kMs;   // each ZDA arrives 150 ms after its second began

/// An edge source a test fires by hand.
class FakeEdges final : public mbemu::drivers::PpsEdgeSource {
 public:
  explicit FakeEdges(bool available = true) : available_(available) {}
  bool start(Handlers handlers, std::string& why) override {
    if (!available_) {
      why = "this fake has no modem lines";
      return false;
    }
    handlers_ = std::move(handlers);
    return true;
  }
  void stop() noexcept override {
    handlers_ = {};
    stopped = true;
  }
  void edge(UtcNs t_local_ns) {
    if (handlers_.edge) handlers_.edge(t_local_ns);
  }
  bool stopped = false;

 private:
  bool available_;
  Handlers handlers_;
};

using LogCapture = mbemu::test::LogCapture;

/// What happens on the line, in local time: edges, and ZDA (arrival, stated time).
struct Plan {
  std::vector<UtcNs> edges_local;
  std::vector<std::pair<UtcNs, UtcNs>> zda_local_and_stated;
};

/// The reference's whole seconds S = kT0 + 3 s + k s for k in [first, last): an edge at S's local
/// time and a ZDA stating S that arrives kZdaLateNs later, except the ones left out.
Plan every_second(int first, int last, bool edges = true, const std::vector<int>& no_edge = {},
                  const std::vector<int>& no_zda = {}) {
  Plan p;
  for (int k = first; k < last; ++k) {
    const UtcNs second = kT0 + 3 * kSecond + k * kSecond;
    const UtcNs local = second - kAheadNs;
    if (edges && std::find(no_edge.begin(), no_edge.end(), k) == no_edge.end())
      p.edges_local.push_back(local);
    if (std::find(no_zda.begin(), no_zda.end(), k) == no_zda.end())
      p.zda_local_and_stated.emplace_back(local + kZdaLateNs, second);
  }
  return p;
}

/// A daemon on simulated local time with the ZDA input "gnss" (serial, pps: dcd or none), a
/// fake edge source behind a PpsWatch, and KMALL and .all recordings of what it sends.
struct PpsRig {
  boost::asio::io_context io;
  SimulatedClock local{kT0};
  std::shared_ptr<mbemu::sim::NavBuffer> nav = std::make_shared<mbemu::sim::NavBuffer>(4096, 1.0);
  std::unique_ptr<Daemon> daemon;
  FakeEdges* edges = nullptr;  // owned by `watch`
  std::unique_ptr<mbemu::daemon::PpsWatch> watch;
  std::filesystem::path dir = test::temp_dir("mbemud-pps");
  std::vector<double> offset_after_zda_s;  ///< the daemon's offset after each ZDA
  std::vector<bool> pps_after_zda;
  UtcNs next_nav = kT0;

  explicit PpsRig(bool pps, int window = 4) {
    DaemonConfig cfg;
    cfg.ping.interval_s = 0.05;
    cfg.navigation.stale_after_s = 0.5;
    cfg.clock.source = ClockSource::zda;
    cfg.clock.zda_input = "gnss";
    cfg.clock.window = window;
    cfg.clock.max_step_s = 0.1;
    mbemu::daemon::InputConfig in;
    in.name = "gnss";
    in.type = mbemu::daemon::InputType::serial;
    in.device = "/dev/fake";
    in.pps = pps ? mbemu::daemon::PpsLine::dcd : mbemu::daemon::PpsLine::none;
    cfg.navigation.inputs.push_back(in);
    mbemu::model::SoundVelocityProfile svp;
    svp.points = {{0.0, 1490.0, 0, 0}, {100.0, 1480.0, 0, 0}};
    daemon = std::make_unique<Daemon>(io, local, cfg, std::make_unique<test::FlatEngine>(nav),
                                      nav, mbemu::model::Installation{}, svp);
    mbemu::daemon::RecordingConfig rec;
    rec.enabled = true;
    rec.directory = dir.string();
    daemon->add_output(mbemu::daemon::make_recording_output(
        mbemu::protocols::kmall_codec(), rec, "TEST", daemon->sonar_clock(), "test.yaml",
        test::kSimTimeRecordingQueue));
    daemon->add_output(mbemu::daemon::make_recording_output(
        mbemu::protocols::all_codec(), rec, "TEST", daemon->sonar_clock(), "test.yaml",
        test::kSimTimeRecordingQueue));
    auto fake = std::make_unique<FakeEdges>();
    edges = fake.get();
    watch = std::make_unique<mbemu::daemon::PpsWatch>(std::move(fake), *daemon, "gnss");
    REQUIRE(watch->start());
    daemon->start();
  }
  ~PpsRig() {
    watch->close();
    // The recordings' writer threads may still be writing: the daemon (and its outputs) go
    // first, then the folder.
    watch.reset();
    daemon.reset();
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
  }
  PpsRig(const PpsRig&) = delete;
  PpsRig& operator=(const PpsRig&) = delete;

  void advance(UtcNs t) {
    local.advance_to(t, [&] { test::settle(io, *daemon); });
  }
  /// Runs the plan's events up to local time t, with navigation (stamped on the sonar's time,
  /// as a GNSS states true time) every 100 ms.
  void run_to(UtcNs t, const Plan& plan) {
    std::size_t e = 0;
    std::size_t z = 0;
    while (e < plan.edges_local.size() && plan.edges_local[e] < local.now_utc_ns()) ++e;
    while (z < plan.zda_local_and_stated.size() &&
           plan.zda_local_and_stated[z].first < local.now_utc_ns())
      ++z;
    for (;;) {
      const UtcNs te = e < plan.edges_local.size() ? plan.edges_local[e] : t + 1;
      const UtcNs tz = z < plan.zda_local_and_stated.size() ? plan.zda_local_and_stated[z].first
                                                            : t + 1;
      const UtcNs next = std::min({next_nav, te, tz});
      if (next > t) break;
      advance(next);
      if (next == next_nav) {
        mbemu::test::feed_fix(*daemon, daemon->sonar_clock().now_utc_ns());
        next_nav += 100 * kMs;
      } else if (next == te) {
        edges->edge(local.now_utc_ns());
        ++e;
      } else {
        mbemu::model::ClockSample c;
        c.t_utc_ns = plan.zda_local_and_stated[z].second;
        c.t_received_utc_ns = daemon->sonar_clock().now_utc_ns();  // as an input stamps it
        c.raw_sentence = "$GPZDA";
        daemon->clock(c, "gnss");
        offset_after_zda_s.push_back(daemon->clock_offset_s());
        pps_after_zda.push_back(daemon->pps_in_use());
        ++z;
      }
    }
    advance(t);
    test::settle(io, *daemon);
  }
  /// Shuts down (recordings complete) and returns the clock records of one recording.
  std::vector<mbemu::model::ClockSample> clock_records(const mbemu::protocols::Codec& codec,
                                                       const std::string& ext) {
    if (!daemon->shut_down()) {
      daemon->shutdown({});
      test::settle(io, *daemon);
      io.poll();
    }
    REQUIRE(daemon->shut_down());
    const auto f = test::only_file(dir, ext);
    REQUIRE_FALSE(f.empty());
    std::vector<mbemu::model::ClockSample> out;
    for (const auto& d : test::decode_all(codec, test::read_file(f)))
      if (const auto* c = std::get_if<mbemu::model::ClockSample>(&d.record)) out.push_back(*c);
    return out;
  }
};

ConfigError reject(const std::string& text) { return mbemu::test::config_rejection(text, "pps.yaml"); }

// Line numbers matter: the tests below name them.
const char* const kPpsConfig = R"(terrain:
  file: t.bag
navigation:
  inputs:
    - name: gnss
      type: serial
      device: /dev/ttyS0
      pps: dcd
    - name: ins
      type: udp
      listen_port: 5602
clock:
  source: zda
  zda_input: gnss
)";

std::string pps_config_with(const std::string& from, const std::string& to) {
  std::string s = kPpsConfig;
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  s.replace(at, from.size(), to);
  return s;
}

}  // namespace

TEST_CASE("1PPS edges with ZDA 150 ms late give the offset to better than 1 ms", "[daemon]") {
  LogCapture log;
  const Plan plan = every_second(0, 8);
  PpsRig with_pps(true);
  with_pps.run_to(kT0 + 8 * kSecond, plan);
  PpsRig zda_only(false);
  zda_only.run_to(kT0 + 8 * kSecond, plan);

  // ZDA alone: its arrival is 150 ms after the second it names.
  CHECK(zda_only.daemon->clock_offset_s() == Approx(2.35).margin(1e-6));
  CHECK_FALSE(zda_only.daemon->pps_in_use());
  // With the edges: the offset is the named second minus the edge.
  CHECK(with_pps.daemon->clock_offset_s() == Approx(2.5).margin(1e-3));
  CHECK(with_pps.daemon->pps_in_use());
  CHECK(with_pps.daemon->status_line().find("clock zda+pps +2.500 s") != std::string::npos);
  CHECK(zda_only.daemon->status_line().find("clock zda +2.350 s") != std::string::npos);
  // The first edge has no edge before it (off the grid): its ZDA is a ZDA-alone sample; from the
  // second edge on every ZDA is paired (1PPS in use, the window restarts) and the third paired
  // one sets the clock.
  const auto& c = with_pps.daemon->clock_discipline()->counters();
  CHECK(c.pps_edges == 8);
  CHECK(c.pps_off_grid == 1);
  CHECK(c.pps_used == 7);
  CHECK(c.zda_unpaired == 0);
  REQUIRE(with_pps.offset_after_zda_s.size() == 8);
  for (std::size_t k = 0; k < 3; ++k) CHECK(with_pps.offset_after_zda_s[k] == 0.0);
  for (std::size_t k = 3; k < 8; ++k) CHECK(with_pps.offset_after_zda_s[k] == Approx(2.5).margin(1e-3));
  CHECK(log.count("1PPS on gnss in use") == 1);

  // The clock records say so: KMALL #SCL status and the .all 'C' PPS flag.
  const auto scl = with_pps.clock_records(mbemu::protocols::kmall_codec(), ".kmall");
  REQUIRE(scl.size() == 8);
  CHECK_FALSE(scl.front().pps_in_use);
  for (std::size_t k = 1; k < scl.size(); ++k) {
    CHECK(scl[k].pps_in_use);
    // Once the clock is set: stated time, the reference's second; header, its arrival on the
    // sonar's (exact) time. (Before, the two lie 2.35 s apart: beyond what #SCL can state.)
    if (k < 3) continue;
    CHECK(scl[k].t_utc_ns == kT0 + 3 * kSecond + static_cast<UtcNs>(k) * kSecond);
    CHECK(scl[k].t_received_utc_ns - scl[k].t_utc_ns == kZdaLateNs);
  }
  const auto all_c = with_pps.clock_records(mbemu::protocols::all_codec(), ".all");
  REQUIRE_FALSE(all_c.empty());
  CHECK(all_c.back().pps_in_use);
  CHECK(std::count_if(all_c.begin(), all_c.end(), [](const auto& r) { return r.pps_in_use; }) == 7);
  for (const auto& r : zda_only.clock_records(mbemu::protocols::kmall_codec(), ".kmall"))
    CHECK_FALSE(r.pps_in_use);
}

TEST_CASE("Edges that stop fall back to ZDA alone, and the status says so", "[daemon]") {
  LogCapture log;
  PpsRig rig(true);
  // Edges for the first 6 s, then ZDA alone for 6 s more.
  Plan plan = every_second(0, 6);
  const Plan later = every_second(6, 12, false);
  plan.zda_local_and_stated.insert(plan.zda_local_and_stated.end(),
                                   later.zda_local_and_stated.begin(),
                                   later.zda_local_and_stated.end());
  rig.run_to(kT0 + 6 * kSecond, plan);
  CHECK(rig.daemon->pps_in_use());
  CHECK(rig.daemon->clock_offset_s() == Approx(2.5).margin(1e-3));
  rig.run_to(kT0 + 15 * kSecond, plan);
  CHECK_FALSE(rig.daemon->pps_in_use());
  CHECK(log.count("1PPS on gnss lost") == 1);
  CHECK(log.count("1PPS on gnss in use") == 1);
  // Back on the ZDA's own arrival (150 ms late, stepped: above max_step_s 0.1 s) after three
  // consistent ZDA alone.
  CHECK(rig.daemon->clock_offset_s() == Approx(2.35).margin(1e-6));
  CHECK(rig.daemon->status_line().find("clock zda +2.350 s") != std::string::npos);
  // The last edge was at local 5.5 s; the ZDA at 6.65 s still finds it fresh (1.15 s) but has
  // no edge of its own, as has the one at 7.65 s (2.15 s: stale, so the fall-back happens).
  const auto& c = rig.daemon->clock_discipline()->counters();
  CHECK(c.zda_unpaired == 1);
  REQUIRE(rig.pps_after_zda.size() == 12);
  for (std::size_t k = 1; k < 7; ++k) CHECK(rig.pps_after_zda[k]);
  for (std::size_t k = 7; k < 12; ++k) CHECK_FALSE(rig.pps_after_zda[k]);
  const auto scl = rig.clock_records(mbemu::protocols::kmall_codec(), ".kmall");
  REQUIRE(scl.size() == 12);
  CHECK(scl[5].pps_in_use);
  CHECK(scl[6].pps_in_use);  // the unpaired one, while 1PPS was still in use
  CHECK_FALSE(scl[7].pps_in_use);
  CHECK_FALSE(scl.back().pps_in_use);
}

TEST_CASE("A ZDA without its edge, an edge without its ZDA or a stray edge leave the clock alone",
          "[daemon]") {
  LogCapture log;
  PpsRig rig(true, 1);  // a window of one: an unpaired ZDA used would show at once
  // No edge for second 4 (its ZDA comes), no ZDA for second 7 (its edge comes), and a stray
  // edge 100 ms into second 9, between that second's edge and its ZDA.
  Plan plan = every_second(0, 14, true, {4}, {7});
  plan.edges_local.push_back(kT0 + 3 * kSecond + 9 * kSecond + 100 * kMs - kAheadNs);
  std::sort(plan.edges_local.begin(), plan.edges_local.end());
  rig.run_to(kT0 + 14 * kSecond, plan);
  // Once 1PPS is in use (the second ZDA), the offset never leaves the edges' value.
  REQUIRE(rig.offset_after_zda_s.size() == 13);
  for (std::size_t k = 1; k < rig.offset_after_zda_s.size(); ++k)
    CHECK(rig.offset_after_zda_s[k] == Approx(2.5).margin(1e-6));
  for (std::size_t k = 1; k < rig.pps_after_zda.size(); ++k) CHECK(rig.pps_after_zda[k]);
  const auto& c = rig.daemon->clock_discipline()->counters();
  // Off the grid: the first edge (none before it) and the stray one. The edge of second 5 is
  // 2 s after the trusted one of second 3, so on the grid.
  CHECK(c.pps_edges == 14);
  CHECK(c.pps_off_grid == 2);
  // Unpaired: the ZDA of second 4 (its edge missing). The ZDA of second 9 pairs with its own
  // trusted edge, not the stray one after it.
  CHECK(c.zda_unpaired == 1);
  CHECK(c.pps_used == 13 - 1 - 1);
  CHECK(c.steps == 2);  // ZDA alone first, then the edges
  CHECK(log.count("1PPS on gnss lost") == 0);
}

TEST_CASE("Edges before any ZDA, or ZDA before any edge, do not set the clock wrongly",
          "[daemon]") {
  LogCapture log;
  SECTION("edges alone") {
    PpsRig rig(true);
    rig.run_to(kT0 + 5 * kSecond, Plan{every_second(0, 5).edges_local, {}});
    CHECK(rig.daemon->clock_discipline()->counters().pps_edges == 5);
    CHECK(rig.daemon->clock_offset_s() == 0.0);
    CHECK_FALSE(rig.daemon->pps_in_use());
    CHECK(rig.daemon->status_line().find("clock zda (none yet)") != std::string::npos);
  }
  SECTION("ZDA alone on a line with pps: dcd") {
    PpsRig rig(true);
    rig.run_to(kT0 + 5 * kSecond, every_second(0, 5, false));
    CHECK(rig.daemon->clock_discipline()->counters().zda_used == 5);
    CHECK(rig.daemon->clock_discipline()->counters().pps_used == 0);
    CHECK(rig.daemon->clock_offset_s() == Approx(2.35).margin(1e-6));
    CHECK_FALSE(rig.daemon->pps_in_use());
  }
}

TEST_CASE("An edge source that cannot start is logged once and the clock runs on ZDA",
          "[daemon]") {
  LogCapture log;
  PpsRig rig(true);
  auto fake = std::make_unique<FakeEdges>(false);
  mbemu::daemon::PpsWatch watch(std::move(fake), *rig.daemon, "gnss");
  CHECK_FALSE(watch.start());
  CHECK_FALSE(watch.available());
  CHECK(log.count("input gnss: 1PPS unavailable (this fake has no modem lines)") == 1);
}

TEST_CASE("Bad pps keys are errors naming the file, line and key", "[daemon]") {
  const DaemonConfig ok = mbemu::daemon::parse_config(kPpsConfig, "pps.yaml", "/etc/mbemu");
  CHECK(ok.navigation.inputs[0].pps == mbemu::daemon::PpsLine::dcd);
  CHECK(ok.navigation.inputs[1].pps == mbemu::daemon::PpsLine::none);
  const DaemonConfig no_pps =
      mbemu::daemon::parse_config(pps_config_with("      pps: dcd\n", ""), "pps.yaml", "/etc/mbemu");
  CHECK(no_pps.navigation.inputs[0].pps == mbemu::daemon::PpsLine::none);

  const auto value = reject(pps_config_with("pps: dcd", "pps: cts"));
  CHECK(value.file() == "pps.yaml");
  CHECK(value.key() == "navigation.inputs[0].pps");
  CHECK(value.line() == 8);
  CHECK(std::string(value.what()).find("cts") != std::string::npos);

  const auto udp = reject(pps_config_with("listen_port: 5602", "listen_port: 5602\n      pps: dcd"));
  CHECK(udp.key() == "navigation.inputs[1].pps");
  CHECK(udp.line() == 12);
  CHECK(std::string(udp.what()).find("only serial inputs") != std::string::npos);

  const auto system = reject(pps_config_with("source: zda", "source: system"));
  CHECK(system.key() == "navigation.inputs[0].pps");
  CHECK(system.line() == 8);
  CHECK(std::string(system.what()).find("clock.source: zda") != std::string::npos);

  const auto other = reject(pps_config_with("zda_input: gnss", "zda_input: ins"));
  CHECK(other.key() == "navigation.inputs[0].pps");
  CHECK(other.line() == 8);
  CHECK(std::string(other.what()).find("clock.zda_input: gnss") != std::string::npos);

  const auto two = reject(pps_config_with(
      "    - name: ins\n      type: udp\n      listen_port: 5602\n",
      "    - name: ins\n      type: serial\n      device: /dev/ttyS1\n      pps: dcd\n"));
  CHECK(two.key() == "navigation.inputs[1].pps");
  CHECK(two.line() == 12);
  CHECK(std::string(two.what()).find("only one input") != std::string::npos);
}

TEST_CASE("pps: dcd on a pty (no modem lines) is logged as unavailable and the line still reads",
          "[daemon]") {
  LogCapture log;
  const auto dir = test::temp_dir("mbemud-pps-pty");
  const test::SocatPair pty(dir);
  if (!pty.installed()) {
    MBEMU_SKIP("socat is not installed");
  }
  REQUIRE(pty.ok());
  const std::string& a = pty.a();
  const std::string& b = pty.b();

  std::string text = kPpsConfig;
  text.replace(text.find("/dev/ttyS0"), 10, a);
  const DaemonConfig cfg = mbemu::daemon::parse_config(text, "pps.yaml", dir.string());

  // The daemon core on the real clock with the real serial input and its DCD watch.
  boost::asio::io_context io;
  mbemu::daemon::RealClock real;
  auto nav = std::make_shared<mbemu::sim::NavBuffer>(4096, 1.0);
  Daemon daemon(io, real, cfg, std::make_unique<test::FlatEngine>(nav), nav,
                mbemu::model::Installation{}, mbemu::model::SoundVelocityProfile{});
  auto input = mbemu::daemon::make_input(io, daemon.sonar_clock(), cfg.navigation.inputs[0],
                                         daemon, "pps.yaml", 0);
  CHECK(log.count("input gnss: 1PPS unavailable") == 1);
  CHECK(log.count("TIOCMGET") == 1);

  // ZDA over the line still reaches the clock discipline (from its arrival).
  const int fd = ::open(b.c_str(), O_WRONLY | O_NOCTTY);
  REQUIRE(fd >= 0);
  // Today's date: a ZDA far from the sonar clock would be implausible (navigation.max_time_offset_s).
  const mbemu::model::UtcNs now = test::system_utc_ns();
  const mbemu::model::CivilTime today = mbemu::model::to_civil(now);
  char date[16];
  std::snprintf(date, sizeof date, ",%02d,%02d,%04d", today.day, today.month, today.year);
  const std::string zda = test::nmea("GPZDA," + test::nmea_time(now) + date + ",00,00");
  REQUIRE(::write(fd, zda.data(), zda.size()) == static_cast<ssize_t>(zda.size()));
  for (int i = 0; i < 200 && daemon.clock_discipline()->counters().zda_used == 0; ++i)
    io.run_for(std::chrono::milliseconds(10));
  CHECK(daemon.clock_discipline()->counters().zda_used == 1);
  CHECK(daemon.clock_discipline()->counters().pps_edges == 0);
  CHECK_FALSE(daemon.pps_in_use());
  input->close();
  input.reset();
  ::close(fd);
  std::filesystem::remove_all(dir);
}

TEST_CASE("A DCD watch that cannot open its device says why", "[daemon]") {
  boost::asio::io_context io;
  mbemu::drivers::DcdPpsSource src(io, "/nonexistent/ttyPPS", [] { return std::int64_t{0}; });
  std::string why;
  CHECK_FALSE(src.start({}, why));
  CHECK(why.find("cannot open /nonexistent/ttyPPS") != std::string::npos);
  src.stop();  // harmless when never started
}

TEST_CASE("A DCD watch blocked on a real serial port stops when asked", "[daemon]") {
  // Needs a serial port whose modem lines can be read (skipped elsewhere): the watcher thread
  // then waits in TIOCMIWAIT with no edge coming, and stop() must interrupt it.
  const char* const device = "/dev/ttyS0";
  const int probe = ::open(device, O_RDWR | O_NOCTTY | O_NONBLOCK);
  int bits = 0;
  const bool usable = probe >= 0 && ::ioctl(probe, TIOCMGET, &bits) == 0;
  if (probe >= 0) ::close(probe);
  if (!usable) {
    MBEMU_SKIP(device << " cannot be opened or has no modem lines");
  }
  boost::asio::io_context io;
  int edges = 0;
  std::vector<std::string> notes;
  {
    mbemu::drivers::DcdPpsSource src(io, device, [] { return std::int64_t{1}; });
    std::string why;
    mbemu::drivers::PpsEdgeSource::Handlers h;
    h.edge = [&](std::int64_t) { ++edges; };
    h.note = [&](const std::string& n) { notes.push_back(n); };
    REQUIRE(src.start(std::move(h), why));
    io.run_for(std::chrono::milliseconds(50));
    src.stop();
    CHECK_FALSE(src.detached());  // the thread answered the stop and was joined
    src.stop();                   // idempotent
  }
  io.poll();  // nothing posted before the stop may call the handler after it
  CHECK(edges == 0);
  for (const auto& n : notes) WARN("1PPS note: " << n);  // e.g. a driver without TIOCMIWAIT
}
