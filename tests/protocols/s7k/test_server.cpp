// GCC 12 at -O3 reports -Wnull-dereference false positives inside Asio's scheduler.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif

#include <catch2/catch.hpp>

#include <chrono>
#include <cstring>
#include <functional>
#include <memory>
#include <string>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>

#include "protocols/s7k/frame.hpp"
#include "protocols/s7k/records.hpp"
#include "protocols/s7k/server.hpp"
#include "tests/protocols/s7k/s7k_test_util.hpp"

using namespace mbemu;
using namespace mbemu::protocols;
using namespace mbemu::protocols::s7k;
namespace asio = boost::asio;
using asio::ip::tcp;

namespace {

constexpr std::uint32_t kDevice = 7125;

/// A loopback 7k client with blocking connect/write and non-blocking reads.
struct Client {
  asio::io_context io;
  tcp::socket sock{io};
  std::vector<std::vector<std::uint8_t>> records;
  std::vector<NetworkFrame> frames;
  Reassembler reassembler{[this](const NetworkFrame& nf, std::span<const std::uint8_t> r) {
    frames.push_back(nf);
    records.emplace_back(r.begin(), r.end());
  }};

  explicit Client(std::uint16_t port) {
    sock.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    sock.non_blocking(true);
  }
  void send_bytes(std::span<const std::uint8_t> b) {
    sock.non_blocking(false);
    asio::write(sock, asio::buffer(b.data(), b.size()));
    sock.non_blocking(true);
  }
  void send(const RemoteControl& rc, std::uint32_t device = kDevice) {
    std::vector<std::uint8_t> rec, packets;
    encode_remote_control(rec, rc, {device, 0, false});
    fragment(rec, 9, {}, packets);
    send_bytes(packets);
  }
  void pump() {
    std::array<std::uint8_t, 65536> buf{};
    for (;;) {
      boost::system::error_code ec;
      const std::size_t n = sock.read_some(asio::buffer(buf), ec);
      if (ec) return;  // would_block, or closed
      reassembler.feed_stream(std::span<const std::uint8_t>(buf.data(), n));
    }
  }
  [[nodiscard]] std::uint32_t type(std::size_t i) const {
    std::uint32_t t = 0;
    std::memcpy(&t, records.at(i).data() + 32, 4);
    return t;
  }
};

/// Runs the server's io_context and pumps the clients until `done` or the time limit (bounded).
bool run_until(asio::io_context& io, std::vector<Client*> clients, const std::function<bool()>& done,
               std::chrono::milliseconds limit = std::chrono::milliseconds(3000)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (io.stopped()) io.restart();
    io.run_for(std::chrono::milliseconds(2));
    for (Client* c : clients) c->pump();
    if (done()) return true;
  }
  return false;
}

RemoteControl command(std::uint32_t id, std::uint32_t ticket, std::vector<std::uint32_t> types = {}) {
  RemoteControl rc;
  rc.command_id = id;
  rc.ticket = ticket;
  rc.tracking = {0xABCDEF0123456789ULL, ticket * 1000ULL};
  rc.record_types = std::move(types);
  return rc;
}

RemoteReply reply_of(const std::vector<std::uint8_t>& rec) {
  RecordView v;
  REQUIRE(parse_record(rec, 0, v) == DecodeStatus::ok);
  RemoteReply r;
  REQUIRE(decode_remote_reply(v, r) == DecodeStatus::ok);
  return r;
}

const Source kSrc{kDevice, 0, false};

ServerOptions options() {
  ServerOptions o;
  o.port = 0;  // ephemeral
  o.device_id = kDevice;
  return o;
}

}  // namespace

