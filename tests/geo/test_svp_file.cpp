#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "src/geo/svp_file.hpp"
#include "src/model/config_error.hpp"

using mbemu::geo::parse_svp;
using mbemu::model::ConfigError;

namespace {

// The ConfigError's line for bad text, or -1 where it parsed.
int error_line(const std::string& text, const std::string& name, std::string* what = nullptr) {
  try {
    (void)parse_svp(text, name);
  } catch (const ConfigError& e) {
    if (what) *what = e.what();
    return e.line();
  }
  return -1;
}

}  // namespace

TEST_CASE("A CSV profile with header and comments parses to its points", "[geo]") {
  const auto svp = parse_svp("# CTD cast\ndepth_m,speed_m_s\n0,1500.5\n10,1498.25\n\n# deep\n250.5,1490\n",
                             "cast.csv");
  REQUIRE(svp.points.size() == 3);
  CHECK(svp.points[0].depth_m == 0.0);
  CHECK(svp.points[1].speed_m_s == 1498.25);
  CHECK(svp.points[2].depth_m == 250.5);
  const auto layers = mbemu::geo::to_layers(svp);
  CHECK(layers.depth_m().size() == 3);
}

TEST_CASE("A Kongsberg .asvp profile parses with its time and position", "[geo]") {
  const std::string text =
      "( SoundVelocity  1.0 0 201307191538 59.43033333 10.49133333 -1 0 0 mbemu NSP P 3 )\n"
      "0.00 1484.78\n5.00 1483.10\n40.00 1479.5\n";
  const auto svp = parse_svp(text, "profile.asvp");
  REQUIRE(svp.points.size() == 3);
  CHECK(svp.points[2].speed_m_s == 1479.5);
  CHECK(svp.lat_deg == Approx(59.43033333));
  CHECK(svp.lon_deg == Approx(10.49133333));
  CHECK(svp.t_utc_ns == mbemu::model::from_civil(2013, 7, 19, 15, 38, 0));
}

TEST_CASE("A CARIS .svp profile parses its first section only", "[geo]") {
  const std::string text =
      "[SVP_VERSION_2]\nprofile.svp\n"
      "Section 2013-200 15:38:00 59:25:49.20 -010:29:28.80\n"
      "0.0 1484.78\n5.0 1483.10\n"
      "Section 2013-200 18:00:00 59:25:49.20 -010:29:28.80\n"
      "0.0 1400.0\n5.0 1400.0\n9.0 1400.0\n";
  const auto svp = parse_svp(text, "profile.svp");
  REQUIRE(svp.points.size() == 2);
  CHECK(svp.points[1].speed_m_s == 1483.10);
  CHECK(svp.lat_deg == Approx(59.0 + 25.0 / 60 + 49.2 / 3600));
  CHECK(svp.lon_deg == Approx(-(10.0 + 29.0 / 60 + 28.8 / 3600)));
  // Day 200 of 2013 is 19 July.
  CHECK(svp.t_utc_ns == mbemu::model::from_civil(2013, 7, 19, 15, 38, 0));
}

TEST_CASE("A CARIS section whose date or time is out of range is rejected with its line", "[geo]") {
  // Found by fuzzing (fuzz/regressions/svp_file/): the year went unchecked into the day count,
  // whose conversion to nanoseconds overflowed (undefined behaviour), and atoi/sscanf overflowed
  // on long digit runs. Each case: the section line, then two valid points.
  const auto caris = [](const std::string& section) {
    return "[SVP_VERSION_2]\nprofile.svp\n" + section + "\n0.0 1484.78\n5.0 1483.10\n";
  };
  for (const std::string section :
       {"Section 9999999-001 12:00:00", "Section 2013-999 12:00:00", "Section 2013-000 12:00:00",
        "Section 2013-200 24:00:00", "Section 2013-200 12:61:00", "Section 2013-200 99999999999:00:00",
        "Section -703092-001 00:00:00", "Section 20x3-200 12:00:00", "Section 2013-2o0 12:00:00"}) {
    std::string what;
    CAPTURE(section);
    CHECK(error_line(caris(section), "p.svp", &what) == 3);
    CHECK(what.find("Section") != std::string::npos);
  }
  // The limits themselves and a time of hours only are accepted.
  CHECK(error_line(caris("Section 1900-001 00:00:00"), "p.svp") == -1);
  CHECK(error_line(caris("Section 2200-366 23:59:60"), "p.svp") == -1);
  CHECK(parse_svp(caris("Section 2013-200 15"), "p.svp").t_utc_ns ==
        mbemu::model::from_civil(2013, 7, 19, 15, 0, 0));
}

TEST_CASE("An .asvp header whose date is out of range is rejected with its line", "[geo]") {
  // Found by fuzzing (fuzz/regressions/svp_file/): year 0 (from non-digits) overflowed the
  // conversion to nanoseconds (undefined behaviour).
  const auto asvp = [](const std::string& date) {
    return "( SoundVelocity 1.0 0 " + date + " 59.4 10.5 -1 0 0 mbemu NSP P 2 )\n0 1500\n10 1501\n";
  };
  for (const std::string date : {"abcd07191538", "000007191538", "201313191538", "201307321538",
                                 "201307192438", "201307191560", "-20107191538"}) {
    std::string what;
    CAPTURE(date);
    CHECK(error_line(asvp(date), "p.asvp", &what) == 1);
    CHECK(what.find("date") != std::string::npos);
  }
  CHECK(parse_svp(asvp("201307191538"), "p.asvp").t_utc_ns ==
        mbemu::model::from_civil(2013, 7, 19, 15, 38, 0));
}

TEST_CASE("Bad profiles are rejected with the file and line of the fault", "[geo]") {
  std::string what;
  CHECK(error_line("depth_m,speed_m_s\n0,1500\n10,1499\n10,1498\n", "a.csv", &what) == 4);
  CHECK(what.find("a.csv:4") != std::string::npos);
  CHECK(error_line("depth_m,speed_m_s\n0,1500\n20,1499\n15,1498\n", "a.csv") == 4);
  CHECK(error_line("depth_m,speed_m_s\n0,1500\n10,1900\n", "a.csv", &what) == 3);
  CHECK(what.find("speed") != std::string::npos);
  CHECK(error_line("depth_m,speed_m_s\n0,1200\n10,1500\n", "a.csv") == 2);
  CHECK(error_line("depth_m,speed_m_s\n0,1500\n", "a.csv") == 2);
  CHECK(error_line("depth_m,speed_m_s\n", "a.csv") == 0);
  CHECK(error_line("depth_m,speed_m_s\n0,1500\n5,nan\n", "a.csv") == 3);
  CHECK(error_line("depth_m,speed_m_s\n0,1500\n5,fast\n", "a.csv") == 3);
  CHECK(error_line("depth_m,speed_m_s\n0,1500\nnot a row at all\n", "a.csv") == 3);
  CHECK(error_line("( SoundVelocity 1.0 0 201307191538 59 10 -1 0 0 x y P 2 )\n0 1500\n-3 1500\n",
                   "b.asvp") == 3);
}

TEST_CASE("A missing SVP file is reported with its path", "[geo]") {
  try {
    (void)mbemu::geo::load_svp("/nonexistent/cast.csv");
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()).find("/nonexistent/cast.csv") != std::string::npos);
  }
}
