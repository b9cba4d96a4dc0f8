// Encode -> decode round trips of every .all datagram mbemu writes, the framing rules checked
// by an independent computation in the test, and the time conventions against hand-computed
// values.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

#include "protocols/all/datagrams.hpp"
#include "protocols/all/decoder.hpp"
#include "protocols/all/frame.hpp"
#include "protocols/all/install_text.hpp"
#include "protocols/all/record_encoder.hpp"
#include "tests/protocols/all/util.hpp"

using namespace mbemu;
using protocols::DecodeStatus;
using protocols::Decoded;
namespace all = mbemu::protocols::all;

namespace {

std::vector<std::uint8_t> write_file(const std::vector<protocols::Record>& records,
                                     const model::Installation& inst = model::Installation{}) {
  std::vector<std::uint8_t> file;
  auto sink = protocols::all_codec().make_writer(
      [&](std::span<const std::uint8_t> b) { file.insert(file.end(), b.begin(), b.end()); }, inst);
  for (const auto& r : records) sink->write(r);
  sink->finish();
  return file;
}

template <typename T>
std::vector<T> records_of(const std::vector<Decoded>& all) {
  std::vector<T> out;
  for (const Decoded& d : all) {
    if (const auto* r = std::get_if<T>(&d.record)) out.push_back(*r);
  }
  return out;
}

}  // namespace

TEST_CASE("UTC converts to the .all date and milliseconds since midnight", "[protocol]") {
  // 2020-05-12T08:30:01.1234567Z: 8*3600000 + 30*60000 + 1123 ms (rounded) = 30601123.
  const model::UtcNs t = model::from_civil(2020, 5, 12, 8, 30, 1, 123'456'700);
  const all::DateTimeMs dt = all::to_date_time_ms(t);
  CHECK(dt.date == 20200512u);
  CHECK(dt.time_ms == 30601123u);
  model::UtcNs back = 0;
  REQUIRE(all::from_date_time_ms(dt.date, dt.time_ms, back));
  CHECK(back == model::from_civil(2020, 5, 12, 8, 30, 1, 123'000'000));
  // Rounding up across midnight moves the date.
  const all::DateTimeMs late = all::to_date_time_ms(model::from_civil(2020, 12, 31, 23, 59, 59, 999'600'000));
  CHECK(late.date == 20210101u);
  CHECK(late.time_ms == 0u);
  // Impossible dates and times are rejected.
  CHECK_FALSE(all::from_date_time_ms(20140231u, 0, back));
  CHECK_FALSE(all::from_date_time_ms(20141301u, 0, back));
  CHECK_FALSE(all::from_date_time_ms(20140406u, 86'400'000u, back));
  CHECK_FALSE(all::from_date_time_ms(0u, 0, back));
}

TEST_CASE("Datagrams are framed with STX, an even length, ETX and the byte-sum checksum", "[protocol]") {
  const model::Ping ping = test::all::make_ping(101);
  for (const auto framing : {all::Framing::file, all::Framing::udp}) {
    std::vector<std::uint8_t> buf;
    all::DatagramBuilder b(buf, framing);
    all::encode_xyz88(b, ping, static_cast<double>(ping.z_water_level_re_ref_m));
    const std::size_t stx = framing == all::Framing::file ? 4 : 0;
    const std::size_t n = buf.size() - stx;
    if (framing == all::Framing::file) {
      std::uint32_t len = 0;
      std::memcpy(&len, buf.data(), 4);
      CHECK(len == n);
    }
    CHECK(buf[stx] == 0x02);
    CHECK(buf[stx + 1] == 'X');
    CHECK(n % 2 == 0);
    // 'X' = 16 header + 20 + 20 per beam + spare + ETX + checksum (manual table 23).
    CHECK(n == 16 + 20 + 20 * 101 + 4);
    CHECK(buf[buf.size() - 3] == 0x03);
    unsigned sum = 0;
    for (std::size_t i = stx + 1; i < buf.size() - 3; ++i) sum += buf[i];
    std::uint16_t stated = 0;
    std::memcpy(&stated, buf.data() + buf.size() - 2, 2);
    CHECK(stated == (sum & 0xFFFFu));
    CHECK(all::check_datagram(std::span<const std::uint8_t>(buf).subspan(stx)) == DecodeStatus::ok);
  }
}