TEST_CASE("A subscribed client receives 7501 then 7000, 7027 and 1003", "[protocol]") {
  asio::io_context io;
  SonarServer server(io, options(), nullptr);
  server.start();
  REQUIRE(server.port() != 0);
  Client a(server.port());
  Client b(server.port());
  REQUIRE(run_until(io, {&a, &b}, [&] { return server.client_count() == 2; }));

  a.send(command(kRcSubscribe, 5, {kSonarSettings, kRawDetection, kPosition}));
  REQUIRE(run_until(io, {&a, &b}, [&] { return a.records.size() == 1; }));
  CHECK(a.type(0) == kRemoteAck);
  const RemoteReply ack = reply_of(a.records[0]);
  CHECK(ack.ticket == 5);
  CHECK(ack.tracking == command(kRcSubscribe, 5).tracking);
  CHECK(a.frames[0].source_device == kDevice);

  // A ping with 2000 beams: its 7027 exceeds one 60 000-byte packet.
  const model::Ping ping = test7k::make_ping(3, 2000);
  std::vector<std::uint8_t> r7000, r7027, r1003, r1013;
  encode_sonar_settings(r7000, ping, kSrc);
  encode_raw_detection(r7027, ping, kSrc);
  encode_position(r1003, test7k::make_position(ping.t_utc_ns), kSrc);
  encode_heading(r1013, test7k::make_attitude(ping.t_utc_ns, 1).front(), kSrc);
  REQUIRE(r7027.size() > kMaxPacketBytes);
  CHECK(server.publish(kSonarSettings, r7000) == 1);
  CHECK(server.publish(kRawDetection, r7027) == 1);
  CHECK(server.publish(kHeading, r1013) == 0);  // nobody subscribed to 1013
  CHECK(server.publish(kPosition, r1003) == 1);
  REQUIRE(run_until(io, {&a, &b}, [&] { return a.records.size() == 4; }));
  CHECK(a.type(1) == kSonarSettings);
  CHECK(a.type(2) == kRawDetection);
  CHECK(a.type(3) == kPosition);
  CHECK(a.records[2] == r7027);  // reassembled byte for byte
  CHECK(a.frames[2].total_packets == 2);
  CHECK(a.frames[1].transmission_id != a.frames[2].transmission_id);
  CHECK(b.records.empty());  // b did not subscribe

  // 1052 ends the subscriptions: ACK, then nothing more.
  a.send(command(kRcUnsubscribeAll, 6));
  REQUIRE(run_until(io, {&a, &b}, [&] { return a.records.size() == 5; }));
  CHECK(a.type(4) == kRemoteAck);
  CHECK(reply_of(a.records[4]).ticket == 6);
  CHECK(server.publish(kSonarSettings, r7000) == 0);
  // Let anything stray arrive (a bounded wait, not a timing assertion).
  run_until(io, {&a, &b}, [] { return false; }, std::chrono::milliseconds(200));
  CHECK(a.records.size() == 5);
  CHECK(server.counters().commands_acked == 2);
}

TEST_CASE("A single record request is answered with 7501 and the record, or 7502", "[protocol]") {
  asio::io_context io;
  const model::Ping ping = test7k::make_ping(1, 16);
  LatestRecords latest;
  std::vector<std::uint8_t> rec;
  encode_sonar_settings(rec, test7k::make_ping(0, 16), kSrc);
  latest.keep(rec);  // an older ping's settings, replaced below
  rec.clear();
  encode_sonar_settings(rec, ping, kSrc);
  latest.keep(rec);
  SonarServer server(io, options(), latest.provider());
  server.start();
  Client c(server.port());
  c.send(command(kRcSingleRecord, 11, {kSonarSettings}));
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 2; }));
  CHECK(c.type(0) == kRemoteAck);
  CHECK(reply_of(c.records[0]).ticket == 11);
  CHECK(c.type(1) == kSonarSettings);
  RecordView v;
  REQUIRE(parse_record(c.records[1], 0, v) == DecodeStatus::ok);
  model::Ping got;
  REQUIRE(decode_sonar_settings(v, got) == DecodeStatus::ok);
  CHECK(got.ping_counter == 1);

  c.send(command(kRcSingleRecord, 12, {7999}));  // a record type the provider does not have
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 3; }));
  CHECK(c.type(2) == kRemoteNak);
  const RemoteReply nak = reply_of(c.records[2]);
  CHECK(nak.ticket == 12);
  CHECK(nak.error_code == 0x7002);  // RECORD_NOT_AVAILABLE (DFD Appendix D)

  c.send(command(1099, 13));  // a command this sonar does not implement
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 4; }));
  CHECK(reply_of(c.records[3]).error_code == 0x7007);  // REMOTE_COMMAND_NOT_FOUND
}

