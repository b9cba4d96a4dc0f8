#include "src/geo/svp_file.hpp"

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>

#include "src/model/config_error.hpp"

namespace mbemu::geo {
namespace {

using model::ConfigError;

constexpr double kMinSpeed_m_s = 1300.0;
constexpr double kMaxSpeed_m_s = 1800.0;

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool iequals_prefix(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[i])) != std::tolower(static_cast<unsigned char>(prefix[i])))
      return false;
  return true;
}

// Splits on commas, semicolons, tabs and spaces (empty fields between commas are kept as empty).
std::vector<std::string> fields_of(std::string_view line) {
  std::vector<std::string> out;
  const bool has_comma = line.find(',') != std::string_view::npos ||
                         line.find(';') != std::string_view::npos;
  std::string cur;
  for (char ch : line) {
    const bool sep = has_comma ? (ch == ',' || ch == ';') : std::isspace(static_cast<unsigned char>(ch)) != 0;
    if (sep) {
      if (has_comma || !cur.empty()) out.push_back(std::string(trim(cur)));
      cur.clear();
    } else {
      cur.push_back(ch);
    }
  }
  if (has_comma || !cur.empty()) out.push_back(std::string(trim(cur)));
  return out;
}

// A number filling the whole field, or nullopt.
bool parse_number(const std::string& field, double& out) {
  if (field.empty()) return false;
  char* end = nullptr;
  out = std::strtod(field.c_str(), &end);
  return end == field.c_str() + field.size();
}

// A whole field as an int in [lo, hi], or nullopt (no number, other characters, out of range).
std::optional<int> int_in_range(std::string_view field, int lo, int hi) {
  int v = 0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
  if (ec != std::errc{} || end != field.data() + field.size() || v < lo || v > hi) return std::nullopt;
  return v;
}

// An .asvp header's "YYYYMMDDhhmm" as UTC. Throws ConfigError (key "date") for digits that are
// no date: year 1900-2200 (what UtcNs holds with room), month, day and time within their ranges.
model::UtcNs asvp_time_utc_ns(std::string_view dt, const std::string& name, int line_no) {
  const auto yy = int_in_range(dt.substr(0, 4), 1900, 2200), mo = int_in_range(dt.substr(4, 2), 1, 12),
             dd = int_in_range(dt.substr(6, 2), 1, 31), hh = int_in_range(dt.substr(8, 2), 0, 23),
             mi = int_in_range(dt.substr(10, 2), 0, 59);
  if (!yy || !mo || !dd || !hh || !mi)
    throw ConfigError(name, line_no, "date", "expected the date-time as YYYYMMDDhhmm (years 1900-2200)");
  return model::from_civil(*yy, *mo, *dd, *hh, *mi, 0);
}

struct PointLine {
  model::SvpPoint point;
  int line = 0;
};

// Checks the points in order, naming the file line of the first bad one.
void check_points(const std::vector<PointLine>& pts, const std::string& name) {
  if (pts.size() < 2)
    throw ConfigError(name, pts.empty() ? 0 : pts.back().line, "",
                      "a sound velocity profile needs at least 2 points, found " + std::to_string(pts.size()));
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const model::SvpPoint& p = pts[k].point;
    if (!std::isfinite(p.depth_m)) throw ConfigError(name, pts[k].line, "depth_m", "depth is not a finite number");
    if (!std::isfinite(p.speed_m_s)) throw ConfigError(name, pts[k].line, "speed_m_s", "speed is not a finite number");
    if (p.speed_m_s < kMinSpeed_m_s || p.speed_m_s > kMaxSpeed_m_s) {
      std::ostringstream os;
      os << "speed " << p.speed_m_s << " m/s is outside " << kMinSpeed_m_s << "-" << kMaxSpeed_m_s << " m/s";
      throw ConfigError(name, pts[k].line, "speed_m_s", os.str());
    }
    if (k > 0 && !(p.depth_m > pts[k - 1].point.depth_m)) {
      std::ostringstream os;
      os << "depth " << p.depth_m << " m does not increase (previous " << pts[k - 1].point.depth_m << " m)";
      throw ConfigError(name, pts[k].line, "depth_m", os.str());
    }
  }
}

