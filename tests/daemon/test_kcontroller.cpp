// The K-Controller port and Kongsberg profile input: the command handler on its own (hooks
// recorded), the whole path on loopback with the daemon on simulated time (S01 in, used from
// the next ping, #SVP and 'U' back; $KSSIS 457/458/454/456; $SMR20; unknown codes counted), and
// the KMALL output's #IIP/#IOP schedule.

#include "src/daemon/asio.hpp"  // first: see its comment

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive, see test_svp_sources
#endif

#include <catch2/catch.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "protocols/codec.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/daemon.hpp"
#include "src/daemon/kcontroller.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/mbemud.hpp"
#include "src/daemon/outputs.hpp"
#include "src/daemon/svp_sources.hpp"
#include "tests/daemon/config_support.hpp"
#include "tests/daemon/doubles.hpp"
#include "tests/daemon/e2e_support.hpp"
#include "tests/daemon/kongsberg_samples.hpp"

namespace asio = boost::asio;
using asio::ip::udp;
using mbemu::daemon::KongsbergCommands;
using Reason = mbemu::daemon::KongsbergCommands::Reason;
using mbemu::model::UtcNs;
namespace test = mbemu::test;

namespace {

constexpr UtcNs kT0 = 1'700'000'000LL * 1'000'000'000LL;
constexpr UtcNs kMs = 1'000'000LL;

const std::string& kS01 = test::kSsmS01;
const std::string kSmr20 = "$SMR20,EMX=2040,*25\\\r\n";  // checksum computed with Python

struct Quiet {
  Quiet() { mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::error); }
  ~Quiet() { mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::info); }
};

struct Recorded {
  std::vector<bool> pinging;
  std::vector<mbemu::model::SoundVelocityProfile> svps;
  int resends = 0;
  int rejected_svps = 0;
};

KongsbergCommands recording_commands(Recorded& r, bool with_recording_hook) {
  mbemu::daemon::KControllerHooks h;
  h.set_pinging = [&r](bool on) { r.pinging.push_back(on); };
  h.pinging = [] { return true; };
  h.push_svp = [&r](mbemu::model::SoundVelocityProfile p, const std::string&) {
    r.svps.push_back(std::move(p));
  };
  h.svp_rejected = [&r] { ++r.rejected_svps; };
  h.resend_installation_and_svp = [&r] { ++r.resends; };
  if (with_recording_hook) h.set_recording = [](bool) {};
  h.data_destination = {"225.1.20.40", 6020};
  h.command_port = 14002;
  mbemu::daemon::SounderIdentity who{"EM2040_1", "EM2040", 2040, 1, "EM2040 (mbemu)"};
  return KongsbergCommands(std::move(h), std::move(who));
}

/// Every KMALL (or .all) datagram waiting on `rx`, decoded, in arrival order. A .all UDP payload
/// starts at STX: the file's 4-byte length is put in front for the decoder.
std::vector<mbemu::protocols::Decoded> drain(udp::socket& rx, const mbemu::protocols::Codec& codec) {
  const bool all = &codec == &mbemu::protocols::all_codec();
  std::vector<mbemu::protocols::Decoded> out;
  std::array<std::uint8_t, 65536 + 4> buf{};
  rx.non_blocking(true);
  for (int i = 0; i < 100'000; ++i) {
    boost::system::error_code ec;
    const std::size_t n = rx.receive(asio::buffer(buf.data() + 4, 65536), 0, ec);
    if (ec) break;
    for (std::size_t b = 0; b < 4; ++b) buf[b] = static_cast<std::uint8_t>(n >> (8 * b));
    const std::span<const std::uint8_t> bytes(buf.data() + (all ? 0 : 4), n + (all ? 4 : 0));
    for (auto& d : test::decode_all(codec, bytes)) out.push_back(std::move(d));
  }
  return out;
}

int count_type(const std::vector<mbemu::protocols::Decoded>& ds, const std::string& type) {
  int n = 0;
  for (const auto& d : ds) n += d.info.type == type ? 1 : 0;
  return n;
}

}  // namespace