TEST_CASE("Nonsense and truncated input is counted and dropped; the connection survives", "[protocol]") {
  asio::io_context io;
  SonarServer server(io, options(), nullptr);
  server.start();
  Client c(server.port());
  REQUIRE(run_until(io, {&c}, [&] { return server.client_count() == 1; }));

  // Garbage bytes.
  std::vector<std::uint8_t> garbage(5000);
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<std::uint8_t>(i * 37 + 11);
  c.send_bytes(garbage);
  // A well-framed record that is not a 7500.
  std::vector<std::uint8_t> rec, packets;
  encode_heading(rec, test7k::make_attitude(test7k::kT0, 1).front(), kSrc);
  fragment(rec, 3, {}, packets);
  c.send_bytes(packets);
  // A 7500 whose RTH is cut short (checksum valid, RTH 8 bytes instead of 24).
  {
    std::vector<std::uint8_t> shortrc, p2;
    RecordBuilder bld(shortrc);
    RecordFrame f;
    f.record_type = kRemoteControl;
    f.device_id = kDevice;
    bld.begin(f);
    shortrc.insert(shortrc.end(), 8, 0x01);
    bld.end();
    fragment(shortrc, 4, {}, p2);
    c.send_bytes(p2);
  }
  // A 7500 addressed to another device: 7502 INVALID_DEVICE_ID.
  c.send(command(kRcSubscribe, 21, {kRawDetection}), 7101);
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 1; }));
  CHECK(c.type(0) == kRemoteNak);
  CHECK(reply_of(c.records[0]).error_code == 0x7009);
  // The same connection still works.
  c.send(command(kRcSubscribe, 22, {kRawDetection}));
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 2; }));
  CHECK(c.type(1) == kRemoteAck);
  // Once the sonar publishes records of device 50 (a T50), commands addressed to 50 are accepted
  // too, and the packets of those records name 50 as their source.
  std::vector<std::uint8_t> t50;
  encode_heading(t50, test7k::make_attitude(test7k::kT0, 1).front(), {50, 0, false});
  CHECK(server.publish(kHeading, t50) == 0);
  c.send(command(kRcSubscribe, 23, {kRawDetection, kHeading}), 50);
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 3; }));
  CHECK(c.type(2) == kRemoteAck);
  CHECK(server.publish(kHeading, t50) == 1);
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 4; }));
  CHECK(c.frames[3].source_device == 50);
  c.records.resize(2);
  c.frames.resize(2);
  const SonarServer::Counters k = server.counters();
  CHECK(k.bad_frames >= 1);
  CHECK(k.bad_records == 2);
  CHECK(k.commands_naked == 1);
  CHECK(k.commands_acked == 2);
  CHECK(server.client_count() == 1);

  SECTION("a client that disconnects mid-frame leaves the server serving others") {
    {
      Client quitter(server.port());
      std::vector<std::uint8_t> r2, p3;
      encode_remote_control(r2, command(kRcSubscribe, 1, {kPosition}), {kDevice, 0, false});
      fragment(r2, 5, {}, p3);
      quitter.send_bytes(std::span<const std::uint8_t>(p3).first(p3.size() / 2));
      REQUIRE(run_until(io, {&c}, [&] { return server.client_count() == 2; }));
    }  // closed here, half a frame sent
    REQUIRE(run_until(io, {&c}, [&] { return server.client_count() == 1; }));
    std::vector<std::uint8_t> r7027;
    encode_raw_detection(r7027, test7k::make_ping(1, 8), kSrc);
    CHECK(server.publish(kRawDetection, r7027) == 1);
    REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 3; }));
    CHECK(c.type(2) == kRawDetection);
  }
}

