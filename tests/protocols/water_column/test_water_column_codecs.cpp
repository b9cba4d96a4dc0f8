// The three water-column codecs round-trip a synthetic fan within their quantisation (KMALL
// #MWC at every revision and phase mode, .all 'k' split over datagrams and re-joined, 7k 7018
// sample-major and 7042 with its flags), survive partitioning over UDP, and never throw on
// damaged bytes (each damage is reported with a status).

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "protocols/all/frame.hpp"
#include "protocols/all/record_encoder.hpp"
#include "protocols/all/water_column.hpp"
#include "protocols/codec.hpp"
#include "protocols/kmall/decoder.hpp"
#include "protocols/kmall/partition.hpp"
#include "protocols/kmall/water_column.hpp"
#include "protocols/s7k/file.hpp"
#include "protocols/s7k/frame.hpp"
#include "protocols/s7k/water_column.hpp"
#include "protocols/water_column_levels.hpp"
#include "protocols/byte_io.hpp"
#include "tests/protocols/water_column/water_column_fixture.hpp"

namespace {

using namespace mbemu;
using model::WaterColumn;
using model::WaterColumnPhase;
using protocols::Decoded;

/// Every sample of `want` equals `got` within the tolerances; beams compared by index.
void check_samples(const WaterColumn& want, const WaterColumn& got, int amp_tol_cdb, int phase_tol_cdeg,
                   bool same_layout = true) {
  REQUIRE(got.beams.size() == want.beams.size());
  int worst_amp = 0;
  int worst_phase = 0;
  for (std::size_t i = 0; i < want.beams.size(); ++i) {
    const model::WaterColumnBeam& a = want.beams[i];
    const model::WaterColumnBeam& b = got.beams[i];
    if (same_layout) {
      CHECK(b.start_range_samples == a.start_range_samples);
      CHECK(b.num_samples == a.num_samples);
    }
    REQUIRE(b.start_range_samples <= a.start_range_samples);
    const std::uint32_t shift = a.start_range_samples - b.start_range_samples;
    REQUIRE(b.num_samples >= a.num_samples + shift);
    for (std::uint32_t k = 0; k < a.num_samples; ++k) {
      const int da = std::abs(want.amplitude_cdb[a.first_sample + k] - got.amplitude_cdb[b.first_sample + shift + k]);
      worst_amp = std::max(worst_amp, da);
      if (!want.phase_cdeg.empty() && !got.phase_cdeg.empty()) {
        int dp = std::abs(want.phase_cdeg[a.first_sample + k] - got.phase_cdeg[b.first_sample + shift + k]);
        dp = std::min(dp, 36000 - dp);  // wrapped
        worst_phase = std::max(worst_phase, dp);
      }
    }
  }
  CHECK(worst_amp <= amp_tol_cdb);
  CHECK(worst_phase <= phase_tol_cdeg);
}

Decoded decode_one_kmall(const std::vector<std::uint8_t>& bytes) {
  return protocols::kmall::decode_datagram(bytes, 0);
}

}  // namespace