TEST_CASE("A ping survives XYZ 88 and raw range and angle 78 to each field's resolution", "[protocol]") {
  const model::Ping in = test::all::make_ping(400);
  const auto file = write_file({in});
  const auto decoded = test::all::decode_all(file);
  const auto pings = records_of<model::Ping>(decoded);
  REQUIRE(pings.size() == 1);
  const model::Ping& out = pings.front();
  CHECK(out.ping_counter == (in.ping_counter & 0xFFFFu));
  CHECK(out.t_utc_ns == in.t_utc_ns);  // in is on a whole millisecond
  CHECK(out.model_number == in.model_number);
  CHECK(out.serial_number == in.serial_number);
  CHECK(out.heading_deg == Approx(in.heading_deg).margin(0.005));
  CHECK(out.sound_speed_at_tx_m_s == Approx(in.sound_speed_at_tx_m_s).margin(0.05));
  CHECK(out.tx_transducer_depth_m == in.tx_transducer_depth_m);
  CHECK(out.sample_rate_hz == in.sample_rate_hz);
  // Position and attitude come back from the 'P' and 'A' synthesised at the ping's time.
  CHECK(out.lat_deg == Approx(in.lat_deg).margin(0.5 / 2e7));
  CHECK(out.lon_deg == Approx(in.lon_deg).margin(0.5 / 1e7));
  CHECK(out.roll_deg == Approx(in.roll_deg).margin(0.005));
  CHECK(out.pitch_deg == Approx(in.pitch_deg).margin(0.005));
  CHECK(out.heave_up_m == Approx(in.heave_up_m).margin(0.005));
  CHECK(out.sog_m_s == Approx(in.sog_m_s).margin(0.005));
  REQUIRE(out.tx_sectors.size() == in.tx_sectors.size());
  for (std::size_t i = 0; i < in.tx_sectors.size(); ++i) {
    const auto& a = in.tx_sectors[i];
    const auto& b = out.tx_sectors[i];
    CHECK(b.sector_index == a.sector_index);
    CHECK(b.tilt_deg == Approx(a.tilt_deg).margin(0.005));
    CHECK(b.focus_range_m == Approx(a.focus_range_m).margin(0.05));
    CHECK(b.signal_length_s == a.signal_length_s);
    CHECK(b.transmit_delay_s == a.transmit_delay_s);
    CHECK(b.centre_frequency_hz == a.centre_frequency_hz);
    CHECK(b.bandwidth_hz == a.bandwidth_hz);
    CHECK(b.absorption_db_per_km == Approx(a.absorption_db_per_km).margin(0.005));
    CHECK(b.waveform == a.waveform);
  }
  REQUIRE(out.soundings.size() == in.soundings.size());
  CHECK(out.valid_soundings() == in.valid_soundings());
  std::size_t checked_invalid = 0;
  for (std::size_t i = 0; i < in.soundings.size(); ++i) {
    const model::Sounding& a = in.soundings[i];
    const model::Sounding& b = out.soundings[i];
    INFO("beam " << i);
    CHECK(b.beam_index == a.beam_index);
    CHECK(b.tx_sector == a.tx_sector);
    CHECK(b.twtt_s == a.twtt_s);
    CHECK(b.beam_angle_re_rx_deg == Approx(a.beam_angle_re_rx_deg).margin(0.005));
    CHECK(b.invalid_reason == a.invalid_reason);
    CHECK(b.detection_type == a.detection_type);
    if (a.invalid_reason != model::InvalidReason::none) {
      ++checked_invalid;  // 'X' carries zeros for a beam without detection
      continue;
    }
    CHECK(b.detection_method == a.detection_method);
    CHECK(b.x_m == a.x_m);
    CHECK(b.y_m == a.y_m);
    CHECK(b.z_m == Approx(a.z_m).margin(1e-4));
    CHECK(b.reflectivity_db == Approx(a.reflectivity_db).margin(0.05));
    CHECK(b.quality_factor == Approx(a.quality_factor).margin(0.02));
    CHECK(b.detection_window_s == Approx(a.detection_window_s).margin(0.5 / static_cast<double>(in.sample_rate_hz)));
    CHECK(b.incidence_angle_deg == Approx(a.incidence_angle_deg).margin(0.06));
  }
  CHECK(checked_invalid > 0);
}

