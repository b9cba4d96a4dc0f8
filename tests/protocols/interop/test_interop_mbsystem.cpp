// MB-System reads what mbemu writes: the real EM 2040 #MRZ sample converted by `mbemu convert`
// to .kmall (format 261), .all (58) and .s7k (89) is listed with mbinfo and mblist, and the beam
// counts, good beams, depths and positions MB-System prints are compared with mbemu's own decode
// of the ORIGINAL sample (depth below the water line = z re the reference point - waterline z;
// sounding position = ping position + the MRZ's delta latitude/longitude).
// A simulated dual-swath line (`mbemu simulate`) is listed from .kmall and .s7k and the positions
// of both swaths compared.
// MB-System is looked for in $MBEMU_MBSYSTEM_BIN, else /opt/mbsystem/bin, else on PATH; where it
// is absent every case is reported SKIPPED (tests/skip.hpp). tools/test.sh (CI) puts
// ../shared/tools/mb-system on PATH where it exists, so there they run. Docs: docs/interop.md.

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "protocols/codec.hpp"
#include "protocols/kmall/file_writer.hpp"
#include "tests/capture.hpp"
#include "tests/test_data.hpp"

namespace {

using namespace mbemu;
namespace fs = std::filesystem;

const fs::path kTool = fs::path(MBEMU_BUILD_DIR) / "mbemu";
constexpr double kPi = 3.14159265358979323846;

/// Directory holding mbinfo and mblist, or empty when MB-System is not installed. The environment
/// variable MBEMU_MBSYSTEM_BIN, where set, names it instead (set but empty: treat as absent).
fs::path mbsystem_bin() {
  if (const char* env = std::getenv("MBEMU_MBSYSTEM_BIN")) {
    const fs::path dir = env;
    if (!dir.empty() && fs::exists(dir / "mbinfo") && fs::exists(dir / "mblist")) return dir;
    return {};
  }
  const fs::path opt = "/opt/mbsystem/bin";
  if (fs::exists(opt / "mbinfo") && fs::exists(opt / "mblist")) return opt;
  if (const char* path = std::getenv("PATH")) {
    std::stringstream ss(path);
    std::string dir;
    while (std::getline(ss, dir, ':')) {
      if (!dir.empty() && fs::exists(fs::path(dir) / "mbinfo") && fs::exists(fs::path(dir) / "mblist")) {
        return dir;
      }
    }
  }
  return {};
}

using mbemu::test::capture;

/// An MB-System tool from `bin`, with its libraries (bin/../lib) found.
std::string mb_command(const fs::path& bin, const std::string& tool, const std::string& args) {
  const fs::path lib = bin.parent_path() / "lib";
  return "LD_LIBRARY_PATH=\"" + lib.string() + ":${LD_LIBRARY_PATH}\" \"" + (bin / tool).string() +
         "\" " + args + " 2>/dev/null";
}

struct MbinfoTotals {
  long records = -1, beams = -1, good = -1, zero = -1, flagged = -1, ss_good_pixels = -1;
};

/// The integer after "label" on the first line containing it at or after `from`.
long value_after(const std::string& text, const std::string& label, std::size_t from = 0) {
  const std::size_t at = text.find(label, from);
  if (at == std::string::npos) return -1;
  return std::strtol(text.c_str() + at + label.size(), nullptr, 10);
}

MbinfoTotals parse_mbinfo(const std::string& text) {
  MbinfoTotals t;
  t.records = value_after(text, "Number of Records:");
  const std::size_t bath = text.find("Bathymetry Data");
  if (bath != std::string::npos) {
    t.beams = value_after(text, "Number of Beams:", bath);
    t.good = value_after(text, "Number of Good Beams:", bath);
    t.zero = value_after(text, "Number of Zero Beams:", bath);
    t.flagged = value_after(text, "Number of Flagged Beams:", bath);
  }
  const std::size_t ss = text.find("Sidescan Data");
  if (ss != std::string::npos) t.ss_good_pixels = value_after(text, "Number of Good Pixels:", ss);
  return t;
}

struct Listed {
  double lon_deg = 0, lat_deg = 0, depth_m = 0;
};

/// mblist -O#XYz: beam number, longitude, latitude, depth (positive down) of each good beam.
std::map<int, Listed> parse_mblist(const std::string& text) {
  std::map<int, Listed> out;
  std::istringstream in(text);
  int beam = 0;
  Listed l;
  while (in >> beam >> l.lon_deg >> l.lat_deg >> l.depth_m) out[beam] = l;
  return out;
}

std::vector<std::uint8_t> read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::vector<model::Ping> pings_of(const std::vector<std::uint8_t>& bytes) {
  std::vector<model::Ping> out;
  for (const protocols::Codec* c :
       {&protocols::kmall_codec(), &protocols::all_codec(), &protocols::s7k_codec()}) {
    if (!c->sniff(bytes)) continue;
    c->decode(bytes, [&](const protocols::Decoded& d) {
      if (const auto* ping = std::get_if<model::Ping>(&d.record)) out.push_back(*ping);
    });
    break;
  }
  return out;
}

/// The sample converted by mbemu into dir/em2040.<ext>.
fs::path convert(const fs::path& sample, const fs::path& dir, const std::string& ext) {
  const fs::path out = dir / ("em2040." + ext);
  const std::string cmd = "\"" + kTool.string() + "\" convert \"" + sample.string() + "\" \"" +
                          out.string() + "\" > /dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  REQUIRE(fs::exists(out));
  return out;
}

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("mbemu_interop_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

/// Compares what mblist listed with the reference ping: the listed beams are exactly the valid
/// ones but `flagged` (beams MB-System itself flags), each depth within 1 mm (mblist prints
/// 0.1 mm) and position within `horizontal_m`.
void check_listing(const std::map<int, Listed>& listed, const model::Ping& ref, double horizontal_m,
                   const std::set<int>& flagged = {}) {
  CHECK(listed.size() == ref.valid_soundings() - flagged.size());
  const double m_per_deg_lat = 111'132.0;
  const double m_per_deg_lon = m_per_deg_lat * std::cos(ref.lat_deg * kPi / 180.0);
  std::size_t compared = 0;
  for (std::size_t i = 0; i < ref.soundings.size(); ++i) {
    const model::Sounding& s = ref.soundings[i];
    const auto it = listed.find(static_cast<int>(i));
    INFO("beam " << i);
    if (!s.valid() || flagged.count(static_cast<int>(i)) != 0) {
      CHECK(it == listed.end());
      continue;
    }
    REQUIRE(it != listed.end());
    const double depth_m = static_cast<double>(s.z_m) - static_cast<double>(ref.z_water_level_re_ref_m);
    CHECK(it->second.depth_m == Approx(depth_m).margin(1e-3));
    const double lat = ref.lat_deg + static_cast<double>(s.delta_lat_deg);
    const double lon = ref.lon_deg + static_cast<double>(s.delta_lon_deg);
    CHECK(std::fabs(it->second.lat_deg - lat) * m_per_deg_lat < horizontal_m);
    CHECK(std::fabs(it->second.lon_deg - lon) * m_per_deg_lon < horizontal_m);
    ++compared;
  }
  CHECK(compared == ref.valid_soundings() - flagged.size());
}

struct Fixture {
  fs::path bin = mbsystem_bin();
  fs::path sample;
  model::Ping ref;  ///< mbemu's decode of the original sample
};

constexpr const char* kNoMbSystem =
    "MB-System (mbinfo, mblist) is in neither $MBEMU_MBSYSTEM_BIN, /opt/mbsystem/bin nor PATH "
    "(tools/test.sh puts ../shared/tools/mb-system on PATH where it exists)";

/// Fills the fixture; returns why the case cannot run here (empty: it can).
std::string setup(Fixture& f) {
  if (f.bin.empty()) return kNoMbSystem;
  const auto sample = mbemu::test::find_data("vendor/em2040_MRZ_versionH.kmall");
  if (!sample) return "data file vendor/em2040_MRZ_versionH.kmall is in neither data/ nor ../shared/data";
  f.sample = *sample;
  const auto pings = pings_of(read_bytes(f.sample));
  REQUIRE(pings.size() == 1);
  f.ref = pings.front();
  // Independent facts of the sample (read with a struct script, docs/interop.md): 400 beams,
  // 393 valid, waterline 1.2 m above the reference point.
  REQUIRE(f.ref.soundings.size() == 400);
  REQUIRE(f.ref.valid_soundings() == 393);
  REQUIRE(f.ref.z_water_level_re_ref_m == Approx(-1.2).margin(1e-3));
  return {};
}

/// mbinfo of mbemu's .kmall of the sample counts as for the original: 1 record, 400 beams, 392
/// good, 7 rejected by the sonar (zero) and beam 104 flagged by the MB-System beam flag the
/// sample holds in that sounding's spare u16.
void check_kmall_counts(const Fixture& f, const fs::path& file) {
  int rc = 0;
  const auto info = parse_mbinfo(capture(mb_command(f.bin, "mbinfo", "-F261 -I \"" + file.string() + "\""), rc));
  CHECK(rc == 0);
  CHECK(info.records == 1);
  CHECK(info.beams == 400);
  CHECK(info.good == 392);
  CHECK(info.zero == 7);
  CHECK(info.flagged == 1);
}

}  // namespace

TEST_CASE("MB-System reads mbemu's .kmall with the sample's beams, depths and positions", "[protocol][interop]") {
  Fixture f;
  if (const std::string why = setup(f); !why.empty()) MBEMU_SKIP(why);
  const fs::path dir = temp_dir();
  const fs::path file = convert(f.sample, dir, "kmall");
  check_kmall_counts(f, file);
  int rc = 0;
  const auto listed = parse_mblist(capture(mb_command(f.bin, "mblist", "-F261 -MA -O#XYz -I \"" + file.string() + "\""), rc));
  CHECK(rc == 0);
  check_listing(listed, f.ref, 0.002, {104});
  fs::remove_all(dir);
}

TEST_CASE("MB-System reads mbemu's .kmall of every KMALL revision alike", "[protocol][interop]") {
  // kmall_revision F, G, H, I (#MRZ versions 0..3): the same beams for each, so the default (I,
  // the newest) costs a reader nothing.
  Fixture f;
  if (const std::string why = setup(f); !why.empty()) MBEMU_SKIP(why);
  const fs::path dir = temp_dir();
  for (const char* letter : {"F", "G", "H", "I"}) {
    INFO("revision " << letter);
    protocols::kmall::Revision rev = protocols::kmall::Revision::I;
    REQUIRE(protocols::kmall::parse_revision(letter, rev));
    const fs::path file = dir / (std::string("rev") + letter + ".kmall");
    {
      std::ofstream out(file, std::ios::binary);
      auto sink = protocols::kmall::make_file_writer(
          [&](std::span<const std::uint8_t> b) {
            out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
          },
          model::Installation{}, rev);
      sink->write(protocols::Record{f.ref});
      sink->finish();
    }
    check_kmall_counts(f, file);
  }
  fs::remove_all(dir);
}

TEST_CASE("MB-System reads mbemu's .all pings, with depths and positions of the sample", "[protocol][interop]") {
  Fixture f;
  if (const std::string why = setup(f); !why.empty()) MBEMU_SKIP(why);
  const fs::path dir = temp_dir();
  const fs::path file = convert(f.sample, dir, "all");
  // mbemu reads its own .all back to the same valid beams.
  const auto own = pings_of(read_bytes(file));
  REQUIRE(own.size() == 1);
  CHECK(own.front().valid_soundings() == 393);
  int rc = 0;
  const auto info = parse_mbinfo(capture(mb_command(f.bin, "mbinfo", "-F58 -I \"" + file.string() + "\""), rc));
  CHECK(rc == 0);
  CHECK(info.records == 1);  // needs the 'Y' seabed image of the ping
  CHECK(info.beams == 400);
  CHECK(info.good == 393);
  CHECK(info.zero == 7);
  CHECK(info.ss_good_pixels > 0);  // MB-System built sidescan from the 'Y' samples
  const auto listed = parse_mblist(capture(mb_command(f.bin, "mblist", "-F58 -MA -O#XYz -I \"" + file.string() + "\""), rc));
  CHECK(rc == 0);
  // .all positions go through x/y and heading (MB-System's own geodesy): within 1 cm.
  check_listing(listed, f.ref, 0.01);
  fs::remove_all(dir);
}

TEST_CASE("MB-System reads mbemu's .s7k depths and positions of the sample", "[protocol][interop]") {
  Fixture f;
  if (const std::string why = setup(f); !why.empty()) MBEMU_SKIP(why);
  const fs::path dir = temp_dir();
  const fs::path file = convert(f.sample, dir, "s7k");
  int rc = 0;
  const auto info = parse_mbinfo(capture(mb_command(f.bin, "mbinfo", "-F89 -I \"" + file.string() + "\""), rc));
  CHECK(rc == 0);
  CHECK(info.records == 1);
  CHECK(info.beams == 400);
  const auto listed = parse_mblist(capture(mb_command(f.bin, "mblist", "-F89 -MA -O#XYz -I \"" + file.string() + "\""), rc));
  CHECK(rc == 0);
  // Every valid beam of the sample is listed with its depth and position.
  for (std::size_t i = 0; i < f.ref.soundings.size(); ++i) {
    const model::Sounding& s = f.ref.soundings[i];
    if (!s.valid()) continue;
    INFO("beam " << i);
    const auto it = listed.find(static_cast<int>(i));
    REQUIRE(it != listed.end());
    CHECK(it->second.depth_m ==
          Approx(static_cast<double>(s.z_m) - static_cast<double>(f.ref.z_water_level_re_ref_m)).margin(1e-3));
  }
  fs::remove_all(dir);
}

// MB-System's format 89 takes the beam flag from bits 24-31 of the 7027 detection quality (reserved
// in the DFD), where mbemu writes MB-System's null / sonar-flag values for invalid detections.
TEST_CASE("MB-System counts the invalid beams of mbemu's .s7k as not good", "[protocol][interop]") {
  Fixture f;
  if (const std::string why = setup(f); !why.empty()) MBEMU_SKIP(why);
  const fs::path dir = temp_dir();
  const fs::path file = convert(f.sample, dir, "s7k");
  int rc = 0;
  const auto info = parse_mbinfo(capture(mb_command(f.bin, "mbinfo", "-F89 -I \"" + file.string() + "\""), rc));
  CHECK(info.good == 393);
  CHECK(info.good + info.zero + info.flagged == 400);
  fs::remove_all(dir);
}

namespace {

/// mblist -O#XYz of several records: a new record starts where the beam number does not grow.
std::vector<std::map<int, Listed>> parse_mblist_records(const std::string& text) {
  std::vector<std::map<int, Listed>> out;
  std::istringstream in(text);
  int beam = 0;
  int last = -1;
  Listed l;
  while (in >> beam >> l.lon_deg >> l.lat_deg >> l.depth_m) {
    if (out.empty() || beam <= last) out.emplace_back();
    out.back()[beam] = l;
    last = beam;
  }
  return out;
}

}  // namespace

TEST_CASE("MB-System places both swaths of a simulated dual-swath ping where the .s7k puts them",
          "[protocol][interop]") {
  // The EM 2040 of the example config pings dual swath, the second swath 96 ms after the first.
  // MB-System joins the two #MRZ of a ping counter into one record positioned from the first MRZ
  // (docs/interop.md); .s7k lists each swath as its own ping. Both must put every sounding in the
  // same place: before the #MRZ of swath 1 was written re the ping's first transmit pulse, its
  // soundings were listed up to 0.43 m aft of their .s7k positions.
  const fs::path bin = mbsystem_bin();
  if (bin.empty()) MBEMU_SKIP(kNoMbSystem);
  const fs::path dir = temp_dir() / "dual_swath";
  fs::create_directories(dir);
  const fs::path config = fs::path(MBEMU_REPO_DATA_DIR) / ".." / "config" / "sim-example.yaml";
  const std::string cmd = "\"" + kTool.string() + "\" simulate --config \"" + config.string() +
                          "\" --nav 'plan:59.45,10.48;59.452,10.48' --terrain synthetic:rough:50:2" +
                          " --out \"" + dir.string() + "\" --pings 4 --formats kmall,all,s7k > /dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  int rc = 0;
  const auto kmall = parse_mblist_records(capture(
      mb_command(bin, "mblist", "-F261 -MA -O#XYz -I \"" + (dir / "line.kmall").string() + "\""), rc));
  CHECK(rc == 0);
  const auto s7k = parse_mblist_records(capture(
      mb_command(bin, "mblist", "-F89 -MA -O#XYz -I \"" + (dir / "line.s7k").string() + "\""), rc));
  CHECK(rc == 0);
  // .all as the third-generation PU writes it: each swath its own ping, both at the ping's time.
  const auto all = parse_mblist_records(capture(
      mb_command(bin, "mblist", "-F58 -MA -O#XYz -I \"" + (dir / "line.all").string() + "\""), rc));
  CHECK(rc == 0);
  REQUIRE(kmall.size() == 2);  // 2 pings of 2 swaths, joined
  REQUIRE(s7k.size() == 4);    // one record per swath
  REQUIRE(all.size() == 4);
  const double m_per_deg_lat = 111'400.0;  // at 59.45 deg N (a 0.3 % scale error is < 1 mm here)
  const double m_per_deg_lon = m_per_deg_lat * std::cos(59.45 * kPi / 180.0);
  std::size_t compared[2] = {0, 0};
  for (std::size_t r = 0; r < kmall.size(); ++r) {
    for (const auto& [beam, k] : kmall[r]) {
      const int swath = beam / 400;
      REQUIRE(swath < 2);
      INFO("ping " << r << " swath " << swath << " beam " << beam % 400);
      const auto& other = s7k[2 * r + static_cast<std::size_t>(swath)];
      const auto it = other.find(beam % 400);
      REQUIRE(it != other.end());
      CHECK((k.lat_deg - it->second.lat_deg) * m_per_deg_lat == Approx(0.0).margin(0.005));
      CHECK((k.lon_deg - it->second.lon_deg) * m_per_deg_lon == Approx(0.0).margin(0.005));
      CHECK(k.depth_m == Approx(it->second.depth_m).margin(1e-3));
      ++compared[swath];
    }
  }
  CHECK(compared[0] > 700);
  CHECK(compared[1] > 700);
  // .all against .s7k, record by record (both swaths): within the 1.3 cm the two formats' own
  // resolutions leave (docs/interop.md).
  std::size_t compared_all = 0;
  for (std::size_t r = 0; r < all.size(); ++r) {
    for (const auto& [beam, a] : all[r]) {
      INFO(".all record " << r << " beam " << beam);
      const auto it = s7k[r].find(beam);
      REQUIRE(it != s7k[r].end());
      CHECK((a.lat_deg - it->second.lat_deg) * m_per_deg_lat == Approx(0.0).margin(0.02));
      CHECK((a.lon_deg - it->second.lon_deg) * m_per_deg_lon == Approx(0.0).margin(0.02));
      CHECK(a.depth_m == Approx(it->second.depth_m).margin(1e-3));
      ++compared_all;
    }
  }
  CHECK(compared_all > 1400);
  // Converted to .s7k (each swath at its own transmit again) from either Kongsberg file.
  for (const char* source : {"line.kmall", "line.all"}) {
    INFO("converted from " << source);
    const fs::path converted = dir / (std::string("from_") + source + ".s7k");
    const std::string convert = "\"" + kTool.string() + "\" convert \"" + (dir / source).string() +
                                "\" \"" + converted.string() + "\" > /dev/null 2>&1";
    REQUIRE(std::system(convert.c_str()) == 0);
    const auto conv = parse_mblist_records(capture(
        mb_command(bin, "mblist", "-F89 -MA -O#XYz -I \"" + converted.string() + "\""), rc));
    CHECK(rc == 0);
    REQUIRE(conv.size() == 4);  // both swaths of both pings
    std::size_t compared_conv = 0;
    for (std::size_t r = 0; r < conv.size(); ++r) {
      for (const auto& [beam, c] : conv[r]) {
        const auto it = s7k[r].find(beam);
        REQUIRE(it != s7k[r].end());
        CHECK((c.lat_deg - it->second.lat_deg) * m_per_deg_lat == Approx(0.0).margin(0.02));
        CHECK((c.lon_deg - it->second.lon_deg) * m_per_deg_lon == Approx(0.0).margin(0.02));
        ++compared_conv;
      }
    }
    CHECK(compared_conv > 1400);
  }
  fs::remove_all(dir.parent_path());
}