TEST_CASE("K-Controller commands act through the hooks and answer as K-Controller does",
          "[daemon]") {
  const Quiet quiet;
  Recorded r;
  KongsbergCommands k = recording_commands(r, false);
  std::string reply;
  REQUIRE(k.handle("$KSSIS,457,EM2040_1", "t", reply));
  REQUIRE(k.handle("$KSSIS,458,EM2040_1\r\n", "t", reply));
  CHECK(r.pinging == std::vector<bool>{false, true});
  CHECK(reply.empty());

  REQUIRE(k.handle("$KSSIS,454,EM2040_1\n\r", "t", reply));  // as SSM sends it
  CHECK(r.resends == 1);
  REQUIRE(k.handle("$KSSIS,456,EM2040_1", "t", reply));
  CHECK(reply == "$KSSIS,455,EM2040_1,225.1.20.40,6020");
  REQUIRE(k.handle("$KSSIS,997", "t", reply));
  CHECK(reply.rfind("$KSSIS,12,NAME=EM2040_1~~", 0) == 0);
  CHECK(reply.find("~~IS_PINGING=1~~") != std::string::npos);
  CHECK(reply.find("~~CMDPORT_PORT=14002~~") != std::string::npos);
  CHECK(k.commands() == 5);

  // Unknown, malformed, other sounders, not emulated: counted, nothing called.
  REQUIRE(k.handle("$KSSIS,12345,EM2040_1", "t", reply));
  REQUIRE(k.handle("$KSSIS,start,EM2040_1", "t", reply));
  REQUIRE(k.handle("$KSSIS,458,EM712_1", "t", reply));
  REQUIRE(k.handle("$KSSIS,473,EM2040_1,ON", "t", reply));    // no recording hook
  REQUIRE(k.handle("$KSSIS,461,EM2040_1", "t", reply));       // no water column hook
  REQUIRE(k.handle("$GPGGA,whatever*00", "t", reply));
  CHECK(r.pinging.size() == 2);
  CHECK(k.rejected(Reason::unknown_code) == 1);
  CHECK(k.rejected(Reason::bad_field) == 1);
  CHECK(k.rejected(Reason::other_sounder) == 1);
  CHECK(k.rejected(Reason::not_emulated) == 2);
  CHECK(k.rejected(Reason::not_kongsberg) == 1);
  CHECK(k.counters().rejected == 6);
  // Text that is not Kongsberg's is left to the caller (the profile port's file formats).
  CHECK_FALSE(k.handle("0.0 1500\n100 1490\n", "t", reply));

  Recorded r2;
  KongsbergCommands k2 = recording_commands(r2, true);
  REQUIRE(k2.handle("$KSSIS,473,EM2040_1,ON", "t", reply));
  REQUIRE(k2.handle("$KSSIS,473,EM2040_1,MAYBE", "t", reply));
  CHECK(k2.commands() == 1);
  CHECK(k2.rejected(Reason::bad_argument) == 1);
}

TEST_CASE("Profile sentences are checked, applied and SIS 4's request answered", "[daemon]") {
  const Quiet quiet;
  Recorded r;
  KongsbergCommands k = recording_commands(r, false);
  std::string reply;
  REQUIRE(k.handle(kS01, "udp:x", reply));
  REQUIRE(r.svps.size() == 1);
  CHECK(r.svps[0].points.size() == 4);
  CHECK(r.svps[0].points[0].speed_m_s == Approx(1512.3));
  CHECK(k.profiles() == 1);

  std::string bad = kS01;
  bad[bad.find("1510.0")] = '2';
  REQUIRE(k.handle(bad, "udp:x", reply));
  // Parses, but depth goes backwards: refused by the profile check.
  const std::string backwards =
      "$MVS00,00000,0002,120000,01,01,2025,10.00,1500.0,,,5.00,1490.0,,,";
  unsigned sum = 0;
  for (char c : backwards.substr(1)) sum ^= static_cast<unsigned char>(c);
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X\r\n", sum);
  REQUIRE(k.handle(backwards + tail, "udp:x", reply));
  CHECK(r.svps.size() == 1);
  CHECK(r.rejected_svps == 2);
  CHECK(k.rejected(Reason::bad_checksum) == 1);
  CHECK(k.rejected(Reason::bad_profile) == 1);

  REQUIRE(k.handle(kSmr20, "udp:x", reply));
  CHECK(r.resends == 1);
  CHECK(k.requests() == 1);
  // SSM asks every model in turn; only ours answers.
  const std::string smr710 = "$SMR20,EMX=710,";
  unsigned s710 = 0;
  for (char c : smr710.substr(1)) s710 ^= static_cast<unsigned char>(c);
  std::snprintf(tail, sizeof tail, "*%02x\\\r\n", s710);
  REQUIRE(k.handle(smr710 + tail, "udp:x", reply));
  CHECK(r.resends == 1);
  CHECK(k.rejected(Reason::other_sounder) == 1);
}

