// The real EM 120 .all sample (R/V N.B. Palmer 2014, data/vendor/em120_nbp1403_filtered.all)
// decoded field by field. Expected values were read from the file independently of mbemu with a
// hand-written /usr/bin/python3 struct script (struct.unpack_from('<IBBHIIHH', d, off) for the
// header, then the body layouts of manual 850-160692/R) and `xxd -s OFFSET -l N`; each check
// names the offset it comes from.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "protocols/all/datagrams.hpp"
#include "protocols/all/frame.hpp"
#include "tests/protocols/all/util.hpp"
#include "tests/test_data.hpp"

using namespace mbemu;
using protocols::DecodeStatus;
using protocols::Decoded;

namespace {

constexpr const char* kSample = "vendor/em120_nbp1403_filtered.all";

const Decoded& at_offset(const std::vector<Decoded>& all, std::size_t offset) {
  const auto it = std::find_if(all.begin(), all.end(),
                               [&](const Decoded& d) { return d.info.offset == offset; });
  REQUIRE(it != all.end());
  return *it;
}

model::UtcNs utc(int y, int mo, int d, std::int64_t ms) {
  return model::from_civil(y, mo, d, 0, 0, 0) + ms * 1'000'000;
}

}  // namespace

TEST_CASE("The EM 120 sample is recognised as .all and every byte is accounted for", "[protocol]") {
  MBEMU_REQUIRE_DATA(path, kSample);
  const auto bytes = test::all::read_bytes(path);
  REQUIRE(bytes.size() == 55856);
  CHECK(protocols::all_codec().sniff(bytes));
  CHECK(protocols::all_codec().format == protocols::Format::all);
  const auto all = test::all::decode_all(bytes);
  // The python walk (read u32 length, skip 4 + length) finds 45 datagrams.
  REQUIRE(all.size() == 45);
  std::size_t next = 0;
  std::map<std::string, int> types;
  for (const Decoded& d : all) {
    CHECK(d.info.offset == next);
    CHECK(d.info.format == protocols::Format::all);
    next = d.info.offset + d.info.size;
    ++types[d.info.type];
  }
  CHECK(next == bytes.size());
  const std::map<std::string, int> expected{{"I", 3}, {"i", 3}, {"R", 3}, {"U", 3}, {"3", 3},
                                            {"C", 3}, {"P", 3}, {"D", 3}, {"f", 3}, {"S", 3},
                                            {"1", 3}, {"A", 3}, {"H", 3}, {"G", 3}, {"W", 3}};
  CHECK(types == expected);
}

TEST_CASE("Two of the sample's three runtime datagrams have bad checksums and are skipped", "[protocol]") {
  MBEMU_REQUIRE_DATA(path, kSample);
  const auto all = test::all::decode_all(test::all::read_bytes(path));
  std::vector<std::size_t> bad;
  for (const Decoded& d : all) {
    if (d.info.status == DecodeStatus::bad_checksum) {
      CHECK(d.info.type == "R");
      CHECK(d.info.size == 56);
      bad.push_back(d.info.offset);
    }
  }
  // Offsets 714 and 770: ETX and checksum bytes are zero (xxd -s 714 -l 112).
  CHECK(bad == std::vector<std::size_t>{714, 770});
  const Decoded& good = at_offset(all, 2398);
  CHECK(good.info.status == DecodeStatus::ok);
  CHECK(good.info.t_utc_ns == utc(2014, 4, 6, 36213306));
  // Body at 2418: mode 3, filter 54, depth 1000..3000 m, absorption 150 (1.50 dB/km), pulse
  // 15000 us, tx beamwidth 10 (1.0 deg), rx beamwidth 20 (2.0 deg), coverage 50/50 deg.
  CHECK(good.info.detail.find("mode 3") != std::string::npos);
  CHECK(good.info.detail.find("depth 1000..3000 m") != std::string::npos);
  CHECK(good.info.detail.find("absorption 1.50 dB/km") != std::string::npos);
  CHECK(good.info.detail.find("pulse 15000 us") != std::string::npos);
  CHECK(good.info.detail.find("rx bw 2.0 deg") != std::string::npos);
  CHECK(good.info.detail.find("coverage 50/50 deg") != std::string::npos);
}

