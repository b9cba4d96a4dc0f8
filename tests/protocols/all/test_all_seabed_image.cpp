// The seabed image 89 datagram ('Y'): its byte layout read back by hand (offsets of the EM
// datagram formats manual, independent of the decoder), the round trip of every beam's samples
// through the file writer and decoder, and a 'Y' that does not fit its ping left out of it.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

#include "protocols/all/datagrams.hpp"
#include "protocols/all/decoder.hpp"
#include "protocols/all/frame.hpp"
#include "tests/protocols/all/util.hpp"

using namespace mbemu;
using protocols::DecodeStatus;
using protocols::Decoded;
namespace all = mbemu::protocols::all;

namespace {

/// A ping of n beams whose beam i has (i % 23) samples (beam 0 none), centre (i % 23) / 2, and
/// sample k of beam i = -300 - 10 i + k (0.1 dB); beam slices are stored in REVERSE beam order in
/// si_samples_cdb so that si_first_sample is not simply the running sum.
model::Ping ping_with_image(std::size_t n) {
  model::Ping p = test::all::make_ping(n);
  p.si_sample_rate_hz = 8'680.5F;
  p.bs_normal_db = -17.3F;
  p.bs_oblique_db = -28.6F;
  std::size_t total = 0;
  for (std::size_t i = 0; i < n; ++i) total += i % 23;
  p.si_samples_cdb.assign(total, 0);
  std::size_t at = total;
  for (std::size_t i = 0; i < n; ++i) {
    model::Sounding& s = p.soundings[i];
    s.si_num_samples = static_cast<std::uint16_t>(i % 23);
    s.si_centre_sample = static_cast<std::uint16_t>(s.si_num_samples / 2);
    at -= s.si_num_samples;
    s.si_first_sample = static_cast<std::uint32_t>(at);
    for (std::size_t k = 0; k < s.si_num_samples; ++k) {
      p.si_samples_cdb[at + k] = static_cast<std::int16_t>(-300 - 10 * static_cast<int>(i) + static_cast<int>(k));
    }
  }
  return p;
}

template <typename T>
T get_le(const std::vector<std::uint8_t>& b, std::size_t at) {
  T v{};
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}

}  // namespace

TEST_CASE("The seabed image datagram holds one entry per beam and the samples in beam order", "[protocol]") {
  const model::Ping in = ping_with_image(120);
  std::vector<std::uint8_t> dg;
  all::DatagramBuilder b(dg, all::Framing::udp);
  all::encode_seabed_image89(b, in);
  // Header: STX, 'Y', model, date, time, counter, serial (16 bytes), then the body.
  REQUIRE(dg.size() > 32);
  CHECK(dg[0] == 0x02);
  CHECK(dg[1] == 'Y');
  CHECK(get_le<std::uint16_t>(dg, 2) == 2040);
  CHECK(get_le<std::uint16_t>(dg, 12) == (in.ping_counter & 0xFFFFu));
  CHECK(get_le<std::uint16_t>(dg, 14) == 217);
  CHECK(get_le<float>(dg, 16) == in.si_sample_rate_hz);
  // Range to normal incidence: the shortest valid two-way time, in samples at the image rate.
  double min_twtt_s = 1e9;
  for (const auto& s : in.soundings)
    if (s.valid()) min_twtt_s = std::min(min_twtt_s, static_cast<double>(s.twtt_s));
  CHECK(get_le<std::uint16_t>(dg, 20) ==
        static_cast<std::uint16_t>(std::lround(min_twtt_s * static_cast<double>(in.si_sample_rate_hz))));
  CHECK(get_le<std::int16_t>(dg, 22) == -173);
  CHECK(get_le<std::int16_t>(dg, 24) == -286);
  CHECK(get_le<std::uint16_t>(dg, 26) == 10);  // tx beamwidth 1.0 deg in 0.1 deg
  CHECK(get_le<std::uint16_t>(dg, 28) == 60);
  REQUIRE(get_le<std::uint16_t>(dg, 30) == 120);
  std::size_t total = 0;
  for (std::size_t i = 0; i < 120; ++i) {
    const std::size_t e = 32 + 6 * i;
    INFO("beam " << i);
    const bool port = in.soundings[i].y_m < 0.0F;
    CHECK(static_cast<std::int8_t>(dg[e]) == (port ? -1 : 1));
    if (in.soundings[i].valid()) {
      CHECK(dg[e + 1] == (i % 2 == 0 ? 0x01 : 0x00));  // phase / amplitude, as 'X'
    } else {
      CHECK((dg[e + 1] & 0x80) != 0);
    }
    CHECK(get_le<std::uint16_t>(dg, e + 2) == i % 23);
    CHECK(get_le<std::uint16_t>(dg, e + 4) == (i % 23) / 2);
    total += i % 23;
  }
  // Samples: beam 0 first (it has none), so beam 1's single sample opens the block.
  const std::size_t s0 = 32 + 6 * 120;
  CHECK(get_le<std::int16_t>(dg, s0) == -310);
  CHECK(get_le<std::int16_t>(dg, s0 + 2) == -320);  // beam 2, sample 0
  CHECK(get_le<std::int16_t>(dg, s0 + 4) == -319);  // beam 2, sample 1
  // Then spare (to an even length), ETX, checksum: the body ends where the samples end.
  const std::size_t end = s0 + 2 * total;
  CHECK(dg.size() - end == ((end + 3) % 2 == 0 ? 3u : 4u));
  CHECK(dg[dg.size() - 3] == 0x03);
}

