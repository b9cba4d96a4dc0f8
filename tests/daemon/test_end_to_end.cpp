// mbemud end to end on loopback, with the real sonar, drivers and protocols: NMEA over UDP drives
// pings whose #SPO and ping position match the input; a 7k client that subscribes gets 7501 and
// then 7027/7000/1003; bad input on every port is counted and dropped while pinging continues;
// the recordings decode; SIGTERM on the executable leaves complete files.
// Bounded: each scenario runs a few seconds of real time.

#include "src/daemon/asio.hpp"  // first: see its comment

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <thread>

#include <modbus.h>

#include "protocols/s7k/frame.hpp"
#include "protocols/s7k/records.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/config.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/mbemud.hpp"
#include "tests/daemon/e2e_support.hpp"
#include "tests/test_data.hpp"

namespace asio = boost::asio;
using asio::ip::tcp;
using asio::ip::udp;
using mbemu::model::UtcNs;
namespace test = mbemu::test;
namespace s7k = mbemu::protocols::s7k;

namespace {

// A stationary vessel in the middle of the JD211 survey's valid area: 65 deg 18.39' N,
// 168 deg 23.256' W (= 65.3065, -168.3876 exactly).
constexpr double kLatDeg = 65.3065;
constexpr double kLonDeg = -168.3876;

std::string gga(UtcNs t) {
  return test::nmea("GPGGA," + test::nmea_time(t) + ",6518.3900,N,16823.2560,W,1,12,0.8,0.0,M,0.0,M,,");
}
std::string psxn23() { return test::nmea("PSXN,23,0.00,0.00,90.00,0.00"); }

struct Received7k {
  std::vector<std::uint32_t> types;
};

}  // namespace