TEST_CASE("Datagram types without a model translation are listed as unsupported", "[protocol]") {
  MBEMU_REQUIRE_DATA(path, kSample);
  const auto all = test::all::decode_all(test::all::read_bytes(path));
  int unsupported = 0;
  for (const Decoded& d : all) {
    if (d.info.status != DecodeStatus::unsupported) continue;
    ++unsupported;
    CHECK((d.info.type == "S" || d.info.type == "1" || d.info.type == "3" || d.info.type == "W"));
    CHECK(d.info.t_utc_ns > utc(2014, 4, 1, 0));
    CHECK(std::holds_alternative<std::monostate>(d.record));
  }
  CHECK(unsupported == 12);
  // Seabed image at 8334: 4708 + 4 bytes, 2014-04-06 36205683 ms.
  const Decoded& s = at_offset(all, 8334);
  CHECK(s.info.type == "S");
  CHECK(s.info.size == 4712);
  CHECK(s.info.t_utc_ns == utc(2014, 4, 6, 36205683));
}

TEST_CASE("The sample's installation datagram gives the vessel offsets", "[protocol]") {
  MBEMU_REQUIRE_DATA(path, kSample);
  const auto all = test::all::decode_all(test::all::read_bytes(path));
  const Decoded& d = at_offset(all, 0);
  REQUIRE(d.info.status == DecodeStatus::ok);
  CHECK(d.info.type == "I");
  // 36213306 ms = 10:03:33.306.
  CHECK(model::to_iso8601(d.info.t_utc_ns) == "2014-04-06T10:03:33.306000Z");
  const auto& inst = std::get<model::Installation>(d.record);
  CHECK(inst.model_number == 120);
  CHECK(inst.survey_line == 413);       // header u16 at 16: 9d01
  CHECK(inst.serial_number == 999);     // SMH=999 and header e703
  CHECK(inst.secondary_serial == 0);
  // Text: WLZ=-7.20,SMH=999,S1Z=-0.06,S1X=-10.28,S1Y=4.84,S1H=359.98,S1R=0.00,S1P=0.00,
  // S2Z=0.00 ..., P1Z=-3.20,P1X=0.48,P1Y=-0.10,P1D=0.00, MSZ=-3.20,MSX=0.48,MSY=-0.10,MSD=0,MSR=0.41
  CHECK(inst.waterline_z_m == Approx(-7.20));
  CHECK(inst.tx.z_m == Approx(-0.06));
  CHECK(inst.tx.x_m == Approx(-10.28));
  CHECK(inst.tx.y_m == Approx(4.84));
  CHECK(inst.tx.heading_deg == Approx(359.98));
  CHECK(inst.rx.x_m == Approx(0.0));
  CHECK(inst.position_antenna.z_m == Approx(-3.20));
  CHECK(inst.position_antenna.x_m == Approx(0.48));
  CHECK(inst.position_antenna.y_m == Approx(-0.10));
  CHECK(inst.motion_sensor.z_m == Approx(-3.20));
  CHECK(inst.motion_sensor.roll_deg == Approx(0.41));
  CHECK(inst.motion_sensor.latency_s == Approx(0.0));
  CHECK(inst.ship_name == "NBP1403");  // SID=NBP1403 (survey identifier)
  const Decoded& stop = at_offset(all, 39652);
  CHECK(stop.info.type == "i");
  CHECK(std::get<model::Installation>(stop.record).survey_line == 414);
}

