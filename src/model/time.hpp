#pragma once
// UTC time inside mbemu: signed nanoseconds since the Unix epoch (1970-01-01T00:00:00Z),
// no leap seconds (as POSIX time). Every datagram codec converts at its encoder/decoder.
// All functions are pure and thread safe.

#include <cstdint>
#include <string>

namespace mbemu::model {

using UtcNs = std::int64_t;  ///< nanoseconds since the Unix epoch, UTC

constexpr UtcNs kNsPerSecond = 1'000'000'000;
constexpr UtcNs kNsPerDay = 86'400 * kNsPerSecond;

/// A broken-down UTC time. month 1-12, day 1-31, day_of_year 1-366, second 0-59 (+ fraction in ns).
struct CivilTime {
  int year = 1970;
  int month = 1;
  int day = 1;
  int day_of_year = 1;
  int hour = 0;
  int minute = 0;
  int second = 0;
  std::int64_t nanosecond = 0;  ///< 0 .. 999 999 999
};

/// Days since 1970-01-01 of a proleptic Gregorian date (valid for any int year).
[[nodiscard]] std::int64_t days_from_civil(int year, int month, int day) noexcept;
/// Breaks a time into its UTC calendar fields (floor semantics for negative times).
[[nodiscard]] CivilTime to_civil(UtcNs t_utc_ns) noexcept;
/// Builds a time from calendar fields; month/day out of range are normalised arithmetically.
[[nodiscard]] UtcNs from_civil(int year, int month, int day, int hour, int minute, int second,
                               std::int64_t nanosecond = 0) noexcept;
/// Year and day-of-year (1..366) to a time at midnight.
[[nodiscard]] UtcNs from_year_day(int year, int day_of_year) noexcept;
/// ISO 8601 with microseconds and a Z suffix, e.g. 2020-05-12T08:30:01.123456Z.
[[nodiscard]] std::string to_iso8601(UtcNs t_utc_ns);
/// Nanoseconds since the preceding UTC midnight.
[[nodiscard]] std::int64_t ns_since_midnight(UtcNs t_utc_ns) noexcept;
/// Seconds (double) between two times, b - a.
[[nodiscard]] constexpr double seconds_between(UtcNs a_utc_ns, UtcNs b_utc_ns) noexcept {
  return static_cast<double>(b_utc_ns - a_utc_ns) * 1e-9;
}
[[nodiscard]] constexpr UtcNs seconds_to_ns(double s) noexcept {
  return static_cast<UtcNs>(s * 1e9 + (s >= 0 ? 0.5 : -0.5));
}

}  // namespace mbemu::model