TEST_CASE("Every beam's seabed image samples survive the .all file writer and decoder", "[protocol]") {
  const model::Ping in = ping_with_image(300);
  std::vector<std::uint8_t> file;
  auto sink = protocols::all_codec().make_writer(
      [&](std::span<const std::uint8_t> bytes) { file.insert(file.end(), bytes.begin(), bytes.end()); },
      model::Installation{});
  sink->write(in);
  sink->finish();
  const auto decoded = test::all::decode_all(file);
  const model::Ping* out = nullptr;
  std::string types;
  for (const Decoded& d : decoded) {
    CHECK(d.info.status == DecodeStatus::ok);
    types += d.info.type;
    if (const auto* p = std::get_if<model::Ping>(&d.record)) out = p;
  }
  CHECK(types.find("XNY") != std::string::npos);
  REQUIRE(out != nullptr);
  CHECK(out->si_sample_rate_hz == in.si_sample_rate_hz);
  CHECK(out->bs_normal_db == Approx(-17.3).margin(0.051));
  CHECK(out->bs_oblique_db == Approx(-28.6).margin(0.051));
  REQUIRE(out->soundings.size() == 300);
  for (std::size_t i = 0; i < 300; ++i) {
    INFO("beam " << i);
    const model::Sounding& b = out->soundings[i];
    REQUIRE(b.si_num_samples == i % 23);
    CHECK(b.si_centre_sample == (i % 23) / 2);
    REQUIRE(b.si_first_sample + b.si_num_samples <= out->si_samples_cdb.size());
    for (std::size_t k = 0; k < b.si_num_samples; ++k) {
      CHECK(out->si_samples_cdb[b.si_first_sample + k] == -300 - 10 * static_cast<int>(i) + static_cast<int>(k));
    }
  }
}

TEST_CASE("A seabed image whose beam count differs from its ping is reported, not merged", "[protocol]") {
  const model::Ping in = ping_with_image(64);
  model::Ping shorter = in;
  shorter.soundings.resize(63);
  std::vector<std::uint8_t> file;
  {
    all::DatagramBuilder b(file, all::Framing::file);
    all::encode_xyz88(b, in, static_cast<double>(in.z_water_level_re_ref_m));
  }
  {
    all::DatagramBuilder b(file, all::Framing::file);
    all::encode_seabed_image89(b, shorter);
  }
  const auto decoded = test::all::decode_all(file);
  REQUIRE(decoded.size() == 2);
  const auto& out = std::get<model::Ping>(decoded[0].record);
  CHECK(out.soundings.size() == 64);
  CHECK(out.si_samples_cdb.empty());
  CHECK(decoded[1].info.type == "Y");
  CHECK(decoded[1].info.status == DecodeStatus::ok);  // decodes alone: 63 beams
  CHECK(decoded[1].info.detail.find("63 beams") != std::string::npos);
}

TEST_CASE("A seabed image too large for one UDP datagram is cut to fit", "[protocol]") {
  // 512 beams x 80 samples = 40960 samples = 81920 bytes: more than a UDP payload can hold.
  model::Ping in = test::all::make_ping(512);
  in.si_samples_cdb.assign(512 * 80, -250);
  for (std::size_t i = 0; i < 512; ++i) {
    in.soundings[i].si_first_sample = static_cast<std::uint32_t>(i * 80);
    in.soundings[i].si_num_samples = 80;
    in.soundings[i].si_centre_sample = 40;
  }
  std::vector<std::uint8_t> dg;
  all::DatagramBuilder b(dg, all::Framing::udp);
  all::encode_seabed_image89(b, in, all::kMaxUdpPayloadBytes);
  CHECK(dg.size() <= all::kMaxUdpPayloadBytes);
  CHECK(dg.size() > all::kMaxUdpPayloadBytes - 8);  // filled, not emptied
  all::DatagramView v{dg, {}};
  REQUIRE(all::read_header(dg, v.header));
  REQUIRE(all::check_datagram(dg) == DecodeStatus::ok);
  model::Ping out;
  REQUIRE(all::decode_seabed_image89(v, out) == DecodeStatus::ok);
  REQUIRE(out.soundings.size() == 512);
  // (65507 - 16 - 16 - 6*512 - 4) / 2 = 31199 samples: 389 whole beams, then 79 of beam 389.
  CHECK(out.si_samples_cdb.size() == 31199u);
  CHECK(out.soundings[388].si_num_samples == 80);
  CHECK(out.soundings[389].si_num_samples == 79);
  CHECK(out.soundings[390].si_num_samples == 0);
  CHECK(out.si_samples_cdb.back() == -250);
}