TEST_CASE("The sample's sound speed profile decodes with its cast time in seconds", "[protocol]") {
  MBEMU_REQUIRE_DATA(path, kSample);
  const auto all = test::all::decode_all(test::all::read_bytes(path));
  const Decoded& d = at_offset(all, 826);
  REQUIRE(d.info.status == DecodeStatus::ok);
  const auto& svp = std::get<model::SoundVelocityProfile>(d.record);
  // Body at 846: date 20140402, time 47703 s (13:15:03), 162 entries, depth resolution 1 cm.
  CHECK(model::to_iso8601(svp.t_utc_ns) == "2014-04-02T13:15:03.000000Z");
  CHECK(d.info.t_utc_ns == utc(2014, 4, 4, 25414021));
  REQUIRE(svp.points.size() == 162);
  // Entries (depth cm, dm/s): (0, 14508), (1000, 14508), ..., (1200000, 16675).
  CHECK(svp.points[0].depth_m == Approx(0.0));
  CHECK(svp.points[0].speed_m_s == Approx(1450.8));
  CHECK(svp.points[1].depth_m == Approx(10.0));
  CHECK(svp.points[161].depth_m == Approx(12000.0));
  CHECK(svp.points[161].speed_m_s == Approx(1667.5));
  for (std::size_t i = 1; i < svp.points.size(); ++i) {
    CHECK(svp.points[i].depth_m > svp.points[i - 1].depth_m);
  }
}

TEST_CASE("The sample's position, clock, attitude, heading and surface sound speed decode", "[protocol]") {
  MBEMU_REQUIRE_DATA(path, kSample);
  const auto all = test::all::decode_all(test::all::read_bytes(path));

  // 'P' at 2246: lat -1160001984 / 2e7, lon -1500001362 / 1e7, quality 699 cm, speed and course
  // 0xffff (unavailable), heading 26089, descriptor 0xc1, 78 input bytes "INGGA,...*7C\r\n".
  const Decoded& p = at_offset(all, 2246);
  REQUIRE(p.info.status == DecodeStatus::ok);
  const auto& pos = std::get<model::PositionSample>(p.record);
  CHECK(pos.t_utc_ns == utc(2014, 4, 6, 36213364));
  CHECK(pos.lat_deg == Approx(-58.0000992).margin(1e-9));
  CHECK(pos.lon_deg == Approx(-150.0001362).margin(1e-9));
  CHECK(pos.fix_quality_m == Approx(6.99F));
  CHECK(pos.sog_m_s < 0.0F);
  CHECK(std::isnan(pos.cog_deg));
  CHECK(pos.raw_sentence ==
        "$INGGA,100333.32,5800.005955,S,15000.008177,W,1,12,0.7,-1.61,M,-28.80,M,,*7C");
  CHECK(pos.gga_quality == 1);
  CHECK(pos.satellites == 12);
  // The sentence states the same position in degrees and minutes: 58 deg 00.005955' S.
  CHECK(pos.lat_deg == Approx(-(58.0 + 0.005955 / 60.0)).margin(1e-6));
  CHECK(pos.lon_deg == Approx(-(150.0 + 0.008177 / 60.0)).margin(1e-6));

  // 'C' at 2214: header 36213329 ms, external 20140406 36213330 ms, 1PPS 1.
  const auto& clock = std::get<model::ClockSample>(at_offset(all, 2214).record);
  CHECK(clock.t_utc_ns == utc(2014, 4, 6, 36213330));
  CHECK(clock.t_received_utc_ns == utc(2014, 4, 6, 36213329));
  CHECK(clock.pps_in_use);

  // 'A' at 13138: 100 entries; first (0 ms, 0x9090, -178, 215, -74, 26093), last
  // (990 ms, 0x9090, -212, 67, -24, 26075). Heave is logged positive down.
  const auto& att = std::get<protocols::AttitudeBlock>(at_offset(all, 13138).record);
  REQUIRE(att.size() == 100);
  CHECK(att.front().t_utc_ns == utc(2014, 4, 6, 36213208));
  CHECK(att.front().roll_deg == Approx(-1.78));
  CHECK(att.front().pitch_deg == Approx(2.15));
  CHECK(att.front().heave_up_m == Approx(0.74));
  CHECK(att.front().heading_deg == Approx(260.93));
  CHECK(att.front().status == 0u);
  CHECK(att.back().t_utc_ns == utc(2014, 4, 6, 36213208 + 990));
  CHECK(att.back().roll_deg == Approx(-2.12));
  CHECK(att.back().pitch_deg == Approx(0.67));
  CHECK(att.back().heave_up_m == Approx(0.24));
  CHECK(att.back().heading_deg == Approx(260.75));

  // 'H' at 17000: 42 entries, first (0, 26002), last (10249 ms, 25944).
  const auto& hdg = std::get<protocols::AttitudeBlock>(at_offset(all, 17000).record);
  REQUIRE(hdg.size() == 42);
  CHECK(hdg.front().heading_deg == Approx(260.02));
  CHECK(hdg.back().heading_deg == Approx(259.44));
  CHECK(hdg.back().t_utc_ns == utc(2014, 4, 6, 36209945 + 10249));
  CHECK(std::isnan(hdg.front().roll_deg));

  // 'G' at 38180: 100 entries, last (198 s, 14574 dm/s).
  const auto& ss = std::get<model::SurfaceSoundSpeed>(at_offset(all, 38180).record);
  CHECK(ss.speed_m_s == Approx(1457.4));
  CHECK(ss.t_utc_ns == utc(2014, 4, 6, 36037502) + 198 * model::kNsPerSecond);
}

