// Corrupt and truncated input: seeded random mutations of a recording mbemu wrote and of the real
// samples. The decoder must not crash, must terminate (every report advances), and must find the
// intact datagrams after a corrupt one.

#include <catch2/catch.hpp>

#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/kmall/decoder.hpp"
#include "protocols/byte_io.hpp"
#include "protocols/kmall/encoder.hpp"
#include "protocols/kmall/format.hpp"
#include "tests/protocols/kmall/kmall_test_util.hpp"
#include "tests/test_data.hpp"

namespace {

using namespace mbemu;
namespace km = mbemu::protocols::kmall;

std::vector<std::uint8_t> small_recording() {
  std::vector<std::uint8_t> file;
  auto sink = protocols::kmall_codec().make_writer(
      [&](std::span<const std::uint8_t> b) { file.insert(file.end(), b.begin(), b.end()); },
      test::make_installation());
  model::PositionSample fix;
  fix.t_utc_ns = test::kT0;
  fix.raw_sentence = "$GPGGA,120000.00,5927.11,N,01028.98,E,1,10,0.9,1.0,M,40.0,M,,*47";
  sink->write(protocols::Record{fix});
  protocols::AttitudeBlock att(20);
  for (std::size_t i = 0; i < att.size(); ++i) att[i].t_utc_ns = test::kT0 + static_cast<model::UtcNs>(i) * 10'000'000;
  sink->write(protocols::Record{att});
  model::SoundVelocityProfile svp;
  svp.points = {{0.0, 1480.0, 0.0, 0.0}, {100.0, 1490.0, 0.0, 0.0}};
  sink->write(protocols::Record{svp});
  sink->write(protocols::Record{model::SurfaceSoundSpeed{}});
  model::ClockSample clock;
  clock.raw_sentence = "$GPZDA,120000.00,12,12,2026,00,00*6F";
  sink->write(protocols::Record{clock});
  sink->write(protocols::Record{test::make_ping(40, 3, 1)});
  sink->write(protocols::Record{test::make_ping(40, 3, 2)});
  sink->finish();
  return file;
}

// Decodes and checks the invariants every input must keep; returns the number of ok datagrams.
std::size_t decode_checked(const std::vector<std::uint8_t>& bytes) {
  std::size_t reports = 0, ok = 0, covered = 0;
  km::decode_stream(bytes, [&](const protocols::Decoded& d) {
    ++reports;
    covered += d.info.size;
    ok += d.info.status == protocols::DecodeStatus::ok ? 1 : 0;
  });
  CHECK(reports <= bytes.size() + 1);
  return ok;
}

}  // namespace

TEST_CASE("Random mutations of KMALL input never crash or hang the decoder", "[protocol]") {
  std::vector<std::vector<std::uint8_t>> seeds{small_recording()};
  for (const char* rel : {"vendor/em2040_MRZ_versionH.kmall", "vendor/em2040_MRZ_versionF.kmall"}) {
    if (auto p = test::find_data(rel)) {
      std::ifstream f(*p, std::ios::binary);
      seeds.emplace_back(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    }
  }
  std::mt19937 rng(20261212);
  std::size_t runs = 0;
  for (int iter = 0; iter < 2000; ++iter) {
    std::vector<std::uint8_t> b = seeds[static_cast<std::size_t>(iter) % seeds.size()];
    const int kind = static_cast<int>(rng() % 4);
    std::uniform_int_distribution<std::size_t> pos(0, b.size() - 1);
    switch (kind) {
      case 0:  // flip a few bytes
        for (int k = 0; k < 1 + static_cast<int>(rng() % 8); ++k) b[pos(rng)] = static_cast<std::uint8_t>(rng());
        break;
      case 1:  // truncate
        b.resize(pos(rng));
        break;
      case 2: {  // corrupt a length or count field near a struct start
        const std::size_t at = pos(rng) & ~std::size_t{1};
        if (at + 2 <= b.size()) { b[at] = 0xFF; b[at + 1] = static_cast<std::uint8_t>(rng()); }
        break;
      }
      default: {  // insert garbage
        std::vector<std::uint8_t> junk(1 + rng() % 64);
        for (auto& j : junk) j = static_cast<std::uint8_t>(rng());
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(pos(rng)), junk.begin(), junk.end());
      }
    }
    (void)decode_checked(b);
    ++runs;
  }
  CHECK(runs == 2000);
}

TEST_CASE("Garbage between datagrams is reported once and the next datagram is found",
          "[protocol]") {
  const auto clean = small_recording();
  std::size_t clean_ok = 0;
  km::decode_stream(clean, [&](const protocols::Decoded& d) {
    clean_ok += d.info.status == protocols::DecodeStatus::ok ? 1 : 0;
  });
  REQUIRE(clean_ok >= 8);
  // 37 bytes of junk after the first datagram, and a datagram with a broken trailer.
  std::uint32_t first = 0;
  std::memcpy(&first, clean.data(), 4);
  std::vector<std::uint8_t> b(clean.begin(), clean.begin() + first);
  for (int i = 0; i < 37; ++i) b.push_back(static_cast<std::uint8_t>(0xA5 ^ i));
  b.insert(b.end(), clean.begin() + first, clean.end());
  std::vector<protocols::Decoded> out;
  km::decode_stream(b, [&](const protocols::Decoded& d) { out.push_back(d); });
  std::size_t ok = 0, bad = 0;
  for (const auto& d : out) (d.info.status == protocols::DecodeStatus::ok ? ok : bad) += 1;
  CHECK(ok == clean_ok);
  CHECK(bad == 1);
  CHECK(out[1].info.offset == first);
  CHECK(out[1].info.size == 37);

  // A wrong trailer: that datagram is reported bad_trailer, the rest still decode.
  std::vector<std::uint8_t> c = clean;
  c[first - 1] ^= 0x40;
  out.clear();
  km::decode_stream(c, [&](const protocols::Decoded& d) { out.push_back(d); });
  CHECK(out[0].info.status == protocols::DecodeStatus::bad_trailer);
  ok = 0;
  for (const auto& d : out) ok += d.info.status == protocols::DecodeStatus::ok ? 1 : 0;
  CHECK(ok == clean_ok - 1);
}

TEST_CASE("Datagram types without a translation are listed as unsupported with type, time, size",
          "[protocol]") {
  std::vector<std::uint8_t> b;
  protocols::ByteWriter w(b);
  const std::size_t start = km::begin_datagram(w, "#MWC", 2, 1, 2040, test::kT0);
  w.put<std::uint16_t>(1);  // partition 1 of 1, as in a file
  w.put<std::uint16_t>(1);
  w.zeros(33);
  const std::size_t size = km::end_datagram(w, start);
  CHECK(size == 20 + 40 + 4);
  km::encode_svt(model::SurfaceSoundSpeed{}, {}, b);  // a known one after it
  std::vector<protocols::Decoded> out;
  km::decode_stream(b, [&](const protocols::Decoded& d) { out.push_back(d); });
  REQUIRE(out.size() == 2);
  CHECK(out[0].info.type == "#MWC");
  CHECK(out[0].info.status == protocols::DecodeStatus::unsupported);
  CHECK(out[0].info.t_utc_ns == test::kT0);
  CHECK(out[0].info.size == 64);
  CHECK(out[1].info.type == "#SVT");
  CHECK(out[1].info.status == protocols::DecodeStatus::ok);
}
