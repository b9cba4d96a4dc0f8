#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>

#include "protocols/codec.hpp"
#include "protocols/s7k/file.hpp"
#include "tests/protocols/s7k/s7k_test_util.hpp"
#include "tests/test_data.hpp"

using namespace mbemu;
using namespace mbemu::protocols;
using namespace mbemu::protocols::s7k;

namespace {

template <typename T>
T at(const std::vector<std::uint8_t>& b, std::size_t off) {
  T v{};
  std::memcpy(&v, b.data() + off, sizeof(T));
  return v;
}

std::vector<std::uint8_t> write_file(const std::vector<Record>& records,
                                     const model::Installation& inst = test7k::make_installation()) {
  std::vector<std::uint8_t> file;
  auto sink = s7k_codec().make_writer(
      [&](std::span<const std::uint8_t> b) { file.insert(file.end(), b.begin(), b.end()); }, inst);
  for (const Record& r : records) sink->write(r);
  sink->finish();
  return file;
}

std::vector<Decoded> decode_all(std::span<const std::uint8_t> bytes) {
  std::vector<Decoded> out;
  s7k_codec().decode(bytes, [&](const Decoded& d) { out.push_back(d); });
  return out;
}

std::vector<Record> sample_records() {
  std::vector<Record> r;
  r.emplace_back(test7k::make_attitude(test7k::kT0 - 500'000'000, 25));
  r.emplace_back(test7k::make_position(test7k::kT0 - 100'000'000));
  model::SurfaceSoundSpeed ss;
  ss.t_utc_ns = test7k::kT0 - 50'000'000;
  ss.speed_m_s = 1497.5;
  r.emplace_back(ss);
  model::SoundVelocityProfile svp;
  svp.t_utc_ns = test7k::kT0 - 3'600'000'000'000LL;
  svp.points = {{0.0, 1497.5, 0, 0}, {20.0, 1490.0, 0, 0}, {80.0, 1485.0, 0, 0}};
  r.emplace_back(svp);
  for (std::uint32_t i = 0; i < 3; ++i) r.emplace_back(test7k::make_ping(100 + i, 128, i));
  model::ClockSample clock;  // not carried by 7k: skipped by the writer
  clock.t_utc_ns = test7k::kT0;
  r.emplace_back(clock);
  return r;
}

}  // namespace

TEST_CASE("An s7k file starts with 7200 and ends with a 7300 catalogue of every record", "[protocol]") {
  const std::vector<std::uint8_t> file = write_file(sample_records());
  REQUIRE(s7k_codec().sniff(file));
  // Walk the records by their size fields, independently of the decoder.
  std::vector<std::pair<std::size_t, std::uint32_t>> walk;  // offset, type
  std::size_t off = 0;
  while (off + 64 <= file.size()) {
    REQUIRE(at<std::uint32_t>(file, off + 4) == 0x0000FFFFU);
    walk.emplace_back(off, at<std::uint32_t>(file, off + 32));
    off += at<std::uint32_t>(file, off + 8);
  }
  REQUIRE(off == file.size());
  REQUIRE(walk.size() >= 5);
  CHECK(walk.front().second == 7200);
  CHECK(walk[1].second == 7001);
  CHECK(walk[2].second == 7030);
  CHECK(walk.back().second == 7300);
  // The catalogue: one 48-byte entry per record before it, with its offset, size and type.
  const std::size_t cat = walk.back().first;
  const auto n = at<std::uint32_t>(file, cat + 64 + 6);
  REQUIRE(n == walk.size() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t e = cat + 64 + 14 + i * 48;
    CHECK(at<std::uint64_t>(file, e + 4) == walk[i].first);
    CHECK(at<std::uint16_t>(file, e + 12) == walk[i].second);
    CHECK(at<std::uint32_t>(file, e) == at<std::uint32_t>(file, walk[i].first + 8));
  }
  // Types per input record: 1016+1012+1013, 1003+1015, 7610, 1009, then 7000/7004/7027 per ping.
  std::map<std::uint32_t, int> count;
  for (const auto& [o, t] : walk) ++count[t];
  CHECK(count[1016] == 1);
  CHECK(count[1012] == 1);
  CHECK(count[1013] == 1);
  CHECK(count[1003] == 1);
  CHECK(count[1015] == 1);
  CHECK(count[7610] == 1);
  CHECK(count[1009] == 1);
  CHECK(count[7000] == 3);
  CHECK(count[7004] == 3);
  CHECK(count[7027] == 3);
}