TEST_CASE("The sample's depth and raw range datagrams merge into one ping", "[protocol]") {
  MBEMU_REQUIRE_DATA(path, kSample);
  const auto all = test::all::decode_all(test::all::read_bytes(path));
  const Decoded& first = at_offset(all, 2726);
  CHECK(first.info.type == "D");
  CHECK(first.info.status == DecodeStatus::ok);
  CHECK(std::holds_alternative<std::monostate>(first.record));
  const Decoded& second = at_offset(all, 5818);
  CHECK(second.info.type == "f");
  REQUIRE(second.info.status == DecodeStatus::ok);
  const auto& ping = std::get<model::Ping>(second.record);
  // 'D' body at 2746: heading 26067, sound speed 14574, tx depth 744 cm, 191/191 beams,
  // z resolution 8 cm, xy resolution 16 cm, 668 Hz. 'f' body: 9 sectors, 191 beams, 66800 cHz.
  CHECK(ping.ping_counter == 42613);
  CHECK(ping.t_utc_ns == utc(2014, 4, 6, 36205683));
  CHECK(ping.model_number == 120);
  CHECK(ping.heading_deg == Approx(260.67F));
  CHECK(ping.sound_speed_at_tx_m_s == Approx(1457.4F));
  CHECK(ping.tx_transducer_depth_m == Approx(7.44F));
  CHECK(ping.z_water_level_re_ref_m == Approx(-7.20F));
  CHECK(ping.sample_rate_hz == Approx(668.0F));
  REQUIRE(ping.soundings.size() == 191);
  REQUIRE(ping.tx_sectors.size() == 9);
  // First 'f' sector: tilt -400, focus 0, 15000 us, offset 0, 11550 Hz, bandwidth 6 (60 Hz).
  CHECK(ping.tx_sectors[0].tilt_deg == Approx(-4.0F));
  CHECK(ping.tx_sectors[0].signal_length_s == Approx(0.015F));
  CHECK(ping.tx_sectors[0].centre_frequency_hz == Approx(11550.0F));
  CHECK(ping.tx_sectors[0].bandwidth_hz == Approx(60.0F));
  // Beam 1 in 'D' (z 37802, y -23390, x -1579, depression 3978, azimuth 26630, range 8723,
  // beam number 1), beam 0 in 'f' (angle 5102 positive to port, range 17441 quarter samples,
  // sector 1). z re the reference point = 37802 * 0.08 + 7.44 - 7.20.
  const model::Sounding& s0 = ping.soundings[0];
  CHECK(s0.beam_index == 0);
  CHECK(s0.z_m == Approx(3024.40F));
  CHECK(s0.y_m == Approx(-3742.40F));
  CHECK(s0.x_m == Approx(-252.64F));
  CHECK(s0.beam_angle_re_rx_deg == Approx(-51.02F));
  CHECK(s0.beam_angle_re_vertical_deg == Approx(-(90.0F - 39.78F)));
  CHECK(s0.twtt_s == Approx(17441.0 / (4.0 * 668.0)));
  CHECK(s0.tx_sector == 1);
  CHECK(s0.reflectivity_db == Approx(-26.5F));
  const model::Sounding& s95 = ping.soundings[95];
  CHECK(s95.z_m == Approx(35962 * 0.08 + 0.24).epsilon(1e-6));
  CHECK(s95.beam_angle_re_rx_deg == Approx(0.57F));
  // Physics: xyz re the transducer and the two-way travel time give a mean sound speed between
  // the profile's extremes (1440 .. 1520 m/s in the upper 5 km of the cast above).
  for (const model::Sounding& s : ping.soundings) {
    if (!s.valid()) continue;
    const double dz = static_cast<double>(s.z_m) - 0.24;
    const double slant = std::sqrt(dz * dz + static_cast<double>(s.y_m * s.y_m + s.x_m * s.x_m));
    const double c = 2.0 * slant / static_cast<double>(s.twtt_s);
    CHECK(c > 1440.0);
    CHECK(c < 1520.0);
  }
  CHECK(ping.position_status == 0);
}