TEST_CASE("NMEA over UDP drives pings; 7k subscribers, recordings and bad input on every port",
          "[daemon][slow]") {
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::warning);
  const auto dir = test::temp_dir("mbemud-e2e");
  const std::uint16_t nav_port = test::free_port(false);
  const std::uint16_t s7k_port = test::free_port(true);
  const std::uint16_t modbus_port = test::free_port(true);

  asio::io_context io;
  // The KMALL listener: bound first so the daemon sends to a port that exists.
  udp::socket kmall_rx(io, {asio::ip::make_address("127.0.0.1"), 0});
  const std::uint16_t kmall_port = kmall_rx.local_endpoint().port();

  std::ostringstream cfg;
  cfg << "kcontroller: {port: 0}\n"  // the default 14002 would collide between parallel tests
      << "sonar: {preset: em2040, ship_name: E2E}\n"
      << "terrain: {file: " << bag.string() << "}\n"
      << "ping: {max_rate_hz: 10}\n"
      << "navigation:\n  stale_after_s: 1.0\n  inputs:\n"
      << "    - {name: gnss, type: udp, listen_address: 127.0.0.1, listen_port: " << nav_port << "}\n"
      << "outputs:\n"
      << "  kmall_udp: {enabled: true, destination_address: 127.0.0.1, destination_port: " << kmall_port << "}\n"
      << "  s7k_server: {enabled: true, bind_address: 127.0.0.1, port: " << s7k_port << "}\n"
      << "  recording: {enabled: true, directory: " << dir.string() << ", formats: [kmall, s7k]}\n"
      << "modbus: {enabled: true, bind_address: 127.0.0.1, port: " << modbus_port << "}\n";
  const auto config = mbemu::daemon::parse_config(cfg.str(), "e2e.yaml", dir.string());

  mbemu::daemon::RealClock clock;
  mbemu::daemon::Mbemud mbemud(io, clock, config);
  mbemud.start();

  // KMALL datagrams as they arrive.
  std::vector<std::vector<std::uint8_t>> kmall_datagrams;
  std::array<std::uint8_t, 65536> kbuf{};
  udp::endpoint kfrom;
  std::function<void()> receive_kmall = [&] {
    kmall_rx.async_receive_from(asio::buffer(kbuf), kfrom, [&](const boost::system::error_code& ec, std::size_t n) {
      if (ec) return;
      kmall_datagrams.emplace_back(kbuf.begin(), kbuf.begin() + static_cast<std::ptrdiff_t>(n));
      receive_kmall();
    });
  };
  receive_kmall();

  // The navigation feed: GGA and $PSXN,23 every 100 ms.
  udp::socket nav_tx(io, udp::v4());
  const udp::endpoint nav_to(asio::ip::make_address("127.0.0.1"), nav_port);
  asio::steady_timer nav_timer(io);
  int nav_sent = 0;
  std::function<void()> send_nav = [&] {
    const std::string s = gga(test::system_utc_ns()) + psxn23();
    nav_tx.send_to(asio::buffer(s), nav_to);
    ++nav_sent;
    nav_timer.expires_after(std::chrono::milliseconds(100));
    nav_timer.async_wait([&](const boost::system::error_code& ec) {
      if (!ec) send_nav();
    });
  };
  send_nav();

  // A 7k client subscribing to 7027, 7000, 1003, 1012, 1013, 1015 and 7610 after 0.5 s.
  Received7k got7k;
  s7k::Reassembler reassembler([&](const s7k::NetworkFrame&, std::span<const std::uint8_t> rec) {
    s7k::RecordView v;
    if (s7k::parse_record(rec, 0, v) == mbemu::protocols::DecodeStatus::ok)
      got7k.types.push_back(v.frame.record_type);
  });
  tcp::socket client7k(io);
  std::array<std::uint8_t, 65536> cbuf{};
  std::function<void()> read7k = [&] {
    client7k.async_read_some(asio::buffer(cbuf), [&](const boost::system::error_code& ec, std::size_t n) {
      if (ec) return;
      reassembler.feed_stream(std::span<const std::uint8_t>(cbuf.data(), n));
      read7k();
    });
  };
  asio::steady_timer t_subscribe(io);
  t_subscribe.expires_after(std::chrono::milliseconds(500));
  t_subscribe.async_wait([&](const boost::system::error_code&) {
    client7k.connect({asio::ip::make_address("127.0.0.1"), s7k_port});
    s7k::RemoteControl rc;
    rc.command_id = 1051;
    rc.ticket = 77;
    rc.record_types = {7027, 7000, 1003, 1012, 1013, 1015, 7610};
    std::vector<std::uint8_t> rec;
    std::vector<std::uint8_t> packets;
    s7k::encode_remote_control(rec, rc, s7k::Source{});
    (void)s7k::fragment(rec, 1, s7k::Addressing{}, packets);
    asio::write(client7k, asio::buffer(packets));
    read7k();
  });

  // Bad input on every port after 1.5 s: garbage, bad checksum, truncated and overlong lines on
  // the navigation port; nonsense and a half frame on the 7k port; out-of-range Modbus writes.
  UtcNs bad_input_utc_ns = 0;
  std::thread modbus_client;
  int modbus_write_result = 0;
  asio::steady_timer t_bad(io);
  t_bad.expires_after(std::chrono::milliseconds(1500));
  t_bad.async_wait([&](const boost::system::error_code&) {
    bad_input_utc_ns = test::system_utc_ns();
    std::string bad_ck = gga(bad_input_utc_ns);
    bad_ck[bad_ck.size() - 3] = bad_ck[bad_ck.size() - 3] == '0' ? '1' : '0';  // wrong checksum
    const std::string junk = "\x01\x02garbage\xff\xfe noise\r\n";
    const std::string truncated = "$GPGGA,120000.00,6518.39\r\n";
    const std::string huge = "$GPGGA," + std::string(60'000, 'A') + "\r\n";  // an overlong line
    for (const std::string& s : {bad_ck, junk, truncated, huge}) nav_tx.send_to(asio::buffer(s), nav_to);
    tcp::socket junk7k(io);
    junk7k.connect({asio::ip::make_address("127.0.0.1"), s7k_port});
    const std::string nonsense(5000, 'Z');
    asio::write(junk7k, asio::buffer(nonsense));
    // A valid network frame announcing more data than follows, then a disconnect.
    std::vector<std::uint8_t> rec;
    std::vector<std::uint8_t> packets;
    s7k::RemoteControl rc;
    rc.command_id = 1051;
    rc.record_types = {7027};
    s7k::encode_remote_control(rec, rc, s7k::Source{});
    (void)s7k::fragment(rec, 2, s7k::Addressing{}, packets);
    asio::write(junk7k, asio::buffer(packets.data(), packets.size() / 2));
    junk7k.close();
    modbus_client = std::thread([&] {
      modbus_t* ctx = modbus_new_tcp("127.0.0.1", modbus_port);
      modbus_set_response_timeout(ctx, 2, 0);
      if (modbus_connect(ctx) == 0) {
        modbus_write_result = modbus_write_register(ctx, 7, 5000);  // loss 500 %: refused
        modbus_close(ctx);
      }
      modbus_free(ctx);
    });
  });

  // Stop after 4 s.
  bool finished = false;
  asio::steady_timer t_stop(io);
  t_stop.expires_after(std::chrono::milliseconds(4000));
  t_stop.async_wait([&](const boost::system::error_code&) {
    nav_timer.cancel();
    mbemud.shutdown([&] {
      finished = true;
      boost::system::error_code ignored;
      client7k.close(ignored);
      kmall_rx.close(ignored);
      io.stop();
    });
  });
  asio::steady_timer watchdog(io);  // bound on the test's real time
  watchdog.expires_after(std::chrono::seconds(20));
  watchdog.async_wait([&](const boost::system::error_code& ec) {
    if (!ec) io.stop();
  });
  io.run();
  if (modbus_client.joinable()) modbus_client.join();
  REQUIRE(finished);

  const auto& d = mbemud.daemon();
  INFO(d.status_line());
  CHECK(d.counters().pings_out >= 10);

  // #SPO datagrams repeat the input position.
  int spo = 0;
  for (const auto& dg : kmall_datagrams) {
    for (const auto& dec : test::decode_all(mbemu::protocols::kmall_codec(), dg)) {
      if (dec.info.type != "#SPO") continue;
      REQUIRE(dec.info.status == mbemu::protocols::DecodeStatus::ok);
      const auto& fix = std::get<mbemu::model::PositionSample>(dec.record);
      CHECK(fix.lat_deg == Approx(kLatDeg).margin(1e-7));
      CHECK(fix.lon_deg == Approx(kLonDeg).margin(1e-7));
      ++spo;
    }
  }
  CHECK(spo >= nav_sent - 3);

  // The recorded .kmall: every datagram intact; pings at the input position over the survey's
  // 51-53 m deep seabed (the BAG's elevation range, read with gdalinfo).
  const auto kmall_file = test::only_file(dir, ".kmall");
  REQUIRE_FALSE(kmall_file.empty());
  const auto kbytes = test::read_file(kmall_file);
  int pings = 0;
  int pings_after_bad = 0;
  std::size_t valid_soundings = 0;
  for (const auto& dec : test::decode_all(mbemu::protocols::kmall_codec(), kbytes)) {
    REQUIRE(dec.info.status == mbemu::protocols::DecodeStatus::ok);
    if (const auto* p = std::get_if<mbemu::model::Ping>(&dec.record)) {
      ++pings;
      if (p->t_utc_ns > bad_input_utc_ns + 200'000'000) ++pings_after_bad;
      CHECK(p->lat_deg == Approx(kLatDeg).margin(1e-6));
      CHECK(p->lon_deg == Approx(kLonDeg).margin(1e-6));
      CHECK(p->heading_deg == Approx(90.0).margin(0.01));
      for (const auto& s : p->soundings) {
        if (!s.valid()) continue;
        ++valid_soundings;
        const double depth_m = static_cast<double>(s.z_m - p->z_water_level_re_ref_m);
        CHECK(depth_m > 49.0);
        CHECK(depth_m < 55.0);
      }
    }
  }
  CHECK(pings == static_cast<int>(d.counters().pings_out));
  CHECK(pings_after_bad >= 5);  // pinging went on after the bad input
  CHECK(valid_soundings > 100);

  // The recorded .s7k decodes without a bad record.
  const auto s7k_file = test::only_file(dir, ".s7k");
  REQUIRE_FALSE(s7k_file.empty());
  int s7k_pings = 0;
  for (const auto& dec : test::decode_all(mbemu::protocols::s7k_codec(), test::read_file(s7k_file))) {
    CHECK((dec.info.status == mbemu::protocols::DecodeStatus::ok ||
           dec.info.status == mbemu::protocols::DecodeStatus::unsupported));
    if (dec.info.type == "7027") ++s7k_pings;
  }
  CHECK(s7k_pings == pings);

  // The 7k subscriber: 7501 first, then the subscribed records.
  REQUIRE_FALSE(got7k.types.empty());
  CHECK(got7k.types.front() == 7501);
  const auto has = [&](std::uint32_t t) {
    return std::find(got7k.types.begin(), got7k.types.end(), t) != got7k.types.end();
  };
  CHECK(has(7027));
  CHECK(has(7000));
  CHECK(has(1003));
  CHECK(has(1012));  // roll, pitch, heave of the $PSXN,23 feed
  CHECK(has(1013));  // its heading
  CHECK(has(1015));  // navigation with that heading
  CHECK(has(7610));  // sound speed at the transducer, per ping
  CHECK_FALSE(has(1016));  // not subscribed

  // Bad input was counted and dropped, per port.
  const auto& inputs = d.inputs();
  REQUIRE(inputs.size() == 1);
  const auto ic = inputs[0]->counters();
  std::map<std::string, std::uint64_t> why;
  for (const auto& r : ic.rejected_by_reason) why[std::string(r.name)] = r.count;
  CHECK(why["bad_checksum"] >= 1);
  CHECK(why["missing_checksum"] + why["too_few_fields"] >= 1);  // the truncated sentence
  CHECK(why["oversize_lines"] >= 1);
  CHECK(why["garbage_bytes"] >= 10);
  CHECK(ic.rejected >= 3);
  CHECK(ic.accepted >= static_cast<std::uint64_t>(2 * nav_sent - 4));
  std::string s7k_detail;
  for (const auto& o : d.outputs())
    if (o->name() == "s7k_server") s7k_detail = o->counters().detail;
  CHECK(s7k_detail.find("bad") != std::string::npos);
  CHECK(modbus_write_result == -1);
  CHECK(d.status().control_rejected >= 1);
  std::filesystem::remove_all(dir);
}