TEST_CASE("Navigation, clock, sound speed and installation records survive the file writer", "[protocol]") {
  model::Installation inst;
  inst.model_number = 712;
  inst.serial_number = 431;
  inst.secondary_serial = 432;
  inst.survey_line = 17;
  inst.waterline_z_m = -0.875;
  inst.tx = {1.234, -0.567, 2.891, 0.05, -0.12, 359.5, 0.0};
  inst.rx = {1.111, -0.444, 2.903, -0.07, 0.03, 0.25, 0.0};
  inst.motion_sensor = {0.1, 0.2, -0.3, 0.11, -0.22, 0.33, 0.005};
  inst.position_antenna = {-2.5, 0.75, -12.125, 0.0, 0.0, 0.0, 0.12};
  inst.software_version = "mbemu 0.1, test";
  inst.ship_name = "Test Vessel";

  const model::UtcNs t0 = model::from_civil(2024, 2, 29, 23, 59, 30, 250'000'000);
  model::SoundVelocityProfile svp;
  svp.t_utc_ns = model::from_civil(2024, 2, 29, 6, 0, 17);
  for (int i = 0; i < 50; ++i) {
    svp.points.push_back({2.5 * i + 0.01, 1480.0 + 0.3 * i, 0.0, 0.0});
  }
  model::PositionSample pos;
  pos.t_utc_ns = t0 + 500'000'000;
  pos.lat_deg = -33.85678912;
  pos.lon_deg = 151.21529871;
  pos.fix_quality_m = 0.35F;
  pos.sog_m_s = 4.12F;
  pos.cog_deg = 271.33F;
  pos.raw_sentence = "$GPGGA,235930.75,3351.40735,S,15112.91792,E,4,14,0.6,21.50,M,0.00,M,,*5B";
  protocols::AttitudeBlock att;
  for (int i = 0; i < 200; ++i) {  // 100 s at 2 Hz: split at 65.534 s into two 'A'
    model::AttitudeSample a;
    a.t_utc_ns = t0 + i * 500'000'000LL;
    a.roll_deg = 3.0 * std::sin(i * 0.1);
    a.pitch_deg = -1.5 * std::cos(i * 0.1);
    a.heave_up_m = 0.42 * std::sin(i * 0.05);
    a.heading_deg = std::fmod(350.0 + 0.2 * i, 360.0);
    att.push_back(a);
  }
  model::ClockSample clock;
  clock.t_utc_ns = t0 + 1'000'000'000;
  clock.t_received_utc_ns = t0 + 1'003'000'000;
  clock.pps_in_use = true;
  model::SurfaceSoundSpeed ss;
  ss.t_utc_ns = t0 + 2'000'000'000;
  ss.speed_m_s = 1492.7;

  const auto file = write_file({svp, pos, att, clock, ss}, inst);
  const auto decoded = test::all::decode_all(file);
  for (const Decoded& d : decoded) CHECK(d.info.status == DecodeStatus::ok);
  // I, U, P, A, A, C, G, i
  std::string types;
  for (const Decoded& d : decoded) types += d.info.type;
  CHECK(types == "IUPAACGi");

  const auto insts = records_of<model::Installation>(decoded);
  REQUIRE(insts.size() == 2);
  for (const auto& o : insts) {
    CHECK(o.model_number == 712);
    CHECK(o.serial_number == 431);
    CHECK(o.secondary_serial == 432);
    CHECK(o.survey_line == 17);
    CHECK(o.waterline_z_m == Approx(-0.875));
    for (const auto& [a, b] : {std::pair{inst.tx, o.tx}, std::pair{inst.rx, o.rx}}) {
      CHECK(b.x_m == Approx(a.x_m).margin(5e-4));
      CHECK(b.y_m == Approx(a.y_m).margin(5e-4));
      CHECK(b.z_m == Approx(a.z_m).margin(5e-4));
      CHECK(b.roll_deg == Approx(a.roll_deg).margin(5e-4));
      CHECK(b.pitch_deg == Approx(a.pitch_deg).margin(5e-4));
      CHECK(b.heading_deg == Approx(a.heading_deg).margin(5e-4));
    }
    CHECK(o.motion_sensor.z_m == Approx(-0.3));
    CHECK(o.motion_sensor.roll_deg == Approx(0.11));
    CHECK(o.motion_sensor.heading_deg == Approx(0.33));
    CHECK(o.motion_sensor.latency_s == Approx(0.005));
    CHECK(o.position_antenna.z_m == Approx(-12.125));
    CHECK(o.position_antenna.latency_s == Approx(0.12));
    CHECK(o.software_version == "mbemu 0.1  test");  // the comma cannot be carried
    CHECK(o.ship_name == "Test Vessel");
  }

  const auto svps = records_of<model::SoundVelocityProfile>(decoded);
  REQUIRE(svps.size() == 1);
  CHECK(svps[0].t_utc_ns == svp.t_utc_ns);  // whole seconds
  REQUIRE(svps[0].points.size() == svp.points.size());
  for (std::size_t i = 0; i < svp.points.size(); ++i) {
    CHECK(svps[0].points[i].depth_m == Approx(svp.points[i].depth_m).margin(0.005));
    CHECK(svps[0].points[i].speed_m_s == Approx(svp.points[i].speed_m_s).margin(0.05));
  }

  const auto poss = records_of<model::PositionSample>(decoded);
  REQUIRE(poss.size() == 1);
  CHECK(poss[0].t_utc_ns == pos.t_utc_ns);
  CHECK(poss[0].lat_deg == Approx(pos.lat_deg).margin(0.5 / 2e7));
  CHECK(poss[0].lon_deg == Approx(pos.lon_deg).margin(0.5 / 1e7));
  CHECK(poss[0].fix_quality_m == Approx(pos.fix_quality_m).margin(0.005));
  CHECK(poss[0].sog_m_s == Approx(pos.sog_m_s).margin(0.005));
  CHECK(poss[0].cog_deg == Approx(pos.cog_deg).margin(0.005));
  CHECK(poss[0].raw_sentence == pos.raw_sentence);
  CHECK(poss[0].gga_quality == 4);
  CHECK(poss[0].satellites == 14);

  const auto blocks = records_of<protocols::AttitudeBlock>(decoded);
  REQUIRE(blocks.size() == 2);
  CHECK(blocks[0].size() == 132);  // 0 .. 65.5 s at 2 Hz
  std::vector<model::AttitudeSample> samples = blocks[0];
  samples.insert(samples.end(), blocks[1].begin(), blocks[1].end());
  REQUIRE(samples.size() == att.size());
  for (std::size_t i = 0; i < att.size(); ++i) {
    CHECK(samples[i].t_utc_ns == att[i].t_utc_ns);
    CHECK(samples[i].roll_deg == Approx(att[i].roll_deg).margin(0.005));
    CHECK(samples[i].pitch_deg == Approx(att[i].pitch_deg).margin(0.005));
    CHECK(samples[i].heave_up_m == Approx(att[i].heave_up_m).margin(0.005));
    CHECK(samples[i].heading_deg == Approx(att[i].heading_deg).margin(0.005));
  }

  const auto clocks = records_of<model::ClockSample>(decoded);
  REQUIRE(clocks.size() == 1);
  CHECK(clocks[0].t_utc_ns == clock.t_utc_ns);
  CHECK(clocks[0].t_received_utc_ns == clock.t_received_utc_ns);
  CHECK(clocks[0].pps_in_use);

  const auto sss = records_of<model::SurfaceSoundSpeed>(decoded);
  REQUIRE(sss.size() == 1);
  CHECK(sss[0].t_utc_ns == ss.t_utc_ns);
  CHECK(sss[0].speed_m_s == Approx(1492.7));
}