TEST_CASE("Re-encoding the sample's decoded records reproduces the vendor's bytes", "[protocol]") {
  MBEMU_REQUIRE_DATA(path, kSample);
  const auto bytes = test::all::read_bytes(path);
  const auto all = test::all::decode_all(bytes);
  const protocols::all::SystemIds em120{120, 999};
  std::vector<std::uint8_t> buf;
  auto original = [&](std::size_t offset) {
    const std::size_t n = at_offset(all, offset).info.size;
    return std::vector<std::uint8_t>(bytes.begin() + static_cast<std::ptrdiff_t>(offset),
                                     bytes.begin() + static_cast<std::ptrdiff_t>(offset + n));
  };
  auto encoded = [&]() { return std::vector<std::uint8_t>(buf.begin(), buf.end()); };
  {
    buf.clear();
    protocols::all::DatagramBuilder b(buf, protocols::all::Framing::file);
    protocols::all::encode_position(b, std::get<model::PositionSample>(at_offset(all, 2246).record),
                                    260.89, em120, 23144);
    CHECK(encoded() == original(2246));
  }
  {
    buf.clear();
    protocols::all::DatagramBuilder b(buf, protocols::all::Framing::file);
    const auto& block = std::get<protocols::AttitudeBlock>(at_offset(all, 13138).record);
    CHECK(protocols::all::encode_attitude(b, block, em120, 5787) == 100);
    CHECK(encoded() == original(13138));
  }
  {
    buf.clear();
    protocols::all::DatagramBuilder b(buf, protocols::all::Framing::file);
    protocols::all::encode_clock(b, std::get<model::ClockSample>(at_offset(all, 2214).record),
                                 em120, 23144);
    CHECK(encoded() == original(2214));
  }
  {
    buf.clear();
    protocols::all::DatagramBuilder b(buf, protocols::all::Framing::file);
    protocols::all::encode_svp(b, std::get<model::SoundVelocityProfile>(at_offset(all, 826).record),
                               em120, utc(2014, 4, 4, 25414021), 29);
    CHECK(encoded() == original(826));
  }
}