model::SoundVelocityProfile finish(std::vector<PointLine>& pts, model::SoundVelocityProfile svp,
                                   const std::string& name) {
  check_points(pts, name);
  svp.points.reserve(pts.size());
  for (const PointLine& p : pts) svp.points.push_back(p.point);
  return svp;
}

// Reads "depth speed [temperature salinity]" rows. Returns false for a line that is not such a row.
bool parse_point_row(const std::string& line, int line_no, const std::string& name, PointLine& out) {
  const std::vector<std::string> f = fields_of(line);
  if (f.size() < 2) return false;
  double d = 0.0;
  double c = 0.0;
  const bool d_ok = parse_number(f[0], d);
  const bool c_ok = parse_number(f[1], c);
  if (!d_ok && !c_ok) return false;
  if (!d_ok) throw ConfigError(name, line_no, "depth_m", "'" + f[0] + "' is not a number");
  if (!c_ok) throw ConfigError(name, line_no, "speed_m_s", "'" + f[1] + "' is not a number");
  out.point.depth_m = d;
  out.point.speed_m_s = c;
  double extra = 0.0;
  if (f.size() > 2 && parse_number(f[2], extra)) out.point.temperature_c = extra;
  if (f.size() > 3 && parse_number(f[3], extra)) out.point.salinity_psu = extra;
  out.line = line_no;
  return true;
}

// CSV: optional header line naming the columns, '#' comments, rows depth_m,speed_m_s[,...].
model::SoundVelocityProfile parse_csv(std::istream& in, const std::string& name) {
  std::vector<PointLine> pts;
  std::string line;
  int line_no = 0;
  bool seen_header = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    PointLine p;
    if (parse_point_row(std::string(t), line_no, name, p)) {
      pts.push_back(p);
    } else if (!seen_header && pts.empty()) {
      seen_header = true;  // a header line such as "depth_m,speed_m_s"
    } else {
      throw ConfigError(name, line_no, "", "expected 'depth_m,speed_m_s', found '" + std::string(t) + "'");
    }
  }
  return finish(pts, {}, name);
}

// Kongsberg .asvp: "( SoundVelocity 1.0 0 YYYYMMDDhhmm lat lon radius ... n )" then "depth speed".
model::SoundVelocityProfile parse_asvp(std::istream& in, const std::string& name) {
  model::SoundVelocityProfile svp;
  std::vector<PointLine> pts;
  std::string line;
  int line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view t = trim(line);
    if (t.empty()) continue;
    if (!header) {
      if (t.front() != '(' || t.find("SoundVelocity") == std::string_view::npos)
        throw ConfigError(name, line_no, "", "an .asvp file starts with '( SoundVelocity ...' ");
      std::vector<std::string> f = fields_of(std::string(t.substr(1)));
      // f[0] = SoundVelocity, f[1] version, f[2] 0, f[3] date-time, f[4] lat, f[5] lon.
      if (f.size() > 5) {
        const std::string& dt = f[3];
        if (dt.size() >= 12) svp.t_utc_ns = asvp_time_utc_ns(dt, name, line_no);
        double v = 0.0;
        if (parse_number(f[4], v)) svp.lat_deg = v;
        if (parse_number(f[5], v)) svp.lon_deg = v;
      }
      header = true;
      continue;
    }
    PointLine p;
    if (!parse_point_row(std::string(t), line_no, name, p))
      throw ConfigError(name, line_no, "", "expected 'depth speed', found '" + std::string(t) + "'");
    pts.push_back(p);
  }
  return finish(pts, svp, name);
}

// "dd:mm:ss.ss" (signed) to degrees.
bool parse_dms(const std::string& s, double& deg) {
  double parts[3] = {0, 0, 0};
  std::size_t n = 0;
  std::string cur;
  for (char ch : s + ":") {
    if (ch == ':') {
      if (n >= 3 || !parse_number(cur, parts[n])) return false;
      ++n;
      cur.clear();
    } else {
      cur.push_back(ch);
    }
  }
  const bool negative = !s.empty() && s.front() == '-';
  deg = std::fabs(parts[0]) + parts[1] / 60.0 + parts[2] / 3600.0;
  if (negative) deg = -deg;
  return true;
}