TEST_CASE("KMALL UDP sends #IIP and #IOP at start, with the first ping, on a runtime change "
          "and periodically", "[daemon]") {
  const Quiet quiet;
  asio::io_context io;
  mbemu::daemon::SimulatedClock clock(kT0);
  udp::socket rx(io, {asio::ip::make_address("127.0.0.1"), 0});
  mbemu::daemon::UdpOutputConfig c;
  c.enabled = true;
  c.destination = {"127.0.0.1", rx.local_endpoint().port()};
  c.installation_interval_s = 1.0;
  auto out = mbemu::daemon::make_kmall_udp_output(io, c, clock, "kc.yaml");
  out->installation(mbemu::model::Installation{});
  clock.advance_to(kT0 + 3500 * kMs, [&] { io.poll(); });
  auto got = drain(rx, mbemu::protocols::kmall_codec());
  CHECK(count_type(got, "#IIP") == 4);  // start, 1 s, 2 s, 3 s
  CHECK(count_type(got, "#IOP") == 0);  // no ping has told the runtime settings yet

  mbemu::model::Ping p;
  p.t_utc_ns = kT0 + 3600 * kMs;
  p.max_coverage_port_deg = 70.0F;
  p.max_coverage_stbd_deg = 70.0F;
  p.soundings.resize(1);
  out->ping(p);  // first settings: both again
  p.t_utc_ns += 100 * kMs;
  out->ping(p);  // unchanged: nothing more
  p.max_coverage_port_deg = 45.0F;  // the operator narrows the swath
  p.t_utc_ns += 100 * kMs;
  out->ping(p);
  got = drain(rx, mbemu::protocols::kmall_codec());
  CHECK(count_type(got, "#MRZ") == 3);
  CHECK(count_type(got, "#IIP") == 2);
  CHECK(count_type(got, "#IOP") == 2);
  clock.advance_to(kT0 + 4500 * kMs, [&] { io.poll(); });
  got = drain(rx, mbemu::protocols::kmall_codec());
  CHECK(count_type(got, "#IIP") == 1);  // the 4 s one, now with its #IOP
  CHECK(count_type(got, "#IOP") == 1);
  out->close();
}

