// Seeded random mutations of .all recordings (the real EM 120 sample and a file mbemu wrote):
// the decoder must terminate, report every input byte in exactly one datagram, in order, and
// never crash or read out of bounds (run under -DMBEMU_SANITIZE=ON to check the latter).

#include <catch2/catch.hpp>

#include <cstring>
#include <random>

#include "tests/protocols/all/util.hpp"
#include "tests/test_data.hpp"

using namespace mbemu;

namespace {

std::vector<std::uint8_t> mutate(std::vector<std::uint8_t> b, std::mt19937& rng) {
  std::uniform_int_distribution<int> kind(0, 5);
  std::uniform_int_distribution<int> byte(0, 255);
  const int edits = 1 + static_cast<int>(rng() % 8);
  for (int e = 0; e < edits && !b.empty(); ++e) {
    std::uniform_int_distribution<std::size_t> pos(0, b.size() - 1);
    const std::size_t at = pos(rng);
    switch (kind(rng)) {
      case 0: b[at] = static_cast<std::uint8_t>(byte(rng)); break;          // overwrite
      case 1: b[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8)); break;  // bit flip
      case 2: b.erase(b.begin() + static_cast<std::ptrdiff_t>(at)); break;   // delete
      case 3:                                                                // insert
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), static_cast<std::uint8_t>(byte(rng)));
        break;
      case 4: b.resize(at); break;  // truncate
      default: {                    // a length field made huge or tiny
        if (at + 4 <= b.size()) {
          const auto v = static_cast<std::uint32_t>(rng() % 2 == 0 ? 0xFFFFFFF0u : rng() % 24);
          std::memcpy(b.data() + at, &v, 4);
        }
        break;
      }
    }
  }
  return b;
}

void check_decodes_everything(const std::vector<std::uint8_t>& bytes) {
  std::size_t next = 0;
  std::size_t count = 0;
  bool in_order = true;
  protocols::all_codec().decode(bytes, [&](const protocols::Decoded& d) {
    in_order = in_order && d.info.offset == next && d.info.size > 0;
    next = d.info.offset + d.info.size;
    ++count;
  });
  REQUIRE(in_order);
  REQUIRE(next == bytes.size());
  REQUIRE(count <= bytes.size());
}

}  // namespace

TEST_CASE("Randomly corrupted .all recordings decode without crash, hang or lost bytes", "[protocol]") {
  std::vector<std::vector<std::uint8_t>> seeds;
  if (const auto sample = test::find_data("vendor/em120_nbp1403_filtered.all")) {
    seeds.push_back(test::all::read_bytes(*sample));
  }
  {
    std::vector<std::uint8_t> file;
    auto sink = protocols::all_codec().make_writer(
        [&](std::span<const std::uint8_t> b) { file.insert(file.end(), b.begin(), b.end()); },
        model::Installation{});
    for (int i = 0; i < 3; ++i) {
      model::Ping p = test::all::make_ping(64, 1'600'000'000'000'000'000LL + i * 200'000'000LL);
      sink->write(p);
    }
    sink->finish();
    seeds.push_back(std::move(file));
  }
  std::mt19937 rng(20260412u);
  for (const auto& seed : seeds) {
    check_decodes_everything(seed);
    for (int i = 0; i < 1000; ++i) check_decodes_everything(mutate(seed, rng));
  }
  // Pure noise and tiny inputs.
  for (int i = 0; i < 200; ++i) {
    std::vector<std::uint8_t> noise(rng() % 300);
    for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
    check_decodes_everything(noise);
  }
  check_decodes_everything({});
}

TEST_CASE("Corrupted datagram bodies with repaired checksums decode without crash", "[protocol]") {
  // The checksum rejects almost every random mutation before the body decoders run; here each
  // mutated datagram gets a correct ETX and checksum again so that every body decoder sees
  // impossible counts, lengths and values.
  std::vector<std::vector<std::uint8_t>> datagrams;  // STX .. checksum
  auto collect = [&](const std::vector<std::uint8_t>& file) {
    protocols::all_codec().decode(file, [&](const protocols::Decoded& d) {
      if (d.info.status != protocols::DecodeStatus::ok && d.info.status != protocols::DecodeStatus::unsupported) return;
      const auto* first = file.data() + d.info.offset + 4;
      datagrams.emplace_back(first, first + d.info.size - 4);
    });
  };
  if (const auto sample = test::find_data("vendor/em120_nbp1403_filtered.all")) {
    collect(test::all::read_bytes(*sample));
  }
  {
    std::vector<std::uint8_t> file;
    auto sink = protocols::all_codec().make_writer(
        [&](std::span<const std::uint8_t> b) { file.insert(file.end(), b.begin(), b.end()); },
        model::Installation{});
    model::SoundVelocityProfile svp;
    svp.t_utc_ns = 1'600'000'000'000'000'000LL;
    svp.points = {{0.0, 1500.0, 0.0, 0.0}, {100.0, 1490.0, 0.0, 0.0}};
    sink->write(svp);
    sink->write(test::all::make_ping(40, 1'600'000'000'000'000'000LL));
    sink->finish();
    collect(file);
  }
  REQUIRE(datagrams.size() > 40);
  std::mt19937 rng(7u);
  std::size_t decoded_ok = 0;
  for (int round = 0; round < 20; ++round) {
    for (const auto& original : datagrams) {
      auto d = original;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits; ++e) {
        // Body bytes only (after the 16-byte header), or a shorter body.
        if (d.size() <= 20) break;
        const std::size_t at = 16 + rng() % (d.size() - 19);
        if (rng() % 5 == 0) {
          d.erase(d.begin() + static_cast<std::ptrdiff_t>(at), d.end() - 3);
        } else {
          d[at] = static_cast<std::uint8_t>(rng());
        }
      }
      if (d.size() >= 20) {
        d[d.size() - 3] = 0x03;
        unsigned sum = 0;
        for (std::size_t i = 1; i < d.size() - 3; ++i) sum += d[i];
        const auto cs = static_cast<std::uint16_t>(sum & 0xFFFFu);
        std::memcpy(d.data() + d.size() - 2, &cs, 2);
      }
      protocols::all::DecodeContext ctx;
      protocols::Decoded out;
      protocols::all::decode_datagram(d, 0, ctx, out);
      decoded_ok += out.info.status == protocols::DecodeStatus::ok ? 1 : 0;
      CHECK(out.info.size == d.size());
    }
  }
  CHECK(decoded_ok > 0);
}
