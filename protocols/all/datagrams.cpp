#include "protocols/all/datagrams.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "protocols/all/install_text.hpp"

namespace mbemu::protocols::all {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// v rounded and clamped to the range of T; NaN gives `fallback`.
template <typename T>
T to_int(double v, T fallback = T{0}) noexcept {
  if (!std::isfinite(v)) {
    if (std::isnan(v)) return fallback;
    return v > 0 ? std::numeric_limits<T>::max() : std::numeric_limits<T>::min();
  }
  const double r = std::round(v);
  constexpr double lo = static_cast<double>(std::numeric_limits<T>::min());
  constexpr double hi = static_cast<double>(std::numeric_limits<T>::max());
  if (r <= lo) return std::numeric_limits<T>::min();
  if (r >= hi) return std::numeric_limits<T>::max();
  return static_cast<T>(r);
}

/// Angle in 0.01 deg wrapped into 0 .. 35999.
std::uint16_t heading_centideg(double heading_deg) noexcept {
  if (!std::isfinite(heading_deg)) return 0;
  double h = std::fmod(heading_deg, 360.0);
  if (h < 0) h += 360.0;
  auto c = to_int<std::uint32_t>(h * 100.0);
  if (c >= 36000u) c -= 36000u;
  return static_cast<std::uint16_t>(c);
}

std::uint16_t ping_counter16(const model::Ping& p) noexcept {
  return static_cast<std::uint16_t>(p.ping_counter & 0xFFFFu);
}

// Detection info byte (XYZ 88 note 4, raw range and angle 78 note 3): bit 7 clear = valid with
// bits 0-3 the detection method (0 amplitude, 1 phase); bit 7 set = invalid with bits 0-3 how it
// was made (3 rejected candidate, 4 no detection data).
constexpr std::uint8_t kDetInvalid = 0x80;
constexpr std::uint8_t kDetRejected = 0x83;
constexpr std::uint8_t kDetNone = 0x84;

std::uint8_t detection_info(const model::Sounding& s) noexcept {
  if (s.invalid_reason != model::InvalidReason::none) return kDetNone;
  if (s.detection_type == model::DetectionType::rejected) return kDetRejected;
  return s.detection_method == model::DetectionMethod::phase ? 0x01 : 0x00;
}

void apply_detection_info(std::uint8_t info, std::int8_t rt_cleaning, model::Sounding& s) noexcept {
  s.invalid_reason = model::InvalidReason::none;
  if ((info & kDetInvalid) == 0) {
    s.detection_type = model::DetectionType::normal;
    s.detection_method =
        (info & 0x0F) == 1 ? model::DetectionMethod::phase : model::DetectionMethod::amplitude;
  } else if ((info & 0x0F) >= 4) {
    s.detection_type = model::DetectionType::normal;
    s.detection_method = model::DetectionMethod::none;
    s.invalid_reason = model::InvalidReason::no_bottom;
  } else {
    s.detection_type = model::DetectionType::rejected;
    s.detection_method = model::DetectionMethod::none;
  }
  if (rt_cleaning < 0 && s.invalid_reason == model::InvalidReason::none) {
    s.detection_type = model::DetectionType::rejected;
  }
}

/// Transducer z re the reference point (m, down) of a ping: waterline + transducer depth.
double tx_z_re_ref_m(const model::Ping& p) noexcept {
  return static_cast<double>(p.z_water_level_re_ref_m) +
         static_cast<double>(p.tx_transducer_depth_m);
}

bool header_ok(const DatagramView& d, std::uint8_t type) noexcept {
  return d.header.type == type && d.bytes.size() >= kMinDatagramBytes;
}

/// A reader over the body: from the end of the header to before ETX and checksum.
ByteReader body_reader(const DatagramView& d) noexcept {
  return ByteReader(d.bytes.first(d.bytes.size() - 3), kHeaderBytes);
}

void fill_ping_header(const Header& h, model::Ping& p) {
  p.clear();
  p.ping_counter = h.counter;
  p.t_utc_ns = h.t_utc_ns;
  p.model_number = h.model;
  p.serial_number = h.serial;
}

}  // namespace

// ================================================================== encoders

void encode_installation(DatagramBuilder& b, const model::Installation& inst,
                         model::UtcNs t_utc_ns, bool stop) {
  b.begin(stop ? 'i' : 'I', inst.model_number, t_utc_ns, inst.survey_line,
          static_cast<std::uint16_t>(inst.serial_number));
  ByteWriter& w = b.writer();
  w.put<std::uint16_t>(static_cast<std::uint16_t>(inst.secondary_serial));
  append_installation_text(inst, w.buffer());
  b.end();
}

void encode_runtime(DatagramBuilder& b, const model::Ping& p, std::uint16_t counter) {
  b.begin('R', p.model_number, p.t_utc_ns, counter, static_cast<std::uint16_t>(p.serial_number));
  ByteWriter& w = b.writer();
  const model::TxSector* s0 = p.tx_sectors.empty() ? nullptr : &p.tx_sectors.front();
  w.put<std::uint8_t>(0);  // operator station status
  w.put<std::uint8_t>(static_cast<std::uint8_t>(  // PU status: attitude / heading invalid bits
      (p.attitude_status != 0 ? 0x04 : 0) | (p.position_status != 0 ? 0x08 : 0)));
  w.put<std::uint8_t>(0);  // BSP status
  w.put<std::uint8_t>(0);  // sonar head / transceiver status
  w.put<std::uint8_t>(p.depth_mode);
  w.put<std::uint8_t>(0);  // filter identifier
  w.put<std::uint16_t>(to_int<std::uint16_t>(static_cast<double>(p.min_depth_m)));
  w.put<std::uint16_t>(to_int<std::uint16_t>(static_cast<double>(p.max_depth_m)));
  w.put<std::uint16_t>(to_int<std::uint16_t>(static_cast<double>(p.absorption_db_per_km) * 100.0));
  w.put<std::uint16_t>(
      s0 ? to_int<std::uint16_t>(static_cast<double>(s0->signal_length_s) * 1e6) : 0);
  w.put<std::uint16_t>(to_int<std::uint16_t>(static_cast<double>(p.tx_beamwidth_deg) * 10.0));
  w.put<std::int8_t>(0);  // transmit power re maximum (dB)
  w.put<std::uint8_t>(to_int<std::uint8_t>(static_cast<double>(p.rx_beamwidth_deg) * 10.0));
  w.put<std::uint8_t>(s0 ? to_int<std::uint8_t>(static_cast<double>(s0->bandwidth_hz) / 50.0) : 0);
  w.put<std::uint8_t>(0);  // mode 2
  w.put<std::uint8_t>(6);  // TVG law crossover angle (deg)
  w.put<std::uint8_t>(0);  // source of sound speed at transducer: from the probe
  w.put<std::uint16_t>(30000);  // maximum port swath width (m): not limited
  w.put<std::uint8_t>(0);       // beam spacing
  w.put<std::uint8_t>(to_int<std::uint8_t>(static_cast<double>(p.max_coverage_port_deg)));
  w.put<std::uint8_t>(0);  // yaw and pitch stabilisation mode
  w.put<std::uint8_t>(to_int<std::uint8_t>(static_cast<double>(p.max_coverage_stbd_deg)));
  w.put<std::uint16_t>(30000);  // maximum starboard swath width (m)
  w.put<std::int16_t>(0);       // transmit along tilt (0.1 deg)
  w.put<std::uint8_t>(0);       // filter identifier 2
  b.end();
}