TEST_CASE("The attitude datagram holds heave positive down and roll positive port up", "[protocol]") {
  // Model: roll +2 deg (starboard down = port up), pitch +1 (bow up), heave +0.5 m (up).
  model::AttitudeSample a;
  a.t_utc_ns = model::from_civil(2021, 1, 1, 0, 0, 0);
  a.roll_deg = 2.0;
  a.pitch_deg = 1.0;
  a.heave_up_m = 0.5;
  a.heading_deg = 90.0;
  std::vector<std::uint8_t> buf;
  all::DatagramBuilder b(buf, all::Framing::udp);
  REQUIRE(all::encode_attitude(b, std::span<const model::AttitudeSample>(&a, 1), {2040, 100}, 0) == 1);
  // Entry at 16 + 2: u16 ms, u16 status, i16 roll, i16 pitch, i16 heave, u16 heading.
  std::int16_t roll = 0, pitch = 0, heave = 0;
  std::uint16_t heading = 0;
  std::memcpy(&roll, buf.data() + 22, 2);
  std::memcpy(&pitch, buf.data() + 24, 2);
  std::memcpy(&heave, buf.data() + 26, 2);
  std::memcpy(&heading, buf.data() + 28, 2);
  CHECK(roll == 200);
  CHECK(pitch == 100);
  CHECK(heave == -50);
  CHECK(heading == 9000);
}