TEST_CASE("A client that never reads is dropped without blocking publish", "[protocol]") {
  asio::io_context io;
  ServerOptions o = options();
  o.max_queue_bytes = 256U << 10U;
  o.max_consecutive_drops = 16;
  SonarServer server(io, o, nullptr);
  server.start();
  Client sleeper(server.port());
  Client reader(server.port());
  sleeper.send(command(kRcSubscribe, 1, {kRawDetection}));
  reader.send(command(kRcSubscribe, 2, {kRawDetection}));
  REQUIRE(run_until(io, {&reader}, [&] { return reader.records.size() == 1 && server.client_count() == 2; }));
  std::vector<std::uint8_t> r7027;
  encode_raw_detection(r7027, test7k::make_ping(2, 1500), kSrc);  // ~81 kB
  // Publish up to 2000 records (~160 MB offered); the sleeper's socket and queue fill and it is
  // disconnected, while publish returns at once each time and the reader keeps up.
  int published = 0;
  for (; published < 2000 && server.counters().clients_dropped_slow == 0; ++published) {
    server.publish(kRawDetection, r7027);
    io.poll();
    reader.pump();
  }
  CHECK(server.counters().clients_dropped_slow == 1);
  CHECK(server.counters().records_dropped >= 16);
  CHECK(server.client_count() == 1);
  // The reader receives what is published after that.
  const std::size_t before = reader.records.size();
  server.publish(kRawDetection, r7027);
  REQUIRE(run_until(io, {&reader}, [&] { return reader.records.size() > before; }));
  CHECK(reader.records.back() == r7027);
}

TEST_CASE("Connections beyond max_clients are closed and counted", "[protocol]") {
  asio::io_context io;
  ServerOptions o = options();
  o.max_clients = 2;
  SonarServer server(io, o, nullptr);
  server.start();
  Client a(server.port());
  Client b(server.port());
  REQUIRE(run_until(io, {&a, &b}, [&] { return server.client_count() == 2; }));
  Client c(server.port());
  REQUIRE(run_until(io, {&a, &b}, [&] { return server.counters().clients_rejected == 1; }));
  CHECK(server.client_count() == 2);
  // The rejected connection reads end-of-file (or a reset).
  std::array<std::uint8_t, 16> buf{};
  boost::system::error_code ec;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  do {
    (void)c.sock.read_some(asio::buffer(buf), ec);
    io.run_for(std::chrono::milliseconds(2));
  } while (ec == asio::error::would_block && std::chrono::steady_clock::now() < deadline);
  CHECK((ec == asio::error::eof || ec == asio::error::connection_reset));
  // The others are still served.
  a.send(command(kRcUnsubscribeAll, 1));
  REQUIRE(run_until(io, {&a, &b}, [&] { return a.records.size() == 1; }));
  CHECK(a.type(0) == kRemoteAck);
}

namespace {

/// A 7500 as MB-System's r7kc sends it: the DRF offset field holds 64 (the DRF size).
std::vector<std::uint8_t> mbsystem_7500(const RemoteControl& rc, std::uint32_t device) {
  std::vector<std::uint8_t> rec, packets;
  encode_remote_control(rec, rc, {device, 0, false});
  const std::uint16_t offset = kDrfRthOffsetMbSystem;
  std::memcpy(rec.data() + 2, &offset, 2);
  const std::uint32_t sum = byte_sum(std::span<const std::uint8_t>(rec).first(rec.size() - 4));
  std::memcpy(rec.data() + rec.size() - 4, &sum, 4);
  fragment(rec, 9, {}, packets);
  return packets;
}

std::uint32_t device_of(const std::vector<std::uint8_t>& rec) {
  std::uint32_t d = 0;
  std::memcpy(&d, rec.data() + 36, 4);
  return d;
}

}  // namespace

TEST_CASE("A subscription from MB-System's 7k client (DRF offset 64) is acknowledged", "[protocol]") {
  asio::io_context io;
  SonarServer server(io, options(), nullptr);
  server.start();
  Client c(server.port());
  c.send_bytes(mbsystem_7500(command(kRcSubscribe, 31, {kSonarSettings, kRawDetection}), kDevice));
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 1; }));
  CHECK(c.type(0) == kRemoteAck);
  CHECK(reply_of(c.records[0]).ticket == 31);
  std::vector<std::uint8_t> r7027;
  encode_raw_detection(r7027, test7k::make_ping(1, 64), kSrc);
  CHECK(server.publish(kRawDetection, r7027) == 1);
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 2; }));
  CHECK(c.records[1] == r7027);
  // One packet per record that fits: what mbtrnpp requires (packet = record + 36-byte frame).
  CHECK(c.frames[1].total_packets == 1);
  CHECK(c.frames[1].packet_size == c.frames[1].total_size + kNetworkFrameSize);
  CHECK(server.counters().bad_records == 0);
}

