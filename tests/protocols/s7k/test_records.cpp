#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>

#include "protocols/s7k/frame.hpp"
#include "protocols/s7k/records.hpp"
#include "tests/protocols/s7k/s7k_test_util.hpp"

using namespace mbemu;
using namespace mbemu::protocols;
using namespace mbemu::protocols::s7k;

namespace {

constexpr double kPi = 3.14159265358979323846;

template <typename T>
T at(std::span<const std::uint8_t> b, std::size_t off) {
  T v{};
  std::memcpy(&v, b.data() + off, sizeof(T));
  return v;
}

RecordView view_of(const std::vector<std::uint8_t>& bytes) {
  RecordView v;
  REQUIRE(parse_record(bytes, 0, v) == DecodeStatus::ok);
  REQUIRE(v.record.size() == bytes.size());
  return v;
}

const Source kSrc{7125, 0, true};

}  // namespace

TEST_CASE("A 7027 carries travel time as a fractional sample and angles in radians", "[protocol]") {
  const model::Ping ping = test7k::make_ping(12, 64);
  std::vector<std::uint8_t> bytes;
  encode_raw_detection(bytes, ping, kSrc);
  const RecordView v = view_of(bytes);
  const auto body = v.body;
  // RTH (Table 72): sonar id, ping number, multiping, N, S, algorithm, flags, sampling rate.
  CHECK(at<std::uint64_t>(body, 0) == 4242);
  CHECK(at<std::uint32_t>(body, 8) == 12);
  CHECK(at<std::uint16_t>(body, 12) == 0);
  CHECK(at<std::uint32_t>(body, 14) == 64);
  CHECK(at<std::uint32_t>(body, 18) == 34);
  CHECK(at<float>(body, 27) == ping.sample_rate_hz);
  // Detection 11 at 99 + 11 * 34: beam descriptor, detection point, rx angle.
  const std::size_t e = 99 + 11 * 34;
  const model::Sounding& s = ping.soundings[11];
  CHECK(at<std::uint16_t>(body, e) == 11);
  CHECK(at<float>(body, e + 2) ==
        Approx(static_cast<double>(s.twtt_s) * static_cast<double>(ping.sample_rate_hz)).epsilon(1e-6));
  CHECK(at<float>(body, e + 6) == Approx(static_cast<double>(s.beam_angle_re_rx_deg) * kPi / 180.0));
  // Beam 11 is a valid phase detection: flags bit 1, quality type 1; valid: both quality bits.
  CHECK((at<std::uint32_t>(body, e + 10) & 3U) == 2U);
  CHECK(((at<std::uint32_t>(body, e + 10) >> 2U) & 0x7FU) == 1U);
  CHECK(at<std::uint32_t>(body, e + 14) == 3U);
  // Beam 3 has no detection: quality bits 0-1 clear, and MB-System's null flag (0x01) in bits 24-31.
  CHECK(at<std::uint32_t>(body, 99 + 3 * 34 + 14) == 0x01000000U);
  // Optional data (Appendix A.4): lat/lon in radians, then per-beam depth re the waterline.
  REQUIRE(v.frame.optional_data_id == 7027);
  const auto od = v.optional_data;
  REQUIRE(od.size() == 45 + 64 * 20);
  CHECK(at<double>(od, 4) == Approx(43.123456789 * kPi / 180.0).epsilon(1e-15));
  CHECK(at<double>(od, 12) == Approx(-70.987654321 * kPi / 180.0).epsilon(1e-15));
  CHECK(at<float>(od, 29) == Approx(2.25 * kPi / 180.0));  // roll: port up positive in both
  CHECK(at<float>(od, 37) == Approx(0.35));                // heave up
  // depth re waterline = z re reference point - z of the waterline = 50 m for this seabed.
  CHECK(at<float>(od, 45 + 11 * 20) == Approx(50.0).margin(1e-4));
  CHECK(at<float>(od, 45 + 11 * 20 + 8) == s.y_m);
}

