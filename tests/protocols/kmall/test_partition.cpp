// UDP partitioning of M datagrams and its reassembly: sizes, the part-1 contents some receivers
// rely on, byte-exact re-joining, and the rejections a receiver must make.

#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include "protocols/kmall/decoder.hpp"
#include "protocols/kmall/encoder.hpp"
#include "protocols/kmall/format.hpp"
#include "protocols/kmall/partition.hpp"
#include "tests/protocols/kmall/kmall_test_util.hpp"

namespace {

using namespace mbemu;
namespace km = mbemu::protocols::kmall;
using Result = km::Reassembler::Result;

std::vector<std::vector<std::uint8_t>> split(const std::vector<std::uint8_t>& d) {
  const km::PartPlan plan = km::plan_parts(d, km::kMaxUdpDatagramBytes);
  std::vector<std::vector<std::uint8_t>> parts;
  for (std::uint16_t k = 1; k <= plan.parts; ++k) {
    parts.emplace_back();
    km::build_part(d, plan, k, parts.back());
  }
  return parts;
}

template <typename T>
T at(const std::vector<std::uint8_t>& b, std::size_t off) {
  T v{};
  std::memcpy(&v, b.data() + off, sizeof(T));
  return v;
}

}  // namespace

TEST_CASE("An MRZ above 64000 bytes is split into parts that re-join byte for byte", "[protocol]") {
  const model::Ping ping = test::make_ping(1024, 40);
  std::vector<std::uint8_t> whole;
  km::encode_mrz(ping, whole);
  REQUIRE(whole.size() == 36 + 152 + 96 + 32 + 1024 * 120 + 1024 * 40 * 2 + 4);
  const auto parts = split(whole);
  // Body 205 232 bytes; part 1 = 284 bytes of header structs + 532 soundings, then 63 972-byte slices.
  REQUIRE(parts.size() == 4);
  std::size_t body = 0;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const auto& p = parts[k];
    INFO("part " << k + 1);
    CHECK(p.size() <= km::kMaxUdpDatagramBytes);
    CHECK(at<std::uint32_t>(p, 0) == p.size());
    CHECK(at<std::uint32_t>(p, p.size() - 4) == p.size());
    CHECK(std::memcmp(p.data() + 4, whole.data() + 4, 16) == 0);  // type, version, ids, time
    CHECK(at<std::uint16_t>(p, 20) == parts.size());
    CHECK(at<std::uint16_t>(p, 22) == k + 1);
    body += p.size() - 28;
  }
  CHECK(body == whole.size() - 28);
  // Part 1 ends on a sounding boundary after pingInfo, sectors and rxInfo.
  const std::size_t soundings_in_part1 = (parts[0].size() - 28 - (36 + 152 + 96 + 32 - 24)) / 120;
  CHECK((parts[0].size() - 28 - (36 + 152 + 96 + 32 - 24)) % 120 == 0);
  CHECK(soundings_in_part1 == (64000 - 28 - 292) / 120);
  CHECK(std::memcmp(parts[0].data() + 24, whole.data() + 24, parts[0].size() - 28) == 0);

  km::Reassembler r;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) CHECK(r.add(parts[k]) == Result::part_stored);
  REQUIRE(r.add(parts.back()) == Result::complete);
  const auto joined = r.datagram();
  REQUIRE(joined.size() == whole.size());
  CHECK(std::memcmp(joined.data(), whole.data(), whole.size()) == 0);
  CHECK(r.rejected_count() == 0);
}

TEST_CASE("Datagrams that fit and non-M datagrams are not partitioned", "[protocol]") {
  std::vector<std::uint8_t> small;
  km::encode_mrz(test::make_ping(100, 4), small);
  CHECK(km::plan_parts(small, km::kMaxUdpDatagramBytes).parts == 1);
  km::Reassembler r;
  CHECK(r.add(small) == Result::whole);
  CHECK(r.datagram().size() == small.size());
  std::vector<std::uint8_t> svp;
  model::SoundVelocityProfile p;
  p.points.resize(3300);  // 66 048 bytes: too big for UDP, and not an M datagram
  for (std::size_t i = 0; i < p.points.size(); ++i) p.points[i].depth_m = static_cast<double>(i);
  km::encode_svp(p, {}, svp);
  REQUIRE(svp.size() > km::kMaxUdpDatagramBytes);
  CHECK(km::plan_parts(svp, km::kMaxUdpDatagramBytes).parts == 0);
}