void encode_svp(DatagramBuilder& b, const model::SoundVelocityProfile& svp, SystemIds ids,
                model::UtcNs t_header_utc_ns, std::uint16_t counter) {
  b.begin('U', ids.model, t_header_utc_ns, counter, ids.serial);
  ByteWriter& w = b.writer();
  const DateTimeMs made = to_date_time_ms(svp.t_utc_ns);
  w.put<std::uint32_t>(made.date);
  w.put<std::uint32_t>(made.time_ms / 1000u);  // seconds since midnight (rev S)
  const std::size_t n = std::min<std::size_t>(svp.points.size(), 65535);
  w.put<std::uint16_t>(static_cast<std::uint16_t>(n));
  w.put<std::uint16_t>(1);  // depth resolution (cm)
  for (std::size_t i = 0; i < n; ++i) {
    w.put<std::uint32_t>(to_int<std::uint32_t>(svp.points[i].depth_m * 100.0));
    w.put<std::uint32_t>(to_int<std::uint32_t>(svp.points[i].speed_m_s * 10.0));
  }
  b.end();
}

std::size_t format_gga(const model::PositionSample& pos, char* out, std::size_t capacity) noexcept {
  const model::CivilTime c = model::to_civil(pos.t_utc_ns);
  const double alat = std::fabs(pos.lat_deg);
  const double alon = std::fabs(pos.lon_deg);
  const int lat_d = static_cast<int>(alat);
  const int lon_d = static_cast<int>(alon);
  const double lat_min = (alat - lat_d) * 60.0;
  const double lon_min = (alon - lon_d) * 60.0;
  char body[160];
  std::snprintf(body, sizeof body, "GPGGA,%02d%02d%02d.%02d,%02d%08.5f,%c,%03d%08.5f,%c,%u,%02u,%.1f,"
                "%.2f,M,0.00,M,,",
                c.hour, c.minute, c.second, static_cast<int>(c.nanosecond / 10'000'000), lat_d,
                lat_min, pos.lat_deg < 0 ? 'S' : 'N', lon_d, lon_min, pos.lon_deg < 0 ? 'W' : 'E',
                static_cast<unsigned>(pos.gga_quality), static_cast<unsigned>(pos.satellites),
                static_cast<double>(pos.fix_quality_m), pos.ellipsoid_height_m);
  std::uint8_t x = 0;
  for (const char* q = body; *q != '\0'; ++q) x ^= static_cast<std::uint8_t>(*q);
  const int n = std::snprintf(out, capacity, "$%s*%02X", body, static_cast<unsigned>(x));
  if (n < 0) return 0;
  return std::min(static_cast<std::size_t>(n), capacity > 0 ? capacity - 1 : 0);
}

std::string make_gga(const model::PositionSample& pos) {
  char buf[kGgaCapacity];
  const std::size_t n = format_gga(pos, buf, sizeof buf);
  return std::string(buf, n);
}

void encode_position(DatagramBuilder& b, const model::PositionSample& pos, double heading_deg,
                     SystemIds ids, std::uint16_t counter) {
  b.begin('P', ids.model, pos.t_utc_ns, counter, ids.serial);
  ByteWriter& w = b.writer();
  w.put<std::int32_t>(to_int<std::int32_t>(pos.lat_deg * 2e7));
  w.put<std::int32_t>(to_int<std::int32_t>(pos.lon_deg * 1e7));
  w.put<std::uint16_t>(to_int<std::uint16_t>(static_cast<double>(pos.fix_quality_m) * 100.0));
  w.put<std::uint16_t>(pos.sog_m_s < 0 ? std::uint16_t{0xFFFF}
                                       : to_int<std::uint16_t>(static_cast<double>(pos.sog_m_s) * 100.0));
  w.put<std::uint16_t>(std::isfinite(pos.cog_deg) ? heading_centideg(static_cast<double>(pos.cog_deg))
                                                 : std::uint16_t{0xFFFF});
  w.put<std::uint16_t>(std::isfinite(heading_deg) ? heading_centideg(heading_deg)
                                                  : std::uint16_t{0xFFFF});
  w.put<std::uint8_t>(0xC1);  // position system 1, active, input datagram time used
  // The input datagram as received, without its leading '$', with its CRLF (as the EM 120 logs).
  std::string_view raw = pos.raw_sentence;
  char synthesized[kGgaCapacity];
  if (raw.empty()) raw = std::string_view(synthesized, format_gga(pos, synthesized, sizeof synthesized));
  if (!raw.empty() && raw.front() == '$') raw.remove_prefix(1);
  while (!raw.empty() && (raw.back() == '\r' || raw.back() == '\n')) raw.remove_suffix(1);
  if (raw.size() > 251) raw = raw.substr(0, 251);
  // The count includes the CRLF and a terminating NUL, as the EM 120 sample has it.
  w.put<std::uint8_t>(static_cast<std::uint8_t>(raw.size() + 3));
  w.text(raw);
  w.text("\r\n");
  w.put<std::uint8_t>(0);
  b.end();
}

