// Corrupt and truncated input: seeded random mutations of a recording mbemu wrote and of the real
// samples. The decoder must not crash, must terminate (every report advances), must account for
// every input byte in exactly one report, and must find every datagram a mutation left intact.
// The coverage-guided fuzz target is fuzz/targets/kmall.cpp (docs/reliability.md).

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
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
#include "protocols/all/install_text.hpp"
#include "protocols/text_number.hpp"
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

// What decoding one input found.
struct Found {
  std::size_t ok = 0;          ///< reports with status ok
  std::size_t bad = 0;         ///< reports with any other status
  bool partitioned = false;    ///< a partition report (part k/n, re-joined, bad_partition)
  bool tiled = true;           ///< reports in order, each input byte in exactly one report
  std::vector<protocols::DatagramInfo> reports;
};

Found decode_found(const std::vector<std::uint8_t>& bytes) {
  Found f;
  std::size_t next = 0;
  km::decode_stream(bytes, [&](const protocols::Decoded& d) {
    (d.info.status == protocols::DecodeStatus::ok ? f.ok : f.bad) += 1;
    f.reports.push_back(d.info);
    if (d.info.status == protocols::DecodeStatus::bad_partition ||
        d.info.detail.rfind("part ", 0) == 0 || d.info.detail.find("re-joined") != std::string::npos) {
      f.partitioned = true;
      return;
    }
    f.tiled = f.tiled && d.info.offset == next && d.info.size > 0;
    next = d.info.offset + d.info.size;
  });
  f.tiled = f.tiled && (f.partitioned || next == bytes.size());
  return f;
}

/// A byte range [begin, end) of a seed.
struct Extent {
  std::size_t begin = 0, end = 0;
};

/// The seed's datagrams that a mutation leaves whole: no position in `touched` lies in them, no
/// insertion falls strictly inside, and a truncation to `kept_bytes` keeps them entire.
std::size_t intact(const std::vector<Extent>& datagrams, const std::vector<std::size_t>& touched,
                   std::size_t inserted_at, std::size_t kept_bytes) {
  std::size_t n = 0;
  for (const Extent& e : datagrams) {
    bool whole = e.end <= kept_bytes && !(e.begin < inserted_at && inserted_at < e.end);
    for (const std::size_t p : touched) whole = whole && !(e.begin <= p && p < e.end);
    n += whole ? 1 : 0;
  }
  return n;
}

}  // namespace

TEST_CASE("Random mutations of KMALL input never crash or hang the decoder, lose no byte and "
          "keep every intact datagram", "[protocol]") {
  std::vector<std::vector<std::uint8_t>> seeds{small_recording()};
  for (const char* rel : {"vendor/em2040_MRZ_versionH.kmall", "vendor/em2040_MRZ_versionF.kmall"}) {
    if (auto p = test::find_data(rel)) {
      std::ifstream f(*p, std::ios::binary);
      seeds.emplace_back(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    }
  }
  // Each seed decodes whole: its datagrams are the extents the mutations are judged against.
  std::vector<std::vector<Extent>> extents;
  for (const auto& seed : seeds) {
    const Found clean = decode_found(seed);
    REQUIRE(clean.bad == 0);
    REQUIRE_FALSE(clean.partitioned);
    REQUIRE(clean.tiled);
    std::vector<Extent> e;
    for (const auto& r : clean.reports) e.push_back({r.offset, r.offset + r.size});
    extents.push_back(std::move(e));
  }
  std::mt19937 rng(20261212);
  constexpr int kKinds = 4;
  std::array<std::size_t, kKinds> damaged_runs{};  // runs per mutation kind with a bad report
  std::size_t partitioned_runs = 0, intact_total = 0, found_total = 0;
  constexpr int kRuns = 2000;
  for (int iter = 0; iter < kRuns; ++iter) {
    const std::size_t s = static_cast<std::size_t>(iter) % seeds.size();
    std::vector<std::uint8_t> b = seeds[s];
    const int kind = static_cast<int>(rng() % kKinds);
    std::uniform_int_distribution<std::size_t> pos(0, b.size() - 1);
    std::vector<std::size_t> touched;
    std::size_t inserted_at = 0, kept = b.size();
    switch (kind) {
      case 0:  // flip a few bytes
        for (int k = 0; k < 1 + static_cast<int>(rng() % 8); ++k) {
          touched.push_back(pos(rng));
          b[touched.back()] = static_cast<std::uint8_t>(rng());
        }
        break;
      case 1:  // truncate
        kept = pos(rng);
        b.resize(kept);
        break;
      case 2: {  // corrupt a length or count field near a struct start
        const std::size_t at = pos(rng) & ~std::size_t{1};
        if (at + 2 <= b.size()) {
          b[at] = 0xFF;
          b[at + 1] = static_cast<std::uint8_t>(rng());
          touched = {at, at + 1};
        }
        break;
      }
      default: {  // insert garbage
        std::vector<std::uint8_t> junk(1 + rng() % 64);
        for (auto& j : junk) j = static_cast<std::uint8_t>(rng());
        inserted_at = pos(rng);
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(inserted_at), junk.begin(), junk.end());
      }
    }
    const Found found = decode_found(b);
    CHECK(found.reports.size() <= b.size() + 1);  // every report advances: the walk ends
    if (found.partitioned) {  // a corrupted partition field: the byte accounting differs
      ++partitioned_runs;
      continue;
    }
    CHECK(found.tiled);
    const std::size_t whole = intact(extents[s], touched, inserted_at, kept);
    CHECK(found.ok >= whole);  // resynchronisation finds every datagram the mutation spared
    intact_total += whole;
    found_total += found.ok;
    if (found.bad > 0) ++damaged_runs[static_cast<std::size_t>(kind)];
  }
  // What the mutations found: every kind damaged some inputs, which were reported, not hidden.
  for (const std::size_t n : damaged_runs) CHECK(n > 0);
  CHECK(partitioned_runs < static_cast<std::size_t>(kRuns) / 20);
  CHECK(intact_total > 0);
  CHECK(found_total >= intact_total);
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
  // #CHE (compatibility heave) is not translated (#MWC, the example before, now is).
  const std::size_t start = km::begin_datagram(w, "#CHE", 0, 1, 2040, test::kT0);
  w.put<std::uint16_t>(1);
  w.put<std::uint16_t>(1);
  w.zeros(33);
  const std::size_t size = km::end_datagram(w, start);
  CHECK(size == 20 + 40 + 4);
  km::encode_svt(model::SurfaceSoundSpeed{}, {}, b);  // a known one after it
  std::vector<protocols::Decoded> out;
  km::decode_stream(b, [&](const protocols::Decoded& d) { out.push_back(d); });
  REQUIRE(out.size() == 2);
  CHECK(out[0].info.type == "#CHE");
  CHECK(out[0].info.status == protocols::DecodeStatus::unsupported);
  CHECK(out[0].info.t_utc_ns == test::kT0);
  CHECK(out[0].info.size == 64);
  CHECK(out[1].info.type == "#SVT");
  CHECK(out[1].info.status == protocols::DecodeStatus::ok);
}

