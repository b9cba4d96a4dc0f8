#include "drivers/nmea.hpp"

#include <charconv>
#include <cmath>

namespace mbemu::drivers {

std::string_view to_string(ParseStatus s) noexcept {
  switch (s) {
    case ParseStatus::ok: return "ok";
    case ParseStatus::no_data: return "no_data";
    case ParseStatus::unsupported: return "unsupported";
    case ParseStatus::bad_checksum: return "bad_checksum";
    case ParseStatus::missing_checksum: return "missing_checksum";
    case ParseStatus::too_few_fields: return "too_few_fields";
    case ParseStatus::bad_field: return "bad_field";
    case ParseStatus::bad_frame: return "bad_frame";
    case ParseStatus::no_time: return "no_time";
    case ParseStatus::implausible_time: return "implausible_time";
    case ParseStatus::rate_limited: return "rate_limited";
    case ParseStatus::count_: break;
  }
  return "?";
}

std::string_view to_string(MessageType t) noexcept {
  switch (t) {
    case MessageType::other: return "other";
    case MessageType::gga: return "GGA";
    case MessageType::rmc: return "RMC";
    case MessageType::vtg: return "VTG";
    case MessageType::hdt: return "HDT";
    case MessageType::hdg: return "HDG";
    case MessageType::ths: return "THS";
    case MessageType::zda: return "ZDA";
    case MessageType::gst: return "GST";
    case MessageType::psxn20: return "PSXN20";
    case MessageType::psxn22: return "PSXN22";
    case MessageType::psxn23: return "PSXN23";
    case MessageType::pashr: return "PASHR";
    case MessageType::tss1: return "TSS1";
    case MessageType::em3000: return "EM3000";
    case MessageType::kmb: return "KMB";
    case MessageType::count_: break;
  }
  return "?";
}

namespace nmea {
namespace {

bool is_digit(char c) noexcept { return c >= '0' && c <= '9'; }

/// Two decimal digits at s[i], or -1.
int two_digits(std::string_view s, std::size_t i) noexcept {
  if (i + 1 >= s.size() || !is_digit(s[i]) || !is_digit(s[i + 1])) return -1;
  return (s[i] - '0') * 10 + (s[i + 1] - '0');
}

/// Normalises an angle in degrees into [0, 360).
double wrap360(double a_deg) noexcept {
  double r = std::fmod(a_deg, 360.0);
  if (r < 0.0) r += 360.0;
  return r;
}

// ---- Sentence decoders. Field numbers count from 1 after the tag (f[0]). ----

using Decoder = ParseStatus (*)(const Fields& f, NavMessage& m) noexcept;

// GGA: 1 time, 2 lat, 3 N/S, 4 lon, 5 E/W, 6 quality, 7 satellites, 8 hdop, 9 altitude (MSL),
// 10 'M', 11 geoid separation, 12 'M', 13 DGPS age, 14 DGPS station.
ParseStatus decode_gga(const Fields& f, NavMessage& m) noexcept {
  if (!f[1].empty()) {
    auto tod = parse_time_of_day(f[1]);
    if (!tod) return ParseStatus::bad_field;
    m.time_of_day_ns = *tod;
    m.fields |= field::kTimeOfDay;
  }
  const auto q = parse_int(f[6]);
  if (f[6].empty() || f[2].empty() || f[4].empty()) return ParseStatus::no_data;
  if (!q || *q < 0 || *q > 9) return ParseStatus::bad_field;
  m.gga_quality = static_cast<std::uint8_t>(*q);
  if (*q == 0) return ParseStatus::no_data;
  const auto lat = parse_angle(f[2], f[3], false);
  const auto lon = parse_angle(f[4], f[5], true);
  if (!lat || !lon) return ParseStatus::bad_field;
  m.lat_deg = *lat;
  m.lon_deg = *lon;
  m.fields |= field::kPosition | field::kFixQuality;
  if (auto n = parse_int(f[7])) m.satellites = static_cast<std::uint8_t>(*n < 0 ? 0 : (*n > 255 ? 255 : *n));
  if (auto h = parse_double(f[8])) m.hdop = static_cast<float>(*h);
  if (auto alt = parse_double(f[9])) {
    m.altitude_msl_m = *alt;
    m.ellipsoid_height_m = *alt + parse_double(f[11]).value_or(0.0);
    m.fields |= field::kHeight;
  }
  return ParseStatus::ok;
}

// RMC: 1 time, 2 status A/V, 3 lat, 4 N/S, 5 lon, 6 E/W, 7 SOG (knots), 8 COG (true),
// 9 date ddmmyy, 10 magnetic variation, 11 E/W, [12 mode, 13 nav status].
ParseStatus decode_rmc(const Fields& f, NavMessage& m) noexcept {
  if (!f[1].empty()) {
    auto tod = parse_time_of_day(f[1]);
    if (!tod) return ParseStatus::bad_field;
    m.time_of_day_ns = *tod;
    m.fields |= field::kTimeOfDay;
  }
  if (f[9].size() == 6 && (m.fields & field::kTimeOfDay) != 0) {
    const int dd = two_digits(f[9], 0), mm = two_digits(f[9], 2), yy = two_digits(f[9], 4);
    if (dd < 1 || dd > 31 || mm < 1 || mm > 12 || yy < 0) return ParseStatus::bad_field;
    const int year = yy < 80 ? 2000 + yy : 1900 + yy;
    m.t_utc_ns = model::from_civil(year, mm, dd, 0, 0, 0) + m.time_of_day_ns;
    m.fields |= field::kUtc;
  } else if (!f[9].empty()) {
    return ParseStatus::bad_field;
  }
  if (f[2] != "A" || f[3].empty() || f[5].empty()) return ParseStatus::no_data;
  const auto lat = parse_angle(f[3], f[4], false);
  const auto lon = parse_angle(f[5], f[6], true);
  if (!lat || !lon) return ParseStatus::bad_field;
  m.lat_deg = *lat;
  m.lon_deg = *lon;
  m.fields |= field::kPosition;
  if (auto sog = parse_double(f[7])) {
    m.sog_m_s = *sog * kKnotToMS;
    m.cog_deg = wrap360(parse_double(f[8]).value_or(0.0));
    m.fields |= field::kVelocity;
  }
  return ParseStatus::ok;
}

// VTG: 1 COG true, 2 'T', 3 COG magnetic, 4 'M', 5 SOG knots, 6 'N', 7 SOG km/h, 8 'K', [9 mode].
ParseStatus decode_vtg(const Fields& f, NavMessage& m) noexcept {
  if (f[9] == "N") return ParseStatus::no_data;
  auto sog_kn = parse_double(f[5]);
  std::optional<double> sog_m_s;
  if (sog_kn) sog_m_s = *sog_kn * kKnotToMS;
  else if (auto kmh = parse_double(f[7])) sog_m_s = *kmh / 3.6;
  const auto cog = parse_double(f[1]);
  if (!sog_m_s || !cog) {
    if ((!f[5].empty() && !sog_kn) || (!f[1].empty() && !cog)) return ParseStatus::bad_field;
    return ParseStatus::no_data;
  }
  m.sog_m_s = *sog_m_s;
  m.cog_deg = wrap360(*cog);
  m.fields |= field::kVelocity;
  return ParseStatus::ok;
}

ParseStatus heading_field(std::string_view s, NavMessage& m) noexcept {
  if (s.empty()) return ParseStatus::no_data;
  const auto h = parse_double(s);
  if (!h || *h < -360.0 || *h > 720.0) return ParseStatus::bad_field;
  m.heading_deg = wrap360(*h);
  m.fields |= field::kHeading;
  return ParseStatus::ok;
}

// HDT: 1 heading (true), 2 'T'.
ParseStatus decode_hdt(const Fields& f, NavMessage& m) noexcept { return heading_field(f[1], m); }

// HDG: 1 magnetic sensor heading, 2 deviation, 3 E/W, 4 variation, 5 E/W.
// True heading = magnetic + deviation + variation (east positive); without a variation the
// true heading is unknown (no_data).
ParseStatus decode_hdg(const Fields& f, NavMessage& m) noexcept {
  const auto mag = parse_double(f[1]);
  if (f[1].empty() || f[4].empty()) return ParseStatus::no_data;
  const auto var = parse_double(f[4]);
  if (!mag || !var) return ParseStatus::bad_field;
  double dev = 0.0;
  if (!f[2].empty()) {
    auto d = parse_double(f[2]);
    if (!d) return ParseStatus::bad_field;
    dev = f[3] == "W" ? -*d : *d;
  }
  const double v = f[5] == "W" ? -*var : *var;
  m.heading_deg = wrap360(*mag + dev + v);
  m.fields |= field::kHeading;
  return ParseStatus::ok;
}

// THS: 1 heading (true), 2 mode (A autonomous, E estimated, M manual, S simulator, V invalid).
ParseStatus decode_ths(const Fields& f, NavMessage& m) noexcept {
  if (f[2] == "V") return ParseStatus::no_data;
  return heading_field(f[1], m);
}

// ZDA: 1 time, 2 day, 3 month, 4 year, 5 local zone hours, 6 local zone minutes.
ParseStatus decode_zda(const Fields& f, NavMessage& m) noexcept {
  if (f[1].empty() || f[2].empty() || f[3].empty() || f[4].empty()) return ParseStatus::no_data;
  const auto tod = parse_time_of_day(f[1]);
  const auto dd = parse_int(f[2]), mm = parse_int(f[3]), yyyy = parse_int(f[4]);
  if (!tod || !dd || !mm || !yyyy || *dd < 1 || *dd > 31 || *mm < 1 || *mm > 12 || *yyyy < 1980 ||
      *yyyy > 2200)
    return ParseStatus::bad_field;
  m.time_of_day_ns = *tod;
  m.t_utc_ns = model::from_civil(static_cast<int>(*yyyy), static_cast<int>(*mm),
                                 static_cast<int>(*dd), 0, 0, 0) + *tod;
  m.fields |= field::kTimeOfDay | field::kUtc;
  return ParseStatus::ok;
}

// GST: 1 time, 2 RMS of ranges, 3 error ellipse semi-major (m), 4 semi-minor (m), 5 orientation
// (deg), 6 latitude 1-sigma (m), 7 longitude 1-sigma (m), 8 altitude 1-sigma (m).
ParseStatus decode_gst(const Fields& f, NavMessage& m) noexcept {
  if (!f[1].empty()) {
    auto tod = parse_time_of_day(f[1]);
    if (!tod) return ParseStatus::bad_field;
    m.time_of_day_ns = *tod;
    m.fields |= field::kTimeOfDay;
  }
  if (f[6].empty() || f[7].empty()) return ParseStatus::no_data;
  const auto lat = parse_double(f[6]), lon = parse_double(f[7]);
  if (!lat || !lon || *lat < 0.0 || *lon < 0.0) return ParseStatus::bad_field;
  m.lat_sigma_m = *lat;
  m.lon_sigma_m = *lon;
  m.height_sigma_m = parse_double(f[8]).value_or(0.0);
  m.fields |= field::kPositionSigma;
  return ParseStatus::ok;
}

// $PSXN,20: 2 horizontal quality, 3 height quality, 4 heading quality, 5 roll/pitch quality
//           (each 0 normal, 1 reduced, 2 invalid).
// $PSXN,22: 2 gyro calibration, 3 gyro offset (accepted, not used).
// $PSXN,23: 2 roll (deg, + port up), 3 pitch (deg, + bow up), 4 heading (deg), 5 heave (m, + down).
ParseStatus decode_psxn(const Fields& f, NavMessage& m) noexcept {
  if (f[1] == "20") {
    m.type = MessageType::psxn20;
    if (f.n < 6) return ParseStatus::too_few_fields;
    for (std::size_t i = 0; i < 4; ++i) {
      const auto q = parse_int(f[2 + i]);
      if (!q || *q < 0 || *q > 2) return ParseStatus::bad_field;
      m.quality[i] = static_cast<std::uint8_t>(*q);
    }
    m.fields |= field::kQuality;
    return ParseStatus::ok;
  }
  if (f[1] == "22") {
    m.type = MessageType::psxn22;
    if (f.n < 4) return ParseStatus::too_few_fields;
    if (!parse_double(f[2]) || !parse_double(f[3])) return ParseStatus::bad_field;
    return ParseStatus::ok;
  }
  if (f[1] == "23") {
    m.type = MessageType::psxn23;
    if (f.n < 6) return ParseStatus::too_few_fields;
    if (f[2].empty() || f[3].empty()) return ParseStatus::no_data;
    const auto roll = parse_double(f[2]), pitch = parse_double(f[3]);
    if (!roll || !pitch || std::abs(*roll) > 180.0 || std::abs(*pitch) > 90.0)
      return ParseStatus::bad_field;
    m.roll_deg = *roll;    // port up + is the model's starboard down +
    m.pitch_deg = *pitch;  // bow up +
    m.fields |= field::kRollPitch;
    if (!f[4].empty()) {
      if (auto s = heading_field(f[4], m); s != ParseStatus::ok) return s;
    }
    if (!f[5].empty()) {
      const auto heave_down = parse_double(f[5]);
      if (!heave_down) return ParseStatus::bad_field;
      m.heave_up_m = -*heave_down;  // Seapath heave is positive down
      m.fields |= field::kHeave;
    }
    return ParseStatus::ok;
  }
  return ParseStatus::unsupported;
}

// $PASHR (POS MV / OxTS form): 1 time, 2 heading (true), 3 'T', 4 roll (deg), 5 pitch (deg),
// 6 heave (m), 7 roll sigma, 8 pitch sigma, 9 heading sigma, 10 aiding (GNSS) quality,
// 11 INS status. The Ashtech $PASHR,<alpha>,... family has a letter in field 1: unsupported.
ParseStatus decode_pashr(const Fields& f, NavMessage& m) noexcept {
  if (f[1].empty() || !is_digit(f[1][0])) return ParseStatus::unsupported;
  if (f.n < 7) return ParseStatus::too_few_fields;
  const auto tod = parse_time_of_day(f[1]);
  if (!tod) return ParseStatus::bad_field;
  m.time_of_day_ns = *tod;
  m.fields |= field::kTimeOfDay;
  if (f[4].empty() || f[5].empty()) return ParseStatus::no_data;
  const auto roll = parse_double(f[4]), pitch = parse_double(f[5]);
  if (!roll || !pitch || std::abs(*roll) > 180.0 || std::abs(*pitch) > 90.0)
    return ParseStatus::bad_field;
  m.roll_deg = *roll;
  m.pitch_deg = *pitch;
  m.fields |= field::kRollPitch;
  if (!f[2].empty()) {
    if (auto s = heading_field(f[2], m); s != ParseStatus::ok) return s;
  }
  if (!f[6].empty()) {
    const auto heave = parse_double(f[6]);
    if (!heave) return ParseStatus::bad_field;
    m.heave_up_m = *heave;
    m.fields |= field::kHeave;
  }
  const auto rs = parse_double(f[7]), ps = parse_double(f[8]), hs = parse_double(f[9]);
  if (rs && ps) {
    m.roll_sigma_deg = *rs;
    m.pitch_sigma_deg = *ps;
    m.heading_sigma_deg = hs.value_or(0.0);
    m.fields |= field::kAttitudeSigma;
  }
  if (auto st = parse_int(f[11])) m.sensor_status = static_cast<std::uint32_t>(*st);
  return ParseStatus::ok;
}

struct Entry {
  std::string_view type;  ///< three-letter type, or the proprietary tag
  MessageType message;
  std::size_t min_fields;  ///< including the tag
  Decoder decode;
};

// The decoder table, gpsd style: sentence type, message type, minimum field count, decoder.
constexpr std::array<Entry, 10> kDecoders{{
    {"GGA", MessageType::gga, 7, decode_gga},
    {"RMC", MessageType::rmc, 10, decode_rmc},
    {"VTG", MessageType::vtg, 6, decode_vtg},
    {"HDT", MessageType::hdt, 2, decode_hdt},
    {"HDG", MessageType::hdg, 6, decode_hdg},
    {"THS", MessageType::ths, 3, decode_ths},
    {"ZDA", MessageType::zda, 5, decode_zda},
    {"GST", MessageType::gst, 8, decode_gst},
    {"PSXN", MessageType::other, 2, decode_psxn},
    {"PASHR", MessageType::pashr, 2, decode_pashr},
}};

}  // namespace

std::optional<double> parse_double(std::string_view s) noexcept {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<long> parse_int(std::string_view s) noexcept {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  long v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<std::int64_t> parse_time_of_day(std::string_view s) noexcept {
  if (s.size() < 6) return std::nullopt;
  const int hh = two_digits(s, 0), mm = two_digits(s, 2), ss = two_digits(s, 4);
  if (hh < 0 || hh > 23 || mm < 0 || mm > 59 || ss < 0 || ss > 60) return std::nullopt;
  std::int64_t frac_ns = 0;
  if (s.size() > 6) {
    if (s[6] != '.') return std::nullopt;
    std::int64_t scale = 100'000'000;
    for (std::size_t i = 7; i < s.size(); ++i) {
      if (!is_digit(s[i])) return std::nullopt;
      frac_ns += (s[i] - '0') * scale;  // digits past nanoseconds add 0
      scale /= 10;
    }
  }
  return (static_cast<std::int64_t>(hh) * 3600 + mm * 60 + ss) * model::kNsPerSecond + frac_ns;
}

std::optional<double> parse_angle(std::string_view value, std::string_view hemi,
                                  bool longitude) noexcept {
  const auto v = parse_double(value);
  if (!v || *v < 0.0) return std::nullopt;
  const double deg = std::floor(*v / 100.0);
  const double minutes = *v - deg * 100.0;
  if (minutes >= 60.0) return std::nullopt;
  double a = deg + minutes / 60.0;
  if (a > (longitude ? 180.0 : 90.0)) return std::nullopt;
  if (longitude) {
    if (hemi == "W") a = -a;
    else if (hemi != "E") return std::nullopt;
  } else {
    if (hemi == "S") a = -a;
    else if (hemi != "N") return std::nullopt;
  }
  return a;
}

ParseStatus split(std::string_view s, Fields& out) noexcept {
  out.n = 0;
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.remove_suffix(1);
  if (s.size() < 2 || (s.front() != '$' && s.front() != '!')) return ParseStatus::bad_frame;
  for (char c : s)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e)
      return ParseStatus::bad_frame;
  const std::size_t star = s.rfind('*');
  if (star == std::string_view::npos || star + 3 != s.size()) return ParseStatus::missing_checksum;
  const int hi = hex_digit(s[star + 1]), lo = hex_digit(s[star + 2]);
  if (hi < 0 || lo < 0) return ParseStatus::missing_checksum;
  const std::string_view body = s.substr(1, star - 1);
  if (checksum(body) != static_cast<std::uint8_t>(hi * 16 + lo)) return ParseStatus::bad_checksum;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = body.find(',', start);
    if (comma == std::string_view::npos || out.n == kMaxFields - 1) {
      out.f[out.n++] = body.substr(start);
      break;
    }
    out.f[out.n++] = body.substr(start, comma - start);
    start = comma + 1;
  }
  return ParseStatus::ok;
}

std::string_view sentence_type(std::string_view tag) noexcept {
  if (!tag.empty() && tag.front() == 'P') return tag;
  return tag.size() >= 3 ? tag.substr(tag.size() - 3) : tag;
}

ParseStatus parse(std::string_view sentence, NavMessage& out) noexcept {
  out = NavMessage{};
  Fields f;
  if (const ParseStatus s = split(sentence, f); s != ParseStatus::ok) return s;
  if (sentence.front() == '!') return ParseStatus::unsupported;  // AIS encapsulation
  const std::string_view type = sentence_type(f[0]);
  for (const Entry& e : kDecoders) {
    if (e.type != type) continue;
    out.type = e.message;
    if (f.n < e.min_fields) return ParseStatus::too_few_fields;
    return e.decode(f, out);
  }
  return ParseStatus::unsupported;
}

}  // namespace nmea
}  // namespace mbemu::drivers