std::size_t encode_attitude(DatagramBuilder& b, std::span<const model::AttitudeSample> samples,
                            SystemIds ids, std::uint16_t counter) {
  if (samples.empty()) return 0;
  const model::UtcNs t0 = samples.front().t_utc_ns;
  std::size_t n = 0;
  while (n < samples.size() && n < 65535) {
    const double dt_ms = model::seconds_between(t0, samples[n].t_utc_ns) * 1e3;
    if (dt_ms < 0 || dt_ms > 65534.0) break;
    ++n;
  }
  if (n == 0) n = 1;
  // The header time is the first sample rounded to the ms; offsets are re that rounded time.
  b.begin('A', ids.model, t0, counter, ids.serial);
  model::UtcNs t_rec = 0;
  const DateTimeMs dt = to_date_time_ms(t0);
  if (!from_date_time_ms(dt.date, dt.time_ms, t_rec)) t_rec = t0;
  ByteWriter& w = b.writer();
  w.put<std::uint16_t>(static_cast<std::uint16_t>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const model::AttitudeSample& a = samples[i];
    w.put<std::uint16_t>(to_int<std::uint16_t>(model::seconds_between(t_rec, a.t_utc_ns) * 1e3));
    w.put<std::uint16_t>(a.status == 0 ? std::uint16_t{0x9090} : std::uint16_t{0x90A0});
    w.put<std::int16_t>(to_int<std::int16_t>(a.roll_deg * 100.0));
    w.put<std::int16_t>(to_int<std::int16_t>(a.pitch_deg * 100.0));
    w.put<std::int16_t>(to_int<std::int16_t>(-a.heave_up_m * 100.0));  // .all heave is down
    w.put<std::uint16_t>(heading_centideg(a.heading_deg));
  }
  // Sensor system descriptor: motion sensor 1; bit 0 set = its heading is in use, bits 1-3
  // clear = its roll, pitch and heave are in use (as the EM 120 sample logs it).
  w.put<std::uint8_t>(0x01);
  b.end();
  return n;
}

void encode_clock(DatagramBuilder& b, const model::ClockSample& clock, SystemIds ids,
                  std::uint16_t counter) {
  const model::UtcNs t_pu = clock.t_received_utc_ns != 0 ? clock.t_received_utc_ns : clock.t_utc_ns;
  b.begin('C', ids.model, t_pu, counter, ids.serial);
  ByteWriter& w = b.writer();
  const DateTimeMs ext = to_date_time_ms(clock.t_utc_ns);
  w.put<std::uint32_t>(ext.date);
  w.put<std::uint32_t>(ext.time_ms);
  w.put<std::uint8_t>(clock.pps_in_use ? 1 : 0);
  b.end();
}

void encode_surface_sound_speed(DatagramBuilder& b, const model::SurfaceSoundSpeed& ss,
                                SystemIds ids, std::uint16_t counter) {
  b.begin('G', ids.model, ss.t_utc_ns, counter, ids.serial);
  ByteWriter& w = b.writer();
  w.put<std::uint16_t>(1);
  w.put<std::uint16_t>(0);  // seconds since record start
  w.put<std::uint16_t>(to_int<std::uint16_t>(ss.speed_m_s * 10.0));
  b.end();
}

void encode_xyz88(DatagramBuilder& b, const model::Ping& p, double waterline_z_m) {
  b.begin('X', p.model_number, p.t_utc_ns, ping_counter16(p),
          static_cast<std::uint16_t>(p.serial_number));
  ByteWriter& w = b.writer();
  const std::size_t n = std::min<std::size_t>(p.soundings.size(), 65535);
  std::size_t valid = 0;
  for (std::size_t i = 0; i < n; ++i) valid += p.soundings[i].valid() ? 1 : 0;
  w.put<std::uint16_t>(heading_centideg(static_cast<double>(p.heading_deg)));
  w.put<std::uint16_t>(to_int<std::uint16_t>(static_cast<double>(p.sound_speed_at_tx_m_s) * 10.0));
  w.put<float>(p.tx_transducer_depth_m);
  w.put<std::uint16_t>(static_cast<std::uint16_t>(n));
  w.put<std::uint16_t>(static_cast<std::uint16_t>(valid));
  w.put<float>(p.sample_rate_hz);
  w.put<std::uint8_t>(0);  // scanning info (EM 2040 only)
  w.zeros(3);
  const double z_tx = waterline_z_m + static_cast<double>(p.tx_transducer_depth_m);
  for (std::size_t i = 0; i < n; ++i) {
    const model::Sounding& s = p.soundings[i];
    const std::uint8_t info = detection_info(s);
    if (info == kDetNone) {  // "no detection data": all parameters zero (note 4)
      w.zeros(12);
      w.put<std::uint16_t>(0);
      w.put<std::uint8_t>(0);
      w.put<std::int8_t>(0);
      w.put<std::uint8_t>(info);
      w.put<std::int8_t>(0);
      w.put<std::int16_t>(0);
      continue;
    }
    const double z = static_cast<double>(s.z_m) - z_tx;
    w.put<float>(static_cast<float>(z));
    w.put<float>(s.y_m);
    w.put<float>(s.x_m);
    w.put<std::uint16_t>(to_int<std::uint16_t>(static_cast<double>(s.detection_window_s) *
                                               static_cast<double>(p.sample_rate_hz)));
    w.put<std::uint8_t>(
        std::min<std::uint8_t>(to_int<std::uint8_t>(static_cast<double>(s.quality_factor) * 2.5), 254));
    // Incidence angle adjustment: BAC (re horizontal, flat seabed) minus the straight-line angle.
    const double straight_deg = std::atan2(z, std::fabs(static_cast<double>(s.y_m))) * kRadToDeg;
    const double bac_deg = 90.0 - static_cast<double>(s.incidence_angle_deg);
    w.put<std::int8_t>(std::max<std::int8_t>(to_int<std::int8_t>((bac_deg - straight_deg) * 10.0), -128));
    w.put<std::uint8_t>(info);
    w.put<std::int8_t>(0);  // real-time cleaning
    w.put<std::int16_t>(to_int<std::int16_t>(static_cast<double>(s.reflectivity_db) * 10.0));
  }
  b.end();
}