TEST_CASE("7000, 7004 and 7027 decode back to the ping they were made from", "[protocol]") {
  const model::Ping ping = test7k::make_ping(7, 256, 2);
  std::vector<std::uint8_t> b7000, b7004, b7027;
  encode_sonar_settings(b7000, ping, kSrc);
  encode_beam_geometry(b7004, ping, kSrc);
  encode_raw_detection(b7027, ping, kSrc);

  model::Ping out;
  REQUIRE(decode_sonar_settings(view_of(b7000), out) == DecodeStatus::ok);
  BeamGeometry geo;
  REQUIRE(decode_beam_geometry(view_of(b7004), geo) == DecodeStatus::ok);
  REQUIRE(geo.along_rad.size() == 256);
  REQUIRE(decode_raw_detection(view_of(b7027), out, ping.z_water_level_re_ref_m) == DecodeStatus::ok);

  CHECK(out.ping_counter == 7);
  CHECK(std::llabs(out.t_utc_ns - ping.t_utc_ns) <= 4'000);
  CHECK(out.model_number == 7125);
  CHECK(out.serial_number == 4242);
  CHECK(out.lat_deg == Approx(ping.lat_deg).epsilon(1e-14));
  CHECK(out.lon_deg == Approx(ping.lon_deg).epsilon(1e-14));
  CHECK(out.heading_deg == Approx(ping.heading_deg).epsilon(1e-6));
  CHECK(out.roll_deg == Approx(ping.roll_deg).epsilon(1e-6));
  CHECK(out.pitch_deg == Approx(ping.pitch_deg).epsilon(1e-6));
  CHECK(out.heave_up_m == ping.heave_up_m);
  CHECK(out.tx_transducer_depth_m == ping.tx_transducer_depth_m);
  CHECK(out.sound_speed_at_tx_m_s == ping.sound_speed_at_tx_m_s);
  CHECK(out.sample_rate_hz == ping.sample_rate_hz);
  CHECK(out.ping_rate_hz == ping.ping_rate_hz);
  CHECK(out.rx_beamwidth_deg == Approx(ping.rx_beamwidth_deg));
  CHECK(out.tx_beamwidth_deg == Approx(ping.tx_beamwidth_deg));
  CHECK(out.max_coverage_port_deg == Approx(ping.max_coverage_port_deg));
  CHECK(out.max_depth_m == ping.max_depth_m);
  CHECK(out.min_depth_m == ping.min_depth_m);
  CHECK(out.absorption_db_per_km == ping.absorption_db_per_km);
  REQUIRE(out.tx_sectors.size() == 1);
  CHECK(out.tx_sectors[0].centre_frequency_hz == ping.tx_sectors[0].centre_frequency_hz);
  CHECK(out.tx_sectors[0].bandwidth_hz == ping.tx_sectors[0].bandwidth_hz);
  CHECK(out.tx_sectors[0].signal_length_s == ping.tx_sectors[0].signal_length_s);
  CHECK(out.tx_sectors[0].tilt_deg == Approx(ping.tx_sectors[0].tilt_deg));
  CHECK(out.tx_sectors[0].source_level_db == ping.tx_sectors[0].source_level_db);
  REQUIRE(out.soundings.size() == ping.soundings.size());
  for (std::size_t i = 0; i < ping.soundings.size(); ++i) {
    const model::Sounding& a = ping.soundings[i];
    const model::Sounding& b = out.soundings[i];
    INFO("beam " << i);
    CHECK(b.beam_index == a.beam_index);
    CHECK(b.twtt_s == Approx(a.twtt_s).epsilon(1e-6));
    CHECK(b.beam_angle_re_rx_deg == Approx(a.beam_angle_re_rx_deg).epsilon(1e-6));
    CHECK(b.beam_angle_re_vertical_deg == Approx(a.beam_angle_re_vertical_deg).epsilon(1e-6));
    CHECK(static_cast<double>(geo.along_rad[i]) * 180.0 / kPi == Approx(a.along_angle_deg).epsilon(1e-6));
    CHECK(b.x_m == a.x_m);
    CHECK(b.y_m == a.y_m);
    CHECK(b.z_m == Approx(a.z_m).margin(1e-5));
    CHECK(b.valid() == a.valid());
    CHECK(b.detection_type == a.detection_type);
    CHECK(b.detection_method == a.detection_method);
    CHECK(b.invalid_reason == a.invalid_reason);
    CHECK(b.reflectivity_db == Approx(a.reflectivity_db).margin(1e-4));
    CHECK(b.uncertainty_vertical_m == Approx(a.uncertainty_vertical_m).epsilon(1e-5));
    CHECK(b.detection_window_s == Approx(a.detection_window_s).epsilon(1e-3));
  }
}

TEST_CASE("Sensor records round-trip with 7k units and signs", "[protocol]") {
  SECTION("1003 position") {
    const model::PositionSample p = test7k::make_position(test7k::kT0);
    std::vector<std::uint8_t> b;
    encode_position(b, p, kSrc);
    const RecordView v = view_of(b);
    CHECK(at<double>(v.body, 8) == Approx(p.lat_deg * kPi / 180.0).epsilon(1e-15));  // radians
    CHECK(v.body[35] == 15);  // RTK fixed (GGA quality 4)
    model::PositionSample q;
    REQUIRE(decode_position(v, q) == DecodeStatus::ok);
    CHECK(std::llabs(q.t_utc_ns - p.t_utc_ns) <= 4'000);  // 7KTIME resolution
    CHECK(q.lat_deg == Approx(p.lat_deg).epsilon(1e-14));
    CHECK(q.lon_deg == Approx(p.lon_deg).epsilon(1e-14));
    CHECK(q.ellipsoid_height_m == p.ellipsoid_height_m);
    CHECK(q.gga_quality == 4);
    CHECK(q.satellites == 14);
  }
  SECTION("1015 navigation") {
    const model::PositionSample p = test7k::make_position(test7k::kT0);
    std::vector<std::uint8_t> b;
    encode_navigation(b, p, 123.5, kSrc);
    model::PositionSample q;
    double heading = 0.0;
    REQUIRE(decode_navigation(view_of(b), q, heading) == DecodeStatus::ok);
    CHECK(heading == Approx(123.5).epsilon(1e-6));
    CHECK(q.sog_m_s == p.sog_m_s);
    CHECK(q.cog_deg == Approx(p.cog_deg).epsilon(1e-6));
    CHECK(q.fix_quality_m == p.fix_quality_m);
    CHECK(q.lat_deg == Approx(p.lat_deg).epsilon(1e-14));
  }
  SECTION("1012, 1013 and 1016 attitude") {
    const AttitudeBlock block = test7k::make_attitude(test7k::kT0, 60);
    std::vector<std::uint8_t> b;
    encode_attitude(b, block, kSrc);
    const RecordView v = view_of(b);
    CHECK(v.body[0] == 60);
    CHECK(at<std::uint16_t>(v.body, 1 + 18 * 5) == 100);  // sample 5: 100 ms after the first
    AttitudeBlock got;
    REQUIRE(decode_attitude(v, got) == DecodeStatus::ok);
    REQUIRE(got.size() == 60);
    for (std::size_t i = 0; i < 60; ++i) {
      CHECK(got[i].t_utc_ns == block[i].t_utc_ns);
      CHECK(got[i].roll_deg == Approx(block[i].roll_deg).margin(1e-5));
      CHECK(got[i].pitch_deg == Approx(block[i].pitch_deg).margin(1e-5));
      CHECK(got[i].heading_deg == Approx(block[i].heading_deg).epsilon(1e-6));
      CHECK(got[i].heave_up_m == Approx(block[i].heave_up_m).margin(1e-6));
    }
    // Model roll +3 deg is starboard down = port up: positive in 7k (DFD Table 2).
    model::AttitudeSample a = block[5];
    a.roll_deg = 3.0;
    std::vector<std::uint8_t> r;
    encode_roll_pitch_heave(r, a, kSrc);
    CHECK(at<float>(view_of(r).body, 0) == Approx(3.0 * kPi / 180.0));
    model::AttitudeSample back;
    REQUIRE(decode_roll_pitch_heave(view_of(r), back) == DecodeStatus::ok);
    CHECK(back.roll_deg == Approx(3.0).epsilon(1e-6));
    CHECK(back.heave_up_m == Approx(a.heave_up_m).margin(1e-6));
    std::vector<std::uint8_t> h;
    encode_heading(h, a, kSrc);
    double hdg = 0.0;
    REQUIRE(decode_heading(view_of(h), hdg) == DecodeStatus::ok);
    CHECK(hdg == Approx(a.heading_deg).epsilon(1e-6));
  }
  SECTION("more than 255 samples do not fit one 1016") {
    const AttitudeBlock block = test7k::make_attitude(test7k::kT0, 300);
    CHECK(max_attitude_samples(block) == 255);
  }
  SECTION("7610 surface sound speed and 1009 profile") {
    model::SurfaceSoundSpeed s;
    s.t_utc_ns = test7k::kT0;
    s.speed_m_s = 1502.25;
    s.temperature_c = 12.5;
    s.pressure_pa = 101325.0;
    std::vector<std::uint8_t> b;
    encode_surface_sound_speed(b, s, kSrc);
    CHECK(at<float>(view_of(b).body, 4) == Approx(285.65));  // Kelvin
    model::SurfaceSoundSpeed q;
    REQUIRE(decode_surface_sound_speed(view_of(b), q) == DecodeStatus::ok);
    CHECK(q.speed_m_s == Approx(1502.25));
    CHECK(q.temperature_c == Approx(12.5).margin(1e-4));
    CHECK(q.pressure_pa == Approx(101325.0));

    model::SoundVelocityProfile svp;
    svp.t_utc_ns = test7k::kT0;
    svp.lat_deg = 43.5;
    svp.lon_deg = -70.25;
    for (int i = 0; i < 20; ++i) svp.points.push_back({i * 10.0, 1480.0 + i * 0.5, 0.0, 0.0});
    std::vector<std::uint8_t> c;
    encode_sound_velocity_profile(c, svp, kSrc);
    model::SoundVelocityProfile got;
    REQUIRE(decode_sound_velocity_profile(view_of(c), got) == DecodeStatus::ok);
    CHECK(got.lat_deg == Approx(43.5));
    REQUIRE(got.points.size() == 20);
    CHECK(got.points[19].depth_m == Approx(190.0));
    CHECK(got.points[19].speed_m_s == Approx(1489.5));
  }
}

TEST_CASE("7030 installation offsets are in the 7k frame (X starboard, Y forward, Z up)", "[protocol]") {
  const model::Installation inst = test7k::make_installation();
  std::vector<std::uint8_t> b;
  encode_installation(b, inst, 400'000.0F, test7k::kT0, kSrc);
  const RecordView v = view_of(b);
  REQUIRE(v.body.size() == 616);
  const std::size_t arrays = 4 + 4 * 130;
  CHECK(at<float>(v.body, arrays + 0) == Approx(inst.tx.y_m));    // X = starboard
  CHECK(at<float>(v.body, arrays + 4) == Approx(inst.tx.x_m));    // Y = forward
  CHECK(at<float>(v.body, arrays + 8) == Approx(-inst.tx.z_m));   // Z = up
  CHECK(at<float>(v.body, 612) == Approx(-inst.waterline_z_m));   // waterline, Z up
  model::Installation out;
  float freq = 0.0F;
  REQUIRE(decode_installation(v, out, freq) == DecodeStatus::ok);
  CHECK(freq == 400'000.0F);
  CHECK(out.model_name == inst.model_name);
  CHECK(out.software_version == inst.software_version);
  for (auto [a, c] : {std::pair{inst.tx, out.tx}, std::pair{inst.rx, out.rx},
                      std::pair{inst.motion_sensor, out.motion_sensor}}) {
    CHECK(c.x_m == Approx(a.x_m));
    CHECK(c.y_m == Approx(a.y_m));
    CHECK(c.z_m == Approx(a.z_m));
    CHECK(c.roll_deg == Approx(a.roll_deg));
    CHECK(c.pitch_deg == Approx(a.pitch_deg));
    CHECK(c.heading_deg == Approx(a.heading_deg));
  }
  CHECK(out.motion_sensor.latency_s == Approx(0.005));
  CHECK(out.position_antenna.z_m == Approx(-12.0));
  CHECK(out.position_antenna.latency_s == Approx(0.12));
  CHECK(out.waterline_z_m == Approx(inst.waterline_z_m));
}

TEST_CASE("Remote control records encode and decode", "[protocol]") {
  RemoteControl rc;
  rc.command_id = kRcSubscribe;
  rc.ticket = 99;
  rc.tracking = {0x1122334455667788ULL, 42};
  rc.record_types = {7000, 7027, 1003};
  std::vector<std::uint8_t> b;
  encode_remote_control(b, rc, {7125, 0, false});
  const RecordView v = view_of(b);
  CHECK(v.frame.record_type == 7500);
  CHECK(at<std::uint32_t>(v.body, 0) == 1051);
  CHECK(at<std::uint32_t>(v.body, 24) == 3);  // N after the 24-byte RTH
  CHECK(at<std::uint32_t>(v.body, 32) == 7027);
  RemoteControl out;
  REQUIRE(decode_remote_control(v, out) == DecodeStatus::ok);
  CHECK(out.command_id == 1051);
  CHECK(out.ticket == 99);
  CHECK(out.tracking == rc.tracking);
  CHECK(out.record_types == rc.record_types);

  SECTION("1052 carries one empty byte") {
    RemoteControl stop;
    stop.command_id = kRcUnsubscribeAll;
    std::vector<std::uint8_t> s;
    encode_remote_control(s, stop, {});
    CHECK(view_of(s).body.size() == 25);
  }
  SECTION("a 1051 whose count exceeds its data is a bad field") {
    std::vector<std::uint8_t> bad;
    RemoteControl lie = rc;
    lie.command_id = 1051;
    encode_remote_control(bad, lie, {});
    // Rewrite N = 1000 and fix the checksum.
    const std::uint32_t n = 1000;
    std::memcpy(bad.data() + 64 + 24, &n, 4);
    const std::uint32_t sum = byte_sum(std::span<const std::uint8_t>(bad).first(bad.size() - 4));
    std::memcpy(bad.data() + bad.size() - 4, &sum, 4);
    RemoteControl o;
    CHECK(decode_remote_control(view_of(bad), o) == DecodeStatus::bad_field);
  }
  SECTION("7501 and 7502 echo ticket and tracking number") {
    for (bool ack : {true, false}) {
      RemoteReply reply{ack, 99, rc.tracking, ack ? 0U : 0x1234U};
      std::vector<std::uint8_t> r;
      encode_remote_reply(r, reply, test7k::kT0, {});
      const RecordView rv = view_of(r);
      CHECK(rv.frame.record_type == (ack ? 7501U : 7502U));
      CHECK(rv.body.size() == (ack ? 20U : 24U));
      RemoteReply got;
      REQUIRE(decode_remote_reply(rv, got) == DecodeStatus::ok);
      CHECK(got.ack == ack);
      CHECK(got.ticket == 99);
      CHECK(got.tracking == rc.tracking);
      CHECK(got.error_code == reply.error_code);
    }
  }
}

TEST_CASE("1006 altitude, 1008 depth and 1010 CTD round-trip with their DFD layouts", "[protocol]") {
  SECTION("1006 altitude: one f32, metres above the seafloor") {
    const Altitude a{test7k::kT0, 42.25};
    std::vector<std::uint8_t> b;
    encode_altitude(b, a, kSrc);
    const RecordView v = view_of(b);
    CHECK(v.frame.record_type == 1006);
    CHECK(v.body.size() == 4);
    CHECK(at<float>(v.body, 0) == 42.25F);
    Altitude q;
    REQUIRE(decode_altitude(v, q) == DecodeStatus::ok);
    CHECK(q.altitude_m == 42.25);
    CHECK(std::llabs(q.t_utc_ns - a.t_utc_ns) <= 4'000);
  }
  SECTION("1008 depth: descriptor, correction flag, reserved, f32 depth") {
    Depth d;
    d.t_utc_ns = test7k::kT0;
    d.depth_m = 3.5;
    std::vector<std::uint8_t> b;
    encode_depth(b, d, kSrc);
    const RecordView v = view_of(b);
    CHECK(v.frame.record_type == 1008);
    REQUIRE(v.body.size() == 8);
    CHECK(v.body[0] == 0);  // depth to sensor
    CHECK(v.body[1] == 0);  // raw
    CHECK(at<float>(v.body, 4) == 3.5F);
    Depth q;
    q.water_depth = true;
    REQUIRE(decode_depth(v, q) == DecodeStatus::ok);
    CHECK_FALSE(q.water_depth);
    CHECK_FALSE(q.corrected);
    CHECK(q.depth_m == 3.5);
  }
  SECTION("1010 CTD from a profile with temperature and salinity") {
    model::SoundVelocityProfile svp;
    svp.t_utc_ns = test7k::kT0;
    svp.lat_deg = 59.5;
    svp.lon_deg = 10.25;
    svp.points = {{0.0, 1490.5, 12.0, 34.5}, {50.0, 1485.25, 8.0, 35.0}, {400.0, 1480.0, 4.5, 35.5}};
    std::vector<std::uint8_t> b;
    encode_ctd(b, svp, svp.t_utc_ns, kSrc);
    const RecordView v = view_of(b);
    CHECK(v.frame.record_type == 1010);
    REQUIRE(v.body.size() == 36 + 3 * 20);   // RTH (Table 25) + 3 samples of 5 f32
    CHECK(v.body[6] == 1);                    // conductivity flag: salinity
    CHECK(v.body[7] == 1);                    // pressure flag: depth
    CHECK(v.body[8] == 1);                    // position valid
    CHECK(v.body[9] == 0x0F);                 // salinity, temperature, depth, sound velocity
    CHECK(at<double>(v.body, 12) == Approx(59.5 * kPi / 180.0).epsilon(1e-15));
    CHECK(at<std::uint32_t>(v.body, 32) == 3);
    CHECK(at<float>(v.body, 36 + 20 + 4) == 8.0F);       // sample 1 temperature
    CHECK(at<float>(v.body, 36 + 20 + 12) == 1485.25F);  // sample 1 sound velocity
    model::SoundVelocityProfile q;
    REQUIRE(decode_ctd(v, q) == DecodeStatus::ok);
    REQUIRE(q.points.size() == 3);
    CHECK(q.lat_deg == Approx(59.5).epsilon(1e-14));
    CHECK(q.points[2].depth_m == 400.0);
    CHECK(q.points[2].speed_m_s == 1480.0);
    CHECK(q.points[2].temperature_c == 4.5);
    CHECK(q.points[2].salinity_psu == 35.5);
  }
  SECTION("1010 CTD from a depth/speed-only profile marks temperature and salinity invalid") {
    model::SoundVelocityProfile svp;
    svp.points = {{0.0, 1500.0, 0.0, 0.0}, {100.0, 1490.0, 0.0, 0.0}};
    std::vector<std::uint8_t> b;
    encode_ctd(b, svp, test7k::kT0, kSrc);
    const RecordView v = view_of(b);
    CHECK(v.body[8] == 0);     // no position
    CHECK(v.body[9] == 0x0C);  // depth and sound velocity only
    model::SoundVelocityProfile q;
    REQUIRE(decode_ctd(v, q) == DecodeStatus::ok);
    REQUIRE(q.points.size() == 2);
    CHECK(q.points[1].speed_m_s == 1490.0);
    CHECK(q.points[1].temperature_c == 0.0);
  }
  SECTION("a 1010 claiming more samples than it carries is bad_field") {
    model::SoundVelocityProfile svp;
    svp.points = {{0.0, 1500.0, 0.0, 0.0}};
    std::vector<std::uint8_t> b;
    encode_ctd(b, svp, test7k::kT0, kSrc);
    const std::uint32_t claimed = 1000;
    std::memcpy(b.data() + kDrfSize + 32, &claimed, 4);
    const std::uint32_t sum = byte_sum(std::span<const std::uint8_t>(b).first(b.size() - 4));
    std::memcpy(b.data() + b.size() - 4, &sum, 4);
    model::SoundVelocityProfile q;
    CHECK(decode_ctd(view_of(b), q) == DecodeStatus::bad_field);
  }
}

TEST_CASE("7610 writes the water temperature in kelvin, and 0 (not valid) when unknown", "[protocol]") {
  model::SurfaceSoundSpeed ss;
  ss.t_utc_ns = test7k::kT0;
  ss.speed_m_s = 1502.0;
  ss.temperature_c = 4.0;
  std::vector<std::uint8_t> b;
  encode_surface_sound_speed(b, ss, kSrc);
  CHECK(at<float>(view_of(b).body, 4) == Approx(277.15F));
  ss.temperature_c = std::numeric_limits<double>::quiet_NaN();
  b.clear();
  encode_surface_sound_speed(b, ss, kSrc);
  CHECK(at<float>(view_of(b).body, 4) == 0.0F);
  model::SurfaceSoundSpeed q;
  REQUIRE(decode_surface_sound_speed(view_of(b), q) == DecodeStatus::ok);
  CHECK(q.speed_m_s == 1502.0);
}