TEST_CASE("The 7200 catalogue pointer is patched to the 7300", "[protocol]") {
  std::vector<std::uint8_t> file = write_file(sample_records());
  std::size_t off = 0;
  std::size_t last = 0;
  while (off < file.size()) {
    last = off;
    off += at<std::uint32_t>(file, off + 8);
  }
  const auto cat_size = at<std::uint32_t>(file, last + 8);
  REQUIRE(patch_file_header(file, cat_size, last));
  const auto od = at<std::uint32_t>(file, 12);
  CHECK(at<std::uint32_t>(file, 16) == 7300);  // optional data identifier
  CHECK(at<std::uint32_t>(file, od) == cat_size);
  CHECK(at<std::uint64_t>(file, od + 4) == last);
  // Still a valid record (checksum fixed).
  const std::vector<Decoded> d = decode_all(file);
  REQUIRE_FALSE(d.empty());
  CHECK(d.front().info.status == DecodeStatus::ok);
  CHECK(d.front().info.detail.find("catalogue at byte " + std::to_string(last)) != std::string::npos);

  SECTION("finalize_file does the same on a file on disk") {
    std::vector<std::uint8_t> fresh = write_file(sample_records());
    const auto path = std::filesystem::temp_directory_path() / "mbemu_test_s7k_finalize.s7k";
    {
      std::ofstream f(path, std::ios::binary);
      f.write(reinterpret_cast<const char*>(fresh.data()), static_cast<std::streamsize>(fresh.size()));
    }
    REQUIRE(finalize_file(path));
    std::ifstream f(path, std::ios::binary);
    const std::vector<std::uint8_t> back((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    CHECK(back == file);
    std::filesystem::remove(path);
  }
}

TEST_CASE("Every record of a written file decodes back to the model", "[protocol]") {
  const std::vector<Record> in = sample_records();
  const std::vector<std::uint8_t> file = write_file(in);
  const std::vector<Decoded> d = decode_all(file);
  std::vector<model::Ping> pings;
  std::vector<model::PositionSample> positions;
  std::vector<AttitudeBlock> attitude;
  std::vector<model::SurfaceSoundSpeed> ssv;
  std::vector<model::SoundVelocityProfile> svps;
  std::vector<model::Installation> installs;
  for (const Decoded& x : d) {
    INFO(x.info.type << " at " << x.info.offset << ": " << x.info.detail);
    CHECK(x.info.status == DecodeStatus::ok);
    CHECK(x.info.format == Format::s7k);
    if (auto* p = std::get_if<model::Ping>(&x.record)) pings.push_back(*p);
    if (auto* p = std::get_if<model::PositionSample>(&x.record)) positions.push_back(*p);
    if (auto* p = std::get_if<AttitudeBlock>(&x.record)) attitude.push_back(*p);
    if (auto* p = std::get_if<model::SurfaceSoundSpeed>(&x.record)) ssv.push_back(*p);
    if (auto* p = std::get_if<model::SoundVelocityProfile>(&x.record)) svps.push_back(*p);
    if (auto* p = std::get_if<model::Installation>(&x.record)) installs.push_back(*p);
  }
  // One model record per input record: the merged 1015, the 1012/1013 of the 1016 do not repeat.
  REQUIRE(pings.size() == 3);
  REQUIRE(positions.size() == 1);
  REQUIRE(attitude.size() == 1);
  REQUIRE(ssv.size() == 1);
  REQUIRE(svps.size() == 1);
  REQUIRE(installs.size() == 1);
  CHECK(installs[0].serial_number == 4242);
  CHECK(installs[0].model_number == 7125);

  const auto& pos_in = std::get<model::PositionSample>(in[1]);
  CHECK(std::llabs(positions[0].t_utc_ns - pos_in.t_utc_ns) <= 4'000);  // 7KTIME resolution
  CHECK(positions[0].lat_deg == Approx(pos_in.lat_deg).epsilon(1e-14));
  CHECK(positions[0].sog_m_s == pos_in.sog_m_s);   // from the merged 1015
  CHECK(positions[0].cog_deg == Approx(pos_in.cog_deg).epsilon(1e-6));
  CHECK(positions[0].satellites == pos_in.satellites);  // from the 1003
  CHECK(attitude[0].size() == 25);

  for (std::uint32_t i = 0; i < 3; ++i) {
    const auto& a = std::get<model::Ping>(in[4 + i]);
    const model::Ping& b = pings[i];
    CHECK(b.ping_counter == a.ping_counter);
    CHECK(b.sound_speed_at_tx_m_s == a.sound_speed_at_tx_m_s);  // joined from the 7000
    CHECK(b.z_water_level_re_ref_m == a.z_water_level_re_ref_m);  // from the 7030
    REQUIRE(b.soundings.size() == a.soundings.size());
    for (std::size_t k = 0; k < a.soundings.size(); ++k) {
      CHECK(b.soundings[k].twtt_s == Approx(a.soundings[k].twtt_s).epsilon(1e-6));
      CHECK(b.soundings[k].along_angle_deg == Approx(a.soundings[k].along_angle_deg).epsilon(1e-6));
      CHECK(b.soundings[k].z_m == Approx(a.soundings[k].z_m).margin(1e-5));
    }
  }
}

TEST_CASE("The real EM 2040 ping survives kmall -> s7k -> model", "[protocol]") {
  MBEMU_REQUIRE_DATA(path, "vendor/em2040_MRZ_versionH.kmall");
  std::ifstream f(path, std::ios::binary);
  const std::vector<std::uint8_t> kmall((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<model::Ping> in;
  kmall_codec().decode(kmall, [&](const Decoded& d) {
    if (auto* p = std::get_if<model::Ping>(&d.record)) in.push_back(*p);
  });
  REQUIRE_FALSE(in.empty());
  std::vector<Record> recs(in.begin(), in.end());
  model::Installation em2040;  // the sonar of the sample (the writer takes its device from it)
  em2040.model_number = in.front().model_number;
  em2040.model_name = "EM2040";
  const std::vector<std::uint8_t> file = write_file(recs, em2040);
  std::vector<model::Ping> out;
  for (const Decoded& d : decode_all(file)) {
    CHECK(d.info.status == DecodeStatus::ok);
    if (auto* p = std::get_if<model::Ping>(&d.record)) out.push_back(*p);
  }
  REQUIRE(out.size() == in.size());
  const model::Ping& a = in.front();
  const model::Ping& b = out.front();
  // The sample's ping: 400 soundings (protocols.md, checked against the file's rxInfo).
  CHECK(a.soundings.size() == 400);
  // EM 2040 is no 7k device: written as 103 "Generic MBES", restored from the 7001's XML.
  CHECK(b.model_number == a.model_number);
  REQUIRE(b.soundings.size() == a.soundings.size());
  CHECK(b.lat_deg == Approx(a.lat_deg).epsilon(1e-14));
  CHECK(b.lon_deg == Approx(a.lon_deg).epsilon(1e-14));
  CHECK(std::llabs(b.t_utc_ns - a.t_utc_ns) <= 4'000);
  for (std::size_t k = 0; k < a.soundings.size(); ++k) {
    const model::Sounding& x = a.soundings[k];
    const model::Sounding& y = b.soundings[k];
    INFO("sounding " << k);
    CHECK(y.twtt_s == Approx(x.twtt_s).epsilon(1e-6));
    CHECK(y.beam_angle_re_rx_deg == Approx(x.beam_angle_re_rx_deg).epsilon(1e-6));
    CHECK(y.x_m == x.x_m);
    CHECK(y.y_m == x.y_m);
    CHECK(y.z_m == Approx(x.z_m).margin(1e-5));
    CHECK(y.valid() == x.valid());
  }
}

TEST_CASE("Random corruption of an s7k file never crashes or hangs the decoder", "[protocol]") {
  const std::vector<std::uint8_t> good = write_file(sample_records());
  // A copy whose records do not claim a valid checksum, so that mutated contents reach the
  // record decoders instead of stopping at the checksum.
  std::vector<std::uint8_t> unchecked = good;
  for (std::size_t off = 0; off + 64 <= unchecked.size(); off += at<std::uint32_t>(unchecked, off + 8)) {
    unchecked[off + 48] = static_cast<std::uint8_t>(unchecked[off + 48] & 0xFEU);
  }
  std::mt19937 rng(20261212);
  std::size_t bad_reports = 0;
  for (int iter = 0; iter < 2000; ++iter) {
    std::vector<std::uint8_t> b = (iter / 4) % 2 == 0 ? good : unchecked;
    const int kind = iter % 4;
    const int edits = 1 + static_cast<int>(rng() % 8);
    for (int e = 0; e < edits; ++e) {
      const std::size_t pos = rng() % b.size();
      if (kind == 0) b[pos] = static_cast<std::uint8_t>(rng());                       // byte flips
      if (kind == 1) b.erase(b.begin() + static_cast<std::ptrdiff_t>(pos));          // deletions
      if (kind == 2) b.insert(b.begin() + static_cast<std::ptrdiff_t>(pos), static_cast<std::uint8_t>(rng()));
      if (kind == 3 && pos + 4 <= b.size()) {                                        // size fields
        const std::uint32_t v = rng() % 4 == 0 ? 0xFFFFFFFFU : static_cast<std::uint32_t>(rng() % 200'000);
        std::memcpy(b.data() + pos, &v, 4);
      }
    }
    if (iter % 10 == 0) b.resize(rng() % b.size());  // truncation
    std::size_t covered = 0;
    std::size_t calls = 0;
    s7k_codec().decode(b, [&](const Decoded& d) {
      // Datagrams tile the input in order: each starts where the previous ended.
      CHECK(d.info.offset == covered);
      covered += d.info.size;
      ++calls;
      if (d.info.status != DecodeStatus::ok) ++bad_reports;
    });
    CHECK(covered == b.size());
    CHECK(calls <= b.size());
  }
  CHECK(bad_reports > 0);
}

TEST_CASE("Unknown records are listed as unsupported and a damaged record is skipped", "[protocol]") {
  std::vector<std::uint8_t> file = write_file(sample_records());
  // Append a record of a type the decoder does not translate (7058), then a valid 7610.
  std::vector<std::uint8_t> extra;
  RecordBuilder b(extra);
  RecordFrame f;
  f.record_type = 7058;
  f.t_utc_ns = test7k::kT0;
  b.begin(f);
  extra.insert(extra.end(), 40, 0x11);
  b.end();
  model::SurfaceSoundSpeed ss;
  ss.t_utc_ns = test7k::kT0;
  ss.speed_m_s = 1490.0;
  encode_surface_sound_speed(extra, ss, {});
  const std::size_t start = file.size();
  file.insert(file.end(), extra.begin(), extra.end());
  std::vector<Decoded> d = decode_all(file);
  REQUIRE(d.size() >= 2);
  CHECK(d[d.size() - 2].info.type == "7058");
  CHECK(d[d.size() - 2].info.status == DecodeStatus::unsupported);
  CHECK(d[d.size() - 2].info.offset == start);
  CHECK(d[d.size() - 2].info.size == 64 + 40 + 4);
  CHECK(d.back().info.status == DecodeStatus::ok);

  // Damage a byte inside the unsupported record's data: its checksum fails, it is reported as
  // bad at its offset, and the 7610 after it still decodes.
  file[start + 70] ^= 0xFF;
  d = decode_all(file);
  CHECK(d[d.size() - 2].info.status == DecodeStatus::bad_checksum);
  CHECK(d[d.size() - 2].info.offset == start);
  CHECK(d.back().info.type == "7610");
  CHECK(d.back().info.status == DecodeStatus::ok);
  CHECK(std::holds_alternative<model::SurfaceSoundSpeed>(d.back().record));
}

TEST_CASE("The writer's own 7200 rewrite equals the record walk of finalize_file", "[protocol]") {
  std::vector<std::uint8_t> file;
  FileWriter w([&](std::span<const std::uint8_t> b) { file.insert(file.end(), b.begin(), b.end()); },
               test7k::make_installation());
  CHECK(w.start_rewrite().empty());  // nothing before finish()
  for (const Record& r : sample_records()) w.write(r);
  w.finish();
  const std::span<const std::uint8_t> head = w.start_rewrite();
  REQUIRE(head.size() == at<std::uint32_t>(file, 8));  // exactly the 7200 record
  std::vector<std::uint8_t> rewritten = file;
  std::copy(head.begin(), head.end(), rewritten.begin());

  const auto path = std::filesystem::temp_directory_path() / "mbemu_test_s7k_rewrite.s7k";
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(file.data()), static_cast<std::streamsize>(file.size()));
  }
  REQUIRE(finalize_file(path));
  std::ifstream f(path, std::ios::binary);
  const std::vector<std::uint8_t> walked((std::istreambuf_iterator<char>(f)),
                                         std::istreambuf_iterator<char>());
  CHECK(rewritten == walked);
  CHECK(rewritten != file);  // the pointer was zero before
  std::filesystem::remove(path);
}

TEST_CASE("The s7k writer asks for a new file once its catalogue reaches the cap", "[protocol]") {
  std::vector<std::uint8_t> file;
  FileWriterOptions o;
  o.max_catalog_entries = 6;
  FileWriter w([&](std::span<const std::uint8_t> b) { file.insert(file.end(), b.begin(), b.end()); },
               test7k::make_installation(), o);
  w.write(test7k::make_position(test7k::kT0));  // 7200, 7001, 7030, 1003, 1015: 5 entries
  CHECK(w.records_written() == 5);
  CHECK_FALSE(w.wants_new_file());
  w.write(test7k::make_position(test7k::kT0 + 100'000'000));
  CHECK(w.records_written() == 7);
  CHECK(w.wants_new_file());
  w.finish();  // still a whole file
  const std::vector<Decoded> d = decode_all(file);
  REQUIRE(d.size() == 8);
  CHECK(d.back().info.type == "7300");
}

TEST_CASE("A multi-sector ping keeps its sectors' beams, delays and tilts through 7004 and 7027",
          "[protocol]") {
  // 7k has no sector record; 7004 states each beam's along angle and transmit delay, which is
  // as far as the format allows: three sectors, 16 ms apart, tilted, come back as three.
  model::Ping ping = test7k::make_ping(21, 90, 3);
  const float delay_s[] = {0.0F, 0.016F, 0.032F};
  const float tilt_deg[] = {0.0F, -1.5F, 1.0F};
  ping.tx_sectors.resize(3, ping.tx_sectors.front());
  for (std::uint8_t k = 0; k < 3; ++k) {
    ping.tx_sectors[k].sector_index = k;
    ping.tx_sectors[k].transmit_delay_s = delay_s[k];
    ping.tx_sectors[k].tilt_deg = tilt_deg[k];
  }
  for (model::Sounding& s : ping.soundings) {
    s.tx_sector = static_cast<std::uint8_t>(s.beam_index / 30);
    s.along_angle_deg = tilt_deg[s.tx_sector];
  }
  const std::vector<Decoded> d = decode_all(write_file({Record{ping}}));
  const model::Ping* got = nullptr;
  for (const Decoded& x : d)
    if (const auto* p = std::get_if<model::Ping>(&x.record)) got = p;
  REQUIRE(got != nullptr);
  REQUIRE(got->tx_sectors.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(got->tx_sectors[k].sector_index == k);
    CHECK(got->tx_sectors[k].transmit_delay_s == Approx(delay_s[k]).margin(1e-6));
    CHECK(got->tx_sectors[k].tilt_deg == Approx(tilt_deg[k]).margin(1e-4));
    CHECK(got->tx_sectors[k].centre_frequency_hz == ping.tx_sectors.front().centre_frequency_hz);
  }
  REQUIRE(got->soundings.size() == ping.soundings.size());
  for (std::size_t i = 0; i < ping.soundings.size(); ++i)
    CHECK(got->soundings[i].tx_sector == ping.soundings[i].tx_sector);
}
