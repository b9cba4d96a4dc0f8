// Round trips: every datagram type mbemu writes decodes to the record it came from; the byte
// layout of #MRZ is checked at the offsets the public EMdgmFormat.h gives (read here directly,
// not through the decoder); the .kmall writer produces a file the decoder walks in order.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/kmall/decoder.hpp"
#include "protocols/kmall/encoder.hpp"
#include "protocols/kmall/format.hpp"
#include "tests/protocols/kmall/kmall_test_util.hpp"

namespace {

using namespace mbemu;
namespace km = mbemu::protocols::kmall;

/// A .kmall file writer appending to `file`, with the test installation.
std::unique_ptr<protocols::RecordSink> writer_into(std::vector<std::uint8_t>& file) {
  return protocols::kmall_codec().make_writer(
      [&file](std::span<const std::uint8_t> b) { file.insert(file.end(), b.begin(), b.end()); },
      test::make_installation());
}

template <typename T>
T at(const std::vector<std::uint8_t>& b, std::size_t off) {
  T v{};
  REQUIRE(off + sizeof(T) <= b.size());
  std::memcpy(&v, b.data() + off, sizeof(T));
  return v;
}

protocols::Decoded decode_one(const std::vector<std::uint8_t>& bytes) {
  std::vector<protocols::Decoded> out;
  km::decode_stream(bytes, [&](const protocols::Decoded& d) { out.push_back(d); });
  REQUIRE(out.size() == 1);
  INFO("detail: " << out[0].info.detail);
  REQUIRE(out[0].info.status == protocols::DecodeStatus::ok);
  return out[0];
}

void check_same_ping(const model::Ping& a, const model::Ping& b) {
  CHECK(b.ping_counter == a.ping_counter);
  CHECK(b.t_utc_ns == a.t_utc_ns);
  CHECK(b.model_number == a.model_number);
  CHECK(b.system_id == a.system_id);
  CHECK(b.lat_deg == a.lat_deg);
  CHECK(b.lon_deg == a.lon_deg);
  CHECK(b.ellipsoid_height_m == a.ellipsoid_height_m);
  CHECK(b.heading_deg == a.heading_deg);
  CHECK(b.sound_speed_at_tx_m_s == a.sound_speed_at_tx_m_s);
  CHECK(b.tx_transducer_depth_m == a.tx_transducer_depth_m);
  CHECK(b.z_water_level_re_ref_m == a.z_water_level_re_ref_m);
  CHECK(b.ping_rate_hz == a.ping_rate_hz);
  CHECK(b.sample_rate_hz == a.sample_rate_hz);
  CHECK(b.si_sample_rate_hz == a.si_sample_rate_hz);
  CHECK(b.rx_beamwidth_deg == a.rx_beamwidth_deg);
  CHECK(b.tx_beamwidth_deg == a.tx_beamwidth_deg);
  CHECK(b.max_coverage_port_deg == a.max_coverage_port_deg);
  CHECK(b.max_coverage_stbd_deg == a.max_coverage_stbd_deg);
  CHECK(b.absorption_db_per_km == a.absorption_db_per_km);
  CHECK(b.bs_normal_db == a.bs_normal_db);
  CHECK(b.bs_oblique_db == a.bs_oblique_db);
  CHECK(b.depth_mode == a.depth_mode);
  REQUIRE(b.tx_sectors.size() == a.tx_sectors.size());
  for (std::size_t k = 0; k < a.tx_sectors.size(); ++k) {
    const model::TxSector& s = a.tx_sectors[k];
    const model::TxSector& t = b.tx_sectors[k];
    CHECK(t.sector_index == s.sector_index);
    CHECK(t.tilt_deg == s.tilt_deg);
    CHECK(t.centre_frequency_hz == s.centre_frequency_hz);
    CHECK(t.bandwidth_hz == s.bandwidth_hz);
    CHECK(t.signal_length_s == s.signal_length_s);
    CHECK(t.effective_signal_length_s == s.effective_signal_length_s);
    CHECK(t.transmit_delay_s == s.transmit_delay_s);
    CHECK(t.focus_range_m == s.focus_range_m);
    CHECK(t.source_level_db == s.source_level_db);
    CHECK(t.absorption_db_per_km == s.absorption_db_per_km);
    CHECK(t.waveform == s.waveform);
  }
  REQUIRE(b.soundings.size() == a.soundings.size());
  for (std::size_t i = 0; i < a.soundings.size(); ++i) {
    const model::Sounding& s = a.soundings[i];
    const model::Sounding& t = b.soundings[i];
    INFO("sounding " << i);
    CHECK(t.beam_index == s.beam_index);
    CHECK(t.tx_sector == s.tx_sector);
    CHECK(t.detection_type == s.detection_type);
    CHECK(t.detection_method == s.detection_method);
    CHECK(t.invalid_reason == s.invalid_reason);
    CHECK(t.twtt_s == s.twtt_s);
    CHECK(t.beam_angle_re_rx_deg == s.beam_angle_re_rx_deg);
    CHECK(t.beam_angle_re_vertical_deg == s.beam_angle_re_vertical_deg);
    CHECK(t.along_angle_deg == s.along_angle_deg);
    CHECK(t.x_m == s.x_m);
    CHECK(t.y_m == s.y_m);
    CHECK(t.z_m == s.z_m);
    CHECK(t.delta_lat_deg == s.delta_lat_deg);
    CHECK(t.delta_lon_deg == s.delta_lon_deg);
    CHECK(t.reflectivity_db == s.reflectivity_db);
    CHECK(t.quality_factor == s.quality_factor);
    CHECK(t.uncertainty_vertical_m == s.uncertainty_vertical_m);
    CHECK(t.uncertainty_horizontal_m == s.uncertainty_horizontal_m);
    CHECK(t.detection_window_s == s.detection_window_s);
    CHECK(t.echo_length_s == s.echo_length_s);
    CHECK(t.si_first_sample == s.si_first_sample);
    CHECK(t.si_num_samples == s.si_num_samples);
    CHECK(t.si_centre_sample == s.si_centre_sample);
  }
  CHECK(b.si_samples_cdb == a.si_samples_cdb);
}

}  // namespace