void encode_raw_range_angle78(DatagramBuilder& b, const model::Ping& p) {
  b.begin('N', p.model_number, p.t_utc_ns, ping_counter16(p),
          static_cast<std::uint16_t>(p.serial_number));
  ByteWriter& w = b.writer();
  const std::size_t ntx = std::min<std::size_t>(p.tx_sectors.size(), 255);
  const std::size_t nrx = std::min<std::size_t>(p.soundings.size(), 65535);
  std::size_t valid = 0;
  for (std::size_t i = 0; i < nrx; ++i) valid += p.soundings[i].valid() ? 1 : 0;
  w.put<std::uint16_t>(to_int<std::uint16_t>(static_cast<double>(p.sound_speed_at_tx_m_s) * 10.0));
  w.put<std::uint16_t>(static_cast<std::uint16_t>(ntx));
  w.put<std::uint16_t>(static_cast<std::uint16_t>(nrx));
  w.put<std::uint16_t>(static_cast<std::uint16_t>(valid));
  w.put<float>(p.sample_rate_hz);
  w.put<std::uint32_t>(1);  // Dscale: no Doppler corrections are applied (D corr = 0)
  for (std::size_t i = 0; i < ntx; ++i) {
    const model::TxSector& t = p.tx_sectors[i];
    w.put<std::int16_t>(to_int<std::int16_t>(static_cast<double>(t.tilt_deg) * 100.0));
    w.put<std::uint16_t>(to_int<std::uint16_t>(static_cast<double>(t.focus_range_m) * 10.0));
    w.put<float>(t.signal_length_s);
    w.put<float>(t.transmit_delay_s);
    w.put<float>(t.centre_frequency_hz);
    w.put<std::uint16_t>(to_int<std::uint16_t>(static_cast<double>(t.absorption_db_per_km) * 100.0));
    w.put<std::uint8_t>(t.waveform);
    w.put<std::uint8_t>(t.sector_index);
    w.put<float>(t.bandwidth_hz);
  }
  for (std::size_t i = 0; i < nrx; ++i) {
    const model::Sounding& s = p.soundings[i];
    w.put<std::int16_t>(to_int<std::int16_t>(-static_cast<double>(s.beam_angle_re_rx_deg) * 100.0));
    w.put<std::uint8_t>(s.tx_sector);
    w.put<std::uint8_t>(detection_info(s));
    w.put<std::uint16_t>(to_int<std::uint16_t>(static_cast<double>(s.detection_window_s) *
                                               static_cast<double>(p.sample_rate_hz)));
    w.put<std::uint8_t>(
        std::min<std::uint8_t>(to_int<std::uint8_t>(static_cast<double>(s.quality_factor) * 25.0), 254));
    w.put<std::int8_t>(0);  // D corr
    w.put<float>(s.twtt_s);
    w.put<std::int16_t>(to_int<std::int16_t>(static_cast<double>(s.reflectivity_db) * 10.0));
    w.put<std::int8_t>(0);  // real-time cleaning
    w.put<std::uint8_t>(0);
  }
  b.end();
}

void encode_seabed_image89(DatagramBuilder& b, const model::Ping& p, std::size_t max_bytes) {
  b.begin('Y', p.model_number, p.t_utc_ns, ping_counter16(p),
          static_cast<std::uint16_t>(p.serial_number));
  ByteWriter& w = b.writer();
  const std::size_t n = std::min<std::size_t>(p.soundings.size(), 65535);
  const double fs_hz = static_cast<double>(p.si_sample_rate_hz);
  double min_twtt_s = kNaN;
  for (std::size_t i = 0; i < n; ++i) {
    const model::Sounding& s = p.soundings[i];
    if (s.valid() && s.twtt_s > 0.0F && !(static_cast<double>(s.twtt_s) >= min_twtt_s)) {
      min_twtt_s = static_cast<double>(s.twtt_s);
    }
  }
  w.put<float>(p.si_sample_rate_hz);
  w.put<std::uint16_t>(to_int<std::uint16_t>(min_twtt_s * fs_hz));  // range to normal incidence
  w.put<std::int16_t>(to_int<std::int16_t>(static_cast<double>(p.bs_normal_db) * 10.0));
  w.put<std::int16_t>(to_int<std::int16_t>(static_cast<double>(p.bs_oblique_db) * 10.0));
  w.put<std::uint16_t>(to_int<std::uint16_t>(static_cast<double>(p.tx_beamwidth_deg) * 10.0));
  w.put<std::uint16_t>(60);  // TVG law crossover angle (0.1 deg), as 'R' states it
  w.put<std::uint16_t>(static_cast<std::uint16_t>(n));
  // The samples of all beams must fit one datagram: later beams lose theirs past the bound
  // (header 16, fixed fields 16, entries 6 n, spare, ETX and checksum 4).
  const std::size_t fixed = 16 + 16 + 6 * n + 4;
  const std::size_t kMaxSamples = max_bytes > fixed ? (max_bytes - fixed) / 2 : 0;
  std::size_t total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const model::Sounding& s = p.soundings[i];
    const std::size_t ns = std::min<std::size_t>(s.si_num_samples, kMaxSamples - total);
    total += ns;
    w.put<std::int8_t>(static_cast<std::int8_t>(s.y_m < 0.0F ? -1 : 1));
    w.put<std::uint8_t>(detection_info(s));
    w.put<std::uint16_t>(static_cast<std::uint16_t>(ns));
    w.put<std::uint16_t>(s.si_centre_sample);
  }
  std::size_t left = total;
  for (std::size_t i = 0; i < n && left > 0; ++i) {
    const model::Sounding& s = p.soundings[i];
    const std::size_t ns = std::min<std::size_t>(s.si_num_samples, left);
    left -= ns;
    for (std::size_t k = 0; k < ns; ++k) {
      const std::size_t at = static_cast<std::size_t>(s.si_first_sample) + k;
      w.put<std::int16_t>(at < p.si_samples_cdb.size() ? p.si_samples_cdb[at] : std::int16_t{0});
    }
  }
  b.end();
}

// ================================================================== decoders

DecodeStatus decode_installation(const DatagramView& d, model::Installation& out,
                                 std::string& detail) {
  if (!header_ok(d, 'I') && !header_ok(d, 'i') && !header_ok(d, 'r')) return DecodeStatus::bad_field;
  ByteReader r = body_reader(d);
  const std::uint16_t secondary = r.get<std::uint16_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  const auto text_bytes = r.bytes(r.remaining());
  std::string_view text(reinterpret_cast<const char*>(text_bytes.data()), text_bytes.size());
  out = model::Installation{};
  out.model_number = d.header.model;
  out.model_name = "EM" + std::to_string(d.header.model);
  out.survey_line = d.header.counter;
  out.serial_number = d.header.serial;
  out.secondary_serial = secondary;
  const std::size_t fields = parse_installation_text(text, out);
  detail = "line " + std::to_string(out.survey_line) + ", " + std::to_string(fields) +
           " fields, WLZ=" + std::to_string(out.waterline_z_m);
  return DecodeStatus::ok;
}