TEST_CASE("S01 on the profile port is used from the next ping and comes back as #SVP and 'U', and "
          "K-Controller stops and starts pinging", "[daemon]") {
  const Quiet quiet;
  asio::io_context io;
  mbemu::daemon::SimulatedClock clock(kT0);
  udp::socket kmall_rx(io, {asio::ip::make_address("127.0.0.1"), 0});
  udp::socket all_rx(io, {asio::ip::make_address("127.0.0.1"), 0});
  mbemu::daemon::DaemonConfig cfg;
  cfg.ping.interval_s = 0.1;
  cfg.outputs.kmall_udp.destination = {"127.0.0.1", kmall_rx.local_endpoint().port()};
  cfg.outputs.kmall_udp.installation_interval_s = 0.0;
  auto nav = std::make_shared<mbemu::sim::NavBuffer>();
  mbemu::model::SoundVelocityProfile svp;
  svp.points = {{0.0, 1480.0, 0, 0}, {100.0, 1470.0, 0, 0}};
  const mbemu::model::Installation inst;
  mbemu::daemon::Daemon daemon(io, clock, cfg, std::make_unique<test::FlatEngine>(nav, 0.1), nav,
                               inst, svp);
  daemon.add_output(mbemu::daemon::make_kmall_udp_output(io, cfg.outputs.kmall_udp, clock, "kc.yaml"));
  mbemu::daemon::UdpOutputConfig all;
  all.enabled = true;
  all.destination = {"127.0.0.1", all_rx.local_endpoint().port()};
  daemon.add_output(mbemu::daemon::make_all_udp_output(io, all, inst, "kc.yaml"));
  auto commands = mbemu::daemon::make_kongsberg_commands(cfg, inst, daemon);
  mbemu::daemon::SvpUdpListener listener(io, {"127.0.0.1", test::free_port(false)}, daemon,
                                         "kc.yaml", commands.get());
  mbemu::daemon::KControllerConfig kc;
  kc.bind = {"127.0.0.1", 0};
  mbemu::daemon::KControllerServer server(io, kc, *commands, "kc.yaml");

  udp::socket tx(io, {asio::ip::make_address("127.0.0.1"), 0});
  const udp::endpoint to_listener(asio::ip::make_address("127.0.0.1"), listener.port());
  const udp::endpoint to_server(asio::ip::make_address("127.0.0.1"), server.port());
  // Sends one datagram and runs the io until `done` (bounded).
  auto send_until = [&](const std::string& text, const udp::endpoint& to,
                        const std::function<bool()>& done) {
    tx.send_to(asio::buffer(text), to);
    for (int i = 0; i < 2000 && !done(); ++i) {
      io.run_for(std::chrono::milliseconds(1));
      io.restart();
    }
    REQUIRE(done());
  };

  UtcNs t_stop = 0;
  UtcNs t_start = 0;
  for (int k = 0; k <= 40; ++k) {
    const UtcNs t = kT0 + k * 100 * kMs;
    clock.advance_to(t, [&] { test::settle(io, daemon); });
    test::feed_fix(daemon, t);
    if (k == 1) daemon.start();
    if (k == 10) send_until(kS01, to_listener, [&] { return commands->profiles() == 1; });
    if (k == 20) {
      send_until("$KSSIS,457,EM2040_1", to_server, [&] { return !daemon.controls().pinging; });
      t_stop = t;
    }
    if (k == 30) {
      send_until("$KSSIS,458,EM2040_1", to_server, [&] { return daemon.controls().pinging; });
      t_start = t;
    }
    if (k == 35) {
      send_until("$KSSIS,454,EM2040_1", to_server, [&] { return commands->commands() == 3; });
      send_until(kSmr20, to_listener, [&] { return commands->requests() == 1; });
      send_until("$KSSIS,12345,EM2040_1", to_server,
                 [&] { return commands->rejected(Reason::unknown_code) == 1; });
    }
  }
  // 456: the multicast address comes back to the sender.
  std::array<char, 512> rbuf{};
  udp::endpoint from;
  tx.send_to(asio::buffer(std::string("$KSSIS,456,EM2040_1")), to_server);
  std::size_t got_n = 0;
  tx.async_receive_from(asio::buffer(rbuf), from,
                        [&](const boost::system::error_code& ec, std::size_t n) { got_n = ec ? 0 : n; });
  for (int i = 0; i < 2000 && got_n == 0; ++i) {
    io.run_for(std::chrono::milliseconds(1));
    io.restart();
  }
  CHECK(std::string(rbuf.data(), got_n) ==
        "$KSSIS,455,EM2040_1,127.0.0.1," + std::to_string(kmall_rx.local_endpoint().port()));
  daemon.shutdown({});
  test::settle(io, daemon);

  const auto kmall = drain(kmall_rx, mbemu::protocols::kmall_codec());
  // Arrival order: pings before the S01 were steered with 1480 m/s, those after it with 1512.3.
  bool new_svp_seen = false;
  int svps_1512 = 0;
  int mrz_before = 0;
  int mrz_after = 0;
  int mrz_while_stopped = 0;
  for (const auto& d : kmall) {
    REQUIRE(d.info.status == mbemu::protocols::DecodeStatus::ok);
    if (const auto* s = std::get_if<mbemu::model::SoundVelocityProfile>(&d.record)) {
      if (s->points.size() == 4 && s->points[0].speed_m_s == Approx(1512.3).margin(0.01)) {
        new_svp_seen = true;
        ++svps_1512;
      }
    }
    if (const auto* p = std::get_if<mbemu::model::Ping>(&d.record)) {
      if (new_svp_seen) {
        ++mrz_after;
        CHECK(p->sound_speed_at_tx_m_s == Approx(1512.3).margin(0.01));
      } else {
        ++mrz_before;
        CHECK(p->sound_speed_at_tx_m_s == Approx(1480.0).margin(0.01));
      }
      if (p->t_utc_ns > t_stop + 150 * kMs && p->t_utc_ns < t_start) ++mrz_while_stopped;
    }
  }
  CHECK(mrz_before >= 5);
  CHECK(mrz_after >= 10);
  CHECK(mrz_while_stopped == 0);
  CHECK(svps_1512 == 3);                   // on arrival, then on 454 and on $SMR20
  CHECK(count_type(kmall, "#IIP") == 4);   // start, first ping, 454, $SMR20
  CHECK(count_type(kmall, "#IOP") == 3);   // first ping, 454, $SMR20

  const auto dotall = drain(all_rx, mbemu::protocols::all_codec());
  int u_1512 = 0;
  for (const auto& d : dotall)
    if (const auto* s = std::get_if<mbemu::model::SoundVelocityProfile>(&d.record))
      if (!s->points.empty() && s->points[0].speed_m_s == Approx(1512.3).margin(0.05)) ++u_1512;
  CHECK(u_1512 == 3);
  CHECK(commands->rejected(Reason::unknown_code) == 1);
  CHECK(daemon.counters().svp_loads == 1);
  listener.stop();
  server.stop();
}