TEST_CASE("7501 and 7502 carry the sonar's device id and the sonar clock's time", "[protocol]") {
  asio::io_context io;
  ServerOptions o = options();
  o.device_id = kGenericMbesDevice;  // until the installation says otherwise
  const model::UtcNs sonar_t = model::from_civil(2031, 2, 3, 4, 5, 6, 0);
  o.now_utc_ns = [&] { return sonar_t; };
  SonarServer server(io, o, nullptr);
  server.set_source(50, 0);  // a SeaBat T50
  server.start();
  Client c(server.port());
  c.send_bytes(mbsystem_7500(command(kRcSubscribe, 41, {kRawDetection}), 50));  // mbtrnpp's T50
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 1; }));
  CHECK(c.type(0) == kRemoteAck);
  CHECK(device_of(c.records[0]) == 50);
  RecordView v;
  REQUIRE(parse_record(c.records[0], 0, v) == DecodeStatus::ok);
  CHECK(std::llabs(v.frame.t_utc_ns - sonar_t) <= 4'000);  // 7KTIME resolution
  // Addressed to a T20 (20): not this sonar.
  c.send_bytes(mbsystem_7500(command(kRcSubscribe, 42, {kRawDetection}), 20));
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 2; }));
  CHECK(c.type(1) == kRemoteNak);
  CHECK(reply_of(c.records[1]).error_code == 0x7009);
  CHECK(device_of(c.records[1]) == 50);
  // The 7k sonar source id (stream7k's 7125 request) is always served.
  c.send_bytes(mbsystem_7500(command(kRcSubscribe, 43, {kRawDetection}), kSonarSourceDevice));
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 3; }));
  CHECK(c.type(2) == kRemoteAck);
}

TEST_CASE("Subscriptions are a bounded set per client: duplicates count once, too many are refused",
          "[protocol]") {
  asio::io_context io;
  ServerOptions o = options();
  o.max_subscriptions = 3;
  SonarServer server(io, o, nullptr);
  server.start();
  Client c(server.port());
  // Five entries, two distinct types: fits the bound of three.
  c.send(command(kRcSubscribe, 1, {kRawDetection, kRawDetection, kPosition, kRawDetection, kPosition}));
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 1; }));
  CHECK(c.type(0) == kRemoteAck);
  std::vector<std::uint8_t> r1003;
  encode_position(r1003, test7k::make_position(test7k::kT0), kSrc);
  CHECK(server.publish(kPosition, r1003) == 1);  // once, not twice
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 2; }));
  // Four distinct types: refused, and the previous set stays.
  c.send(command(kRcSubscribe, 2, {kRawDetection, kPosition, kHeading, kAttitude}));
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 3; }));
  CHECK(c.type(2) == kRemoteNak);
  CHECK(reply_of(c.records[2]).error_code == 0x7008);
  CHECK(server.counters().subscriptions_refused == 1);
  CHECK(server.publish(kPosition, r1003) == 1);
  CHECK(server.publish(kHeading, r1003) == 0);
  // A long list of one repeated type is one subscription (no per-publish scan of the list).
  std::vector<std::uint32_t> many(200'000, kHeading);
  c.send(command(kRcSubscribe, 3, many));
  REQUIRE(run_until(io, {&c}, [&] { return c.records.size() == 5; }));
  CHECK(c.type(4) == kRemoteAck);
  CHECK(server.publish(kHeading, r1003) == 1);
  CHECK(server.publish(kPosition, r1003) == 0);  // the new set replaced the old
}

