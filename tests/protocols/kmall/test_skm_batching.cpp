// The .kmall writer's #SKM batches, read as MB-System's format 261 reads them: datagrams in
// header-time order, each #MRZ interpolated at its header time from the samples read before it,
// with no extrapolation. Every ping must then have samples on both sides of its time.

#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/kmall/format.hpp"
#include "protocols/kmall/skm_batcher.hpp"
#include "tests/protocols/kmall/kmall_test_util.hpp"

namespace {

using namespace mbemu;
using model::UtcNs;
constexpr UtcNs kMs = 1'000'000;

model::AttitudeSample sample_at(UtcNs t) {
  model::AttitudeSample a;
  a.t_utc_ns = t;
  a.heading_deg = 92.0;
  a.lat_deg = 65.3;
  a.lon_deg = -168.4;
  return a;
}

struct Datagram {
  UtcNs t_header = 0;
  bool ping = false;
  std::vector<UtcNs> samples;
};

/// Decodes `file`; every #SKM's header time is its first sample's, and holds at most 148.
std::vector<Datagram> decode(const std::vector<std::uint8_t>& file) {
  std::vector<Datagram> out;
  protocols::kmall_codec().decode(file, [&](const protocols::Decoded& d) {
    REQUIRE(d.info.status == protocols::DecodeStatus::ok);
    if (const auto* b = std::get_if<protocols::AttitudeBlock>(&d.record)) {
      REQUIRE(!b->empty());
      CHECK(b->size() <= protocols::kmall::kMaxSkmSamples);
      CHECK(d.info.t_utc_ns == b->front().t_utc_ns);
      Datagram g{d.info.t_utc_ns, false, {}};
      for (const auto& a : *b) g.samples.push_back(a.t_utc_ns);
      out.push_back(g);
    } else if (std::holds_alternative<model::Ping>(d.record)) {
      out.push_back({d.info.t_utc_ns, true, {}});
    }
  });
  return out;
}

/// Pings (of `dgs`) that a header-time-ordered reader cannot bracket with samples. Ties put the
/// ping first (the worst case: MB-System's sort is not stable).
std::vector<UtcNs> unbracketed(std::vector<Datagram> dgs) {
  std::stable_sort(dgs.begin(), dgs.end(), [](const Datagram& a, const Datagram& b) {
    return a.t_header != b.t_header ? a.t_header < b.t_header : (a.ping && !b.ping);
  });
  std::vector<UtcNs> fed, bad;
  for (const Datagram& g : dgs) {
    if (!g.ping) {
      fed.insert(fed.end(), g.samples.begin(), g.samples.end());
      continue;
    }
    const bool before = std::any_of(fed.begin(), fed.end(), [&](UtcNs t) { return t <= g.t_header; });
    const bool after = std::any_of(fed.begin(), fed.end(), [&](UtcNs t) { return t >= g.t_header; });
    if (!before || !after) bad.push_back(g.t_header);
  }
  return bad;
}

}  // namespace