DecodeStatus decode_runtime(const DatagramView& d, std::string& detail) {
  if (!header_ok(d, 'R')) return DecodeStatus::bad_field;
  ByteReader r = body_reader(d);
  r.skip(4);  // statuses
  const unsigned mode = r.get<std::uint8_t>();
  r.skip(1);
  const unsigned min_depth = r.get<std::uint16_t>();
  const unsigned max_depth = r.get<std::uint16_t>();
  const double absorption = r.get<std::uint16_t>() * 0.01;
  const unsigned pulse_us = r.get<std::uint16_t>();
  const double tx_bw = r.get<std::uint16_t>() * 0.1;
  const int power = r.get<std::int8_t>();
  const double rx_bw = r.get<std::uint8_t>() * 0.1;
  r.skip(7);  // rx bandwidth, mode 2, TVG crossover, sound speed source, port swath, spacing
  const unsigned port_cov = r.get<std::uint8_t>();
  r.skip(1);
  const unsigned stbd_cov = r.get<std::uint8_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "mode %u, depth %u..%u m, absorption %.2f dB/km, pulse %u us, tx bw %.1f deg, "
                "power %d dB, rx bw %.1f deg, coverage %u/%u deg",
                mode, min_depth, max_depth, absorption, pulse_us, tx_bw, power, rx_bw, port_cov,
                stbd_cov);
  detail = buf;
  return DecodeStatus::ok;
}