TEST_CASE("A client that never subscribes is closed after the idle timeout", "[protocol]") {
  asio::io_context io;
  ServerOptions o = options();
  o.idle_timeout_s = 0.2;
  SonarServer server(io, o, nullptr);
  server.start();
  Client silent(server.port());
  REQUIRE(run_until(io, {&silent}, [&] { return server.counters().clients_accepted == 1; }));
  REQUIRE(run_until(io, {&silent}, [&] { return server.client_count() == 0; },
                    std::chrono::milliseconds(5000)));
  CHECK(server.counters().clients_timed_out == 1);
}

TEST_CASE("A subscribed client that reads is never timed out; one that stops reading is", "[protocol]") {
  asio::io_context io;
  ServerOptions o = options();
  o.idle_timeout_s = 0.2;
  o.max_consecutive_drops = 1'000'000;  // only the idle timeout may close the sleeper
  o.max_queue_bytes = 1U << 20U;
  SonarServer server(io, o, nullptr);
  server.start();
  Client reader(server.port());
  Client sleeper(server.port());
  reader.send(command(kRcSubscribe, 1, {kRawDetection}));
  sleeper.send(command(kRcSubscribe, 2, {kRawDetection}));
  REQUIRE(run_until(io, {&reader}, [&] {
    return reader.records.size() == 1 && server.counters().commands_acked == 2;
  }));
  std::vector<std::uint8_t> r7027;
  encode_raw_detection(r7027, test7k::make_ping(2, 1500), kSrc);  // ~81 kB
  // Publish for at least ten idle timeouts (bounded by a record count too): the sleeper's socket
  // and queue fill, it takes nothing and is closed; the reader keeps reading and stays.
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 200'000 && std::chrono::steady_clock::now() - start < std::chrono::seconds(2); ++i) {
    server.publish(kRawDetection, r7027);
    io.run_for(std::chrono::milliseconds(1));
    reader.pump();
  }
  CHECK(server.counters().clients_timed_out == 1);
  CHECK(server.client_count() == 1);
  const std::size_t before = reader.records.size();
  CHECK(server.publish(kRawDetection, r7027) == 1);
  REQUIRE(run_until(io, {&reader}, [&] { return reader.records.size() > before; }));
}

TEST_CASE("Accept errors (out of descriptors) pause accepting, are counted and reported once",
          "[protocol]") {
  asio::io_context io;
  ServerOptions o = options();
  o.accept_retry_s = 0.1;
  std::vector<std::string> warnings;
  o.on_warning = [&](const std::string& m) { warnings.push_back(m); };
  SonarServer server(io, o, nullptr);
  server.start();
  // Lower this process's descriptor limit so that the client's socket still fits but the
  // server's accept does not (EMFILE), then restore it.
  rlimit saved{};
  REQUIRE(::getrlimit(RLIMIT_NOFILE, &saved) == 0);
  const int probe = ::dup(0);
  REQUIRE(probe >= 0);
  ::close(probe);
  rlimit tight = saved;
  tight.rlim_cur = static_cast<rlim_t>(probe) + 1;  // room for exactly one more descriptor
  REQUIRE(::setrlimit(RLIMIT_NOFILE, &tight) == 0);
  // A plain socket: an io_context would need descriptors of its own.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(server.port());
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const int connected =
      fd >= 0 ? ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) : -1;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 50; ++i) io.run_for(std::chrono::milliseconds(10));
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const SonarServer::Counters during = server.counters();
  REQUIRE(::setrlimit(RLIMIT_NOFILE, &saved) == 0);
  REQUIRE(fd >= 0);
  REQUIRE(connected == 0);
  CHECK(during.accept_errors >= 1);
  // Paced by the retry pause, not a busy loop (which would fail thousands of times).
  CHECK(static_cast<double>(during.accept_errors) <= 2.0 + elapsed_s / o.accept_retry_s);
  CHECK(during.clients_accepted == 0);
  // With descriptors available again the waiting client is accepted.
  const bool accepted = run_until(io, {}, [&] { return server.client_count() == 1; });
  ::close(fd);
  REQUIRE(accepted);
  REQUIRE(warnings.size() == 2);  // one for the failing episode, one when it ends
  CHECK(warnings[0].find("accept failed") != std::string::npos);
}
