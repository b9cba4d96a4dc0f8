#include <catch2/catch.hpp>

#include <cstring>
#include <limits>
#include <random>

#include "protocols/byte_io.hpp"
#include "protocols/s7k/frame.hpp"
#include "protocols/s7k/records.hpp"
#include "tests/protocols/s7k/s7k_test_util.hpp"

using namespace mbemu;
using namespace mbemu::protocols;
using namespace mbemu::protocols::s7k;

namespace {

template <typename T>
T at(const std::vector<std::uint8_t>& b, std::size_t off) {
  T v{};
  std::memcpy(&v, b.data() + off, sizeof(T));
  return v;
}

std::vector<std::uint8_t> record_of_size(std::size_t body_bytes, std::uint32_t seed) {
  std::vector<std::uint8_t> out;
  RecordBuilder b(out);
  RecordFrame f;
  f.record_type = 7027;
  f.device_id = 7125;
  f.t_utc_ns = test7k::kT0;
  b.begin(f);
  std::mt19937 rng(seed);
  for (std::size_t i = 0; i < body_bytes; ++i) out.push_back(static_cast<std::uint8_t>(rng()));
  b.end();
  return out;
}

}  // namespace

TEST_CASE("7KTIME holds the UTC calendar fields of a time", "[protocol]") {
  // 2020-05-12 is day 133 of the leap year 2020 (31+29+31+30+12).
  const Time7k t = to_time7k(test7k::kT0);
  CHECK(t.year == 2020);
  CHECK(t.day == 133);
  CHECK(t.hours == 8);
  CHECK(t.minutes == 30);
  CHECK(t.seconds == Approx(1.5F));
  CHECK(from_time7k(t) == test7k::kT0);
  // Resolution of the f32 seconds: within 4 us anywhere in a minute.
  for (std::int64_t ns : {0LL, 999'999LL, 59'999'996'000LL, 33'123'456'789LL}) {
    const model::UtcNs u = model::from_civil(2024, 12, 31, 23, 59, 0) + ns;
    CHECK(std::llabs(from_time7k(to_time7k(u)) - u) <= 4'000);
  }
  CHECK(from_time7k(Time7k{}) == 0);
  // Out-of-range fields (garbage in a damaged record) give "no time", never an overflow.
  CHECK(from_time7k(Time7k{133, 100, 1.0F, 1, 1}) == 0);
  CHECK(from_time7k(Time7k{2020, 400, 1.0F, 1, 1}) == 0);
  CHECK(from_time7k(Time7k{2020, 10, std::numeric_limits<float>::quiet_NaN(), 1, 1}) == 0);
  CHECK(from_time7k(Time7k{2020, 10, 1e30F, 1, 1}) == 0);
}

TEST_CASE("A data record frame has the layout of DFD Table 5 and a byte-sum checksum", "[protocol]") {
  const std::vector<std::uint8_t> rec = record_of_size(10, 3);
  REQUIRE(rec.size() == 64 + 10 + 4);
  CHECK(at<std::uint16_t>(rec, 0) == 5);          // protocol version
  CHECK(at<std::uint16_t>(rec, 2) == 60);         // sync pattern to RTH
  CHECK(at<std::uint32_t>(rec, 4) == 0x0000FFFFU);
  CHECK(at<std::uint32_t>(rec, 8) == rec.size());
  CHECK(at<std::uint32_t>(rec, 12) == 0);         // no optional data
  CHECK(at<std::uint16_t>(rec, 20) == 2020);      // 7KTIME year
  CHECK(at<std::uint16_t>(rec, 22) == 133);       // day of year
  CHECK(at<float>(rec, 24) == Approx(1.5F));
  CHECK(rec[28] == 8);
  CHECK(rec[29] == 30);
  CHECK(at<std::uint16_t>(rec, 30) == 1);         // record version
  CHECK(at<std::uint32_t>(rec, 32) == 7027);
  CHECK(at<std::uint32_t>(rec, 36) == 7125);
  CHECK((at<std::uint16_t>(rec, 48) & 1U) == 1U); // checksum valid flag
  CHECK(at<std::uint32_t>(rec, 56) == 0);
  CHECK(at<std::uint32_t>(rec, 60) == 0);
  // Checksum: an independent sum of every byte before it.
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i + 4 < rec.size(); ++i) sum += rec[i];
  CHECK(at<std::uint32_t>(rec, rec.size() - 4) == sum);

  RecordView v;
  REQUIRE(parse_record(rec, 0, v) == DecodeStatus::ok);
  CHECK(v.checksum_checked);
  CHECK(v.body.size() == 10);
  CHECK(v.frame.t_utc_ns == test7k::kT0);
}

TEST_CASE("Corrupt record frames are rejected with their reason", "[protocol]") {
  std::vector<std::uint8_t> rec = record_of_size(20, 4);
  RecordView v;
  SECTION("a flipped data byte breaks the checksum") {
    rec[70] ^= 0x10;
    CHECK(parse_record(rec, 0, v) == DecodeStatus::bad_checksum);
    // With flags bit 0 clear the checksum is not claimed to be valid and is not checked.
    rec[48] = 0;
    CHECK(parse_record(rec, 0, v) == DecodeStatus::ok);
    CHECK_FALSE(v.checksum_checked);
  }
  SECTION("a wrong sync pattern") {
    rec[5] = 0;
    CHECK(parse_record(rec, 0, v) == DecodeStatus::bad_sync);
  }
  SECTION("a size beyond the input is truncation") {
    rec.pop_back();
    CHECK(parse_record(rec, 0, v) == DecodeStatus::truncated);
  }
  SECTION("an impossible size") {
    std::uint32_t small = 10;
    std::memcpy(rec.data() + 8, &small, 4);
    CHECK(parse_record(rec, 0, v) == DecodeStatus::bad_length);
  }
  SECTION("an optional-data offset outside the record") {
    std::uint32_t od = 5000;
    std::memcpy(rec.data() + 12, &od, 4);
    CHECK(parse_record(rec, 0, v) == DecodeStatus::bad_length);
  }
}

TEST_CASE("Large records are split into network packets of at most 60000 bytes", "[protocol]") {
  const std::vector<std::uint8_t> rec = record_of_size(150'000, 5);
  std::vector<std::uint8_t> packets;
  Addressing addr;
  addr.source_device = 7125;
  const std::size_t n = fragment(rec, 77, addr, packets);
  // 60000 - 36 data bytes per packet: ceil(150068 / 59964) = 3.
  REQUIRE(n == 3);
  REQUIRE(packets.size() == rec.size() + 3 * 36);
  std::size_t off = 0;
  std::size_t data_total = 0;
  for (std::uint32_t i = 0; i < 3; ++i) {
    CHECK(at<std::uint16_t>(packets, off) == 5);
    CHECK(at<std::uint16_t>(packets, off + 2) == 36);
    CHECK(at<std::uint32_t>(packets, off + 4) == 3);       // total packets
    CHECK(at<std::uint16_t>(packets, off + 8) == 1);       // total records
    CHECK(at<std::uint16_t>(packets, off + 10) == 77);     // transmission id
    const auto size = at<std::uint32_t>(packets, off + 12);
    CHECK(size <= 60'000);
    if (i < 2) CHECK(size == 60'000);
    CHECK(at<std::uint32_t>(packets, off + 16) == rec.size());  // total size without frames
    CHECK(at<std::uint32_t>(packets, off + 20) == i);
    CHECK(at<std::uint32_t>(packets, off + 32) == 7125);
    // The DRF (sync pattern) is in the first packet only, at the start of its data.
    const bool has_sync = at<std::uint32_t>(packets, off + 36 + 4) == 0x0000FFFFU;
    CHECK(has_sync == (i == 0));
    data_total += size - 36;
    off += size;
  }
  CHECK(data_total == rec.size());

  std::vector<std::vector<std::uint8_t>> got;
  Reassembler r([&](const NetworkFrame& nf, std::span<const std::uint8_t> record) {
    CHECK(nf.transmission_id == 77);
    got.emplace_back(record.begin(), record.end());
  });
  SECTION("reassembled from a stream in arbitrary chunks") {
    std::mt19937 rng(9);
    std::size_t p = 0;
    while (p < packets.size()) {
      const std::size_t k = std::min<std::size_t>(packets.size() - p, 1 + rng() % 7000);
      r.feed_stream(std::span<const std::uint8_t>(packets).subspan(p, k));
      p += k;
    }
    REQUIRE(got.size() == 1);
    CHECK(got[0] == rec);
    CHECK(r.pending_bytes() == 0);
  }
  SECTION("reassembled packet by packet, and a missing packet drops the record") {
    const auto first = std::span<const std::uint8_t>(packets).first(60'000);
    const auto second = std::span<const std::uint8_t>(packets).subspan(60'000, 60'000);
    const auto third = std::span<const std::uint8_t>(packets).subspan(120'000);
    r.feed_packet(first);
    r.feed_packet(third);  // out of order: the record is dropped
    CHECK(got.empty());
    CHECK(r.counters().sequence_errors == 1);
    r.feed_packet(first);
    r.feed_packet(second);
    r.feed_packet(third);
    REQUIRE(got.size() == 1);
    CHECK(got[0] == rec);
  }
  SECTION("garbage between packets is skipped") {
    std::vector<std::uint8_t> noisy(1000, 0xAB);
    noisy.insert(noisy.end(), packets.begin(), packets.end());
    noisy.insert(noisy.end(), 333, 0x05);
    noisy.insert(noisy.end(), packets.begin(), packets.end());
    r.feed_stream(noisy);
    CHECK(got.size() == 2);
    CHECK(r.counters().resync_bytes >= 1000);
  }
}

TEST_CASE("Adjacent transmissions carry distinct identifiers and small records one packet", "[protocol]") {
  const std::vector<std::uint8_t> rec = record_of_size(100, 6);
  std::vector<std::uint8_t> a, b;
  CHECK(fragment(rec, 1, {}, a) == 1);
  CHECK(fragment(rec, 2, {}, b) == 1);
  CHECK(a.size() == rec.size() + 36);
  CHECK(at<std::uint16_t>(a, 10) != at<std::uint16_t>(b, 10));
  CHECK(std::equal(rec.begin(), rec.end(), a.begin() + 36));
}

TEST_CASE("Random bytes and mutated packets never crash or stall the reassembler", "[protocol]") {
  const std::vector<std::uint8_t> rec = record_of_size(70'000, 8);
  std::vector<std::uint8_t> packets;
  fragment(rec, 5, {}, packets);
  std::mt19937 rng(77);
  std::size_t delivered = 0;
  Reassembler r([&](const NetworkFrame&, std::span<const std::uint8_t> got) {
    ++delivered;
    CHECK(got.size() <= kMaxRecordBytes);
  });
  for (int iter = 0; iter < 500; ++iter) {
    std::vector<std::uint8_t> b = packets;
    for (int e = 0; e < 1 + static_cast<int>(rng() % 6); ++e) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
    if (iter % 5 == 0) b.resize(rng() % b.size());
    std::size_t p = 0;
    while (p < b.size()) {
      const std::size_t k = std::min<std::size_t>(b.size() - p, 1 + rng() % 20'000);
      r.feed_stream(std::span<const std::uint8_t>(b).subspan(p, k));
      p += k;
    }
    // The buffer never holds more than one packet's worth of unprocessed bytes.
    CHECK(r.pending_bytes() <= 65'536);
    r.reset();
  }
  // Intact transmissions still come through after all that.
  r.feed_stream(packets);
  CHECK(delivered >= 1);
}

TEST_CASE("A 7500's header is read after the DRF whether its offset says 60 (DFD) or 64 (MB-System)",
          "[protocol]") {
  // MB-System's r7kc writes the DRF size (64) into the offset field; the DFD's value is 60 (from
  // the sync pattern). A Teledyne sonar source reads the RTH at byte 64 either way.
  std::vector<std::uint8_t> rec = record_of_size(24, 7);
  const auto with_offset = [&](std::uint16_t offset) {
    std::vector<std::uint8_t> r = rec;
    std::memcpy(r.data() + 2, &offset, 2);
    const std::uint32_t sum = byte_sum(std::span<const std::uint8_t>(r).first(r.size() - 4));
    std::memcpy(r.data() + r.size() - 4, &sum, 4);
    return r;
  };
  for (const std::uint16_t offset : {kDrfRthOffset, kDrfRthOffsetMbSystem}) {
    const std::vector<std::uint8_t> r = with_offset(offset);
    RecordView v;
    REQUIRE(parse_record(r, 0, v, RthAt::after_drf) == DecodeStatus::ok);
    CHECK(v.body.data() == r.data() + kDrfSize);
    CHECK(v.body.size() == 24);
  }
  // Read by the offset field (files), 64 puts the RTH 4 bytes later.
  const std::vector<std::uint8_t> mbsystem = with_offset(kDrfRthOffsetMbSystem);
  RecordView by_field;
  REQUIRE(parse_record(mbsystem, 0, by_field) == DecodeStatus::ok);
  CHECK(by_field.body.size() == 20);
  // Any other offset is not a record the sonar source understands.
  RecordView v;
  CHECK(parse_record(with_offset(62), 0, v, RthAt::after_drf) == DecodeStatus::bad_length);
}
