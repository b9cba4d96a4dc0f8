// .all over UDP on 127.0.0.1: packets start at STX, one datagram each, decodable on their own;
// sends never block and failures are counted.

// GCC 12 at -O3 reports -Wnull-dereference false positives inside Asio's scheduler.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif

#include <catch2/catch.hpp>

#include <array>
#include <chrono>
#include <thread>

#include <boost/asio/ip/udp.hpp>

#include "protocols/all/decoder.hpp"
#include "protocols/all/udp_sender.hpp"
#include "src/model/config_error.hpp"
#include "tests/protocols/all/util.hpp"

using namespace mbemu;
namespace asio = boost::asio;

namespace {

/// Receives what is queued on a non-blocking socket, waiting at most ~2 s for `want` packets.
std::vector<std::vector<std::uint8_t>> receive(asio::ip::udp::socket& s, std::size_t want) {
  std::vector<std::vector<std::uint8_t>> packets;
  std::array<std::uint8_t, 65536> buf{};
  for (int tries = 0; tries < 200 && packets.size() < want; ++tries) {
    boost::system::error_code ec;
    asio::ip::udp::endpoint from;
    const std::size_t n = s.receive_from(asio::buffer(buf), from, 0, ec);
    if (ec == asio::error::would_block) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    REQUIRE_FALSE(ec);
    packets.emplace_back(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return packets;
}

}  // namespace

TEST_CASE("A ping goes out on UDP as STX-framed .all datagrams that decode alone", "[protocol]") {
  asio::io_context io;
  asio::ip::udp::socket rx(io, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  rx.non_blocking(true);
  const std::uint16_t port = rx.local_endpoint().port();

  protocols::all::UdpSender tx(io, "127.0.0.1", port);
  CHECK(tx.destination().port() == port);
  const model::Ping ping = test::all::make_ping(128);
  tx.send(ping);
  tx.finish();
  // I, R, C, P, A, X, N, Y, then i.
  const auto packets = receive(rx, 9);
  REQUIRE(packets.size() == 9);
  CHECK(tx.stats().datagrams_sent == 9);
  CHECK(tx.stats().datagrams_dropped == 0);
  std::string types;
  std::size_t bytes = 0;
  protocols::all::DecodeContext ctx;
  model::Ping xyz;
  for (const auto& p : packets) {
    REQUIRE(p.size() >= 20);
    CHECK(p[0] == 0x02);
    bytes += p.size();
    protocols::Decoded d;
    protocols::all::decode_datagram(p, 0, ctx, d);
    CHECK(d.info.status == protocols::DecodeStatus::ok);
    CHECK(d.info.size == p.size());
    types += d.info.type;
    if (d.info.type == "X") xyz = std::get<model::Ping>(d.record);
    if (d.info.type == "N") {
      const auto& ra = std::get<model::Ping>(d.record);
      REQUIRE(protocols::all::merge_range_angle(xyz, ra, ctx));
    }
    if (d.info.type == "Y") {
      protocols::all::DatagramView v{p, {}};
      REQUIRE(protocols::all::read_header(p, v.header));
      REQUIRE(protocols::all::decode_seabed_image89(v, xyz) == protocols::DecodeStatus::ok);
    }
  }
  CHECK(types == "IRCPAXNYi");
  CHECK(tx.stats().bytes_sent == bytes);
  REQUIRE(xyz.soundings.size() == 128);
  CHECK(xyz.soundings[17].twtt_s == ping.soundings[17].twtt_s);
  CHECK(xyz.soundings[17].y_m == ping.soundings[17].y_m);
  CHECK(xyz.soundings[17].si_num_samples == ping.soundings[17].si_num_samples);
  CHECK(xyz.si_samples_cdb.size() == ping.si_samples_cdb.size());
}

TEST_CASE("A datagram the socket cannot take is dropped and counted, not queued", "[protocol]") {
  asio::io_context io;
  protocols::all::UdpSender tx(io, "127.0.0.1", 9);  // discard port: nothing listens
  // Larger than any UDP payload: the kernel refuses it at once (EMSGSIZE).
  std::vector<std::uint8_t> huge(70'000, 0);
  huge[0] = 0x02;
  CHECK_FALSE(tx.send_datagram(huge));
  CHECK(tx.stats().datagrams_dropped == 1);
  CHECK(tx.stats().datagrams_sent == 0);
}

TEST_CASE("A non-numeric destination address is a configuration error", "[protocol]") {
  asio::io_context io;
  CHECK_THROWS_AS(protocols::all::UdpSender(io, "not-an-address", 5000), model::ConfigError);
}
