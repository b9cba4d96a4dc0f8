// MB-System's own 7k clients against a live mbemud (a SeaBat T50 preset, real time, the 7k
// server on a free loopback port, everything it serves also recorded to .s7k):
//  - mbtrnpp --format=88 --input=socket:127.0.0.1:PORT:0 (MBARI's TRN preprocessor) subscribes
//    as a T50 client and writes one MB1 record per ping: its ping numbers are consecutive, each
//    a 7027 of the recording, at that 7027's time;
//  - stream7k (7125_400 request, DRF id 7000) subscribes and streams: its hex dump of the socket
//    reassembles into valid records, a 7501 first;
//  - frames7k: its socket mode is unreachable in this MB-System (parse_args switches to file
//    input whenever optind > 0, i.e. always), so the test subscribes exactly as r7kc does (DRF
//    offset 64, frames7k's default 7125_400 device), captures the TCP stream and has
//    `frames7k --net` read it: every network frame valid, as many as were sent.
// Without MB-System, one case still checks what the server says as a T50 (device id, clock,
// 7030 frequency, 7610 water temperature, 1008, 1010).
// The tools come from ../shared/tools/mb-system (or $MBEMU_MBSYSTEM_BIN); where they are absent
// or cannot run, the cases are skipped. Every wait is bounded; children are always reaped.

// GCC 12 at -O3 reports -Wnull-dereference false positives inside Asio's scheduler.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif

#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <fcntl.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/write.hpp>

#include "protocols/s7k/frame.hpp"
#include "protocols/s7k/records.hpp"
#include "tests/daemon/e2e_support.hpp"
#include "tests/skip.hpp"
#include "tests/test_data.hpp"

namespace {

namespace fs = std::filesystem;
namespace asio = boost::asio;
namespace s7k = mbemu::protocols::s7k;
using mbemu::protocols::DecodeStatus;

/// The record types mbtrnpp and stream7k subscribe to (mbtrnpp.c, stream7k.c).
const std::vector<std::uint32_t> kMbSystemSubscription = {1003, 1006, 1008, 1010, 1012, 1013,
                                                          1015, 1016, 7000, 7004, 7027};

/// A blocking loopback connection to `port`.
asio::ip::tcp::socket connect_to(asio::io_context& io, std::uint16_t port) {
  asio::ip::tcp::socket sock(io);
  sock.connect({asio::ip::make_address("127.0.0.1"), port});
  return sock;
}

/// MB-System's bin directory when its 7k clients can run here, else empty.
fs::path mbsystem_bin() {
  fs::path dir;
  if (const char* env = std::getenv("MBEMU_MBSYSTEM_BIN")) {
    dir = env;
  } else {
    dir = fs::path(MBEMU_SHARED_DATA_DIR).parent_path() / "tools" / "mb-system" / "bin";
  }
  for (const char* tool : {"mbtrnpp", "stream7k", "frames7k", "mbinfo"})
    if (dir.empty() || !fs::exists(dir / tool)) return {};
  // The runtime libraries (../shared/tools/mb-system/env.sh installs them): mbinfo must run.
  const std::string probe = "LD_LIBRARY_PATH=\"" + (dir.parent_path() / "lib").string() + "\" \"" +
                            (dir / "mbinfo").string() + "\" -h >/dev/null 2>&1";
  if (std::system(probe.c_str()) != 0) return {};
  return dir;
}

/// A child process with stdout and stderr to files; killed and reaped when it goes out of scope.
struct Child {
  pid_t pid = -1;
  bool reaped = false;
  int status = 0;