TEST_CASE("A live .kmall recording brackets every ping with #SKM samples in header-time order",
          "[protocol]") {
  // 20 Hz attitude for 6 s and a ping every 0.23 s, each #MRZ recorded 12 ms after its time,
  // before the sample that follows it (as a live daemon records them); some pings fall exactly on
  // a sample time and some right after a second's last sample, where a batch would end.
  std::vector<std::uint8_t> file;
  auto sink = protocols::kmall_codec().make_writer(
      [&file](std::span<const std::uint8_t> b) { file.insert(file.end(), b.begin(), b.end()); },
      test::make_installation());
  const UtcNs t0 = test::kT0 - test::kT0 % (50 * kMs);
  std::vector<UtcNs> ping_times;
  for (UtcNs t = t0 + 10 * kMs; t < t0 + 6000 * kMs; t += 230 * kMs) ping_times.push_back(t);
  ping_times.push_back(t0 + 1000 * kMs);  // on the sample that would start the second batch
  ping_times.push_back(t0 + 2970 * kMs);  // between the third batch's last sample and the next
  std::sort(ping_times.begin(), ping_times.end());
  std::size_t next_ping = 0;
  std::uint32_t counter = 1;
  for (UtcNs t = t0; t < t0 + 6000 * kMs; t += 50 * kMs) {
    while (next_ping < ping_times.size() && ping_times[next_ping] + 12 * kMs <= t) {
      model::Ping p = test::make_ping(8, 0, counter++);
      p.t_utc_ns = ping_times[next_ping++];
      sink->write(protocols::Record{p});
    }
    sink->write(protocols::Record{protocols::AttitudeBlock{sample_at(t)}});
  }
  sink->finish();
  const std::vector<Datagram> dgs = decode(file);
  const auto pings = std::count_if(dgs.begin(), dgs.end(), [](const Datagram& g) { return g.ping; });
  CHECK(pings == static_cast<long>(next_ping));
  CHECK(unbracketed(dgs).empty());
  // About a second per batch, as a processing unit writes them: 6 s in 5 to 7 #SKM.
  const auto skm = dgs.size() - static_cast<std::size_t>(pings);
  CHECK(skm >= 5);
  CHECK(skm <= 7);
}

TEST_CASE("The #SKM batcher writes a batch a second after its end when no ping comes",
          "[protocol]") {
  std::vector<std::size_t> sizes;
  protocols::kmall::SkmBatcher batcher(
      [&sizes](std::span<const model::AttitudeSample> b) { sizes.push_back(b.size()); });
  // 10 Hz for 3.5 s, pinging stopped: the first second goes out once a second more has come.
  for (int i = 0; i < 35; ++i) batcher.attitude(sample_at(test::kT0 + i * 100 * kMs));
  REQUIRE(sizes.size() >= 2);
  CHECK(sizes[0] == 10);
  CHECK(sizes[1] == 10);
  batcher.finish();
  std::size_t total = 0;
  for (std::size_t n : sizes) total += n;
  CHECK(total == 35);
}

TEST_CASE("The #SKM batcher keeps the two samples around a ping in one batch", "[protocol]") {
  std::vector<std::vector<UtcNs>> batches;
  protocols::kmall::SkmBatcher batcher([&batches](std::span<const model::AttitudeSample> b) {
    batches.emplace_back();
    for (const auto& a : b) batches.back().push_back(a.t_utc_ns);
  });
  for (int i = 0; i <= 10; ++i) batcher.attitude(sample_at(test::kT0 + i * 100 * kMs));
  // Sample 10 (1 s after the first) would start the next batch; a ping between 9 and 10.
  batcher.ping(test::kT0 + 950 * kMs);
  CHECK(batches.empty());
  batcher.attitude(sample_at(test::kT0 + 1100 * kMs));
  batcher.ping(test::kT0 + 1150 * kMs);  // past the new boundary: the batch is complete
  REQUIRE(batches.size() == 1);
  CHECK(batches[0].size() == 11);
  CHECK(batches[0].back() == test::kT0 + 1000 * kMs);
}

TEST_CASE("The #SKM batcher never writes more than 148 samples in one datagram", "[protocol]") {
  std::vector<std::size_t> sizes;
  protocols::kmall::SkmBatcher batcher(
      [&sizes](std::span<const model::AttitudeSample> b) { sizes.push_back(b.size()); });
  // 200 Hz for 2 s, a ping in every gap: the limit still splits.
  for (int i = 0; i < 400; ++i) {
    batcher.attitude(sample_at(test::kT0 + i * 5 * kMs));
    batcher.ping(test::kT0 + i * 5 * kMs + 2 * kMs);
  }
  batcher.finish();
  std::size_t total = 0;
  for (std::size_t n : sizes) {
    CHECK(n <= protocols::kmall::kMaxSkmSamples);
    total += n;
  }
  CHECK(total == 400);
}