TEST_CASE("The reassembler rejects missing, out-of-order, mismatched and impossible parts",
          "[protocol]") {
  std::vector<std::uint8_t> whole;
  km::encode_mrz(test::make_ping(1024, 40), whole);
  const auto parts = split(whole);
  REQUIRE(parts.size() == 4);
  km::Reassembler r;

  SECTION("a missing middle part") {
    CHECK(r.add(parts[0]) == Result::part_stored);
    CHECK(r.add(parts[1]) == Result::part_stored);
    CHECK(r.add(parts[3]) == Result::rejected);
    CHECK_FALSE(r.pending());
  }
  SECTION("parts out of order") {
    CHECK(r.add(parts[0]) == Result::part_stored);
    CHECK(r.add(parts[2]) == Result::rejected);
    CHECK(r.add(parts[1]) == Result::rejected);  // nothing pending any more
  }
  SECTION("a later part with another time") {
    auto late = parts[1];
    late[16] ^= 1;  // time_nanosec differs
    CHECK(r.add(parts[0]) == Result::part_stored);
    CHECK(r.add(late) == Result::rejected);
  }
  SECTION("a part number above the count") {
    auto bad = parts[1];
    bad[22] = 9;
    CHECK(r.add(bad) == Result::rejected);
  }
  SECTION("a new part 1 while a datagram is pending drops the old one") {
    CHECK(r.add(parts[0]) == Result::part_stored);
    CHECK(r.add(parts[0]) == Result::part_stored);
    CHECK(r.rejected_count() == 1);
    for (std::size_t k = 1; k < parts.size(); ++k) (void)r.add(parts[k]);
    CHECK(r.datagram().size() == whole.size());
  }
  CHECK(r.rejected_count() >= 1);
}

TEST_CASE("Decoding a capture of UDP parts re-joins them into the ping", "[protocol]") {
  const model::Ping ping = test::make_ping(1024, 40);
  std::vector<std::uint8_t> whole;
  km::encode_mrz(ping, whole);
  const auto parts = split(whole);
  std::vector<std::uint8_t> capture;
  for (const auto& p : parts) capture.insert(capture.end(), p.begin(), p.end());
  // The same capture with part 3 lost: the ping is reported as a partition error.
  std::vector<std::uint8_t> lossy;
  for (std::size_t k = 0; k < parts.size(); ++k)
    if (k != 2) lossy.insert(lossy.end(), parts[k].begin(), parts[k].end());

  std::vector<protocols::Decoded> out;
  km::decode_stream(capture, [&](const protocols::Decoded& d) { out.push_back(d); });
  REQUIRE(out.size() == parts.size());
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) CHECK(out[k].info.detail.find("part") == 0);
  const protocols::Decoded& last = out.back();
  REQUIRE(last.info.status == protocols::DecodeStatus::ok);
  CHECK(last.info.offset == 0);
  const auto& got = std::get<model::Ping>(last.record);
  CHECK(got.soundings.size() == 1024);
  CHECK(got.si_samples_cdb == ping.si_samples_cdb);
  CHECK(got.soundings[1000].twtt_s == ping.soundings[1000].twtt_s);

  out.clear();
  km::decode_stream(lossy, [&](const protocols::Decoded& d) { out.push_back(d); });
  std::size_t bad = 0;
  for (const auto& d : out) bad += d.info.status == protocols::DecodeStatus::bad_partition ? 1 : 0;
  CHECK(bad == 1);
  for (const auto& d : out) CHECK_FALSE(std::holds_alternative<model::Ping>(d.record));
}