// A CARIS section's "YYYY-DDD" (day of year; "YYYY" alone is day 1) and "hh[:mm[:ss]]" as UTC.
// Throws ConfigError (key "Section") for fields that are no date or time: the year must lie in
// 1900-2200 (what UtcNs holds with room), the day in 1-366, the time within a day.
model::UtcNs section_time_utc_ns(std::string_view date, std::string_view time, const std::string& name,
                                 int line_no) {
  const std::string_view day_text = date.size() > 5 ? date.substr(5) : std::string_view("1");
  const auto year = int_in_range(date.substr(0, 4), 1900, 2200);
  const auto doy = int_in_range(day_text, 1, 366);
  std::array<std::optional<int>, 3> hms{0, 0, 0};
  constexpr std::array<int, 3> kMax{23, 59, 60};
  for (std::size_t k = 0; k < hms.size() && !time.empty(); ++k) {
    const std::size_t colon = time.find(':');
    hms[k] = int_in_range(time.substr(0, colon), 0, kMax[k]);
    time = colon == std::string_view::npos ? std::string_view() : time.substr(colon + 1);
  }
  if (!year || !doy || !hms[0] || !hms[1] || !hms[2] || (date.size() > 4 && date[4] != '-'))
    throw ConfigError(name, line_no, "Section",
                      "expected the date as YYYY-DDD (1900-2200, day 1-366) and the time as hh:mm:ss");
  return model::from_year_day(*year, *doy) +
         ((*hms[0] * 60LL + *hms[1]) * 60LL + *hms[2]) * model::kNsPerSecond;
}

// CARIS .svp: "[SVP_VERSION_2]", a file name line, then sections
// "Section YYYY-DDD hh:mm:ss lat lon" each followed by "depth speed" rows. Only the first section.
model::SoundVelocityProfile parse_caris(std::istream& in, const std::string& name) {
  model::SoundVelocityProfile svp;
  std::vector<PointLine> pts;
  std::string line;
  int line_no = 0;
  bool in_section = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '[') continue;
    if (iequals_prefix(t, "Section")) {
      if (in_section) break;  // first section only
      in_section = true;
      const std::vector<std::string> f = fields_of(std::string(t));
      if (f.size() >= 3) svp.t_utc_ns = section_time_utc_ns(f[1], f[2], name, line_no);
      double v = 0.0;
      if (f.size() >= 5 && parse_dms(f[3], v)) svp.lat_deg = v;
      if (f.size() >= 5 && parse_dms(f[4], v)) svp.lon_deg = v;
      continue;
    }
    if (!in_section) continue;  // the file-name line
    PointLine p;
    if (!parse_point_row(std::string(t), line_no, name, p))
      throw ConfigError(name, line_no, "", "expected 'depth speed', found '" + std::string(t) + "'");
    pts.push_back(p);
  }
  if (!in_section) throw ConfigError(name, line_no, "", "no 'Section' found in the CARIS .svp file");
  return finish(pts, svp, name);
}

bool ends_with_ci(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && iequals_prefix(std::string_view(s).substr(s.size() - suffix.size()), suffix);
}

}  // namespace

model::SoundVelocityProfile parse_svp(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  const std::string_view head = trim(std::string_view(text).substr(0, 64));
  if (ends_with_ci(name, ".asvp") || (!head.empty() && head.front() == '(')) return parse_asvp(in, name);
  if (ends_with_ci(name, ".svp") || iequals_prefix(head, "[SVP_VERSION")) return parse_caris(in, name);
  return parse_csv(in, name);
}

model::SoundVelocityProfile load_svp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, "", "cannot open the sound velocity profile");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_svp(text.str(), path);
}

void validate_svp(const model::SoundVelocityProfile& svp, const std::string& name) {
  std::vector<PointLine> pts;
  pts.reserve(svp.points.size());
  for (std::size_t k = 0; k < svp.points.size(); ++k)
    pts.push_back({svp.points[k], static_cast<int>(k + 1)});
  check_points(pts, name);  // "line" is the 1-based point number here
}

core::SvpLayers to_layers(const model::SoundVelocityProfile& svp) {
  std::vector<double> depth_m;
  std::vector<double> speed_m_s;
  depth_m.reserve(svp.points.size());
  speed_m_s.reserve(svp.points.size());
  for (const model::SvpPoint& p : svp.points) {
    depth_m.push_back(p.depth_m);
    speed_m_s.push_back(p.speed_m_s);
  }
  return core::SvpLayers(depth_m, speed_m_s);
}

}  // namespace mbemu::geo