DecodeStatus decode_svp(const DatagramView& d, model::SoundVelocityProfile& out) {
  if (!header_ok(d, 'U')) return DecodeStatus::bad_field;
  ByteReader r = body_reader(d);
  const std::uint32_t date = r.get<std::uint32_t>();
  const std::uint32_t time = r.get<std::uint32_t>();
  const std::uint16_t n = r.get<std::uint16_t>();
  const std::uint16_t res_cm = r.get<std::uint16_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  if (r.remaining() < static_cast<std::size_t>(n) * 8) return DecodeStatus::bad_field;
  out.points.clear();
  out.lat_deg = 0.0;
  out.lon_deg = 0.0;
  // Rev S: seconds since midnight; a value beyond one day can only be the older ms convention.
  const std::uint32_t time_ms = time < 86'400u ? time * 1000u : time;
  if (!from_date_time_ms(date, time_ms, out.t_utc_ns)) out.t_utc_ns = d.header.t_utc_ns;
  out.points.reserve(n);
  for (std::uint16_t i = 0; i < n; ++i) {
    model::SvpPoint pt;
    pt.depth_m = r.get<std::uint32_t>() * (res_cm * 0.01);
    pt.speed_m_s = r.get<std::uint32_t>() * 0.1;
    out.points.push_back(pt);
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

DecodeStatus decode_position(const DatagramView& d, model::PositionSample& out,
                             double& heading_deg) {
  if (!header_ok(d, 'P')) return DecodeStatus::bad_field;
  ByteReader r = body_reader(d);
  const std::int32_t lat = r.get<std::int32_t>();
  const std::int32_t lon = r.get<std::int32_t>();
  const std::uint16_t quality_cm = r.get<std::uint16_t>();
  const std::uint16_t speed = r.get<std::uint16_t>();
  const std::uint16_t course = r.get<std::uint16_t>();
  const std::uint16_t heading = r.get<std::uint16_t>();
  (void)r.get<std::uint8_t>();  // position system descriptor
  const std::uint8_t nraw = r.get<std::uint8_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  if (r.remaining() < nraw) return DecodeStatus::bad_field;
  const auto raw = r.bytes(nraw);
  out = model::PositionSample{};
  out.t_utc_ns = d.header.t_utc_ns;
  out.lat_deg = lat / 2e7;
  out.lon_deg = lon / 1e7;
  out.fix_quality_m = static_cast<float>(quality_cm * 0.01);
  out.sog_m_s = speed == 0xFFFF ? -1.0F : static_cast<float>(speed * 0.01);
  out.cog_deg = course == 0xFFFF ? std::numeric_limits<float>::quiet_NaN()
                                 : static_cast<float>(course * 0.01);
  heading_deg = heading == 0xFFFF ? kNaN : heading * 0.01;
  std::string s(raw.begin(), raw.end());
  while (!s.empty() && (s.back() == '\r' || s.back() == '\n' || s.back() == '\0')) s.pop_back();
  if (!s.empty() && s.front() != '$') s.insert(s.begin(), '$');
  out.raw_sentence = std::move(s);
  // Fix quality and satellites from the GGA fields 6 and 7 where the sentence is a GGA.
  const std::string_view sv = out.raw_sentence;
  if (sv.size() > 6 && sv.substr(3, 3) == "GGA") {
    std::size_t field = 0;
    std::size_t start = 0;
    for (std::size_t i = 0; i <= sv.size(); ++i) {
      if (i == sv.size() || sv[i] == ',' || sv[i] == '*') {
        const std::string_view f = sv.substr(start, i - start);
        if (field == 6 && f.size() == 1 && f[0] >= '0' && f[0] <= '9') {
          out.gga_quality = static_cast<std::uint8_t>(f[0] - '0');
        }
        if (field == 7 && !f.empty() && f.size() <= 2) {
          unsigned v = 0;
          bool digits = true;
          for (const char c : f) {
            digits = digits && c >= '0' && c <= '9';
            v = v * 10 + static_cast<unsigned>(c - '0');
          }
          if (digits) out.satellites = static_cast<std::uint8_t>(v);
        }
        ++field;
        start = i + 1;
        if (i < sv.size() && sv[i] == '*') break;
      }
    }
  }
  return DecodeStatus::ok;
}

DecodeStatus decode_attitude(const DatagramView& d, AttitudeBlock& out) {
  if (!header_ok(d, 'A')) return DecodeStatus::bad_field;
  ByteReader r = body_reader(d);
  const std::uint16_t n = r.get<std::uint16_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  if (r.remaining() < static_cast<std::size_t>(n) * 12) return DecodeStatus::bad_field;
  out.clear();
  out.reserve(n);
  for (std::uint16_t i = 0; i < n; ++i) {
    model::AttitudeSample a;
    const std::uint16_t dt_ms = r.get<std::uint16_t>();
    const std::uint16_t status = r.get<std::uint16_t>();
    a.t_utc_ns = d.header.t_utc_ns + static_cast<model::UtcNs>(dt_ms) * 1'000'000;
    a.status = (status == 0x9090 || status == 0x9000 || status == 0) ? 0u : status;
    a.roll_deg = r.get<std::int16_t>() * 0.01;
    a.pitch_deg = r.get<std::int16_t>() * 0.01;
    a.heave_up_m = -r.get<std::int16_t>() * 0.01;
    a.heading_deg = r.get<std::uint16_t>() * 0.01;
    out.push_back(a);
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

DecodeStatus decode_heading(const DatagramView& d, AttitudeBlock& out) {
  if (!header_ok(d, 'H')) return DecodeStatus::bad_field;
  ByteReader r = body_reader(d);
  const std::uint16_t n = r.get<std::uint16_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  if (r.remaining() < static_cast<std::size_t>(n) * 4) return DecodeStatus::bad_field;
  out.clear();
  out.reserve(n);
  for (std::uint16_t i = 0; i < n; ++i) {
    model::AttitudeSample a;
    const std::uint16_t dt_ms = r.get<std::uint16_t>();
    a.t_utc_ns = d.header.t_utc_ns + static_cast<model::UtcNs>(dt_ms) * 1'000'000;
    a.heading_deg = r.get<std::uint16_t>() * 0.01;
    a.roll_deg = kNaN;
    a.pitch_deg = kNaN;
    a.heave_up_m = kNaN;
    out.push_back(a);
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

DecodeStatus decode_clock(const DatagramView& d, model::ClockSample& out) {
  if (!header_ok(d, 'C')) return DecodeStatus::bad_field;
  ByteReader r = body_reader(d);
  const std::uint32_t date = r.get<std::uint32_t>();
  const std::uint32_t time_ms = r.get<std::uint32_t>();
  const std::uint8_t pps = r.get<std::uint8_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  out = model::ClockSample{};
  if (!from_date_time_ms(date, time_ms, out.t_utc_ns)) return DecodeStatus::bad_field;
  out.t_received_utc_ns = d.header.t_utc_ns;
  out.pps_in_use = pps != 0;
  return DecodeStatus::ok;
}

DecodeStatus decode_surface_sound_speed(const DatagramView& d, model::SurfaceSoundSpeed& out) {
  if (!header_ok(d, 'G')) return DecodeStatus::bad_field;
  ByteReader r = body_reader(d);
  const std::uint16_t n = r.get<std::uint16_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  if (n == 0 || r.remaining() < static_cast<std::size_t>(n) * 4) return DecodeStatus::bad_field;
  r.skip((static_cast<std::size_t>(n) - 1) * 4);
  const std::uint16_t dt_s = r.get<std::uint16_t>();
  const std::uint16_t ss_dm_s = r.get<std::uint16_t>();
  out = model::SurfaceSoundSpeed{};
  out.t_utc_ns = d.header.t_utc_ns + static_cast<model::UtcNs>(dt_s) * model::kNsPerSecond;
  out.speed_m_s = ss_dm_s * 0.1;
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

DecodeStatus decode_xyz88(const DatagramView& d, const DecodeContext& ctx, model::Ping& p) {
  if (!header_ok(d, 'X')) return DecodeStatus::bad_field;
  ByteReader r = body_reader(d);
  const std::uint16_t heading = r.get<std::uint16_t>();
  const std::uint16_t ss = r.get<std::uint16_t>();
  const float tx_depth_m = r.get<float>();
  const std::uint16_t n = r.get<std::uint16_t>();
  (void)r.get<std::uint16_t>();  // valid detections (recounted from the beams)
  const float fs_hz = r.get<float>();
  r.skip(4);  // scanning info, spare
  if (!r.ok()) return DecodeStatus::bad_length;
  if (r.remaining() < static_cast<std::size_t>(n) * 20) return DecodeStatus::bad_field;
  fill_ping_header(d.header, p);
  p.heading_deg = static_cast<float>(heading * 0.01);
  p.sound_speed_at_tx_m_s = static_cast<float>(ss * 0.1);
  p.tx_transducer_depth_m = tx_depth_m;
  p.z_water_level_re_ref_m = static_cast<float>(ctx.waterline_z_m);
  p.sample_rate_hz = fs_hz;
  const double z_tx = tx_z_re_ref_m(p);
  p.soundings.resize(n);
  for (std::uint16_t i = 0; i < n; ++i) {
    model::Sounding& s = p.soundings[i];
    s = model::Sounding{};
    s.beam_index = i;
    const float z = r.get<float>();
    s.y_m = r.get<float>();
    s.x_m = r.get<float>();
    const std::uint16_t window = r.get<std::uint16_t>();
    const std::uint8_t qf = r.get<std::uint8_t>();
    const std::int8_t iba = r.get<std::int8_t>();
    const std::uint8_t info = r.get<std::uint8_t>();
    const std::int8_t cleaning = r.get<std::int8_t>();
    const std::int16_t bs = r.get<std::int16_t>();
    apply_detection_info(info, cleaning, s);
    s.z_m = static_cast<float>(static_cast<double>(z) + z_tx);
    s.detection_window_s = fs_hz > 0 ? static_cast<float>(window / static_cast<double>(fs_hz)) : 0.0F;
    s.quality_factor = static_cast<float>(qf / 2.5);
    s.reflectivity_db = static_cast<float>(bs * 0.1);
    if (s.invalid_reason == model::InvalidReason::none) {
      const double straight_deg =
          std::atan2(static_cast<double>(z), std::fabs(static_cast<double>(s.y_m))) * kRadToDeg;
      s.incidence_angle_deg = static_cast<float>(90.0 - (straight_deg + iba * 0.1));
      s.beam_angle_re_vertical_deg = static_cast<float>(
          std::atan2(static_cast<double>(s.y_m), static_cast<double>(z)) * kRadToDeg);
    }
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

DecodeStatus decode_raw_range_angle78(const DatagramView& d, model::Ping& p) {
  if (!header_ok(d, 'N')) return DecodeStatus::bad_field;
  ByteReader r = body_reader(d);
  const std::uint16_t ss = r.get<std::uint16_t>();
  const std::uint16_t ntx = r.get<std::uint16_t>();
  const std::uint16_t nrx = r.get<std::uint16_t>();
  (void)r.get<std::uint16_t>();  // valid detections
  const float fs_hz = r.get<float>();
  (void)r.get<std::uint32_t>();  // Dscale
  if (!r.ok()) return DecodeStatus::bad_length;
  if (r.remaining() < static_cast<std::size_t>(ntx) * 24 + static_cast<std::size_t>(nrx) * 16) {
    return DecodeStatus::bad_field;
  }
  fill_ping_header(d.header, p);
  p.sound_speed_at_tx_m_s = static_cast<float>(ss * 0.1);
  p.sample_rate_hz = fs_hz;
  p.tx_sectors.resize(ntx);
  for (std::uint16_t i = 0; i < ntx; ++i) {
    model::TxSector& t = p.tx_sectors[i];
    t = model::TxSector{};
    t.tilt_deg = static_cast<float>(r.get<std::int16_t>() * 0.01);
    t.focus_range_m = static_cast<float>(r.get<std::uint16_t>() * 0.1);
    t.signal_length_s = r.get<float>();
    t.effective_signal_length_s = t.signal_length_s;
    t.transmit_delay_s = r.get<float>();
    t.centre_frequency_hz = r.get<float>();
    t.absorption_db_per_km = static_cast<float>(r.get<std::uint16_t>() * 0.01);
    t.waveform = r.get<std::uint8_t>();
    t.sector_index = r.get<std::uint8_t>();
    t.bandwidth_hz = r.get<float>();
  }
  p.soundings.resize(nrx);
  for (std::uint16_t i = 0; i < nrx; ++i) {
    model::Sounding& s = p.soundings[i];
    s = model::Sounding{};
    s.beam_index = i;
    s.beam_angle_re_rx_deg = static_cast<float>(-r.get<std::int16_t>() * 0.01);
    s.tx_sector = r.get<std::uint8_t>();
    const std::uint8_t info = r.get<std::uint8_t>();
    const std::uint16_t window = r.get<std::uint16_t>();
    const std::uint8_t qf = r.get<std::uint8_t>();
    (void)r.get<std::int8_t>();  // D corr
    s.twtt_s = r.get<float>();
    s.reflectivity_db = static_cast<float>(r.get<std::int16_t>() * 0.1);
    const std::int8_t cleaning = r.get<std::int8_t>();
    r.skip(1);
    apply_detection_info(info, cleaning, s);
    s.detection_window_s = fs_hz > 0 ? static_cast<float>(window / static_cast<double>(fs_hz)) : 0.0F;
    s.quality_factor = static_cast<float>(qf / 25.0);
    if (s.tx_sector >= ntx && ntx > 0) return DecodeStatus::bad_field;
  }
  if (!p.tx_sectors.empty()) {
    p.absorption_db_per_km = p.tx_sectors.front().absorption_db_per_km;
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

DecodeStatus decode_seabed_image89(const DatagramView& d, model::Ping& p) {
  if (!header_ok(d, 'Y')) return DecodeStatus::bad_field;
  ByteReader r = body_reader(d);
  const float fs_hz = r.get<float>();
  (void)r.get<std::uint16_t>();  // range to normal incidence (samples)
  const std::int16_t bsn = r.get<std::int16_t>();
  const std::int16_t bso = r.get<std::int16_t>();
  r.skip(4);  // tx beamwidth, TVG crossover
  const std::uint16_t n = r.get<std::uint16_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  if (r.remaining() < static_cast<std::size_t>(n) * 6) return DecodeStatus::bad_field;
  if (!p.soundings.empty() && p.soundings.size() != n) return DecodeStatus::bad_field;
  // Entries first (sample counts checked against the bytes left) before anything changes.
  const ByteReader entries = r;
  std::size_t total = 0;
  for (std::uint16_t i = 0; i < n; ++i) {
    r.skip(2);  // sorting direction, detection info
    total += r.get<std::uint16_t>();
    r.skip(2);
  }
  if (!r.ok()) return DecodeStatus::bad_length;
  if (r.remaining() < total * 2) return DecodeStatus::bad_field;
  if (p.soundings.empty()) p.soundings.resize(n);
  p.si_sample_rate_hz = fs_hz;
  p.bs_normal_db = static_cast<float>(bsn * 0.1);
  p.bs_oblique_db = static_cast<float>(bso * 0.1);
  p.si_samples_cdb.resize(total);
  ByteReader e = entries;
  std::uint32_t first = 0;
  for (std::uint16_t i = 0; i < n; ++i) {
    model::Sounding& s = p.soundings[i];
    e.skip(2);
    s.si_num_samples = e.get<std::uint16_t>();
    s.si_centre_sample = e.get<std::uint16_t>();
    s.si_first_sample = first;
    first += s.si_num_samples;
  }
  for (std::size_t k = 0; k < total; ++k) p.si_samples_cdb[k] = r.get<std::int16_t>();
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

DecodeStatus decode_depth(const DatagramView& d, const DecodeContext& ctx, model::Ping& p) {
  if (!header_ok(d, 'D')) return DecodeStatus::bad_field;
  ByteReader r = body_reader(d);
  const std::uint16_t heading = r.get<std::uint16_t>();
  const std::uint16_t ss = r.get<std::uint16_t>();
  const std::uint16_t tx_depth_cm = r.get<std::uint16_t>();
  const std::uint8_t max_beams = r.get<std::uint8_t>();
  const std::uint8_t n = r.get<std::uint8_t>();
  const std::uint8_t z_res_cm = r.get<std::uint8_t>();
  const std::uint8_t xy_res_cm = r.get<std::uint8_t>();
  const std::uint16_t fs_hz = r.get<std::uint16_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  if (r.remaining() < static_cast<std::size_t>(n) * 16 + 1) return DecodeStatus::bad_field;
  // EM 120 and EM 300 write unsigned depths, the others signed (note 2).
  const bool unsigned_z = d.header.model == 120 || d.header.model == 300;
  fill_ping_header(d.header, p);
  p.heading_deg = static_cast<float>(heading * 0.01);
  p.sound_speed_at_tx_m_s = static_cast<float>(ss * 0.1);
  p.sample_rate_hz = static_cast<float>(fs_hz);
  p.z_water_level_re_ref_m = static_cast<float>(ctx.waterline_z_m);
  p.soundings.resize(n);
  for (std::uint8_t i = 0; i < n; ++i) {
    model::Sounding& s = p.soundings[i];
    s = model::Sounding{};
    const std::uint16_t z_raw = r.get<std::uint16_t>();
    const double z_m = (unsigned_z ? z_raw : static_cast<std::int16_t>(z_raw)) * (z_res_cm * 0.01);
    s.y_m = static_cast<float>(r.get<std::int16_t>() * (xy_res_cm * 0.01));
    s.x_m = static_cast<float>(r.get<std::int16_t>() * (xy_res_cm * 0.01));
    const double depression_deg = r.get<std::int16_t>() * 0.01;
    const double azimuth_deg = r.get<std::uint16_t>() * 0.01;
    const std::uint16_t range = r.get<std::uint16_t>();
    const std::uint8_t qf = r.get<std::uint8_t>();
    const std::uint8_t window = r.get<std::uint8_t>();
    const std::int8_t bs = r.get<std::int8_t>();
    const std::uint8_t beam = r.get<std::uint8_t>();
    s.beam_index = static_cast<std::uint16_t>(beam > 0 ? beam - 1 : 0);  // beam numbers from 1
    s.z_m = static_cast<float>(z_m);
    // One-way travel time = range / sampling rate / 4 (note 3).
    s.twtt_s = fs_hz > 0 ? static_cast<float>(2.0 * range / (4.0 * fs_hz)) : 0.0F;
    const double side = (azimuth_deg > 0.0 && azimuth_deg < 180.0) ? 1.0 : -1.0;
    s.beam_angle_re_vertical_deg = static_cast<float>(side * (90.0 - depression_deg));
    s.detection_method = (qf & 0x80) != 0 ? model::DetectionMethod::phase
                                          : model::DetectionMethod::amplitude;
    s.detection_window_s = fs_hz > 0 ? static_cast<float>(window * 4.0 / fs_hz) : 0.0F;
    s.reflectivity_db = static_cast<float>(bs * 0.5);
    if (range == 0 && z_raw == 0) {
      s.invalid_reason = model::InvalidReason::no_bottom;
      s.detection_method = model::DetectionMethod::none;
    }
  }
  const std::int8_t multiplier = r.get<std::int8_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  p.tx_transducer_depth_m = static_cast<float>((tx_depth_cm + 65536.0 * multiplier) * 0.01);
  const double z_tx = tx_z_re_ref_m(p);
  for (model::Sounding& s : p.soundings) {
    s.z_m = static_cast<float>(static_cast<double>(s.z_m) + z_tx);
  }
  (void)max_beams;
  return DecodeStatus::ok;
}

DecodeStatus decode_raw_range_angle_f(const DatagramView& d, model::Ping& p) {
  if (!header_ok(d, 'f')) return DecodeStatus::bad_field;
  ByteReader r = body_reader(d);
  const std::uint16_t ntx = r.get<std::uint16_t>();
  const std::uint16_t n = r.get<std::uint16_t>();
  const std::uint32_t f_centihz = r.get<std::uint32_t>();
  (void)r.get<std::int32_t>();  // ROV depth
  const std::uint16_t ss = r.get<std::uint16_t>();
  r.skip(6);  // maximum number of beams, spares
  if (!r.ok()) return DecodeStatus::bad_length;
  if (r.remaining() < static_cast<std::size_t>(ntx) * 20 + static_cast<std::size_t>(n) * 12) {
    return DecodeStatus::bad_field;
  }
  fill_ping_header(d.header, p);
  p.sound_speed_at_tx_m_s = static_cast<float>(ss * 0.1);
  p.sample_rate_hz = static_cast<float>(f_centihz * 0.01);
  p.tx_sectors.resize(ntx);
  for (std::uint16_t i = 0; i < ntx; ++i) {
    model::TxSector& t = p.tx_sectors[i];
    t = model::TxSector{};
    t.tilt_deg = static_cast<float>(r.get<std::int16_t>() * 0.01);
    t.focus_range_m = static_cast<float>(r.get<std::uint16_t>() * 0.1);
    t.signal_length_s = static_cast<float>(r.get<std::uint32_t>() * 1e-6);
    t.effective_signal_length_s = t.signal_length_s;
    t.transmit_delay_s = static_cast<float>(r.get<std::uint32_t>() * 1e-6);
    t.centre_frequency_hz = static_cast<float>(r.get<std::uint32_t>());
    t.bandwidth_hz = static_cast<float>(r.get<std::uint16_t>() * 10.0);
    t.waveform = r.get<std::uint8_t>();
    t.sector_index = r.get<std::uint8_t>();
  }
  p.soundings.resize(n);
  for (std::uint16_t i = 0; i < n; ++i) {
    model::Sounding& s = p.soundings[i];
    s = model::Sounding{};
    s.beam_angle_re_rx_deg = static_cast<float>(-r.get<std::int16_t>() * 0.01);
    const std::uint16_t range_qs = r.get<std::uint16_t>();  // 0.25 samples
    s.tx_sector = r.get<std::uint8_t>();
    s.reflectivity_db = static_cast<float>(r.get<std::int8_t>() * 0.5);
    (void)r.get<std::uint8_t>();  // quality factor
    const std::uint8_t window = r.get<std::uint8_t>();
    const std::int16_t beam = r.get<std::int16_t>();
    r.skip(2);
    s.beam_index = static_cast<std::uint16_t>(beam < 0 ? 0 : beam);
    // Two-way travel time = R / (4 F / 100) (note 2).
    s.twtt_s = f_centihz > 0 ? static_cast<float>(range_qs / (4.0 * f_centihz / 100.0)) : 0.0F;
    s.detection_window_s = f_centihz > 0 ? static_cast<float>(window / (f_centihz * 0.01)) : 0.0F;
    if (s.tx_sector >= ntx && ntx > 0) return DecodeStatus::bad_field;
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

bool merge_range_angle(model::Ping& xyz, const model::Ping& ra, const DecodeContext& ctx) {
  (void)ctx;
  if (xyz.soundings.size() != ra.soundings.size()) return false;
  xyz.tx_sectors = ra.tx_sectors;
  if (!ra.tx_sectors.empty()) xyz.absorption_db_per_km = ra.absorption_db_per_km;
  for (std::size_t i = 0; i < xyz.soundings.size(); ++i) {
    model::Sounding& s = xyz.soundings[i];
    const model::Sounding& a = ra.soundings[i];
    s.twtt_s = a.twtt_s;
    s.beam_angle_re_rx_deg = a.beam_angle_re_rx_deg;
    s.tx_sector = a.tx_sector;
    // 'N' carries its own detection window and a ten times finer quality factor.
    if (a.quality_factor < 254.0F / 25.0F) s.quality_factor = a.quality_factor;
    if (xyz.model_number != 120 && xyz.model_number != 300 &&
        s.invalid_reason == model::InvalidReason::none) {
      s.detection_window_s = a.detection_window_s;
    }
    // A beam with no detection has zero x/y/z in 'X'; its range and angle come from 'N'.
    if (s.invalid_reason != model::InvalidReason::none) s.reflectivity_db = a.reflectivity_db;
  }
  return true;
}

}  // namespace mbemu::protocols::all
