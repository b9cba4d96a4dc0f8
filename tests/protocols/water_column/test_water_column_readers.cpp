// Independent readers accept every water-column record mbemu writes (issue 11's acceptance):
// recordings of a few pings, each with its fan of water column (the synthetic fixture), written
// through the codecs as the daemon's recorder writes them (.kmall + .kmwcd, .all + .wcd, .s7k):
//  - MB-System (../shared/tools/mb-system): `mbinfo -N` counts the .wcd's water-column records
//    (format 58); it reads every 7018 of the .s7k as part of its ping (89) and every #MWC of a
//    .kmall as part of its ping (261: MB-System needs the #MRZ, so a .kmwcd alone lists nothing);
//    `mbcopy` reads each file whole;
//  - kmall.py (../shared/tools/kmall/read-all.py) reads every #MWC without an error;
//  - Teledyne's pyread7k (../shared/tools/pyread7k/read-all.py) reads every 7018 and decodes
//    its amplitudes, paired with the 7000 / 7004 of its ping.
// `mbemu convert` carries the water column .kmall -> .all -> .s7k -> .kmall through the model.
// Each reader that is absent makes its case SKIPPED (tests/skip.hpp). MBEMU_WC_KEEP=1 keeps the
// files (their directory is printed).

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <functional>
#include <span>
#include <utility>
#include <iostream>
#include <string>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/kmall/file_writer.hpp"
#include "protocols/kmall/format.hpp"
#include "protocols/s7k/file.hpp"
#include "tests/capture.hpp"
#include "tests/protocols/s7k/s7k_test_util.hpp"
#include "tests/protocols/water_column/water_column_fixture.hpp"
#include "tests/skip.hpp"

