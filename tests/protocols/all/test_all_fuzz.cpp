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