TEST_CASE("An MRZ with 1024 soundings and seabed image survives encode and decode", "[protocol]") {
  const model::Ping ping = test::make_ping(1024, 24);
  std::vector<std::uint8_t> bytes;
  km::encode_mrz(ping, bytes);
  // 20 header + 4 partition + 12 body + 152 pingInfo + 2*48 + 32 rxInfo + 1024*120 + SI + 4.
  const std::size_t expected = 20 + 4 + 12 + 152 + 96 + 32 + 1024 * 120 + 1024 * 24 * 2 + 4;
  REQUIRE(bytes.size() == expected);
  CHECK(bytes.size() > km::kMaxUdpDatagramBytes);
  const protocols::Decoded d = decode_one(bytes);
  CHECK(d.info.type == "#MRZ");
  REQUIRE(std::holds_alternative<model::Ping>(d.record));
  check_same_ping(ping, std::get<model::Ping>(d.record));
}

TEST_CASE("The MRZ bytes sit where the public struct definitions put them", "[protocol]") {
  const model::Ping ping = test::make_ping(10, 4);
  std::vector<std::uint8_t> b;
  km::encode_mrz(ping, b);
  CHECK(at<std::uint32_t>(b, 0) == b.size());
  CHECK(at<std::uint32_t>(b, b.size() - 4) == b.size());
  CHECK(std::memcmp(b.data() + 4, "#MRZ", 4) == 0);
  CHECK(at<std::uint8_t>(b, 8) == 3);  // dgmVersion
  CHECK(at<std::uint8_t>(b, 9) == 3);  // systemID
  CHECK(at<std::uint16_t>(b, 10) == 2040);
  CHECK(at<std::uint32_t>(b, 12) == 1'700'000'001U);  // kT0 + 7 * 0.25 s
  CHECK(at<std::uint32_t>(b, 16) == 873'456'789U);
  CHECK(at<std::uint16_t>(b, 20) == 1);  // numOfDgms
  CHECK(at<std::uint16_t>(b, 22) == 1);  // dgmNum
  CHECK(at<std::uint16_t>(b, 24) == 12);
  CHECK(at<std::uint16_t>(b, 26) == 7);  // pingCnt
  const std::size_t pi = 36;
  CHECK(at<std::uint16_t>(b, pi) == 152);
  CHECK(at<std::uint16_t>(b, pi + 92) == 2);
  CHECK(at<std::uint16_t>(b, pi + 94) == 48);
  CHECK(at<float>(b, pi + 96) == 187.25F);
  CHECK(at<float>(b, pi + 100) == 1457.5F);
  CHECK(at<float>(b, pi + 104) == 2.75F);
  CHECK(at<double>(b, pi + 124) == 59.4518976);
  CHECK(at<double>(b, pi + 132) == 10.4830397);
  CHECK(at<float>(b, pi + 44) == 65.0F);    // port sector edge, port positive
  CHECK(at<float>(b, pi + 48) == -62.5F);   // starboard edge, negative
  const std::size_t tx = pi + 152;
  CHECK(at<float>(b, tx + 8) == -1.5F);     // tilt of sector 0
  CHECK(at<float>(b, tx + 48 + 20) == 315'000.0F);
  const std::size_t rx = tx + 96;
  CHECK(at<std::uint16_t>(b, rx) == 32);
  CHECK(at<std::uint16_t>(b, rx + 2) == 10);
  CHECK(at<std::uint16_t>(b, rx + 4) == ping.valid_soundings());
  CHECK(at<std::uint16_t>(b, rx + 6) == 120);
  const std::size_t s = rx + 32;
  for (std::size_t i = 0; i < 10; ++i) {
    const std::size_t o = s + 120 * i;
    const model::Sounding& m = ping.soundings[i];
    INFO("sounding " << i);
    CHECK(at<std::uint16_t>(b, o) == i);
    CHECK(at<float>(b, o + 80) == m.twtt_s);
    CHECK(at<float>(b, o + 72) == -m.beam_angle_re_rx_deg);  // Kongsberg: port positive
    CHECK(at<float>(b, o + 96) == m.z_m);
    CHECK(at<float>(b, o + 100) == m.y_m);
    CHECK(at<float>(b, o + 104) == m.x_m);
    CHECK(at<std::uint16_t>(b, o + 118) == 4);
    const bool valid = m.valid();
    CHECK((at<std::uint8_t>(b, o + 3) == 0) == valid);  // detectionType normal
    CHECK((at<std::uint8_t>(b, o + 4) != 0) == valid);  // detectionMethod
  }
  // Port beams have negative y and a positive Kongsberg angle, as in the real samples.
  CHECK(at<float>(b, s + 100) < 0.0F);
  CHECK(at<float>(b, s + 72) > 0.0F);
  CHECK(at<std::int16_t>(b, s + 1200) == ping.si_samples_cdb[0]);
}

TEST_CASE("Extra detections are written after the main soundings and come back as extra",
          "[protocol]") {
  model::Ping ping = test::make_ping(6, 2);
  ping.soundings[5].detection_type = model::DetectionType::extra;
  std::vector<std::uint8_t> b;
  km::encode_mrz(ping, b);
  const std::size_t rx = 36 + 152 + 96;
  CHECK(at<std::uint16_t>(b, rx + 2) == 5);   // numSoundingsMaxMain
  CHECK(at<std::uint16_t>(b, rx + 26) == 1);  // numExtraDetections
  CHECK(at<std::uint16_t>(b, rx + 28) == 1);  // one class
  const protocols::Decoded decoded = decode_one(b);
    const auto& q = std::get<model::Ping>(decoded.record);
  REQUIRE(q.soundings.size() == 6);
  CHECK(q.soundings[5].detection_type == model::DetectionType::extra);
  CHECK(q.soundings[5].twtt_s == ping.soundings[5].twtt_s);
}

TEST_CASE("Position, attitude, sound speed, clock and installation datagrams round-trip",
          "[protocol]") {
  const km::Identity id{3, 2040};
  std::vector<std::uint8_t> b;

  SECTION("#SPO keeps the fix and its raw sentence") {
    model::PositionSample fix;
    fix.t_utc_ns = test::kT0;
    fix.t_received_utc_ns = test::kT0 + 15'000'000;
    fix.lat_deg = -33.8567844;
    fix.lon_deg = 151.2152967;
    fix.ellipsoid_height_m = 21.5;
    fix.fix_quality_m = 0.75F;
    fix.sog_m_s = 2.5F;
    fix.cog_deg = 45.25F;
    fix.raw_sentence = "$GPGGA,120000.00,3351.40706,S,15112.91780,E,4,14,0.8,1.2,M,20.3,M,1.0,0000*5C";
    km::encode_spo(fix, id, b);
    CHECK(b.size() % 4 == 0);
    CHECK(std::memcmp(b.data() + 4, "#SPO", 4) == 0);
    const auto d = decode_one(b);
    CHECK(d.info.t_utc_ns == fix.t_received_utc_ns);
    const auto& g = std::get<model::PositionSample>(d.record);
    CHECK(g.t_utc_ns == fix.t_utc_ns);
    CHECK(g.t_received_utc_ns == fix.t_received_utc_ns);
    CHECK(g.lat_deg == fix.lat_deg);
    CHECK(g.lon_deg == fix.lon_deg);
    CHECK(g.ellipsoid_height_m == Approx(21.5));
    CHECK(g.fix_quality_m == fix.fix_quality_m);
    CHECK(g.sog_m_s == fix.sog_m_s);
    CHECK(g.cog_deg == fix.cog_deg);
    CHECK(g.raw_sentence == fix.raw_sentence);
    CHECK(g.gga_quality == 4);   // from the raw GGA
    CHECK(g.satellites == 14);
  }
  SECTION("#SKM keeps 148 samples with KM binary's heave sign and the INS position") {
    std::vector<model::AttitudeSample> att;
    for (int i = 0; i < 148; ++i) {
      model::AttitudeSample a;
      a.t_utc_ns = test::kT0 + i * 10'000'000LL;
      a.roll_deg = 2.5 * std::sin(0.1 * i);
      a.pitch_deg = -1.25 + 0.01 * i;
      a.heading_deg = 120.0 + 0.05 * i;
      a.heave_up_m = 0.5 * std::cos(0.2 * i);
      a.roll_rate_deg_s = 0.25;
      a.pitch_rate_deg_s = -0.125;
      a.yaw_rate_deg_s = 0.5;
      a.status = i == 3 ? 0x0EU : 0U;
      if (i % 2 == 0) {  // an INS position in every other sample
        a.lat_deg = 59.4518976 + 1e-6 * i;
        a.lon_deg = 10.4830397 - 1e-6 * i;
        a.ellipsoid_height_m = 37.5;
      }
      att.push_back(a);
    }
    km::encode_skm(att, id, b);
    CHECK((at<std::uint16_t>(b, 20 + 10) & 1U) == 1U);      // sensorDataContents: position
    CHECK((at<std::uint32_t>(b, 20 + 12 + 16) & 1U) == 0U);  // sample 0: position valid
    CHECK((at<std::uint32_t>(b, 20 + 12 + 132 + 16) & 1U) == 1U);  // sample 1: none
    CHECK(b.size() == 20 + 12 + 148 * 132 + 4);
    // First sample's heave at 20 + 12 + 52, positive down.
    CHECK(at<float>(b, 20 + 12 + 52) == static_cast<float>(-att[0].heave_up_m));
    CHECK(std::memcmp(b.data() + 32, "#KMB", 4) == 0);
    const auto d = decode_one(b);
    CHECK(d.info.t_utc_ns == att.front().t_utc_ns);  // a batch is stamped with its first sample
    const auto& got = std::get<protocols::AttitudeBlock>(d.record);
    REQUIRE(got.size() == att.size());
    for (std::size_t i = 0; i < att.size(); ++i) {
      INFO("sample " << i);
      CHECK(got[i].t_utc_ns == att[i].t_utc_ns);
      CHECK(got[i].roll_deg == Approx(att[i].roll_deg).margin(1e-5));
      CHECK(got[i].pitch_deg == Approx(att[i].pitch_deg).margin(1e-5));
      CHECK(got[i].heading_deg == Approx(att[i].heading_deg).margin(1e-4));
      CHECK(got[i].heave_up_m == Approx(att[i].heave_up_m).margin(1e-6));
      CHECK(got[i].roll_rate_deg_s == Approx(0.25));
      CHECK(got[i].yaw_rate_deg_s == Approx(0.5));
      CHECK((got[i].status != 0) == (att[i].status != 0));
      REQUIRE(got[i].has_position() == att[i].has_position());
      if (att[i].has_position()) {
        CHECK(got[i].lat_deg == att[i].lat_deg);
        CHECK(got[i].lon_deg == att[i].lon_deg);
        CHECK(got[i].ellipsoid_height_m == Approx(37.5));
      }
    }
  }
  SECTION("#SVP keeps every point") {
    model::SoundVelocityProfile svp;
    svp.t_utc_ns = test::kT0;
    svp.lat_deg = 59.45;
    svp.lon_deg = 10.48;
    for (int i = 0; i < 50; ++i)
      svp.points.push_back({i * 10.0, 1480.0 + 0.5 * i, 8.0 - 0.1 * i, 34.5});
    km::encode_svp(svp, id, b);
    CHECK(b.size() == 20 + 28 + 50 * 20 + 4);
    CHECK(std::memcmp(b.data() + 24, "S00", 3) == 0);
    const protocols::Decoded decoded = decode_one(b);
    const auto& got = std::get<model::SoundVelocityProfile>(decoded.record);
    CHECK(got.t_utc_ns == svp.t_utc_ns);
    CHECK(got.lat_deg == svp.lat_deg);
    REQUIRE(got.points.size() == 50);
    for (int i = 0; i < 50; ++i) {
      CHECK(got.points[i].depth_m == Approx(svp.points[i].depth_m));
      CHECK(got.points[i].speed_m_s == Approx(svp.points[i].speed_m_s));
      CHECK(got.points[i].temperature_c == Approx(svp.points[i].temperature_c).margin(1e-5));
      CHECK(got.points[i].salinity_psu == Approx(34.5));
    }
  }
  SECTION("#SVT keeps the probe's sample") {
    model::SurfaceSoundSpeed sv{test::kT0, 1487.25, 11.5, 34.75, 150'000.0};
    km::encode_svt(sv, id, b);
    CHECK(b.size() == 68);  // as in real files: one sample
    const protocols::Decoded decoded = decode_one(b);
    const auto& got = std::get<model::SurfaceSoundSpeed>(decoded.record);
    CHECK(got.t_utc_ns == sv.t_utc_ns);
    CHECK(got.speed_m_s == Approx(1487.25));
    CHECK(got.temperature_c == Approx(11.5));
    CHECK(got.salinity_psu == Approx(34.75));
    CHECK(got.pressure_pa == Approx(150'000.0));
  }
  SECTION("#SCL keeps the clock offset and the raw ZDA") {
    model::ClockSample c;
    c.t_utc_ns = test::kT0;
    c.t_received_utc_ns = test::kT0 + 2'500'000;
    c.pps_in_use = true;
    c.raw_sentence = "$GPZDA,221320.12,14,11,2023,00,00*6A";
    km::encode_scl(c, id, b);
    const auto d = decode_one(b);
    const auto& got = std::get<model::ClockSample>(d.record);
    CHECK(d.info.t_utc_ns == c.t_received_utc_ns);
    CHECK(got.t_received_utc_ns == c.t_received_utc_ns);
    CHECK(got.t_utc_ns == c.t_utc_ns);
    CHECK(got.pps_in_use);
    CHECK(got.raw_sentence == c.raw_sentence);
  }
  SECTION("#IIP keeps the installation offsets in the text readers parse") {
    const model::Installation in = test::make_installation();
    km::encode_iip(in, test::kT0, b);
    const std::string text = km::installation_text(in);
    CHECK(text.find("EMXV:EM2040,") != std::string::npos);
    CHECK(text.find("TRAI_TX1:N=10234;X=0.512;Y=-0.250;Z=1.875;") != std::string::npos);
    CHECK(at<std::uint16_t>(b, 20) == 6 + text.size());
    const protocols::Decoded decoded = decode_one(b);
    const auto& got = std::get<model::Installation>(decoded.record);
    CHECK(got.model_number == 2040);
    CHECK(got.model_name == "EM2040");
    CHECK(got.system_id == 3);
    CHECK(got.serial_number == 10234);
    CHECK(got.secondary_serial == 10235);
    CHECK(got.tx.x_m == Approx(0.512));
    CHECK(got.tx.y_m == Approx(-0.25));
    CHECK(got.tx.z_m == Approx(1.875));
    CHECK(got.tx.heading_deg == Approx(359.5));
    CHECK(got.rx.x_m == Approx(0.625));
    CHECK(got.rx.roll_deg == Approx(-0.05));
    CHECK(got.motion_sensor.z_m == Approx(-2.25));
    CHECK(got.motion_sensor.latency_s == Approx(0.005));
    CHECK(got.position_antenna.z_m == Approx(-12.0));
    CHECK(got.position_antenna.latency_s == Approx(0.1));
    CHECK(got.waterline_z_m == Approx(-1.25));
  }
  SECTION("#IOP is listed as ok") {
    km::encode_iop(test::make_ping(4, 0), test::kT0, b);
    const auto d = decode_one(b);
    CHECK(d.info.type == "#IOP");
    CHECK(std::holds_alternative<std::monostate>(d.record));
  }
}

TEST_CASE("The kmall file writer emits IIP, IOP, sensors and pings that decode in order",
          "[protocol]") {
  std::vector<std::uint8_t> file;
  auto sink = writer_into(file);
  model::PositionSample fix;
  fix.t_utc_ns = test::kT0;
  fix.lat_deg = 59.45;
  fix.lon_deg = 10.48;
  fix.raw_sentence = "$GPGGA,x";
  sink->write(protocols::Record{fix});
  // 2.5 s of attitude at 50 Hz, delivered in blocks of 5 samples: #SKM groups of ~1 s.
  for (int blk = 0; blk < 25; ++blk) {
    protocols::AttitudeBlock att;
    for (int i = 0; i < 5; ++i) {
      model::AttitudeSample a;
      a.t_utc_ns = test::kT0 + (blk * 5 + i) * 20'000'000LL;
      a.roll_deg = 0.01 * (blk * 5 + i);
      att.push_back(a);
    }
    sink->write(protocols::Record{att});
  }
  sink->write(protocols::Record{test::make_ping(64, 2, 1)});
  sink->write(protocols::Record{test::make_ping(64, 2, 2)});
  sink->finish();

  std::vector<protocols::Decoded> all;
  protocols::kmall_codec().decode(file, [&](const protocols::Decoded& d) { all.push_back(d); });
  std::vector<std::string> types;
  std::size_t attitude_samples = 0;
  std::size_t next_offset = 0;
  for (const auto& d : all) {
    CHECK(d.info.status == protocols::DecodeStatus::ok);
    CHECK(d.info.offset == next_offset);
    next_offset += d.info.size;
    types.push_back(d.info.type);
    if (const auto* b = std::get_if<protocols::AttitudeBlock>(&d.record)) {
      attitude_samples += b->size();
      CHECK(b->size() <= 50);  // at most one second per #SKM
    }
  }
  CHECK(next_offset == file.size());
  CHECK(attitude_samples == 125);
  REQUIRE(types.size() >= 6);
  CHECK(types[0] == "#IIP");
  CHECK(types[1] == "#SPO");
  CHECK(std::count(types.begin(), types.end(), "#SKM") == 3);
  CHECK(std::count(types.begin(), types.end(), "#IOP") == 1);
  CHECK(std::count(types.begin(), types.end(), "#MRZ") == 2);
}

TEST_CASE("A recording with every datagram type mbemu emits decodes completely", "[protocol]") {
  // Also left in the build directory (test_output/mbemu_all_types.kmall) for the independent
  // readers of docs/interop-kmall.md.
  std::vector<std::uint8_t> file;
  auto sink = writer_into(file);
  model::SoundVelocityProfile svp;
  svp.t_utc_ns = test::kT0 - 600 * model::kNsPerSecond;
  svp.lat_deg = 59.45;
  svp.lon_deg = 10.48;
  for (int i = 0; i <= 20; ++i) svp.points.push_back({i * 5.0, 1470.0 + 0.4 * i, 9.0 - 0.2 * i, 34.0});
  sink->write(protocols::Record{svp});
  for (int second = 0; second < 3; ++second) {
    const model::UtcNs t = test::kT0 + second * model::kNsPerSecond;
    model::ClockSample clock;
    clock.t_utc_ns = t;
    clock.t_received_utc_ns = t + 1'000'000;
    clock.pps_in_use = true;
    clock.raw_sentence = "$GPZDA,221320.00,14,11,2023,00,00*6B";
    sink->write(protocols::Record{clock});
    model::PositionSample fix;
    fix.t_utc_ns = t;
    fix.t_received_utc_ns = t + 5'000'000;
    fix.lat_deg = 59.4518976 + 1e-6 * second;
    fix.lon_deg = 10.4830397;
    fix.ellipsoid_height_m = 40.0;
    fix.sog_m_s = 2.0F;
    fix.cog_deg = 187.0F;
    fix.raw_sentence = "$GPGGA,221320.00,5927.11386,N,01028.98238,E,4,12,0.8,1.5,M,38.5,M,1.0,0000*4A";
    sink->write(protocols::Record{fix});
    sink->write(protocols::Record{model::SurfaceSoundSpeed{t, 1457.5, 9.5, 34.0, 20'000.0}});
    protocols::AttitudeBlock att;
    for (int i = 0; i < 50; ++i) {
      model::AttitudeSample a;
      a.t_utc_ns = t + i * 20'000'000LL;
      a.roll_deg = 1.5;
      a.pitch_deg = -0.5;
      a.heading_deg = 187.25;
      a.heave_up_m = 0.25;
      att.push_back(a);
    }
    sink->write(protocols::Record{att});
    model::Ping ping = test::make_ping(second == 1 ? 1024 : 256, 20, static_cast<std::uint32_t>(second));
    ping.t_utc_ns = t + 500'000'000;
    sink->write(protocols::Record{ping});
  }
  sink->finish();

  std::map<std::string, int> counts;
  std::size_t bytes_seen = 0;
  protocols::kmall_codec().decode(file, [&](const protocols::Decoded& d) {
    CHECK(d.info.status == protocols::DecodeStatus::ok);
    ++counts[d.info.type];
    bytes_seen += d.info.size;
  });
  CHECK(bytes_seen == file.size());
  for (const char* type : {"#IIP", "#IOP", "#SVP", "#SCL", "#SPO", "#SVT", "#SKM", "#MRZ"})
    CHECK(counts[type] >= 1);
  CHECK(counts["#MRZ"] == 3);
  CHECK(counts["#SKM"] == 3);

  const std::filesystem::path dir = std::filesystem::path(MBEMU_BUILD_DIR) / "test_output";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "mbemu_all_types.kmall", std::ios::binary)
      .write(reinterpret_cast<const char*>(file.data()), static_cast<std::streamsize>(file.size()));
}

TEST_CASE("Re-encoding into a cleared buffer reuses its storage", "[protocol]") {
  // The daemon encodes every ping into the same vector: after the first ping nothing allocates.
  const model::Ping ping = test::make_ping(1024, 24);
  std::vector<std::uint8_t> buf;
  km::encode_mrz(ping, buf);
  const std::uint8_t* storage = buf.data();
  const std::vector<std::uint8_t> first = buf;
  for (int i = 0; i < 3; ++i) {
    buf.clear();
    km::encode_mrz(ping, buf);
    CHECK(buf.data() == storage);
  }
  CHECK(buf == first);
}

TEST_CASE("Each KMALL revision writes its MRZ version and struct sizes and decodes to the same ping",
          "[protocol]") {
  // Rev F: #MRZ version 0, pingInfo 144 bytes, tx sectors 36 (no effective signal length);
  // G, H, I: versions 1, 2, 3 with pingInfo 152 and tx sectors 48. The #IIP names the revision.
  struct Case {
    const char* letter;
    std::uint8_t version;
    std::uint16_t ping_info_bytes;
    std::uint16_t sector_bytes;
  };
  const Case c = GENERATE(Case{"F", 0, 144, 36}, Case{"G", 1, 152, 48}, Case{"H", 2, 152, 48},
                          Case{"I", 3, 152, 48});
  INFO("revision " << c.letter);
  km::Revision rev = km::Revision::I;
  REQUIRE(km::parse_revision(c.letter, rev));
  const model::Ping ping = test::make_ping(40, 3);
  std::vector<std::uint8_t> d;
  km::encode_mrz(ping, d, rev);
  REQUIRE(d.size() > 40);
  CHECK(d[8] == c.version);                                            // header dgmVersion
  const std::size_t pi = 24 + 12;                                      // after partition + body
  CHECK((d[pi] | (d[pi + 1] << 8U)) == c.ping_info_bytes);             // numBytesInfoData
  CHECK((d[pi + 94] | (d[pi + 95] << 8U)) == c.sector_bytes);          // numBytesPerTxSector
  const auto decoded = km::decode_datagram(d, 0);
  REQUIRE(decoded.info.status == protocols::DecodeStatus::ok);
  const auto& q = std::get<model::Ping>(decoded.record);
  REQUIRE(q.soundings.size() == ping.soundings.size());
  for (std::size_t i = 0; i < q.soundings.size(); ++i) {
    CHECK(q.soundings[i].twtt_s == ping.soundings[i].twtt_s);
    CHECK(q.soundings[i].z_m == ping.soundings[i].z_m);
  }
  REQUIRE(q.tx_sectors.size() == ping.tx_sectors.size());
  CHECK(q.tx_sectors[1].tilt_deg == ping.tx_sectors[1].tilt_deg);
  CHECK(q.si_samples_cdb == ping.si_samples_cdb);
  const std::string text = km::installation_text(test::make_installation(), rev);
  CHECK(text.find(std::string("KMALL:Rev ") + c.letter + ",") != std::string::npos);
  CHECK_FALSE(km::parse_revision("J", rev));
}