// Found by the kmall libFuzzer target (fuzz/regressions/kmall/): an #IIP serial number of
// 2040000000000 was cast from double to uint32 (undefined behaviour). The .all 'I' text's SMH had
// the same cast, guarded only against negative values.
TEST_CASE("Installation text numbers too large for their field are not converted", "[protocol]") {
  using mbemu::protocols::unsigned_in_range_or;
  CHECK(unsigned_in_range_or<std::uint32_t>(4294967295.0, 7) == 4294967295U);
  CHECK(unsigned_in_range_or<std::uint32_t>(4294967296.0, 7) == 7);
  CHECK(unsigned_in_range_or<std::uint16_t>(65535.9, 7) == 65535);
  CHECK(unsigned_in_range_or<std::uint16_t>(-0.5, 7) == 7);
  CHECK(unsigned_in_range_or<std::uint32_t>(std::nan(""), 7) == 7);

  mbemu::model::Installation kmall_inst;
  (void)mbemu::protocols::kmall::parse_installation_text(
      "SERIALno:,TX:2040000000000,RX:40001,SERIALno-END,EMXV:EM9999999,SN=1e12,", kmall_inst);
  CHECK(kmall_inst.serial_number == 0);  // SN=1e12 came last: not representable
  CHECK(kmall_inst.secondary_serial == 40001);
  CHECK(kmall_inst.model_number == 0);

  mbemu::model::Installation all_inst;
  all_inst.serial_number = 123;
  (void)mbemu::protocols::all::parse_installation_text("WLZ=-7.20,SMH=1000000000000,", all_inst);
  CHECK(all_inst.serial_number == 123);  // kept: the text's value does not fit
}

// Found by the kmall libFuzzer target (fuzz/regressions/kmall/): an #SCL clock offset of 2.9e32 s
// went into seconds_to_ns, whose double-to-int64 conversion is then undefined behaviour.
TEST_CASE("An #SCL clock offset out of range or NaN is a bad field", "[protocol]") {
  namespace kmall = mbemu::protocols::kmall;
  mbemu::model::ClockSample clock;
  clock.t_utc_ns = 1'700'000'000'000'000'000LL;
  clock.t_received_utc_ns = clock.t_utc_ns + 12'345;  // deviation 12345 ns marks the field
  std::vector<std::uint8_t> dg;
  kmall::encode_scl(clock, kmall::Identity{}, dg);
  const std::int32_t dev_ns = 12'345;
  std::size_t dev_at = 0;
  // (after the header, whose nanoseconds field holds 12345 too)
  for (std::size_t i = kmall::kHeaderBytes; i + 4 <= dg.size() && dev_at == 0; ++i)
    if (std::memcmp(dg.data() + i, &dev_ns, 4) == 0) dev_at = i;
  REQUIRE(dev_at >= kmall::kHeaderBytes + 4);
  REQUIRE(kmall::decode_datagram(dg, 0).info.status == mbemu::protocols::DecodeStatus::ok);
  for (const float offset_s : {2.9e32F, -1e10F, std::nanf("")}) {
    std::memcpy(dg.data() + dev_at - 4, &offset_s, 4);
    CHECK(kmall::decode_datagram(dg, 0).info.status == mbemu::protocols::DecodeStatus::bad_field);
  }
  const float one_hour_s = 3600.0F;
  std::memcpy(dg.data() + dev_at - 4, &one_hour_s, 4);
  CHECK(kmall::decode_datagram(dg, 0).info.status == mbemu::protocols::DecodeStatus::ok);
}