TEST_CASE("SIGTERM stops the mbemud executable with complete recordings", "[daemon][slow]") {
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  const std::filesystem::path exe = std::filesystem::path(MBEMU_BUILD_DIR) / "mbemud";
  REQUIRE(std::filesystem::exists(exe));
  const auto dir = test::temp_dir("mbemud-term");
  std::ostringstream cfg;
  cfg << "kcontroller: {port: 0}\n"  // the default 14002 would collide between parallel tests
      << "sonar: {preset: em2040}\n"
      << "terrain: {file: " << bag.string() << "}\n"
      << "navigation:\n  inputs:\n    - name: nav\n      type: builtin\n      builtin:\n"
      << "        waypoints_deg: [[65.3083176, -168.4078415], [65.3076116, -168.3671228]]\n"
      << "outputs:\n  kmall_udp: {enabled: false}\n"
      << "  recording: {enabled: true, directory: " << (dir / "rec").string()
      << ", formats: [kmall, all, s7k]}\n"
      << "status: {log_level: warning}\n";
  test::write_file(dir / "term.yaml", cfg.str());

  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string conf = (dir / "term.yaml").string();
    ::execl(exe.c_str(), exe.c_str(), "--config", conf.c_str(), "--duration-s", "30",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Let it ping for a while (bounded), then SIGTERM.
  struct Reaper {  // never leave the child running when a check throws
    pid_t pid;
    bool reaped = false;
    ~Reaper() {
      if (!reaped) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, nullptr, 0);
      }
    }
  } reaper{pid};
  // Until the recording holds several pings (an EM 2040 #MRZ is about 60 kB), at most 15 s.
  for (int i = 0; i < 150; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto k = test::only_file(dir / "rec", ".kmall");
    std::error_code ec;
    if (!k.empty() && std::filesystem::file_size(k, ec) > 600'000) break;
  }
  REQUIRE(::kill(pid, SIGTERM) == 0);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  reaper.reaped = true;
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);

  struct Expect {
    const char* ext;
    const mbemu::protocols::Codec& codec;
    const char* ping_type;
  };
  for (const Expect& e : {Expect{".kmall", mbemu::protocols::kmall_codec(), "#MRZ"},
                          Expect{".all", mbemu::protocols::all_codec(), "X"},
                          Expect{".s7k", mbemu::protocols::s7k_codec(), "7027"}}) {
    const auto f = test::only_file(dir / "rec", e.ext);
    INFO(e.ext);
    REQUIRE_FALSE(f.empty());
    // Vendor naming: 0000_YYYYMMDD_HHMMSS_MBEMU.ext
    const std::string name = f.filename().string();
    CHECK(name.size() == std::string("0000_20240101_000000_MBEMU").size() + std::strlen(e.ext));
    CHECK(name.rfind("0000_", 0) == 0);
    const auto bytes = test::read_file(f);
    const auto all = test::decode_all(e.codec, bytes);
    REQUIRE_FALSE(all.empty());
    int pings = 0;
    std::size_t covered = 0;
    for (const auto& dec : all) {
      CHECK((dec.info.status == mbemu::protocols::DecodeStatus::ok ||
             dec.info.status == mbemu::protocols::DecodeStatus::unsupported));
      covered += dec.info.size;
      if (dec.info.type == e.ping_type) ++pings;
    }
    CHECK(pings >= 5);
    CHECK(covered == bytes.size());  // no torn datagram at the end
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("NMEA over a serial line (a socat pty pair) drives pings at the input position",
          "[daemon][slow]") {
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::warning);
  const auto dir = test::temp_dir("mbemud-pty");
  const test::SocatPair pty(dir);
  if (!pty.installed()) {
    MBEMU_SKIP("socat is not installed");
  }
  REQUIRE(pty.ok());
  const std::string& a = pty.a();
  const std::string& b = pty.b();

  std::ostringstream cfg;
  cfg << "kcontroller: {port: 0}\n"  // the default 14002 would collide between parallel tests
      << "sonar: {preset: em2040}\n"
      << "terrain: {file: " << bag.string() << "}\n"
      << "ping: {max_rate_hz: 10}\n"
      << "navigation:\n  inputs:\n"
      << "    - {name: ins, type: serial, device: " << a << ", baud_rate_bd: 19200}\n"
      << "outputs:\n  kmall_udp: {enabled: false}\n"
      << "  recording: {enabled: true, directory: " << (dir / "rec").string() << "}\n";
  asio::io_context io;
  mbemu::daemon::RealClock clock;
  mbemu::daemon::Mbemud mbemud(io, clock,
                               mbemu::daemon::parse_config(cfg.str(), "pty.yaml", dir.string()));
  mbemud.start();

  // The INS end of the line: 65 deg 18.5' N 168 deg 22.8' W, every 100 ms.
  const double lat_deg = 65.0 + 18.5 / 60.0;
  const double lon_deg = -(168.0 + 22.8 / 60.0);
  const int fd = ::open(b.c_str(), O_WRONLY | O_NOCTTY);
  REQUIRE(fd >= 0);
  asio::steady_timer tick(io);
  std::function<void()> send = [&] {
    const std::string s =
        test::nmea("GPGGA," + test::nmea_time(test::system_utc_ns()) +
                   ",6518.5000,N,16822.8000,W,1,12,0.8,0.0,M,0.0,M,,") +
        test::nmea("PSXN,23,0.00,0.00,180.00,0.00");
    if (::write(fd, s.data(), s.size()) < 0) return;
    tick.expires_after(std::chrono::milliseconds(100));
    tick.async_wait([&](const boost::system::error_code& ec) {
      if (!ec) send();
    });
  };
  send();
  asio::steady_timer stop(io);
  stop.expires_after(std::chrono::milliseconds(3000));
  stop.async_wait([&](const boost::system::error_code&) {
    tick.cancel();
    mbemud.shutdown([&] { io.stop(); });
  });
  io.run_for(std::chrono::seconds(20));
  ::close(fd);

  const auto f = test::only_file(dir / "rec", ".kmall");
  REQUIRE_FALSE(f.empty());
  int pings = 0;
  for (const auto& dec : test::decode_all(mbemu::protocols::kmall_codec(), test::read_file(f))) {
    REQUIRE(dec.info.status == mbemu::protocols::DecodeStatus::ok);
    if (const auto* p = std::get_if<mbemu::model::Ping>(&dec.record)) {
      ++pings;
      CHECK(p->lat_deg == Approx(lat_deg).margin(1e-6));
      CHECK(p->lon_deg == Approx(lon_deg).margin(1e-6));
      CHECK(p->heading_deg == Approx(180.0).margin(0.01));
    }
  }
  CHECK(pings >= 5);
  std::filesystem::remove_all(dir);
}