namespace {

using namespace mbemu;
namespace fs = std::filesystem;

const fs::path kShared = fs::path(MBEMU_SHARED_DATA_DIR).parent_path();
constexpr std::uint32_t kPings = 4;

using mbemu::test::capture;

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

/// Writes `records` through a writer into `path`.
void write_file(const fs::path& path, const std::function<std::unique_ptr<protocols::RecordSink>(
                                          std::function<void(std::span<const std::uint8_t>)>)>& make,
                const std::vector<protocols::Record>& records) {
  std::ofstream f(path, std::ios::binary);
  auto sink = make([&](std::span<const std::uint8_t> b) {
    f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  });
  for (const auto& r : records) sink->write(r);
  sink->finish();
  f.close();
  if (const auto& rw = sink->start_rewrite(); !rw.empty()) {
    std::fstream u(path, std::ios::in | std::ios::out | std::ios::binary);
    u.write(reinterpret_cast<const char*>(rw.data()), static_cast<std::streamsize>(rw.size()));
  }
}

/// The recordings of one short line: pings with their water column, in the three formats.
struct Recordings {
  fs::path dir;
  fs::path kmall, kmwcd, all, wcd, s7k;
  fs::path kmall_with_mwc;  ///< each #MWC right after its #MRZ (as `mbemu convert` writes)
  Recordings() {
    dir = fs::temp_directory_path() / ("mbemu-wc-readers-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    kmall = dir / "0000_20200512_083001_MBEMU.kmall";
    kmwcd = dir / "0000_20200512_083001_MBEMU.kmwcd";
    all = dir / "0000_20200512_083001_MBEMU.all";
    wcd = dir / "0000_20200512_083001_MBEMU.wcd";
    s7k = dir / "0000_20200512_083001_MBEMU.s7k";
    kmall_with_mwc = dir / "converted.kmall";
    // An EM 2040 (Kongsberg readers refuse other model numbers in .kmall / .all).
    model::Installation inst = test7k::make_installation();
    inst.model_number = 2040;
    inst.model_name = "EM2040";
    std::vector<protocols::Record> pings, fans;
    for (std::uint32_t k = 1; k <= kPings; ++k) {
      model::Ping p = test7k::make_ping(k, 32, k);
      p.model_number = 2040;
      test::WaterColumnShape shape;
      shape.beams = p.soundings.size();
      shape.ping_counter = p.ping_counter;
      shape.phase = model::WaterColumnPhase::bits8;
      shape.seabed_samples = 40;  // small records: they also seed the fuzz corpus
      shape.max_samples = 120;
      model::WaterColumn wc = test::synthetic_water_column(shape);
      wc.t_utc_ns = p.t_utc_ns;
      wc.model_number = p.model_number;
      wc.serial_number = p.serial_number;
      wc.sample_rate_hz = p.sample_rate_hz;
      pings.emplace_back(p);
      fans.emplace_back(std::move(wc));
    }
    std::vector<protocols::Record> mixed;
    for (std::size_t i = 0; i < pings.size(); ++i) {
      mixed.push_back(pings[i]);
      mixed.push_back(fans[i]);
    }
    using Out = std::function<void(std::span<const std::uint8_t>)>;
    auto kmall_writer = [&](Out out) {
      return protocols::kmall::make_file_writer(std::move(out), inst, protocols::kmall::kDefaultRevision);
    };
    auto all_writer = [&](Out out) { return protocols::all_codec().make_writer(std::move(out), inst); };
    auto s7k_writer = [&](Out out) { return protocols::s7k_codec().make_writer(std::move(out), inst); };
    write_file(kmall, kmall_writer, pings);
    write_file(kmwcd, kmall_writer, fans);
    write_file(all, all_writer, pings);
    write_file(wcd, all_writer, fans);
    write_file(s7k, s7k_writer, mixed);
    write_file(kmall_with_mwc, kmall_writer, mixed);
  }
  ~Recordings() {
    if (std::getenv("MBEMU_WC_KEEP") != nullptr) {
      std::cout << "kept " << dir << '\n';
      return;
    }
    fs::remove_all(dir);
  }
};

fs::path mbsystem_bin() {
  if (const char* env = std::getenv("MBEMU_MBSYSTEM_BIN")) return env;
  return kShared / "tools" / "mb-system" / "bin";
}

std::string mb(const std::string& tool, const std::string& args, int& rc) {
  const fs::path bin = mbsystem_bin();
  return capture("LD_LIBRARY_PATH='" + (bin.parent_path() / "lib").string() + "':${LD_LIBRARY_PATH} '" +
                     (bin / tool).string() + "' " + args + " 2>&1",
                 rc);
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// mbinfo's "Number of Records:", -1 when absent.
long records_of(const std::string& text) {
  const std::string label = "Number of Records:";
  const std::size_t at = text.find(label);
  return at == std::string::npos ? -1 : std::strtol(text.c_str() + at + label.size(), nullptr, 10);
}

/// The count mbinfo -N prints for water-column records ("... Water Column ...: N"), -1 if none.
long water_column_count(const std::string& text) {
  std::size_t at = 0;
  while ((at = text.find('\n', at)) != std::string::npos) {
    ++at;
    const std::size_t end = text.find('\n', at);
    const std::string line = text.substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (line.find("Water Column") != std::string::npos || line.find("water column") != std::string::npos) {
      const std::size_t colon = line.rfind(':');
      if (colon != std::string::npos) return std::strtol(line.c_str() + colon + 1, nullptr, 10);
    }
  }
  return -1;
}

}  // namespace

TEST_CASE("MB-System reads every water-column record of .wcd, .s7k and .kmall", "[protocol][interop]") {
  if (!fs::exists(mbsystem_bin() / "mbinfo")) MBEMU_SKIP("MB-System is not in " << mbsystem_bin());
  int rc = 0;
  (void)mb("mbinfo", "-h", rc);
  if (rc != 0) MBEMU_SKIP("MB-System's mbinfo does not run here (source ../shared/tools/mb-system/env.sh)");
  const Recordings r;
  // Format 58: the .wcd's 'k' are water-column records of their own, counted by mbinfo -N.
  std::string info = mb("mbinfo", "-F58 -I " + quoted(r.wcd) + " -N", rc);
  INFO(info);
  CHECK(rc == 0);
  CHECK(water_column_count(info) == static_cast<long>(kPings));
  // Format 89: a 7018 belongs to its ping (MB-System's ping records); each one is read, and the
  // pings are all there.
  info = mb("mbinfo", "-F89 -I " + quoted(r.s7k) + " -N --debug-record-types", rc);
  CHECK(rc == 0);
  CHECK(occurrences(info, "R7KRECID_Beamformed 7018") == kPings);
  CHECK(records_of(info) == static_cast<long>(kPings));
  // Format 261: MB-System returns #MWC as part of the survey ping ("not MB_DATA_WATER_COLUMN
  // because for this format water column is returned as part of the survey ping"), so it needs
  // the ping's #MRZ: the .kmall with each #MWC after its #MRZ (what `mbemu convert` writes) reads
  // as every ping, without a problem notice. (A .kmwcd alone has no #MRZ: MB-System lists
  // nothing of it, for SIS files as for these.)
  info = mb("mbinfo", "-F261 -I " + quoted(r.kmall_with_mwc) + " -N", rc);
  CHECK(rc == 0);
  CHECK(records_of(info) == static_cast<long>(kPings));
  CHECK(info.find("PN:") == std::string::npos);
  // mbcopy reads each file whole (and keeps the 7018s).
  struct Case {
    fs::path file;
    int format;
  };
  for (const Case& c : {Case{r.wcd, 58}, Case{r.s7k, 89}, Case{r.kmall_with_mwc, 261}}) {
    const fs::path copy = r.dir / ("copy_" + c.file.filename().string());
    const std::string f = std::to_string(c.format);
    const std::string out = mb("mbcopy", "-F" + f + "/" + f + " -I " + quoted(c.file) + " -O " + quoted(copy), rc);
    INFO(c.file.filename().string() << ": " << out);
    CHECK(rc == 0);
    CHECK(fs::exists(copy));
  }
  const fs::path s7k_copy = r.dir / ("copy_" + r.s7k.filename().string());
  info = mb("mbinfo", "-F89 -I " + quoted(s7k_copy) + " --debug-record-types", rc);
  CHECK(occurrences(info, "R7KRECID_Beamformed 7018") == kPings);
}

TEST_CASE("kmall.py reads every #MWC of the .kmwcd without an error", "[protocol][interop]") {
  const fs::path script = kShared / "tools" / "kmall" / "read-all.py";
  if (!fs::exists(script)) MBEMU_SKIP("kmall.py is not in " << script.parent_path());
  int rc = 0;
  (void)capture("/usr/bin/python3 -c 'import numpy, pandas, pyproj, scipy' 2>&1", rc);
  if (rc != 0) MBEMU_SKIP("kmall.py's Python modules are not installed (run " << (script.parent_path() / "run.sh") << ")");
  const Recordings r;
  const std::string out = capture("/usr/bin/python3 " + quoted(script) + " " + quoted(r.kmwcd) + " 2>&1", rc);
  INFO(out);
  CHECK(rc == 0);
  CHECK(out.find("\"MWC\": " + std::to_string(kPings)) != std::string::npos);
  CHECK(out.find("\"errors\": []") != std::string::npos);
}

TEST_CASE("pyread7k reads every 7018 of the .s7k and decodes its amplitudes", "[protocol][interop]") {
  const fs::path script = kShared / "tools" / "pyread7k" / "read-all.py";
  if (!fs::exists(script)) MBEMU_SKIP("pyread7k is not in " << script.parent_path());
  int rc = 0;
  (void)capture("/usr/bin/python3 -c 'import numpy, geopy, psutil' 2>&1", rc);
  if (rc != 0) MBEMU_SKIP("pyread7k's Python modules are not installed (run " << (script.parent_path() / "run.sh") << ")");
  const Recordings r;
  const std::string out = capture("/usr/bin/python3 " + quoted(script) + " " + quoted(r.s7k) + " 2>&1", rc);
  INFO(out);
  CHECK(rc == 0);
  CHECK(out.find("\"beamformed\": " + std::to_string(kPings)) != std::string::npos);
  CHECK(out.find("\"errors\": {}") != std::string::npos);
}

TEST_CASE("mbemu convert carries the water column through .kmall, .all and .s7k", "[protocol][tools]") {
  const fs::path tool = fs::path(MBEMU_BUILD_DIR) / "mbemu";
  if (!fs::exists(tool)) MBEMU_SKIP(tool << " not built");
  const Recordings r;
  // Fans of the original, by ping counter.
  auto fans_of = [](const fs::path& file) {
    std::ifstream f(file, std::ios::binary);
    const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
    std::vector<model::WaterColumn> out;
    const protocols::Codec* codec = protocols::detect_codec(bytes);
    REQUIRE(codec != nullptr);
    codec->decode(bytes, [&](const protocols::Decoded& d) {
      if (const auto* wc = std::get_if<model::WaterColumn>(&d.record)) out.push_back(*wc);
    });
    return out;
  };
  const std::vector<model::WaterColumn> original = fans_of(r.kmall_with_mwc);
  REQUIRE(original.size() == kPings);
  fs::path from = r.kmall_with_mwc;
  for (const char* ext : {".all", ".s7k", ".kmall"}) {
    const fs::path to = r.dir / (std::string("leg") + ext);
    int rc = 0;
    const std::string out = capture("'" + tool.string() + "' convert " + quoted(from) + " " + quoted(to) + " 2>&1", rc);
    INFO(from.filename().string() << " -> " << to.filename().string() << ": " << out);
    REQUIRE(rc == 0);
    const std::vector<model::WaterColumn> got = fans_of(to);
    REQUIRE(got.size() == kPings);
    for (std::size_t p = 0; p < kPings; ++p) {
      CHECK(got[p].ping_counter == original[p].ping_counter);
      REQUIRE(got[p].beams.size() == original[p].beams.size());
      // Every sample of every beam at its range, within two 0.5 dB steps (0.5 dB rounding, then
      // the 7k magnitude's, then 0.5 dB again).
      int worst = 0;
      for (std::size_t i = 0; i < original[p].beams.size(); ++i) {
        const model::WaterColumnBeam& a = original[p].beams[i];
        const model::WaterColumnBeam& b = got[p].beams[i];
        REQUIRE(b.start_range_samples <= a.start_range_samples);
        const std::uint32_t shift = a.start_range_samples - b.start_range_samples;
        REQUIRE(b.num_samples >= a.num_samples + shift);
        for (std::uint32_t k = 0; k < a.num_samples; ++k)
          worst = std::max(worst, std::abs(original[p].amplitude_cdb[a.first_sample + k] -
                                           got[p].amplitude_cdb[b.first_sample + shift + k]));
      }
      CHECK(worst <= 50);
    }
    from = to;
  }
}