  Child(const std::vector<std::string>& argv, const fs::path& out, const fs::path& err,
        const fs::path& lib_dir = {}) {
    pid = ::fork();
    if (pid == 0) {
      if (!lib_dir.empty()) ::setenv("LD_LIBRARY_PATH", lib_dir.c_str(), 1);
      const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (o >= 0) ::dup2(o, 1);
      if (e >= 0) ::dup2(e, 2);
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  /// Sends `sig` and waits up to `limit` for the exit; true when it exited.
  bool stop(int sig, std::chrono::milliseconds limit) {
    if (reaped || pid <= 0) return reaped;
    ::kill(pid, sig);
    return wait_for(limit);
  }
  bool wait_for(std::chrono::milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (!reaped && std::chrono::steady_clock::now() < deadline) {
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        reaped = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return reaped;
  }
  ~Child() {
    if (!reaped && pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

std::string read_text(const fs::path& p) {
  const auto bytes = mbemu::test::read_file(p);
  return {bytes.begin(), bytes.end()};
}

/// mbemud with a T50 serving 7k on `port` and recording .s7k into dir/rec, for at most 90 s.
struct Daemon {
  fs::path dir;
  std::uint16_t port = 0;
  std::unique_ptr<Child> child;

  /// `sonar` is the YAML of the sonar section's value.
  Daemon(const fs::path& bag, const std::string& stem,
         const std::string& sonar = "{preset: seabat_t50}") {
    dir = mbemu::test::temp_dir(stem);
    port = mbemu::test::free_port(true);
    std::ostringstream cfg;
    cfg << "sonar: " << sonar << "\n"
        << "terrain: {file: " << bag.string() << "}\n"
        << "navigation:\n  inputs:\n    - name: nav\n      type: builtin\n      builtin:\n"
        << "        waypoints_deg: [[65.3083176, -168.4078415], [65.3076116, -168.3671228]]\n"
        << "outputs:\n  kmall_udp: {enabled: false}\n"
        << "  s7k_server: {enabled: true, bind_address: 127.0.0.1, port: " << port << "}\n"
        << "  recording: {enabled: true, directory: " << (dir / "rec").string()
        << ", formats: [s7k]}\n"
        << "kcontroller: {port: 0}\n"  // the default 14002 would collide between parallel tests
        << "status: {log_level: info}\n";
    mbemu::test::write_file(dir / "mbemud.yaml", cfg.str());
    const fs::path exe = fs::path(MBEMU_BUILD_DIR) / "mbemud";
    child = std::make_unique<Child>(
        std::vector<std::string>{exe.string(), "--config", (dir / "mbemud.yaml").string(),
                                 "--duration-s", "90"},
        dir / "mbemud.out", dir / "mbemud.err");
  }
  /// True once the 7k port accepts connections (at most 20 s).
  bool wait_listening() const {
    for (int i = 0; i < 200; ++i) {
      asio::io_context io;
      asio::ip::tcp::socket s(io);
      boost::system::error_code ec;
      s.connect({asio::ip::make_address("127.0.0.1"), port}, ec);
      if (!ec) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }
  /// Stops mbemud (SIGTERM) and returns the ping number and time of every recorded 7027.
  std::map<std::uint32_t, mbemu::model::UtcNs> stop_and_read_pings() {
    REQUIRE(child->stop(SIGTERM, std::chrono::seconds(20)));
    const fs::path f = mbemu::test::only_file(dir / "rec", ".s7k");
    REQUIRE_FALSE(f.empty());
    const auto bytes = mbemu::test::read_file(f);
    std::map<std::uint32_t, mbemu::model::UtcNs> pings;
    for (std::size_t at = 0; at < bytes.size();) {
      s7k::RecordView v;
      if (s7k::parse_record(bytes, at, v) != DecodeStatus::ok) break;
      if (v.frame.record_type == s7k::kRawDetection) {
        mbemu::model::Ping p;
        if (s7k::decode_raw_detection(v, p, 0.0) == DecodeStatus::ok) pings[p.ping_counter] = p.t_utc_ns;
      }
      at += v.frame.size;
    }
    return pings;
  }
  ~Daemon() {
    child.reset();
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

struct Mb1Record {
  double t_epoch_s = 0.0;
  std::int32_t ping_number = 0;
  std::uint32_t beams = 0;
};

/// The records of an MB1 file (mb1_msg.h: u32 'MB1\0', u32 size, f64 ts, lat, lon, depth, hdg,
/// i32 ping number, u32 beams, beams, u32 checksum); stops at the first malformed one.
std::vector<Mb1Record> read_mb1(const fs::path& p) {
  const auto b = mbemu::test::read_file(p);
  std::vector<Mb1Record> out;
  for (std::size_t at = 0; at + 56 <= b.size();) {
    std::uint32_t type = 0, size = 0;
    std::memcpy(&type, b.data() + at, 4);
    std::memcpy(&size, b.data() + at + 4, 4);
    if (type != 0x0031424DU || size < 60 || at + size > b.size()) break;
    Mb1Record r;
    std::memcpy(&r.t_epoch_s, b.data() + at + 8, 8);
    std::memcpy(&r.ping_number, b.data() + at + 48, 4);
    std::memcpy(&r.beams, b.data() + at + 52, 4);
    out.push_back(r);
    at += size;
  }
  return out;
}

/// The bytes of a stream7k hex dump ("  0960  00 00 ...", one line per 16 bytes) in order.
std::vector<std::uint8_t> bytes_of_hex_dump(const std::string& text) {
  std::vector<std::uint8_t> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string offset;
    if (!(ls >> offset) || offset.size() < 4 ||
        !std::all_of(offset.begin(), offset.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    std::string hex;
    std::vector<std::uint8_t> row;
    bool ok = true;
    while (ls >> hex) {
      if (hex.size() != 2 || !std::isxdigit(static_cast<unsigned char>(hex[0])) ||
          !std::isxdigit(static_cast<unsigned char>(hex[1]))) {
        ok = false;
        break;
      }
      row.push_back(static_cast<std::uint8_t>(std::stoi(hex, nullptr, 16)));
    }
    if (ok && !row.empty() && row.size() <= 16) out.insert(out.end(), row.begin(), row.end());
  }
  return out;
}

}  // namespace

TEST_CASE("mbtrnpp subscribes to mbemud's 7k server and writes one MB1 record per ping",
          "[daemon][slow]") {
  const fs::path bin = mbsystem_bin();
  if (bin.empty()) MBEMU_SKIP("MB-System's 7k clients (../shared/tools/mb-system) cannot run here");
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  Daemon d(bag, "mbtrnpp-7k");
  REQUIRE(d.wait_listening());
  const fs::path log_dir = d.dir / "trn";
  fs::create_directories(log_dir);
  const fs::path mb1 = log_dir / "out.mb1";
  std::map<std::uint32_t, mbemu::model::UtcNs> pings;
  {
    Child trn({(bin / "mbtrnpp").string(), "--verbose=0", "--format=88",
               "--input=socket:127.0.0.1:" + std::to_string(d.port) + ":0",
               "--output=file:" + mb1.string(), "--log-directory=" + log_dir.string(), "--trn-en=N"},
              d.dir / "mbtrnpp.out", d.dir / "mbtrnpp.err", bin.parent_path() / "lib");
    // Until about 30 pings are out (the T50 pings at ~4 Hz), at most 40 s.
    for (int i = 0; i < 400 && (!fs::exists(mb1) || fs::file_size(mb1) < 30 * 368); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    // SIGINT while connected: mbtrnpp stops and flushes its MB1 file.
    CHECK(trn.stop(SIGINT, std::chrono::seconds(15)));
    pings = d.stop_and_read_pings();
  }
  const std::string err = read_text(d.dir / "mbtrnpp.err");
  CHECK(err.find("ESUB") == std::string::npos);  // today's code: "connect error (ESUB)"
  CHECK((read_text(d.dir / "mbemud.out") + read_text(d.dir / "mbemud.err")).find("NAKs") ==
        std::string::npos);
  const std::vector<Mb1Record> records = read_mb1(mb1);
  REQUIRE(records.size() >= 10);
  // One MB1 record per ping from mbtrnpp's first to its last: consecutive ping numbers, each a
  // 7027 that mbemud sent (and recorded), at that 7027's time.
  for (std::size_t i = 0; i < records.size(); ++i) {
    INFO("MB1 record " << i << " ping " << records[i].ping_number);
    if (i > 0) CHECK(records[i].ping_number == records[i - 1].ping_number + 1);
    const auto it = pings.find(static_cast<std::uint32_t>(records[i].ping_number));
    REQUIRE(it != pings.end());
    CHECK(records[i].t_epoch_s == Approx(static_cast<double>(it->second) * 1e-9).margin(1e-3));
    CHECK(records[i].beams > 0);
  }
}

TEST_CASE("stream7k subscribes to mbemud's 7k server and streams valid records", "[daemon][slow]") {
  const fs::path bin = mbsystem_bin();
  if (bin.empty()) MBEMU_SKIP("MB-System's 7k clients (../shared/tools/mb-system) cannot run here");
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  Daemon d(bag, "stream7k");
  REQUIRE(d.wait_listening());
  {
    // --cycles=0 streams until interrupted; it prints every chunk it reads as hex.
    Child s({(bin / "stream7k").string(), "--host=127.0.0.1:" + std::to_string(d.port), "--cycles=0"},
            d.dir / "stream7k.out", d.dir / "stream7k.err", bin.parent_path() / "lib");
    for (int i = 0; i < 400; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      std::error_code ec;
      if (fs::file_size(d.dir / "stream7k.err", ec) > 2'000'000) break;  // ~200 kB of records
    }
    CHECK(s.stop(SIGINT, std::chrono::seconds(15)));
  }
  const std::string err = read_text(d.dir / "stream7k.err");
  CHECK(err.find("subscribe failed") == std::string::npos);
  // The dump is the socket's bytes after the 7501 (r7k_subscribe consumed that): whole records
  // in network frames, of the subscribed types.
  const std::vector<std::uint8_t> stream = bytes_of_hex_dump(err);
  std::vector<std::uint32_t> types;
  s7k::Reassembler reassembler([&](const s7k::NetworkFrame& nf, std::span<const std::uint8_t> rec) {
    s7k::RecordView v;
    if (s7k::parse_record(rec, 0, v) == DecodeStatus::ok && nf.packet_size == nf.total_size + 36)
      types.push_back(v.frame.record_type);
  });
  reassembler.feed_stream(stream);
  CHECK(reassembler.counters().bad_frames == 0);
  CHECK(reassembler.counters().sequence_errors == 0);
  REQUIRE(types.size() >= 20);
  for (const std::uint32_t t : types) {
    INFO("record type " << t);
    CHECK(std::find(kMbSystemSubscription.begin(), kMbSystemSubscription.end(), t) !=
          kMbSystemSubscription.end());
  }
  CHECK(std::count(types.begin(), types.end(), s7k::kRawDetection) >= 1);
  CHECK(std::count(types.begin(), types.end(), s7k::kDepth) >= 1);
}

TEST_CASE("frames7k reads mbemud's 7k stream, as r7kc subscribes to it, frame by frame",
          "[daemon][slow]") {
  const fs::path bin = mbsystem_bin();
  if (bin.empty()) MBEMU_SKIP("MB-System's 7k clients (../shared/tools/mb-system) cannot run here");
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  Daemon d(bag, "frames7k");
  REQUIRE(d.wait_listening());
  // Subscribe as r7kc does for frames7k's default device (7125_400: DRF id 7000, enumerator 1)
  // with the DRF offset field holding 64.
  asio::io_context io;
  asio::ip::tcp::socket sock = connect_to(io, d.port);
  {
    s7k::RemoteControl rc;
    rc.command_id = s7k::kRcSubscribe;
    rc.ticket = 1;
    rc.record_types = kMbSystemSubscription;
    std::vector<std::uint8_t> rec, packets;
    s7k::encode_remote_control(rec, rc, {s7k::kSonarSourceDevice, 1, false});
    const std::uint16_t offset = s7k::kDrfRthOffsetMbSystem;
    std::memcpy(rec.data() + 2, &offset, 2);
    const std::uint32_t sum = s7k::byte_sum(std::span<const std::uint8_t>(rec).first(rec.size() - 4));
    std::memcpy(rec.data() + rec.size() - 4, &sum, 4);
    (void)s7k::fragment(rec, 1, {}, packets);
    asio::write(sock, asio::buffer(packets));
  }
  // Capture about 300 kB of the stream (at most 40 s).
  std::vector<std::uint8_t> capture;
  std::array<std::uint8_t, 65536> buf{};
  sock.non_blocking(true);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  while (capture.size() < 300'000 && std::chrono::steady_clock::now() < deadline) {
    boost::system::error_code ec;
    const std::size_t n = sock.read_some(asio::buffer(buf), ec);
    if (ec == asio::error::would_block) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    if (ec) break;
    capture.insert(capture.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  }
  sock.close();
  // Our own count of the whole packets captured, and the first record must be the 7501.
  std::size_t packets = 0;
  std::vector<std::uint32_t> types;
  s7k::Reassembler reassembler([&](const s7k::NetworkFrame&, std::span<const std::uint8_t> rec) {
    s7k::RecordView v;
    if (s7k::parse_record(rec, 0, v) == DecodeStatus::ok) types.push_back(v.frame.record_type);
  });
  std::size_t whole_bytes = 0;
  for (std::size_t at = 0; at + 36 <= capture.size();) {
    s7k::NetworkFrame nf;
    REQUIRE(s7k::read_network_frame(std::span<const std::uint8_t>(capture).subspan(at), nf) == DecodeStatus::ok);
    if (at + nf.packet_size > capture.size()) break;
    ++packets;
    at += nf.packet_size;
    whole_bytes = at;
  }
  reassembler.feed_stream(std::span<const std::uint8_t>(capture).first(whole_bytes));
  REQUIRE_FALSE(types.empty());
  REQUIRE(types.front() == s7k::kRemoteAck);
  REQUIRE(packets >= 20);
  {
    std::ofstream(d.dir / "capture.bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(capture.data()), static_cast<std::streamsize>(whole_bytes));
  }
  Child f({(bin / "frames7k").string(), "--net", (d.dir / "capture.bin").string()},
          d.dir / "frames7k.out", d.dir / "frames7k.err", bin.parent_path() / "lib");
  REQUIRE(f.wait_for(std::chrono::seconds(30)));
  CHECK(WIFEXITED(f.status));
  CHECK(WEXITSTATUS(f.status) == 0);
  const std::string err = read_text(d.dir / "frames7k.err");
  // frames7k prints "NF:" for each network frame it accepts (its check: packet = total + 36).
  std::size_t shown = 0;
  for (std::size_t p = err.find("NF:"); p != std::string::npos; p = err.find("NF:", p + 3)) ++shown;
  CHECK(shown == packets);
  CHECK(err.find("invalid") == std::string::npos);
  (void)d.stop_and_read_pings();
}

namespace {

/// Sends one 7500 (DFD offset) and collects the records that come back until `n` arrived (10 s).
std::vector<std::vector<std::uint8_t>> ask(asio::ip::tcp::socket& sock, const s7k::RemoteControl& rc,
                                           std::uint32_t device, std::size_t n) {
  std::vector<std::uint8_t> rec, packets;
  s7k::encode_remote_control(rec, rc, {device, 0, false});
  (void)s7k::fragment(rec, 7, {}, packets);
  sock.non_blocking(false);
  asio::write(sock, asio::buffer(packets));
  sock.non_blocking(true);
  std::vector<std::vector<std::uint8_t>> got;
  s7k::Reassembler reassembler([&](const s7k::NetworkFrame&, std::span<const std::uint8_t> r) {
    got.emplace_back(r.begin(), r.end());
  });
  std::array<std::uint8_t, 65536> buf{};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (got.size() < n && std::chrono::steady_clock::now() < deadline) {
    boost::system::error_code ec;
    const std::size_t k = sock.read_some(asio::buffer(buf), ec);
    if (ec == asio::error::would_block) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    if (ec) break;
    reassembler.feed_stream(std::span<const std::uint8_t>(buf.data(), k));
  }
  return got;
}

s7k::RecordView view(const std::vector<std::uint8_t>& rec) {
  s7k::RecordView v;
  REQUIRE(s7k::parse_record(rec, 0, v) == DecodeStatus::ok);
  return v;
}

}  // namespace

TEST_CASE("mbemud's 7k server speaks as the sonar: device id, sonar clock, frequency, water",
          "[daemon][slow]") {
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  // A T50 in water of 4 deg C (the profile has no temperatures).
  const fs::path sim_dir = mbemu::test::temp_dir("sim-t50");
  mbemu::test::write_file(sim_dir / "t50.yaml",
                          "sonar: seabat_t50\nwater: {temperature_c: 4.0, salinity_psu: 35.0, ph: 8.0}\n");
  Daemon d(bag, "speaks-7k", "{simulation_file: " + (sim_dir / "t50.yaml").string() + "}");
  REQUIRE(d.wait_listening());
  asio::io_context io;
  asio::ip::tcp::socket sock = connect_to(io, d.port);
  s7k::RemoteControl rc;
  rc.command_id = s7k::kRcSingleRecord;
  rc.ticket = 1;
  rc.record_types = {s7k::kInstallation};
  // The T50's own device id (50, mbtrnpp's default request) is served.
  const auto inst = ask(sock, rc, 50, 2);
  REQUIRE(inst.size() == 2);
  const s7k::RecordView ack = view(inst[0]);
  CHECK(ack.frame.record_type == s7k::kRemoteAck);
  CHECK(ack.frame.device_id == 50);
  // The reply's time is the sonar clock's (here the system clock: no ZDA), not zero or stale.
  CHECK(std::llabs(ack.frame.t_utc_ns - mbemu::test::system_utc_ns()) < 60 * 1'000'000'000LL);
  mbemu::model::Installation installation;
  float frequency_hz = 0.0F;
  REQUIRE(s7k::decode_installation(view(inst[1]), installation, frequency_hz) == DecodeStatus::ok);
  CHECK(frequency_hz == 400'000.0F);  // the T50 preset's centre frequency
  // 7610 and 1008 per ping, 1010 for the profile.
  rc.command_id = s7k::kRcSubscribe;
  rc.ticket = 2;
  rc.record_types = {s7k::kSurfaceSoundVelocity, s7k::kDepth};
  const auto live = ask(sock, rc, 50, 5);
  REQUIRE(live.size() == 5);
  CHECK(view(live[0]).frame.record_type == s7k::kRemoteAck);
  bool saw_7610 = false, saw_1008 = false;
  for (std::size_t i = 1; i < live.size(); ++i) {
    const s7k::RecordView v = view(live[i]);
    CHECK(v.frame.device_id == 50);
    if (v.frame.record_type == s7k::kSurfaceSoundVelocity) {
      mbemu::model::SurfaceSoundSpeed ss;
      REQUIRE(s7k::decode_surface_sound_speed(v, ss) == DecodeStatus::ok);
      CHECK(ss.temperature_c == Approx(4.0).margin(1e-3));
      saw_7610 = true;
    } else if (v.frame.record_type == s7k::kDepth) {
      s7k::Depth depth;
      REQUIRE(s7k::decode_depth(v, depth) == DecodeStatus::ok);
      CHECK(depth.depth_m >= 0.0);  // the transducer at or below the water line
      CHECK_FALSE(depth.water_depth);
      saw_1008 = true;
    }
  }
  CHECK(saw_7610);
  CHECK(saw_1008);
  rc.command_id = s7k::kRcSingleRecord;
  rc.ticket = 3;
  rc.record_types = {s7k::kCtd};
  // Published records keep arriving; look for the 7501 and the 1010 among the next ones.
  const auto ctd = ask(sock, rc, 50, 40);
  bool saw_1010 = false;
  for (const auto& r : ctd) {
    const s7k::RecordView v = view(r);
    if (v.frame.record_type != s7k::kCtd) continue;
    mbemu::model::SoundVelocityProfile p;
    REQUIRE(s7k::decode_ctd(v, p) == DecodeStatus::ok);
    CHECK(p.points.size() >= 2);
    saw_1010 = true;
  }
  CHECK(saw_1010);
  sock.close();
  (void)d.stop_and_read_pings();
  std::error_code ec;
  fs::remove_all(sim_dir, ec);
}