TEST_CASE("The raw range and angle datagram holds beam angles positive to port", "[protocol]") {
  model::Ping p = test::all::make_ping(2);
  p.soundings[0].beam_angle_re_rx_deg = -30.0F;  // port
  p.soundings[1].beam_angle_re_rx_deg = 45.5F;   // starboard
  std::vector<std::uint8_t> buf;
  all::DatagramBuilder b(buf, all::Framing::udp);
  all::encode_raw_range_angle78(b, p);
  // rx entries after 16 + 16 header bytes and 3 x 24 sector bytes.
  std::int16_t a0 = 0, a1 = 0;
  std::memcpy(&a0, buf.data() + 32 + 72, 2);
  std::memcpy(&a1, buf.data() + 32 + 72 + 16, 2);
  CHECK(a0 == 3000);
  CHECK(a1 == -4550);
}

TEST_CASE("Runtime parameters are written on the first ping and when they change", "[protocol]") {
  model::Ping a = test::all::make_ping(16);
  model::Ping b = a;
  b.t_utc_ns += 500'000'000;
  b.ping_counter += 1;
  model::Ping c = b;
  c.t_utc_ns += 500'000'000;
  c.ping_counter += 1;
  c.max_depth_m = 900.0F;
  const auto decoded = test::all::decode_all(write_file({a, b, c}));
  std::vector<std::string> runtime;
  for (const Decoded& d : decoded) {
    CHECK(d.info.status == DecodeStatus::ok);
    if (d.info.type == "R") runtime.push_back(d.info.detail);
  }
  REQUIRE(runtime.size() == 2);
  CHECK(runtime[0].find("depth 3..600 m") != std::string::npos);
  CHECK(runtime[0].find("absorption 62.31 dB/km") != std::string::npos);
  CHECK(runtime[0].find("pulse 125 us") != std::string::npos);
  CHECK(runtime[0].find("coverage 65/64 deg") != std::string::npos);
  CHECK(runtime[1].find("depth 3..900 m") != std::string::npos);
  CHECK(records_of<model::Ping>(decoded).size() == 3);
}

TEST_CASE("A single datagram with a bad checksum, ETX or length is reported, not decoded", "[protocol]") {
  std::vector<std::uint8_t> buf;
  all::DatagramBuilder b(buf, all::Framing::udp);
  model::ClockSample c;
  c.t_utc_ns = model::from_civil(2022, 6, 1, 12, 0, 0);
  all::encode_clock(b, c, {2040, 100}, 7);
  all::DecodeContext ctx;
  Decoded d;
  all::decode_datagram(buf, 0, ctx, d);
  CHECK(d.info.status == DecodeStatus::ok);
  CHECK(d.info.type == "C");

  auto bad = buf;
  bad[20] ^= 0x01;  // a body byte: the sum changes
  all::decode_datagram(bad, 0, ctx, d);
  CHECK(d.info.status == DecodeStatus::bad_checksum);
  CHECK(std::holds_alternative<std::monostate>(d.record));

  bad = buf;
  bad[bad.size() - 3] = 0x00;  // ETX gone, checksum still right
  all::decode_datagram(bad, 0, ctx, d);
  CHECK(d.info.status == DecodeStatus::bad_sync);

  all::decode_datagram(std::span<const std::uint8_t>(buf).first(10), 0, ctx, d);
  CHECK(d.info.status == DecodeStatus::truncated);
}

TEST_CASE("Garbage between datagrams is reported once and decoding resumes after it", "[protocol]") {
  const model::Ping ping = test::all::make_ping(32);
  auto file = write_file({ping});
  const auto clean = test::all::decode_all(file);
  // Insert 37 bytes of garbage (with a stray STX) after the first datagram.
  const std::size_t at = clean[1].info.offset;
  std::vector<std::uint8_t> garbage(37, 0xA5);
  garbage[3] = 0x02;
  file.insert(file.begin() + static_cast<std::ptrdiff_t>(at), garbage.begin(), garbage.end());
  const auto dirty = test::all::decode_all(file);
  REQUIRE(dirty.size() == clean.size() + 1);
  CHECK(dirty[1].info.offset == at);
  CHECK(dirty[1].info.size == 37);
  CHECK(dirty[1].info.status == DecodeStatus::bad_sync);
  for (std::size_t i = 2; i < dirty.size(); ++i) {
    CHECK(dirty[i].info.status == DecodeStatus::ok);
    CHECK(dirty[i].info.type == clean[i - 1].info.type);
  }
  CHECK(records_of<model::Ping>(dirty).size() == 1);

  // A file cut in its last datagram reports it truncated.
  file.resize(file.size() - 5);
  const auto cut = test::all::decode_all(file);
  CHECK(cut.back().info.status == DecodeStatus::truncated);
  CHECK(cut.back().info.type == "i");
}