TEST_CASE("An #MWC round-trips the fan at every revision and phase mode", "[protocol]") {
  namespace km = protocols::kmall;
  const auto revision = GENERATE(km::Revision::F, km::Revision::G, km::Revision::H, km::Revision::I);
  const auto phase = GENERATE(WaterColumnPhase::off, WaterColumnPhase::bits8, WaterColumnPhase::bits16);
  test::WaterColumnShape shape;
  shape.phase = phase;
  shape.start_samples = 5;
  const WaterColumn wc = test::synthetic_water_column(shape);
  std::vector<std::uint8_t> bytes;
  km::encode_mwc(wc, bytes, revision);
  REQUIRE(bytes.size() % 4 == 0);
  const Decoded d = decode_one_kmall(bytes);
  REQUIRE(d.info.status == protocols::DecodeStatus::ok);
  CHECK(d.info.type == "#MWC");
  CHECK(bytes[8] == km::mwc_version(revision));  // dgmVersion of the revision
  const auto* got = std::get_if<WaterColumn>(&d.record);
  REQUIRE(got != nullptr);
  CHECK(got->ping_counter == wc.ping_counter);
  CHECK(got->t_utc_ns == wc.t_utc_ns);
  CHECK(got->model_number == 2040);
  CHECK(got->sample_rate_hz == wc.sample_rate_hz);
  CHECK(got->sound_speed_at_tx_m_s == wc.sound_speed_at_tx_m_s);
  CHECK(got->heave_up_m == Approx(wc.heave_up_m));
  CHECK(got->tvg_function_x == 30);
  CHECK(got->tvg_offset_db == Approx(-12.0));
  CHECK(got->phase == phase);
  REQUIRE(got->tx_sectors.size() == 1);
  CHECK(got->tx_sectors[0].centre_frequency_hz == 300'000.0F);
  for (std::size_t i = 0; i < wc.beams.size(); ++i) {
    CHECK(got->beams[i].beam_angle_re_vertical_deg == wc.beams[i].beam_angle_re_vertical_deg);
    CHECK(got->beams[i].detected_range_samples == wc.beams[i].detected_range_samples);
  }
  // 0.5 dB steps: within 0.25 dB; phase 180/128 deg steps (8-bit) or exact (16-bit).
  check_samples(wc, *got, 25, phase == WaterColumnPhase::bits8 ? 71 : 0);
}

TEST_CASE("An #MWC above 64000 bytes is partitioned for UDP and re-joins into the same fan",
          "[protocol]") {
  namespace km = protocols::kmall;
  test::WaterColumnShape shape;
  shape.beams = 400;
  shape.seabed_samples = 600;
  shape.max_samples = 1500;
  shape.phase = WaterColumnPhase::bits16;
  const WaterColumn wc = test::synthetic_water_column(shape);
  std::vector<std::uint8_t> whole;
  km::encode_mwc(wc, whole);
  REQUIRE(whole.size() > km::kMaxUdpDatagramBytes);
  const km::PartPlan plan = km::plan_parts(whole, km::kMaxUdpDatagramBytes);
  REQUIRE(plan.parts > 1);
  std::vector<std::uint8_t> capture;
  std::vector<std::uint8_t> part;
  for (std::uint16_t k = 1; k <= plan.parts; ++k) {
    km::build_part(whole, plan, k, part);
    CHECK(part.size() <= km::kMaxUdpDatagramBytes);
    capture.insert(capture.end(), part.begin(), part.end());
  }
  std::size_t fans = 0;
  km::decode_stream(capture, [&](const Decoded& d) {
    if (const auto* got = std::get_if<WaterColumn>(&d.record)) {
      ++fans;
      check_samples(wc, *got, 25, 0);
    }
  });
  CHECK(fans == 1);
}

TEST_CASE("A fan too big for one 'k' is split over whole-beam datagrams and re-joined", "[protocol]") {
  namespace al = protocols::all;
  test::WaterColumnShape shape;
  shape.beams = 256;
  shape.seabed_samples = 500;
  shape.max_samples = 1200;
  const WaterColumn wc = test::synthetic_water_column(shape);
  const std::uint16_t n = al::water_column_datagrams(wc);
  REQUIRE(n > 1);
  al::RecordEncoder enc(al::Framing::file, model::Installation{});
  std::vector<std::uint8_t> file;
  std::size_t k_datagrams = 0;
  const al::RecordEncoder::Emit emit = [&](std::span<const std::uint8_t> b) {
    if (b.size() > 5 && b[5] == 'k') {
      ++k_datagrams;
      CHECK(b.size() - 4 <= al::kWcMaxDatagramBytes);
    }
    file.insert(file.end(), b.begin(), b.end());
  };
  enc.encode(protocols::Record{wc}, emit);
  enc.finish(emit);
  CHECK(k_datagrams == n);
  std::size_t fans = 0;
  std::size_t bad = 0;
  protocols::all_codec().decode(file, [&](const Decoded& d) {
    if (d.info.status != protocols::DecodeStatus::ok) ++bad;
    if (const auto* got = std::get_if<WaterColumn>(&d.record)) {
      ++fans;
      CHECK(got->ping_counter == wc.ping_counter);
      CHECK(got->sample_rate_hz == Approx(wc.sample_rate_hz));
      CHECK(got->sound_speed_at_tx_m_s == Approx(wc.sound_speed_at_tx_m_s));
      CHECK(got->heave_up_m == Approx(wc.heave_up_m));
      for (std::size_t i = 0; i < wc.beams.size(); ++i) {
        CHECK(got->beams[i].beam_angle_re_vertical_deg == Approx(wc.beams[i].beam_angle_re_vertical_deg).margin(0.005));
        CHECK(got->beams[i].detected_range_samples == wc.beams[i].detected_range_samples);
      }
      check_samples(wc, *got, 25, 0);
    }
  });
  CHECK(fans == 1);
  CHECK(bad == 0);
}

TEST_CASE("A 7018 is sample-major and round-trips magnitude and phase", "[protocol]") {
  namespace s7 = protocols::s7k;
  test::WaterColumnShape shape;
  shape.beams = 32;
  shape.phase = WaterColumnPhase::bits16;
  const WaterColumn wc = test::synthetic_water_column(shape);
  std::vector<std::uint8_t> rec;
  s7::encode_beamformed(rec, wc, s7::Source{});
  s7::RecordView v;
  REQUIRE(s7::parse_record(rec, 0, v) == protocols::DecodeStatus::ok);
  CHECK(v.frame.record_type == 7018);
  // Sample-major: the second (u16, i16) pair of the data is beam 1 at sample 0.
  {
    protocols::ByteReader r(v.body, s7::kBeamformedRthBytes);
    const auto beam0_amp = r.get<std::uint16_t>();
    (void)r.get<std::int16_t>();
    const auto beam1_amp = r.get<std::uint16_t>();
    CHECK(beam0_amp == protocols::wc_levels::cdb_to_magnitude(wc.amplitude_cdb[wc.beams[0].first_sample]));
    CHECK(beam1_amp == protocols::wc_levels::cdb_to_magnitude(wc.amplitude_cdb[wc.beams[1].first_sample]));
  }
  WaterColumn got;
  REQUIRE(s7::decode_beamformed(v, got) == protocols::DecodeStatus::ok);
  CHECK(got.ping_counter == wc.ping_counter);
  CHECK(got.serial_number == wc.serial_number);
  // Linear u16 magnitudes: at -33 dB and up (magnitude >= 35) within 0.13 dB; phase 1/10430 rad.
  check_samples(wc, got, 13, 1, false);
}

TEST_CASE("A 7042 honours its flags: magnitude only, 8-bit, down-sampling, truncation", "[protocol]") {
  namespace s7 = protocols::s7k;
  test::WaterColumnShape shape;
  shape.beams = 16;
  shape.phase = WaterColumnPhase::bits16;
  const WaterColumn wc = test::synthetic_water_column(shape);
  auto round_trip = [&](const s7::CompressedWaterColumnOptions& o, std::size_t& bytes) {
    std::vector<std::uint8_t> rec;
    s7::encode_compressed_water_column(rec, wc, o, s7::Source{});
    bytes = rec.size();
    s7::RecordView v;
    REQUIRE(s7::parse_record(rec, 0, v) == protocols::DecodeStatus::ok);
    CHECK(v.frame.record_type == 7042);
    WaterColumn got;
    REQUIRE(s7::decode_compressed_water_column(v, got) == protocols::DecodeStatus::ok);
    return got;
  };
  std::size_t full_bytes = 0, mag_bytes = 0, eight_bytes = 0, down_bytes = 0, cut_bytes = 0;
  const WaterColumn full = round_trip({}, full_bytes);
  CHECK(full.phase == WaterColumnPhase::bits16);
  CHECK(full.sample_rate_hz == wc.sample_rate_hz);
  check_samples(wc, full, 13, 1, false);

  s7::CompressedWaterColumnOptions mag;
  mag.magnitude_only = true;
  const WaterColumn m = round_trip(mag, mag_bytes);
  CHECK(m.phase == WaterColumnPhase::off);
  CHECK(m.phase_cdeg.empty());
  CHECK(mag_bytes < full_bytes * 6 / 10);
  check_samples(wc, m, 13, 0, false);

  s7::CompressedWaterColumnOptions eight;
  eight.eight_bit = true;
  const WaterColumn e = round_trip(eight, eight_bytes);
  CHECK(e.phase == WaterColumnPhase::bits8);
  CHECK(eight_bytes < full_bytes * 6 / 10);
  // 40 log10 in whole steps: 20 log10 in 0.5 dB steps, so within 0.25 dB (+ the u16 rounding);
  // the phase's high byte: 256/10430 rad = 1.41 deg steps.
  check_samples(wc, e, 38, 141, false);

  s7::CompressedWaterColumnOptions down;
  down.downsampling = s7::Downsampling::middle;
  down.downsampling_divisor = 5;
  const WaterColumn ds = round_trip(down, down_bytes);
  CHECK(ds.sample_rate_hz == Approx(wc.sample_rate_hz / 5.0F));
  REQUIRE(ds.beams.size() == wc.beams.size());
  CHECK(ds.beams[0].num_samples == (full.beams[0].num_samples + 4) / 5);
  for (std::uint32_t k = 0; k + 1 < ds.beams[3].num_samples; ++k) {
    // Middle of each window of 5: sample 5k + 2.
    CHECK(ds.amplitude_cdb[ds.beams[3].first_sample + k] ==
          full.amplitude_cdb[full.beams[3].first_sample + 5 * k + 2]);
  }

  s7::CompressedWaterColumnOptions cut;
  cut.truncate_after_bottom = true;
  const WaterColumn c = round_trip(cut, cut_bytes);
  CHECK(cut_bytes < full_bytes);
  for (std::size_t i = 0; i < wc.beams.size(); ++i) {
    const std::uint32_t det = wc.beams[i].detected_range_samples;
    if (det == 0) continue;
    CHECK(c.beams[i].num_samples <= static_cast<std::uint32_t>(std::ceil(det * 1.1)) + 1);
    CHECK(c.beams[i].num_samples > det);  // the bottom itself is kept
  }
}

TEST_CASE("An .s7k file carries the water column as 7018 (default) or 7042, rate from the 7000",
          "[protocol]") {
  namespace s7 = protocols::s7k;
  const bool compressed = GENERATE(false, true);
  test::WaterColumnShape shape;
  shape.phase = WaterColumnPhase::bits16;
  WaterColumn wc = test::synthetic_water_column(shape);
  model::Ping ping;
  ping.ping_counter = wc.ping_counter;
  ping.t_utc_ns = wc.t_utc_ns;
  ping.sample_rate_hz = wc.sample_rate_hz;
  ping.soundings.resize(wc.beams.size());
  std::vector<std::uint8_t> file;
  s7::FileWriterOptions options;
  if (compressed) options.water_column = s7::WaterColumnRecord::compressed_7042;
  s7::FileWriter writer([&](std::span<const std::uint8_t> b) { file.insert(file.end(), b.begin(), b.end()); },
                        model::Installation{}, options);
  writer.write(ping);
  writer.write(wc);
  writer.finish();
  std::size_t fans = 0;
  std::string types;
  protocols::s7k_codec().decode(file, [&](const Decoded& d) {
    types += d.info.type + " ";
    if (const auto* got = std::get_if<WaterColumn>(&d.record)) {
      ++fans;
      CHECK(d.info.type == (compressed ? "7042" : "7018"));
      CHECK(got->sample_rate_hz == wc.sample_rate_hz);
      CHECK(got->ping_counter == wc.ping_counter);
    }
  });
  INFO(types);
  CHECK(fans == 1);
}

TEST_CASE("Damaged water-column bytes never throw and are reported with a status", "[protocol]") {
  test::WaterColumnShape shape;
  shape.phase = WaterColumnPhase::bits8;
  const WaterColumn wc = test::synthetic_water_column(shape);
  const protocols::Codec* codec = GENERATE(&protocols::kmall_codec(), &protocols::all_codec(),
                                           &protocols::s7k_codec());
  std::vector<std::uint8_t> file;
  auto sink = codec->make_writer([&](std::span<const std::uint8_t> b) { file.insert(file.end(), b.begin(), b.end()); },
                                 model::Installation{});
  sink->write(wc);
  sink->finish();
  REQUIRE(file.size() > 1000);
  // Damage: truncations and count fields overwritten at many places (bounded, deterministic).
  std::size_t reported_bad = 0;
  std::uint32_t rng = 7;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint8_t> bad = file;
    rng = rng * 1664525U + 1013904223U;
    const std::size_t at = rng % bad.size();
    if (trial % 3 == 0) {
      bad.resize(at);
    } else {
      bad[at] = static_cast<std::uint8_t>(0xFF);
      if (at + 1 < bad.size()) bad[at + 1] = static_cast<std::uint8_t>(0xFF);
    }
    REQUIRE_NOTHROW(codec->decode(bad, [&](const Decoded& d) {
      if (d.info.status != protocols::DecodeStatus::ok) ++reported_bad;
    }));
  }
  CHECK(reported_bad > 50);
}

TEST_CASE("#MWC counts that exceed the datagram are bad_field, not a read past the end", "[protocol]") {
  namespace km = protocols::kmall;
  const WaterColumn wc = test::synthetic_water_column();
  std::vector<std::uint8_t> bytes;
  km::encode_mwc(wc, bytes);
  // numBeams of rxInfo: after header 20 + partition 4 + cmnPart 12 + txInfo 12 + one sector 16.
  const std::size_t rx = 20 + 4 + 12 + 12 + 16;
  bytes[rx + 2] = 0xFF;
  bytes[rx + 3] = 0xFF;
  const Decoded d = decode_one_kmall(bytes);
  CHECK(d.info.status == protocols::DecodeStatus::bad_field);
  CHECK(std::holds_alternative<std::monostate>(d.record));
}