TEST_CASE("mbemud refuses a bad configuration with file, line and key, and exit status 1",
          "[daemon]") {
  const std::filesystem::path exe = std::filesystem::path(MBEMU_BUILD_DIR) / "mbemud";
  REQUIRE(std::filesystem::exists(exe));
  const auto dir = test::temp_dir("mbemud-bad");
  test::write_file(dir / "bad.yaml",
                   "terrain: {file: x.tif}\nnavigation:\n"
                   "  inputs: [{name: a, type: udp, listen_port: 5000}]\n  stale_aftr_s: 2\n");
  const std::string cmd = exe.string() + " --config " + (dir / "bad.yaml").string() +
                          " --check-config 2>&1";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::string out;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) out += buf.data();
  const int status = ::pclose(p);
  INFO(out);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 1);
  CHECK(out.find((dir / "bad.yaml").string() + ":4: navigation.stale_aftr_s: unknown key") !=
        std::string::npos);
  // Bad usage is status 2.
  const int usage = std::system((exe.string() + " --no-such-option > /dev/null 2>&1").c_str());
  CHECK(WEXITSTATUS(usage) == 2);
  std::filesystem::remove_all(dir);
}

TEST_CASE("A TCP navigation input reconnects after the server drops it; pinging resumes",
          "[daemon][slow]") {
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::error);
  asio::io_context io;
  tcp::acceptor server(io, {asio::ip::make_address("127.0.0.1"), 0});
  std::ostringstream cfg;
  cfg << "kcontroller: {port: 0}\n"  // the default 14002 would collide between parallel tests
      << "sonar: {preset: em2040}\n"
      << "terrain: {file: " << bag.string() << "}\n"
      << "ping: {max_rate_hz: 10}\n"
      << "navigation:\n  stale_after_s: 0.5\n  inputs:\n"
      << "    - {name: ins, type: tcp, connect_address: 127.0.0.1, connect_port: "
      << server.local_endpoint().port() << ", reconnect_interval_s: 0.1}\n"
      << "outputs:\n  kmall_udp: {enabled: false}\n";
  mbemu::daemon::RealClock clock;
  mbemu::daemon::Mbemud mbemud(io, clock, mbemu::daemon::parse_config(cfg.str(), "tcp.yaml", "/tmp"));
  mbemud.start();

  // Two sessions of 2.5 s each; the server closes the first connection in between.
  int sessions = 0;
  std::uint64_t pings_after_first = 0;
  tcp::socket conn(io);
  asio::steady_timer tick(io);
  int sent_in_session = 0;
  std::function<void()> accept_next;
  std::function<void()> send = [&] {
    const std::string s = gga(test::system_utc_ns()) + psxn23();
    boost::system::error_code ec;
    asio::write(conn, asio::buffer(s), ec);
    if (++sent_in_session >= 25) {
      conn.close(ec);
      if (sessions == 1) {
        pings_after_first = mbemud.daemon().counters().pings_out;
        accept_next();
      } else {
        mbemud.shutdown([&] { io.stop(); });
      }
      return;
    }
    tick.expires_after(std::chrono::milliseconds(100));
    tick.async_wait([&](const boost::system::error_code& e) {
      if (!e) send();
    });
  };
  accept_next = [&] {
    server.async_accept([&](const boost::system::error_code& ec, tcp::socket s) {
      if (ec) return;
      conn = std::move(s);
      ++sessions;
      sent_in_session = 0;
      send();
    });
  };
  accept_next();
  io.run_for(std::chrono::seconds(20));

  const auto& d = mbemud.daemon();
  CHECK(sessions == 2);
  CHECK(pings_after_first >= 3);
  CHECK(d.counters().pings_out >= pings_after_first + 3);  // pinging resumed on the new connection
  REQUIRE(d.inputs().size() == 1);
  CHECK(d.inputs()[0]->counters().accepted >= 90);  // 2 x 25 x (GGA + PSXN,23), a few lost at most
}