TEST_CASE("A recording of every datagram type is written for the independent readers", "[protocol]") {
  // build-dir/interop/mbemu_em2040.all: read by hand with pyall and MB-System (docs/interop-all.md).
  model::Installation inst;
  inst.model_number = 2040;
  inst.serial_number = 217;
  inst.waterline_z_m = -1.25;
  inst.tx = {0.5, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0};
  inst.rx = {0.4, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0};
  inst.ship_name = "MBEMU";
  const model::UtcNs t0 = model::from_civil(2020, 5, 12, 8, 30, 0);
  std::vector<protocols::Record> records;
  model::SoundVelocityProfile svp;
  svp.t_utc_ns = t0 - 3600 * model::kNsPerSecond;
  for (int i = 0; i <= 20; ++i) svp.points.push_back({10.0 * i, 1487.0 + 0.2 * i, 0.0, 0.0});
  records.emplace_back(svp);
  for (int k = 0; k < 10; ++k) {
    const model::UtcNs t = t0 + k * 500'000'000LL;
    if (k % 2 == 0) {
      model::ClockSample c;
      c.t_utc_ns = t;
      c.t_received_utc_ns = t + 2'000'000;
      c.pps_in_use = true;
      records.emplace_back(c);
    }
    model::PositionSample pos;
    pos.t_utc_ns = t;
    pos.lat_deg = 59.4287512 + 1e-5 * k;
    pos.lon_deg = 10.4889013 + 2e-5 * k;
    pos.sog_m_s = 2.5F;
    pos.cog_deg = 45.0F;
    records.emplace_back(pos);
    protocols::AttitudeBlock att;
    for (int j = 0; j < 50; ++j) {
      model::AttitudeSample a;
      a.t_utc_ns = t + j * 10'000'000LL;
      a.roll_deg = 2.0 * std::sin(0.01 * (k * 50 + j));
      a.pitch_deg = 0.5;
      a.heave_up_m = 0.1;
      a.heading_deg = 45.0;
      att.push_back(a);
    }
    records.emplace_back(att);
    model::Ping p = test::all::make_ping(256, t);
    p.ping_counter = static_cast<std::uint32_t>(100 + k);
    p.lat_deg = pos.lat_deg;
    p.lon_deg = pos.lon_deg;
    p.heading_deg = 45.0F;
    records.emplace_back(p);
  }
  const auto file = write_file(records, inst);
  const auto decoded = test::all::decode_all(file);
  std::size_t pings = 0;
  for (const Decoded& d : decoded) {
    CHECK(d.info.status == DecodeStatus::ok);
    pings += std::holds_alternative<model::Ping>(d.record) ? 1 : 0;
  }
  CHECK(pings == 10);
  const std::filesystem::path dir = std::filesystem::path(MBEMU_BUILD_DIR) / "interop";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "mbemu_em2040.all", std::ios::binary)
      .write(reinterpret_cast<const char*>(file.data()), static_cast<std::streamsize>(file.size()));
}

TEST_CASE("Raw range and angle before XYZ merges into one ping as well", "[protocol]") {
  const model::Ping in = test::all::make_ping(64);
  std::vector<std::uint8_t> file;
  {
    all::DatagramBuilder b(file, all::Framing::file);
    model::Installation inst;
    inst.waterline_z_m = static_cast<double>(in.z_water_level_re_ref_m);
    all::encode_installation(b, inst, in.t_utc_ns, false);
  }
  {
    all::DatagramBuilder b(file, all::Framing::file);
    all::encode_raw_range_angle78(b, in);
  }
  {
    all::DatagramBuilder b(file, all::Framing::file);
    all::encode_xyz88(b, in, static_cast<double>(in.z_water_level_re_ref_m));
  }
  const auto decoded = test::all::decode_all(file);
  REQUIRE(decoded.size() == 3);
  CHECK(decoded[1].info.type == "N");
  CHECK(std::holds_alternative<std::monostate>(decoded[1].record));
  CHECK(decoded[2].info.type == "X");
  const auto& out = std::get<model::Ping>(decoded[2].record);
  REQUIRE(out.soundings.size() == 64);
  CHECK(out.tx_sectors.size() == 3);
  CHECK(out.soundings[10].twtt_s == in.soundings[10].twtt_s);
  CHECK(out.soundings[10].z_m == Approx(in.soundings[10].z_m).margin(1e-4));
  // No 'P' or 'A' in this recording: the ping says so.
  CHECK(out.position_status == 1);
  CHECK(out.attitude_status == 1);
}

