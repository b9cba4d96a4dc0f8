#include "src/model/time.hpp"

#include <cstdio>

namespace mbemu::model {
namespace {

// Floor division and modulo for negative times.
constexpr std::int64_t floor_div(std::int64_t a, std::int64_t b) noexcept {
  return a / b - ((a % b != 0) && ((a < 0) != (b < 0)) ? 1 : 0);
}

}  // namespace

// Days from civil: the era-based algorithm for the proleptic Gregorian calendar
// (400-year eras of 146097 days, March-based years so that the leap day is last).
std::int64_t days_from_civil(int year, int month, int day) noexcept {
  // Normalise the month into 1..12 first.
  std::int64_t y = year + floor_div(month - 1, 12);
  const std::int64_t m = month - 1 - 12 * floor_div(month - 1, 12) + 1;
  y -= m <= 2 ? 1 : 0;
  const std::int64_t era = floor_div(y, 400);
  const std::int64_t yoe = y - era * 400;
  const std::int64_t mp = (m + 9) % 12;  // March = 0
  const std::int64_t doy = (153 * mp + 2) / 5 + day - 1;
  const std::int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

CivilTime to_civil(UtcNs t_utc_ns) noexcept {
  CivilTime c;
  const std::int64_t days = floor_div(t_utc_ns, kNsPerDay);
  std::int64_t ns_of_day = t_utc_ns - days * kNsPerDay;
  // Civil from days (inverse of days_from_civil).
  const std::int64_t z = days + 719468;
  const std::int64_t era = floor_div(z, 146097);
  const std::int64_t doe = z - era * 146097;
  const std::int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const std::int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const std::int64_t mp = (5 * doy + 2) / 153;
  const std::int64_t d = doy - (153 * mp + 2) / 5 + 1;
  const std::int64_t m = mp < 10 ? mp + 3 : mp - 9;
  const std::int64_t y = yoe + era * 400 + (m <= 2 ? 1 : 0);
  c.year = static_cast<int>(y);
  c.month = static_cast<int>(m);
  c.day = static_cast<int>(d);
  c.day_of_year = static_cast<int>(days - days_from_civil(c.year, 1, 1) + 1);
  c.hour = static_cast<int>(ns_of_day / (3600 * kNsPerSecond));
  ns_of_day -= c.hour * 3600 * kNsPerSecond;
  c.minute = static_cast<int>(ns_of_day / (60 * kNsPerSecond));
  ns_of_day -= c.minute * 60 * kNsPerSecond;
  c.second = static_cast<int>(ns_of_day / kNsPerSecond);
  c.nanosecond = ns_of_day - c.second * kNsPerSecond;
  return c;
}

UtcNs from_civil(int year, int month, int day, int hour, int minute, int second,
                 std::int64_t nanosecond) noexcept {
  return days_from_civil(year, month, day) * kNsPerDay +
         ((static_cast<std::int64_t>(hour) * 60 + minute) * 60 + second) * kNsPerSecond + nanosecond;
}

UtcNs from_year_day(int year, int day_of_year) noexcept {
  return (days_from_civil(year, 1, 1) + day_of_year - 1) * kNsPerDay;
}

std::int64_t ns_since_midnight(UtcNs t_utc_ns) noexcept {
  return t_utc_ns - floor_div(t_utc_ns, kNsPerDay) * kNsPerDay;
}

std::string to_iso8601(UtcNs t_utc_ns) {
  const CivilTime c = to_civil(t_utc_ns);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%06lldZ", c.year, c.month, c.day,
                c.hour, c.minute, c.second, static_cast<long long>(c.nanosecond / 1000));
  return buf;
}

}  // namespace mbemu::model