TEST_CASE("A replayed Seapath log, moved onto the survey, drives pings along its track",
          "[daemon][slow]") {
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  MBEMU_REQUIRE_DATA(log, "navlogs/NBP1406_s330-2014-08-01");
  mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::error);
  const auto dir = test::temp_dir("mbemud-replay");
  std::ostringstream cfg;
  cfg << "kcontroller: {port: 0}\n"  // the default 14002 would collide between parallel tests
      << "sonar: {preset: em2040}\n"
      << "terrain: {file: " << bag.string() << "}\n"
      << "ping: {max_rate_hz: 10}\n"
      << "navigation:\n  inputs:\n"
      << "    - {name: s330, type: file, file: " << log.string()
      << ", speed_factor: 1, translate_to_deg: [65.3065, -168.3876]}\n"
      << "outputs:\n  kmall_udp: {enabled: false}\n"
      << "  recording: {enabled: true, directory: " << dir.string() << "}\n";
  asio::io_context io;
  mbemu::daemon::RealClock clock;
  mbemu::daemon::Mbemud mbemud(io, clock, mbemu::daemon::parse_config(cfg.str(), "replay.yaml", "/tmp"));
  mbemud.start();
  asio::steady_timer stop(io);
  stop.expires_after(std::chrono::milliseconds(3500));
  stop.async_wait([&](const boost::system::error_code&) { mbemud.shutdown([&] { io.stop(); }); });
  io.run_for(std::chrono::seconds(20));

  const auto f = test::only_file(dir, ".kmall");
  REQUIRE_FALSE(f.empty());
  int pings = 0;
  std::size_t valid = 0;
  for (const auto& dec : test::decode_all(mbemu::protocols::kmall_codec(), test::read_file(f))) {
    REQUIRE(dec.info.status == mbemu::protocols::DecodeStatus::ok);
    if (const auto* p = std::get_if<mbemu::model::Ping>(&dec.record)) {
      ++pings;
      // The log starts at 22 00.110899 S 17 56.359432 W steaming 215 deg at 9.1 kn (read from
      // its first lines): moved to the survey, 3.5 s of it stay within 20 m of the new origin.
      CHECK(p->lat_deg == Approx(65.3065).margin(20.0 / 111'000.0));
      CHECK(p->lon_deg == Approx(-168.3876).margin(20.0 / 46'000.0));
      CHECK(p->heading_deg == Approx(218.3).margin(1.5));  // $INHDT and $PSXN,23: 218.26
      valid += p->valid_soundings();
    }
  }
  CHECK(pings >= 3);
  CHECK(valid > 100);
  std::filesystem::remove_all(dir);
}