TEST_CASE("The kcontroller section defaults to 127.0.0.1:14002 and bad keys name file, line and key",
          "[daemon]") {
  const std::string base =
      "terrain: {file: t.tif}\nnavigation:\n  inputs: [{name: a, type: udp, listen_port: 5000}]\n";
  const auto d = mbemu::daemon::parse_config(base, "kc.yaml", "/etc/mbemu");
  CHECK(d.kcontroller.enabled);
  CHECK(d.kcontroller.bind.address == "127.0.0.1");
  CHECK(d.kcontroller.bind.port == 14002);
  CHECK(d.kcontroller.reply_port == 0);
  CHECK(d.outputs.kmall_udp.installation_interval_s == 10.0);
  const auto c = mbemu::daemon::parse_config(
      base + "kcontroller: {port: 0, reply_port: 4002, sounder_name: EM2040_40}\n"
             "outputs:\n  kmall_udp: {installation_interval_s: 2.5}\n",
      "kc.yaml", "/etc/mbemu");
  CHECK(c.kcontroller.bind.port == 0);
  CHECK(c.kcontroller.reply_port == 4002);
  CHECK(c.kcontroller.sounder_name == "EM2040_40");
  CHECK(c.outputs.kmall_udp.installation_interval_s == 2.5);

  const auto e = test::config_rejection(base + "kcontroller:\n  enabled: true\n  prot: 14002\n", "kc.yaml");
  CHECK(e.line() == 6);
  CHECK(e.key() == "kcontroller.prot");
  const auto f = test::config_rejection(base + "kcontroller: {port: 70000}\n", "kc.yaml");
  CHECK(f.key() == "kcontroller.port");
  const auto g = test::config_rejection(base + "kcontroller: {sounder_name: 'EM,1'}\n", "kc.yaml");
  CHECK(g.key() == "kcontroller.sounder_name");
  // The interval is KMALL's: the .all output has none.
  const auto h = test::config_rejection(base + "outputs:\n  all_udp: {installation_interval_s: 1}\n",
                                        "kc.yaml");
  CHECK(h.key() == "outputs.all_udp.installation_interval_s");
}
