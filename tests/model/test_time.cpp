#include <catch2/catch.hpp>

#include "src/model/time.hpp"

using namespace mbemu::model;

TEST_CASE("Known epochs convert to their calendar dates", "[model]") {
  CHECK(days_from_civil(1970, 1, 1) == 0);
  CHECK(days_from_civil(2000, 3, 1) == 11017);
  CHECK(days_from_civil(1969, 12, 31) == -1);
  // 2020-05-12T08:30:01.5Z is 1589272201.5 s after the epoch (date -d ... +%s).
  const UtcNs t = from_civil(2020, 5, 12, 8, 30, 1, 500'000'000);
  CHECK(t == 1589272201'500000000LL);
  const CivilTime c = to_civil(t);
  CHECK(c.year == 2020);
  CHECK(c.month == 5);
  CHECK(c.day == 12);
  CHECK(c.day_of_year == 133);
  CHECK(c.hour == 8);
  CHECK(c.minute == 30);
  CHECK(c.second == 1);
  CHECK(c.nanosecond == 500'000'000);
  CHECK(to_iso8601(t) == "2020-05-12T08:30:01.500000Z");
}

TEST_CASE("Calendar conversion round-trips across leap years and before the epoch", "[model]") {
  for (UtcNs t = from_civil(1899, 12, 31, 23, 59, 59); t < from_civil(2101, 1, 1, 0, 0, 0);
       t += 7 * kNsPerDay + 3'600'000'000'123LL) {
    const CivilTime c = to_civil(t);
    CHECK(from_civil(c.year, c.month, c.day, c.hour, c.minute, c.second, c.nanosecond) == t);
    CHECK(from_year_day(c.year, c.day_of_year) + ns_since_midnight(t) == t);
  }
  CHECK(to_civil(from_civil(2024, 12, 31, 0, 0, 0)).day_of_year == 366);
  CHECK(to_civil(from_civil(2023, 12, 31, 0, 0, 0)).day_of_year == 365);
}