TEST_CASE("Records before the first ping wait so that the I carries the ping's waterline", "[protocol]") {
  // A sound speed profile first (as `mbemu convert` synthesises one), then a ping stating a
  // waterline 1.2 m above the reference point, as the real EM 2040 sample.
  model::SoundVelocityProfile svp;
  model::Ping in = test::all::make_ping(32);
  svp.t_utc_ns = in.t_utc_ns;
  svp.points.push_back({0.0, 1487.0, 0.0, 0.0});
  svp.points.push_back({100.0, 1490.0, 0.0, 0.0});
  in.z_water_level_re_ref_m = -1.2F;
  const auto decoded = test::all::decode_all(write_file({svp, in}));
  REQUIRE(decoded.size() >= 3);
  CHECK(decoded[0].info.type == "I");
  CHECK(decoded[1].info.type == "U");
  const auto insts = records_of<model::Installation>(decoded);
  REQUIRE(!insts.empty());
  CHECK(insts.front().waterline_z_m == Approx(-1.2).margin(1e-9));
  const auto pings = records_of<model::Ping>(decoded);
  REQUIRE(pings.size() == 1);
  CHECK(pings.front().soundings[10].z_m == Approx(in.soundings[10].z_m).margin(1e-4));
  CHECK(records_of<model::SoundVelocityProfile>(decoded).size() == 1);
}

TEST_CASE("Depth below the water line holds where the ping's waterline differs from the I WLZ", "[protocol]") {
  // UDP cannot hold records back: a 'G' first sends the 'I' with the installation's WLZ (0 m),
  // the ping then states a waterline 1.2 m above the reference point.
  model::Ping in = test::all::make_ping(32);
  in.z_water_level_re_ref_m = -1.2F;
  model::SurfaceSoundSpeed ss;
  ss.t_utc_ns = in.t_utc_ns;
  ss.speed_m_s = 1487.0;
  all::RecordEncoder enc(all::Framing::udp, model::Installation{});
  std::vector<std::vector<std::uint8_t>> dgs;
  const all::RecordEncoder::Emit emit = [&](std::span<const std::uint8_t> b) { dgs.emplace_back(b.begin(), b.end()); };
  enc.encode(ss, emit);
  enc.encode(in, emit);
  REQUIRE(dgs.size() >= 3);
  CHECK(dgs[0][1] == 'I');
  // 'X' read by hand: z of beam 10 (re the transducer) + the header's transducer depth is the
  // depth below the water line = z re the reference point - the ping's waterline z.
  bool found = false;
  all::DecodeContext ctx;
  for (const auto& dg : dgs) {
    protocols::Decoded d;
    all::decode_datagram(dg, 0, ctx, d);
    if (dg[1] != 'X') continue;
    found = true;
    float tx_depth = 0, z10 = 0;
    std::memcpy(&tx_depth, dg.data() + 16 + 4, 4);
    std::memcpy(&z10, dg.data() + 16 + 20 + 10 * 20, 4);
    CHECK(static_cast<double>(z10) + static_cast<double>(tx_depth) ==
          Approx(static_cast<double>(in.soundings[10].z_m) + 1.2).margin(1e-4));
    // The decoder keeps the depth below the water line (z - waterline z) of the ping.
    const auto& out = std::get<model::Ping>(d.record);
    CHECK(out.z_water_level_re_ref_m == Approx(0.0).margin(1e-6));  // the 'I' WLZ
    CHECK(static_cast<double>(out.soundings[10].z_m - out.z_water_level_re_ref_m) ==
          Approx(static_cast<double>(in.soundings[10].z_m - in.z_water_level_re_ref_m)).margin(1e-4));
  }
  CHECK(found);
}
