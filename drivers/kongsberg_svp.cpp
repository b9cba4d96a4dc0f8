#include "drivers/kongsberg_svp.hpp"

#include <cmath>
#include <cstring>

#include "drivers/nmea.hpp"

namespace mbemu::drivers {
namespace {

bool blank(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

bool digit(char c) noexcept { return c >= '0' && c <= '9'; }

/// Walks the comma-separated fields of a body, each trimmed of blanks and line breaks.
class FieldCursor {
 public:
  explicit FieldCursor(std::string_view body) noexcept : rest_(body) {}
  /// The next field; false when none is left.
  bool next(std::string_view& field) noexcept {
    if (done_) return false;
    const std::size_t comma = rest_.find(',');
    if (comma == std::string_view::npos) {
      field = trim_blanks(rest_);
      done_ = true;
    } else {
      field = trim_blanks(rest_.substr(0, comma));
      rest_.remove_prefix(comma + 1);
    }
    return true;
  }

 private:
  std::string_view rest_;
  bool done_ = false;
};

/// An optional number: empty -> 0.
bool optional_number(std::string_view f, double& out) noexcept {
  if (f.empty()) {
    out = 0.0;
    return true;
  }
  const auto v = nmea::parse_double(f);
  if (!v || !std::isfinite(*v)) return false;
  out = *v;
  return true;
}

}  // namespace

std::string_view trim_blanks(std::string_view s) noexcept {
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

bool looks_like_kongsberg_svp(std::string_view t) noexcept {
  t = trim_blanks(t);
  return t.size() >= 7 && t[0] == '$' && t[3] == 'S' && digit(t[4]) && digit(t[5]) && t[6] == ',';
}

ParseStatus check_kongsberg_sentence(std::string_view text, std::string_view& body) noexcept {
  text = trim_blanks(text);
  if (text.size() < 2 || text.front() != '$') return ParseStatus::bad_frame;
  const std::size_t star = text.rfind('*');
  if (star == std::string_view::npos) return ParseStatus::missing_checksum;
  std::string_view tail = text.substr(star + 1);
  if (tail.size() < 2) return ParseStatus::missing_checksum;
  const int hi = nmea::hex_digit(tail[0]);
  const int lo = nmea::hex_digit(tail[1]);
  if (hi < 0 || lo < 0) return ParseStatus::missing_checksum;
  for (char c : tail.substr(2))
    if (c != '\\' && !blank(c)) return ParseStatus::bad_frame;
  body = text.substr(1, star - 1);
  if (nmea::checksum(body) != static_cast<std::uint8_t>(hi * 16 + lo)) return ParseStatus::bad_checksum;
  return ParseStatus::ok;
}

ParseStatus parse_kongsberg_svp(std::string_view text, KongsbergSvp& out) noexcept {
  out = KongsbergSvp{};
  if (!looks_like_kongsberg_svp(text)) return ParseStatus::bad_frame;
  std::string_view body;
  if (const ParseStatus s = check_kongsberg_sentence(text, body); s != ParseStatus::ok) return s;

  // Field 0: talker + format.
  FieldCursor f(body);
  std::string_view tag;
  (void)f.next(tag);
  std::memcpy(out.format, tag.data() + 2, 3);
  const std::string_view format(out.format, 3);
  // S02/S22 give temperature and salinity only: we compute no speed from them.
  if (format != "S00" && format != "S10" && format != "S01" && format != "S12")
    return ParseStatus::unsupported;
  out.apply_now = format[1] == '0';

  // Fields 1-6: identifier, number of points, hhmmss, dd, mm, yyyy.
  std::string_view id, count, hms, dd, mm, yyyy;
  if (!f.next(id) || !f.next(count) || !f.next(hms) || !f.next(dd) || !f.next(mm) || !f.next(yyyy))
    return ParseStatus::too_few_fields;
  const auto n = nmea::parse_int(count);
  if (!n || *n < 0 || *n > 10'000) return ParseStatus::bad_field;
  if (!hms.empty() || !dd.empty() || !mm.empty() || !yyyy.empty()) {
    const auto tod_ns = nmea::parse_time_of_day(hms);
    const auto d = nmea::parse_int(dd);
    const auto m = nmea::parse_int(mm);
    const auto y = nmea::parse_int(yyyy);
    if (!tod_ns || !d || !m || !y || *d < 1 || *d > 31 || *m < 1 || *m > 12 || *y < 1970 ||
        *y > 9999)
      return ParseStatus::bad_field;
    out.profile.t_utc_ns = model::from_civil(static_cast<int>(*y), static_cast<int>(*m),
                                             static_cast<int>(*d), 0, 0, 0) + *tod_ns;
  }

  // The points: depth, speed, temperature, salinity.
  try {
    out.profile.points.reserve(static_cast<std::size_t>(*n));
    for (long i = 0; i < *n; ++i) {
      std::string_view fd, fc, ft, fs;
      if (!f.next(fd) || !f.next(fc) || !f.next(ft) || !f.next(fs)) return ParseStatus::too_few_fields;
      model::SvpPoint p;
      const auto depth = nmea::parse_double(fd);
      const auto speed = nmea::parse_double(fc);
      if (!depth || !speed || !std::isfinite(*depth) || !std::isfinite(*speed))
        return ParseStatus::bad_field;
      p.depth_m = *depth;
      p.speed_m_s = *speed;
      if (!optional_number(ft, p.temperature_c) || !optional_number(fs, p.salinity_psu))
        return ParseStatus::bad_field;
      out.profile.points.push_back(p);
    }
  } catch (...) {
    return ParseStatus::bad_field;
  }

  // Position of the cast (optional).
  std::string_view lat, ns, lon, ew;
  if (f.next(lat) && f.next(ns) && f.next(lon) && f.next(ew)) {
    if (!lat.empty()) {
      const auto a = nmea::parse_angle(lat, ns, false);
      if (!a) return ParseStatus::bad_field;
      out.profile.lat_deg = *a;
    }
    if (!lon.empty()) {
      const auto a = nmea::parse_angle(lon, ew, true);
      if (!a) return ParseStatus::bad_field;
      out.profile.lon_deg = *a;
    }
  }
  return ParseStatus::ok;
}

}  // namespace mbemu::drivers
