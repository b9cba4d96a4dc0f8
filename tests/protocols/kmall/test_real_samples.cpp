// The real EM 2040 #MRZ samples (data/vendor) decode field by field to the values a separate
// reader gives. Expected values were read once with a hand-written /usr/bin/python3 struct script
// at the offsets of the public EMdgmFormat.h structs (header '<I4sBBHII' at 0; pingInfo at 36:
// heading/sound speed/tx depth/waterline '<4f' at +96, lat/lon '<dd' at +124; rxInfo '<4H4f4H';
// sounding i at 316 + 120*i (v2) or 320 + 120*i (v0): twtt '<f' at +80, beamAngleReRx at +72,
// z/y/x '<3f' at +96, reflectivity1 at +48, qualityFactor at +16; SI '<h' after the soundings).
// Kongsberg angles are positive to port; the model's are positive to starboard, hence the signs.

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/kmall/decoder.hpp"
#include "protocols/kmall/encoder.hpp"
#include "tests/test_data.hpp"

namespace {

using namespace mbemu;

std::vector<std::uint8_t> read_file(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::vector<protocols::Decoded> decode_all(const std::vector<std::uint8_t>& bytes) {
  std::vector<protocols::Decoded> out;
  protocols::kmall_codec().decode(bytes, [&](const protocols::Decoded& d) { out.push_back(d); });
  return out;
}

/// A real sample's bytes, its one ping as decoded and mbemu's #MRZ of that ping.
struct Reencoded {
  std::vector<std::uint8_t> bytes;
  model::Ping ping;
  std::vector<std::uint8_t> again;
};

Reencoded reencode(const std::filesystem::path& path) {
  Reencoded r;
  r.bytes = read_file(path);
  const auto first = decode_all(r.bytes);
  REQUIRE(first.size() == 1);
  r.ping = std::get<model::Ping>(first[0].record);
  protocols::kmall::encode_mrz(r.ping, r.again);
  return r;
}

}  // namespace

TEST_CASE("The real EM 2040 MRZ version 2 sample decodes to the values read independently",
          "[protocol]") {
  MBEMU_REQUIRE_DATA(path, "vendor/em2040_MRZ_versionH.kmall");
  const auto bytes = read_file(path);
  REQUIRE(bytes.size() == 51356);
  CHECK(protocols::kmall_codec().sniff(bytes));
  const auto all = decode_all(bytes);
  REQUIRE(all.size() == 1);
  const protocols::Decoded& d = all.front();
  CHECK(d.info.type == "#MRZ");
  CHECK(d.info.status == protocols::DecodeStatus::ok);
  CHECK(d.info.size == 51356);
  CHECK(d.info.t_utc_ns == 1588071926LL * 1'000'000'000LL + 295769580LL);
  REQUIRE(std::holds_alternative<model::Ping>(d.record));
  const auto& p = std::get<model::Ping>(d.record);
  CHECK(p.model_number == 2040);
  CHECK(p.system_id == 214);
  CHECK(p.ping_counter == 31464);
  CHECK(p.lat_deg == Approx(59.451897682084685).margin(1e-12));
  CHECK(p.lon_deg == Approx(10.48303971158045).margin(1e-12));
  CHECK(p.heading_deg == Approx(187.90829F));
  CHECK(p.sound_speed_at_tx_m_s == Approx(1457.18457F));
  CHECK(p.tx_transducer_depth_m == Approx(2.8702126F));
  CHECK(p.z_water_level_re_ref_m == Approx(-1.2F));
  CHECK(p.ping_rate_hz == Approx(8.1011505F));
  CHECK(p.max_coverage_port_deg == Approx(50.0F));
  CHECK(p.max_coverage_stbd_deg == Approx(50.0F));
  CHECK(p.sample_rate_hz == Approx(6127.4512F));
  CHECK(p.si_sample_rate_hz == Approx(15318.628F));
  REQUIRE(p.tx_sectors.size() == 2);
  CHECK(p.tx_sectors[0].tilt_deg == Approx(-3.2497079F));
  CHECK(p.tx_sectors[0].centre_frequency_hz == Approx(575000.0F));
  CHECK(p.tx_sectors[1].centre_frequency_hz == Approx(605000.0F));
  CHECK(p.tx_sectors[0].signal_length_s == Approx(0.0006F));
  CHECK(p.tx_sectors[0].effective_signal_length_s == Approx(0.000411F));
  REQUIRE(p.soundings.size() == 400);
  CHECK(p.valid_soundings() == 393);  // rxInfo numSoundingsValidMain says 393 too
  const model::Sounding& s0 = p.soundings.front();
  CHECK(s0.twtt_s == Approx(0.08557426F));
  CHECK(s0.beam_angle_re_rx_deg == Approx(-48.110535F));  // port beam: negative in the model
  CHECK(s0.z_m == Approx(41.48998F));
  CHECK(s0.y_m == Approx(-49.281128F));
  CHECK(s0.x_m == Approx(5.3587275F));
  CHECK(s0.reflectivity_db == Approx(-27.542919F));
  CHECK(s0.quality_factor == Approx(0.21897708F));
  CHECK(s0.detection_method == model::DetectionMethod::phase);
  CHECK(s0.along_angle_deg == Approx(-3.2497079F));  // sector 0's tilt
  const model::Sounding& sl = p.soundings.back();
  CHECK(sl.tx_sector == 1);
  CHECK(sl.twtt_s == Approx(0.07746088F));
  CHECK(sl.beam_angle_re_rx_deg == Approx(51.161663F));
  CHECK(sl.y_m == Approx(43.03717F));
  // Depth plausibility: about 40 m below the reference point near Horten.
  for (const model::Sounding& s : p.soundings)
    if (s.valid()) CHECK((s.z_m > 30.0F && s.z_m < 50.0F));
  REQUIRE(p.si_samples_cdb.size() == 1518);
  CHECK(p.si_samples_cdb[0] == -258);
  CHECK(p.si_samples_cdb[1] == -209);
  CHECK(p.si_samples_cdb[2] == -227);
  CHECK(p.si_samples_cdb.back() == -302);
}

TEST_CASE("The real EM 2040 MRZ version 0 sample decodes with its shorter structs", "[protocol]") {
  MBEMU_REQUIRE_DATA(path, "vendor/em2040_MRZ_versionF.kmall");
  const auto bytes = read_file(path);
  const auto all = decode_all(bytes);
  REQUIRE(all.size() == 1);
  REQUIRE(all[0].info.status == protocols::DecodeStatus::ok);
  const auto& p = std::get<model::Ping>(all[0].record);
  CHECK(all[0].info.t_utc_ns == 1557607590LL * 1'000'000'000LL + 267123522LL);
  CHECK(p.system_id == 40);
  CHECK(p.ping_counter == 43165);
  CHECK(p.lat_deg == Approx(45.05056361324688).margin(1e-12));
  CHECK(p.lon_deg == Approx(-83.43504435869403).margin(1e-12));
  CHECK(p.heading_deg == Approx(289.25964F));
  CHECK(p.sound_speed_at_tx_m_s == Approx(1445.036F));
  REQUIRE(p.tx_sectors.size() == 3);
  CHECK(p.tx_sectors[0].centre_frequency_hz == Approx(260000.0F));
  CHECK(p.tx_sectors[0].tilt_deg == Approx(-9.2406445F));
  // Version 0 has no effective signal length: the total length stands in.
  CHECK(p.tx_sectors[0].effective_signal_length_s == Approx(0.000101F));
  REQUIRE(p.soundings.size() == 400);
  CHECK(p.valid_soundings() == 393);
  CHECK(p.soundings[0].twtt_s == Approx(0.009391326F));
  CHECK(p.soundings[0].beam_angle_re_rx_deg == Approx(-53.577744F));
  CHECK(p.soundings[0].z_m == Approx(4.609578F));
  CHECK(p.soundings[0].y_m == Approx(-5.6002297F));
  CHECK(p.soundings[0].x_m == Approx(-1.1707044F));
  CHECK(p.soundings.back().tx_sector == 2);
  CHECK(p.soundings.back().y_m == Approx(5.440357F));
  REQUIRE(p.si_samples_cdb.size() == 1218);
  CHECK(p.si_samples_cdb[0] == -278);
  CHECK(p.si_samples_cdb.back() == -399);
}

TEST_CASE("A real sample re-encoded by mbemu keeps every carried sounding field", "[protocol]") {
  MBEMU_REQUIRE_DATA(path, "vendor/em2040_MRZ_versionH.kmall");
  const Reencoded r = reencode(path);
  const model::Ping& p = r.ping;
  const auto second = decode_all(r.again);
  REQUIRE(second.size() == 1);
  REQUIRE(second[0].info.status == protocols::DecodeStatus::ok);
  const auto& q = std::get<model::Ping>(second[0].record);
  REQUIRE(q.soundings.size() == p.soundings.size());
  for (std::size_t i = 0; i < p.soundings.size(); ++i) {
    INFO("sounding " << i);
    CHECK(q.soundings[i].twtt_s == p.soundings[i].twtt_s);
    CHECK(q.soundings[i].beam_angle_re_rx_deg == p.soundings[i].beam_angle_re_rx_deg);
    CHECK(q.soundings[i].x_m == p.soundings[i].x_m);
    CHECK(q.soundings[i].y_m == p.soundings[i].y_m);
    CHECK(q.soundings[i].z_m == p.soundings[i].z_m);
    CHECK(q.soundings[i].valid() == p.soundings[i].valid());
  }
  CHECK(q.si_samples_cdb == p.si_samples_cdb);
  CHECK(q.lat_deg == p.lat_deg);
  CHECK(q.lon_deg == p.lon_deg);
}

namespace {

/// Offset of the first #MRZ sounding, walked through the numBytes fields (header 20, partition 4,
/// body, pingInfo, sectors, rxInfo, extra-detection classes) independently of the decoder.
std::size_t first_sounding_offset(const std::vector<std::uint8_t>& d) {
  auto u16 = [&](std::size_t at) { return static_cast<std::size_t>(d.at(at) | (d.at(at + 1) << 8U)); };
  const std::size_t ping_info = 24 + u16(24);
  const std::size_t rx_info = ping_info + u16(ping_info) + u16(ping_info + 92) * u16(ping_info + 94);
  return rx_info + u16(rx_info) + u16(rx_info + 28) * u16(rx_info + 30);
}

}  // namespace

TEST_CASE("The real samples re-encoded keep each sounding's detection detail byte for byte",
          "[protocol]") {
  // Sector, detection type and method, rejectionInfo1/2, postProcessingInfo, detectionClass,
  // detectionConfidenceLevel, the spare u16 (MB-System's beam flag: one beam of version H is
  // flagged there), rangeFactor, qualityFactor (bytes 2..20), realTimeCleanInfo (112..114).
  const char* sample = GENERATE("vendor/em2040_MRZ_versionH.kmall", "vendor/em2040_MRZ_versionF.kmall");
  MBEMU_REQUIRE_DATA(path, sample);
  const Reencoded r = reencode(path);
  const auto& bytes = r.bytes;
  const auto& again = r.again;
  const model::Ping& p = r.ping;
  const std::size_t at_real = first_sounding_offset(bytes);
  const std::size_t at_ours = first_sounding_offset(again);
  REQUIRE(p.soundings.size() == 400);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < p.soundings.size(); ++i) {
    const std::size_t a = at_real + 120 * i;
    const std::size_t b = at_ours + 120 * i;
    REQUIRE(b + 120 <= again.size());
    const bool same = std::equal(bytes.begin() + static_cast<std::ptrdiff_t>(a + 2),
                                 bytes.begin() + static_cast<std::ptrdiff_t>(a + 20),
                                 again.begin() + static_cast<std::ptrdiff_t>(b + 2)) &&
                      std::equal(bytes.begin() + static_cast<std::ptrdiff_t>(a + 112),
                                 bytes.begin() + static_cast<std::ptrdiff_t>(a + 114),
                                 again.begin() + static_cast<std::ptrdiff_t>(b + 112));
    if (!same) {
      UNSCOPED_INFO("sounding " << i << " differs");
      ++differing;
    }
  }
  CHECK(differing == 0);
}
