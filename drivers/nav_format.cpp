#include "drivers/nav_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>

#include "drivers/nmea.hpp"

namespace mbemu::drivers::format {
namespace {

constexpr double kMsToKnot = 3600.0 / 1852.0;

double wrap360(double a_deg) {
  double r = std::fmod(a_deg, 360.0);
  if (r < 0.0) r += 360.0;
  return r >= 360.0 ? 0.0 : r;
}

/// Appends printf output (short fields only).
template <typename... A>
void appendf(std::string& out, const char* fmt, A... a) {
  char buf[96];
  const int n = std::snprintf(buf, sizeof buf, fmt, a...);
  if (n > 0) out.append(buf, static_cast<std::size_t>(std::min(n, static_cast<int>(sizeof buf) - 1)));
}

/// "hhmmss.ss" of a UTC time (truncated to centiseconds).
void append_time_of_day(std::string& out, model::UtcNs t) {
  const std::int64_t ns = model::ns_since_midnight(t);
  const std::int64_t cs = ns / 10'000'000;
  const auto s = cs / 100;
  appendf(out, "%02d%02d%02d.%02d", static_cast<int>(s / 3600), static_cast<int>(s / 60 % 60),
          static_cast<int>(s % 60), static_cast<int>(cs % 100));
}

/// Reuses a thread-local buffer for the sentence body so that append_* do not allocate once warm.
std::string& body_buffer() {
  thread_local std::string b;
  b.clear();
  return b;
}

void put_i16(std::string& out, int v) {
  const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
  out.push_back(static_cast<char>(u & 0xFFU));
  out.push_back(static_cast<char>(u >> 8U));
}

/// A heading rounded to 2 decimals in [0, 360) (359.996 gives 0.00, never 360.00).
double heading_2dp(double h_deg) {
  const double r = std::round(wrap360(h_deg) * 100.0) / 100.0;
  return r >= 360.0 ? 0.0 : r;
}

int clamp_round(double v, int lo, int hi) {
  const double r = std::round(v);
  return static_cast<int>(std::clamp(r, static_cast<double>(lo), static_cast<double>(hi)));
}

// A rewritten sentence: its start character ('$' or '!'), the body, a new checksum; no CR LF.
std::string framed(char start, std::string_view body) {
  std::string out;
  out.reserve(body.size() + 4);
  out.push_back(start);
  out.append(body);
  appendf(out, "*%02X", static_cast<unsigned>(nmea::checksum(body)));
  return out;
}

}  // namespace

void append_sentence(std::string& out, std::string_view body) {
  out.push_back('$');
  out.append(body);
  appendf(out, "*%02X\r\n", static_cast<unsigned>(nmea::checksum(body)));
}

void append_angle(std::string& out, double angle_deg, bool longitude, int decimals) {
  const double a = std::abs(angle_deg);
  int deg = static_cast<int>(std::floor(a));
  double minutes = (a - deg) * 60.0;
  const double scale = std::pow(10.0, decimals);
  minutes = std::round(minutes * scale) / scale;
  if (minutes >= 60.0) {
    minutes -= 60.0;
    ++deg;
  }
  if (longitude) appendf(out, "%03d%0*.*f", deg, decimals + 3, decimals, minutes);
  else appendf(out, "%02d%0*.*f", deg, decimals + 3, decimals, minutes);
  out.push_back(',');
  out.push_back(longitude ? (angle_deg < 0.0 ? 'W' : 'E') : (angle_deg < 0.0 ? 'S' : 'N'));
}

// GGA: time, lat, N/S, lon, E/W, quality, satellites, hdop, altitude, M, separation, M, age, id.
void append_gga(std::string& out, std::string_view talker, const model::PositionSample& p) {
  std::string& b = body_buffer();
  b.append(talker).append("GGA,");
  append_time_of_day(b, p.t_utc_ns);
  b.push_back(',');
  append_angle(b, p.lat_deg, false, 7);
  b.push_back(',');
  append_angle(b, p.lon_deg, true, 7);
  appendf(b, ",%u,%02u,1.0,%.3f,M,0.000,M,,", static_cast<unsigned>(p.gga_quality),
          static_cast<unsigned>(p.satellites), p.ellipsoid_height_m);
  append_sentence(out, b);
}

// RMC: time, A, lat, N/S, lon, E/W, SOG kn, COG, ddmmyy, variation, E/W, mode.
void append_rmc(std::string& out, std::string_view talker, const model::PositionSample& p) {
  std::string& b = body_buffer();
  b.append(talker).append("RMC,");
  append_time_of_day(b, p.t_utc_ns);
  b.append(",A,");
  append_angle(b, p.lat_deg, false, 7);
  b.push_back(',');
  append_angle(b, p.lon_deg, true, 7);
  const model::CivilTime c = model::to_civil(p.t_utc_ns);
  appendf(b, ",%.2f,%.2f,%02d%02d%02d,,,A", std::max(0.0, static_cast<double>(p.sog_m_s)) * kMsToKnot,
          heading_2dp(static_cast<double>(p.cog_deg)), c.day, c.month, c.year % 100);
  append_sentence(out, b);
}

// VTG: COG true, T, COG magnetic (empty), M, SOG kn, N, SOG km/h, K, mode.
void append_vtg(std::string& out, std::string_view talker, double cog_deg, double sog_m_s) {
  std::string& b = body_buffer();
  b.append(talker);
  appendf(b, "VTG,%.2f,T,,M,%.2f,N,%.2f,K,A", heading_2dp(cog_deg), sog_m_s * kMsToKnot, sog_m_s * 3.6);
  append_sentence(out, b);
}

void append_hdt(std::string& out, std::string_view talker, double heading_deg) {
  std::string& b = body_buffer();
  b.append(talker);
  appendf(b, "HDT,%.2f,T", heading_2dp(heading_deg));
  append_sentence(out, b);
}

void append_zda(std::string& out, std::string_view talker, model::UtcNs t) {
  std::string& b = body_buffer();
  b.append(talker).append("ZDA,");
  append_time_of_day(b, t);
  const model::CivilTime c = model::to_civil(t);
  appendf(b, ",%02d,%02d,%04d,00,00", c.day, c.month, c.year);
  append_sentence(out, b);
}

// $PSXN,23: roll (+ port up = model roll), pitch (+ bow up), heading, heave (+ down = -model).
void append_psxn23(std::string& out, const model::AttitudeSample& a) {
  std::string& b = body_buffer();
  appendf(b, "PSXN,23,%.2f,%.2f,%.2f,%.2f", a.roll_deg, a.pitch_deg, heading_2dp(a.heading_deg),
          -a.heave_up_m);
  append_sentence(out, b);
}

// TSS1: ':' XX AAAA ' ' heave-sign HHHH status roll-sign RRRR ' ' pitch-sign PPPP CR LF;
// heave cm + up, roll 0.01 deg + port up, pitch 0.01 deg + bow up (all as the model).
void append_tss1(std::string& out, const model::AttitudeSample& a) {
  const int heave_cm = clamp_round(a.heave_up_m * 100.0, -9999, 9999);
  const int roll_cd = clamp_round(a.roll_deg * 100.0, -9999, 9999);
  const int pitch_cd = clamp_round(a.pitch_deg * 100.0, -9999, 9999);
  appendf(out, ":000000 %c%04d%c%c%04d %c%04d\r\n", heave_cm < 0 ? '-' : ' ', std::abs(heave_cm),
          a.status != 0 ? 'f' : 'F', roll_cd < 0 ? '-' : ' ', std::abs(roll_cd),
          pitch_cd < 0 ? '-' : ' ', std::abs(pitch_cd));
}

// EM Attitude 3000: status, 0x90, i16 roll 0.01 deg (+ port up), i16 pitch 0.01 deg (+ bow up),
// i16 heave cm (+ up), u16 heading 0.01 deg; little endian.
void append_em3000(std::string& out, const model::AttitudeSample& a) {
  out.push_back(static_cast<char>(a.status != 0 ? 0x9A : 0x90));
  out.push_back(static_cast<char>(0x90));
  put_i16(out, clamp_round(a.roll_deg * 100.0, -17999, 17999));
  put_i16(out, clamp_round(a.pitch_deg * 100.0, -9000, 9000));
  put_i16(out, clamp_round(a.heave_up_m * 100.0, -32768, 32767));
  int heading_cd = clamp_round(wrap360(a.heading_deg) * 100.0, 0, 36000);
  if (heading_cd == 36000) heading_cd = 0;
  const auto h = static_cast<std::uint16_t>(heading_cd);
  out.push_back(static_cast<char>(h & 0xFFU));
  out.push_back(static_cast<char>(h >> 8U));
}

std::string translate_sentence(std::string_view sentence, double dlat_deg, double dlon_deg) {
  while (!sentence.empty() && (sentence.back() == '\n' || sentence.back() == '\r'))
    sentence.remove_suffix(1);
  nmea::Fields f;
  if (nmea::split(sentence, f) != ParseStatus::ok) return std::string(sentence);
  const std::string_view type = nmea::sentence_type(f[0]);
  std::size_t lat_at = 0;
  if (type == "GGA" || type == "GNS") lat_at = 2;
  else if (type == "RMC") lat_at = 3;
  else if (type == "GLL") lat_at = 1;
  else return std::string(sentence);
  const auto lat = nmea::parse_angle(f[lat_at], f[lat_at + 1], false);
  const auto lon = nmea::parse_angle(f[lat_at + 2], f[lat_at + 3], true);
  if (!lat || !lon) return std::string(sentence);
  const auto decimals = [](std::string_view v) {
    const auto dot = v.find('.');
    return dot == std::string_view::npos ? 0 : static_cast<int>(v.size() - dot - 1);
  };
  const double new_lat = std::clamp(*lat + dlat_deg, -90.0, 90.0);
  double new_lon = std::fmod(*lon + dlon_deg + 540.0, 360.0) - 180.0;
  if (new_lon < -180.0) new_lon += 360.0;
  std::string body;
  body.reserve(sentence.size() + 8);
  for (std::size_t i = 0; i < f.n; ++i) {
    if (i > 0) body.push_back(',');
    if (i == lat_at) {
      append_angle(body, new_lat, false, decimals(f[lat_at]));
    } else if (i == lat_at + 2) {
      append_angle(body, new_lon, true, decimals(f[lat_at + 2]));
    } else if (i == lat_at + 1 || i == lat_at + 3) {
      body.pop_back();  // hemisphere already written by append_angle, with its comma
    } else {
      body.append(f[i]);
    }
  }
  return framed(sentence.front(), body);
}

namespace {

/// "hhmmss" plus `decimals` digits of the fraction (truncated) of a time of day.
void append_tod_decimals(std::string& out, std::int64_t tod_ns, int decimals) {
  const auto s = tod_ns / model::kNsPerSecond;
  appendf(out, "%02d%02d%02d", static_cast<int>(s / 3600), static_cast<int>(s / 60 % 60),
          static_cast<int>(s % 60));
  if (decimals <= 0) return;
  std::int64_t frac = tod_ns % model::kNsPerSecond;
  char digits[10];
  for (int i = 8; i >= 0; --i) {
    digits[i] = static_cast<char>('0' + frac % 10);
    frac /= 10;
  }
  out.push_back('.');
  out.append(digits, static_cast<std::size_t>(std::min(decimals, 9)));
  for (int i = 9; i < decimals; ++i) out.push_back('0');
}

int decimals_of(std::string_view v) {
  const auto dot = v.find('.');
  return dot == std::string_view::npos ? 0 : static_cast<int>(v.size() - dot - 1);
}

std::int64_t floor_mod(std::int64_t a, std::int64_t b) {
  const std::int64_t r = a % b;
  return r < 0 ? r + b : r;
}

}  // namespace

std::string retime_sentence(std::string_view sentence, std::int64_t shift_ns) {
  while (!sentence.empty() && (sentence.back() == '\n' || sentence.back() == '\r'))
    sentence.remove_suffix(1);
  nmea::Fields f;
  if (shift_ns == 0 || nmea::split(sentence, f) != ParseStatus::ok) return std::string(sentence);
  const std::string_view type = nmea::sentence_type(f[0]);
  std::size_t tod_at = 1;
  if (type == "GLL") tod_at = 5;
  else if (type == "PASHR") {
    if (f[1].empty() || f[1][0] < '0' || f[1][0] > '9') return std::string(sentence);
  } else if (type != "GGA" && type != "RMC" && type != "ZDA" && type != "GST" && type != "GNS")
    return std::string(sentence);
  const auto tod = nmea::parse_time_of_day(f[tod_at]);
  if (!tod) return std::string(sentence);

  // The full time where the sentence has a date; the time of day alone otherwise.
  std::optional<model::UtcNs> full;
  if (type == "ZDA" || type == "RMC") {
    NavMessage m;
    if (nmea::parse(sentence, m) != ParseStatus::ok && !m.has(field::kUtc)) return std::string(sentence);
    if (m.has(field::kUtc)) full = m.t_utc_ns + shift_ns;
  }
  const std::int64_t new_tod = full ? model::ns_since_midnight(*full)
                                    : floor_mod(*tod + shift_ns, model::kNsPerDay);
  const model::CivilTime c = model::to_civil(full.value_or(0));

  std::string body;
  body.reserve(sentence.size() + 4);
  for (std::size_t i = 0; i < f.n; ++i) {
    if (i > 0) body.push_back(',');
    if (i == tod_at) {
      append_tod_decimals(body, new_tod, decimals_of(f[i]));
    } else if (full && type == "RMC" && i == 9) {
      appendf(body, "%02d%02d%02d", c.day, c.month, c.year % 100);
    } else if (full && type == "ZDA" && i == 2) {
      appendf(body, "%02d", c.day);
    } else if (full && type == "ZDA" && i == 3) {
      appendf(body, "%02d", c.month);
    } else if (full && type == "ZDA" && i == 4) {
      appendf(body, "%04d", c.year);
    } else {
      body.append(f[i]);
    }
  }
  return framed(sentence.front(), body);
}

void retime_kmb(std::span<std::uint8_t> frame, std::int64_t shift_ns) noexcept {
  if (frame.size() < 132) return;
  for (std::size_t at : {std::size_t{8}, std::size_t{120}}) {
    std::uint32_t sec = 0, ns = 0;
    std::memcpy(&sec, frame.data() + at, 4);
    std::memcpy(&ns, frame.data() + at + 4, 4);
    if (sec == 0 && ns == 0) continue;  // delayed heave time not set
    const std::int64_t t = static_cast<std::int64_t>(sec) * model::kNsPerSecond + ns + shift_ns;
    if (t < 0) continue;
    sec = static_cast<std::uint32_t>(t / model::kNsPerSecond);
    ns = static_cast<std::uint32_t>(t % model::kNsPerSecond);
    std::memcpy(frame.data() + at, &sec, 4);
    std::memcpy(frame.data() + at + 4, &ns, 4);
  }
}

void translate_kmb(std::span<std::uint8_t> frame, double dlat_deg, double dlon_deg) noexcept {
  if (frame.size() < 36) return;
  double lat = 0.0, lon = 0.0;
  std::memcpy(&lat, frame.data() + 20, sizeof lat);
  std::memcpy(&lon, frame.data() + 28, sizeof lon);
  lat = std::clamp(lat + dlat_deg, -90.0, 90.0);
  lon = std::fmod(lon + dlon_deg + 540.0, 360.0) - 180.0;
  std::memcpy(frame.data() + 20, &lat, sizeof lat);
  std::memcpy(frame.data() + 28, &lon, sizeof lon);
}

}  // namespace mbemu::drivers::format
