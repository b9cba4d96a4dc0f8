#include "drivers/attitude_binary.hpp"

#include <cmath>
#include <numbers>

#include "protocols/byte_io.hpp"

namespace mbemu::drivers::binary {
namespace {

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

/// Four decimal digits after a sign character (' ' or '+' positive, '-' negative): value or -1e9.
long signed_4(std::string_view s, std::size_t sign_at) noexcept {
  const char sign = s[sign_at];
  if (sign != ' ' && sign != '-' && sign != '+') return -1'000'000'000L;
  long v = 0;
  for (std::size_t i = sign_at + 1; i < sign_at + 5; ++i) {
    if (s[i] < '0' || s[i] > '9') return -1'000'000'000L;
    v = v * 10 + (s[i] - '0');
  }
  return sign == '-' ? -v : v;
}

double wrap360(double a_deg) noexcept {
  double r = std::fmod(a_deg, 360.0);
  if (r < 0.0) r += 360.0;
  return r;
}

}  // namespace

// TSS1 columns: 0 ':', 1-2 sway acceleration (hex), 3-6 vertical acceleration (hex, two's
// complement), 7 ' ', 8 heave sign, 9-12 heave (cm, + up), 13 status (U u G g H h F f),
// 14 roll sign, 15-18 roll (0.01 deg, + port up), 19 ' ', 20 pitch sign, 21-24 pitch (0.01 deg,
// + bow up).
ParseStatus parse_tss1(std::string_view s, NavMessage& out) noexcept {
  out = NavMessage{};
  out.type = MessageType::tss1;
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.remove_suffix(1);
  if (s.size() != kTss1Chars || s[0] != ':' || s[7] != ' ' || s[19] != ' ')
    return ParseStatus::bad_frame;
  for (std::size_t i = 1; i <= 6; ++i)
    if (hex_value(s[i]) < 0) return ParseStatus::bad_field;
  const long heave_cm = signed_4(s, 8), roll_cdeg = signed_4(s, 14), pitch_cdeg = signed_4(s, 20);
  if (heave_cm < -9999 || roll_cdeg < -9999 || pitch_cdeg < -9999) return ParseStatus::bad_field;
  const char q = s[13];
  switch (q) {
    case 'U': case 'G': case 'H': case 'F': break;
    case 'u': case 'g': case 'h': case 'f': out.status_reduced = true; break;
    default: return ParseStatus::bad_field;
  }
  out.sensor_status = static_cast<std::uint8_t>(q);
  out.heave_up_m = static_cast<double>(heave_cm) * 0.01;
  out.roll_deg = static_cast<double>(roll_cdeg) * 0.01;
  out.pitch_deg = static_cast<double>(pitch_cdeg) * 0.01;
  out.fields = field::kRollPitch | field::kHeave;
  return ParseStatus::ok;
}

// EM Attitude 1000/3000 (little endian): 0 u8 status (EM1000: 0x00), 1 u8 sync 0x90,
// 2 i16 roll (0.01 deg, + port up), 4 i16 pitch (0.01 deg, + bow up), 6 i16 heave (cm, + up),
// 8 u16 heading (0.01 deg, 0..35999).
ParseStatus parse_em3000(std::span<const std::uint8_t> frame, NavMessage& out) noexcept {
  out = NavMessage{};
  out.type = MessageType::em3000;
  if (frame.size() != kEm3000Bytes || !em3000_status_byte(frame[0]) || frame[1] != kEm3000Sync)
    return ParseStatus::bad_frame;
  protocols::ByteReader r(frame, 2);
  const auto roll = r.get<std::int16_t>();
  const auto pitch = r.get<std::int16_t>();
  const auto heave = r.get<std::int16_t>();
  const auto heading = r.get<std::uint16_t>();
  if (roll < -17999 || roll > 17999 || pitch < -9000 || pitch > 9000 || heading > 35999)
    return ParseStatus::bad_field;
  out.sensor_status = frame[0];
  out.status_reduced = frame[0] == 0x91;
  out.status_invalid = frame[0] == 0x9A || frame[0] == 0xA0;
  out.roll_deg = roll * 0.01;
  out.pitch_deg = pitch * 0.01;
  out.heave_up_m = heave * 0.01;
  out.heading_deg = heading * 0.01;
  out.fields = field::kRollPitch | field::kHeave | field::kHeading;
  return ParseStatus::ok;
}

// KM binary, version 1 (little endian): 0 "#KMB", 4 u16 length, 6 u16 version, 8 u32 UTC s,
// 12 u32 ns, 16 u32 status, 20 f64 lat, 28 f64 lon, 36 f32 ellipsoid height (m, up),
// 40 f32 roll (+ port up), 44 f32 pitch (+ bow up), 48 f32 heading, 52 f32 heave (m, + down),
// 56/60/64 f32 roll/pitch/yaw rate (deg/s), 68/72/76 f32 velocity N/E/D (m/s),
// 80/84/88 f32 lat/lon/height sigma (m), 92/96/100 f32 roll/pitch/heading sigma (deg),
// 104 f32 heave sigma, 108..116 f32 acceleration NED, 120 u32 delayed heave s, 124 u32 ns,
// 128 f32 delayed heave. Status bits 0-5 invalid (position, roll/pitch, heading, heave,
// acceleration, delayed heave), bits 16-21 reduced (same order).
ParseStatus parse_kmb(std::span<const std::uint8_t> frame, NavMessage& out) noexcept {
  out = NavMessage{};
  out.type = MessageType::kmb;
  if (frame.size() < kKmbBytes || frame[0] != '#' || frame[1] != 'K' || frame[2] != 'M' ||
      frame[3] != 'B')
    return ParseStatus::bad_frame;
  protocols::ByteReader r(frame, 4);
  const auto length = r.get<std::uint16_t>();
  const auto version = r.get<std::uint16_t>();
  if (length != frame.size() || length < kKmbBytes) return ParseStatus::bad_frame;
  if (version != 1) return ParseStatus::unsupported;
  const auto sec = r.get<std::uint32_t>();
  const auto ns = r.get<std::uint32_t>();
  const auto status = r.get<std::uint32_t>();
  const double lat = r.get<double>();
  const double lon = r.get<double>();
  const float height = r.get<float>();
  const float roll = r.get<float>(), pitch = r.get<float>(), heading = r.get<float>();
  const float heave_down = r.get<float>();
  const float roll_rate = r.get<float>(), pitch_rate = r.get<float>(), yaw_rate = r.get<float>();
  const float vn = r.get<float>(), ve = r.get<float>();
  (void)r.get<float>();  // down velocity
  const float lat_sigma = r.get<float>(), lon_sigma = r.get<float>(), h_sigma = r.get<float>();
  const float roll_sigma = r.get<float>(), pitch_sigma = r.get<float>(),
              heading_sigma = r.get<float>();
  if (!r.ok() || ns >= 1'000'000'000U) return ParseStatus::bad_field;
  if (!std::isfinite(lat) || !std::isfinite(lon) || std::abs(lat) > 90.0 ||
      std::abs(lon) > 360.0 || !std::isfinite(roll) || !std::isfinite(pitch) ||
      !std::isfinite(heading) || !std::isfinite(heave_down) || !std::isfinite(height))
    return ParseStatus::bad_field;
  out.t_utc_ns = static_cast<model::UtcNs>(sec) * model::kNsPerSecond + ns;
  out.lat_deg = lat;
  out.lon_deg = lon > 180.0 ? lon - 360.0 : lon;
  out.ellipsoid_height_m = height;
  out.roll_deg = roll;
  out.pitch_deg = pitch;
  out.heading_deg = wrap360(heading);
  out.heave_up_m = -static_cast<double>(heave_down);
  out.roll_rate_deg_s = roll_rate;
  out.pitch_rate_deg_s = pitch_rate;
  out.yaw_rate_deg_s = yaw_rate;
  out.sog_m_s = std::hypot(static_cast<double>(vn), static_cast<double>(ve));
  out.cog_deg = wrap360(std::atan2(static_cast<double>(ve), static_cast<double>(vn)) * 180.0 / std::numbers::pi);
  out.lat_sigma_m = lat_sigma;
  out.lon_sigma_m = lon_sigma;
  out.height_sigma_m = h_sigma;
  out.roll_sigma_deg = roll_sigma;
  out.pitch_sigma_deg = pitch_sigma;
  out.heading_sigma_deg = heading_sigma;
  out.sensor_status = status;
  out.status_invalid = (status & 0x0FU) != 0;      // position, roll/pitch, heading, heave
  out.status_reduced = (status & 0x0F0000U) != 0;
  out.fields = field::kUtc | field::kPosition | field::kHeight | field::kRollPitch |
               field::kHeading | field::kHeave | field::kRates | field::kVelocity |
               field::kPositionSigma | field::kAttitudeSigma;
  return ParseStatus::ok;
}

}  // namespace mbemu::drivers::binary
