// GCC 12 at -O3 reports -Wnull-dereference false positives inside Asio's scheduler (inlined
// into this file); the warning stays on everywhere else.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif

// The KMALL UDP sender on 127.0.0.1 only: a receiver socket in the test gets every payload,
// partitioned MRZ parts re-join to the datagram sent, and bad settings are refused.

#include <catch2/catch.hpp>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/socket_base.hpp>

#include "protocols/codec.hpp"
#include "protocols/kmall/encoder.hpp"
#include "protocols/kmall/partition.hpp"
#include "protocols/kmall/udp_sender.hpp"
#include "src/model/config_error.hpp"
#include "tests/protocols/kmall/kmall_test_util.hpp"

namespace {

using namespace mbemu;
namespace km = mbemu::protocols::kmall;
namespace ip = boost::asio::ip;

// Receives up to `n` payloads, waiting at most about two seconds in total.
std::vector<std::vector<std::uint8_t>> receive(ip::udp::socket& s, std::size_t n) {
  std::vector<std::vector<std::uint8_t>> got;
  std::vector<std::uint8_t> buf(65536);
  for (int tries = 0; tries < 200 && got.size() < n; ++tries) {
    boost::system::error_code ec;
    ip::udp::endpoint from;
    const std::size_t len = s.receive_from(boost::asio::buffer(buf), from, 0, ec);
    if (ec == boost::asio::error::would_block) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    REQUIRE_FALSE(ec);
    got.emplace_back(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(len));
  }
  return got;
}

}  // namespace

TEST_CASE("The UDP sender delivers datagrams and partitioned MRZ on loopback", "[protocol]") {
  boost::asio::io_context io;
  ip::udp::socket rx(io, ip::udp::endpoint(ip::make_address("127.0.0.1"), 0));
  rx.set_option(boost::asio::socket_base::receive_buffer_size(1 << 20));
  rx.non_blocking(true);
  km::UdpSenderConfig cfg;
  cfg.port = rx.local_endpoint().port();
  km::UdpSender tx(io, cfg);

  std::vector<std::uint8_t> spo, mrz;
  model::PositionSample fix;
  fix.t_utc_ns = test::kT0;
  fix.raw_sentence = "$GPGGA,1";
  km::encode_spo(fix, {}, spo);
  const model::Ping ping = test::make_ping(512, 40);  // about 103 kB: two parts
  km::encode_mrz(ping, mrz);
  REQUIRE(km::plan_parts(mrz, km::kMaxUdpDatagramBytes).parts == 2);

  for (int round = 0; round < 3; ++round) {
    REQUIRE(tx.send(spo));
    REQUIRE(tx.send(mrz));
    const auto got = receive(rx, 3);
    REQUIRE(got.size() == 3);
    CHECK(got[0] == spo);
    km::Reassembler joiner;
    CHECK(got[1].size() <= km::kMaxUdpDatagramBytes);
    CHECK(got[2].size() <= km::kMaxUdpDatagramBytes);
    CHECK(joiner.add(got[1]) == km::Reassembler::Result::part_stored);
    REQUIRE(joiner.add(got[2]) == km::Reassembler::Result::complete);
    const auto joined = joiner.datagram();
    CHECK(std::vector<std::uint8_t>(joined.begin(), joined.end()) == mrz);
  }
  CHECK(tx.stats().datagrams_sent == 6);
  CHECK(tx.stats().packets_sent == 9);
  CHECK(tx.stats().partitioned == 3);
  CHECK(tx.stats().dropped_would_block == 0);

  // A non-M datagram too big for UDP is counted, not sent.
  model::SoundVelocityProfile svp;
  svp.points.resize(3300);
  std::vector<std::uint8_t> big;
  km::encode_svp(svp, {}, big);
  CHECK_FALSE(tx.send(big));
  CHECK(tx.stats().dropped_oversize == 1);
}

TEST_CASE("The UDP sender refuses impossible settings with the key named", "[protocol]") {
  boost::asio::io_context io;
  km::UdpSenderConfig cfg;
  cfg.address = "not-an-address";
  CHECK_THROWS_WITH(km::UdpSender(io, cfg), Catch::Contains("address"));
  cfg.address = "225.1.20.40";
  cfg.multicast_ttl = 300;
  CHECK_THROWS_WITH(km::UdpSender(io, cfg), Catch::Contains("multicast_ttl"));
  cfg = {};
  cfg.max_datagram_bytes = 70'000;
  CHECK_THROWS_WITH(km::UdpSender(io, cfg), Catch::Contains("max_datagram_bytes"));
}

TEST_CASE("The record writer feeds the UDP sender one datagram at a time", "[protocol]") {
  boost::asio::io_context io;
  ip::udp::socket rx(io, ip::udp::endpoint(ip::make_address("127.0.0.1"), 0));
  rx.set_option(boost::asio::socket_base::receive_buffer_size(1 << 20));
  rx.non_blocking(true);
  km::UdpSenderConfig cfg;
  cfg.port = rx.local_endpoint().port();
  km::UdpSender tx(io, cfg);
  auto sink = protocols::kmall_codec().make_writer(
      [&](std::span<const std::uint8_t> b) { CHECK(tx.send(b)); }, test::make_installation());
  model::PositionSample fix;
  fix.t_utc_ns = test::kT0;
  fix.raw_sentence = "$GPGGA,1";
  sink->write(protocols::Record{fix});
  sink->write(protocols::Record{test::make_ping(512, 40)});
  // #IIP, #SPO, #IOP, then the ping in two parts.
  const auto got = receive(rx, 5);
  REQUIRE(got.size() == 5);
  auto type = [](const std::vector<std::uint8_t>& b) { return std::string(b.begin() + 4, b.begin() + 8); };
  CHECK(type(got[0]) == "#IIP");
  CHECK(type(got[1]) == "#SPO");
  CHECK(type(got[2]) == "#IOP");
  CHECK(type(got[3]) == "#MRZ");
  CHECK(type(got[4]) == "#MRZ");
  CHECK(tx.stats().datagrams_sent == 4);
}
