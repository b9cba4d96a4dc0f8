// The byte lexer and the decoder on damaged streams: garbage, truncation, bad checksums, a 1 MB
// line, random bytes between sentences, binary frames mixed with noise. Everything must be
// counted, dropped and resynchronised without a crash.

#include <catch2/catch.hpp>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "drivers/lexer.hpp"
#include "drivers/nav_decoder.hpp"

using namespace mbemu::drivers;

namespace {

const std::vector<std::string> kSentences{
    "$INZDA,000000.17,01,08,2014,,*7E",
    "$INGGA,000000.16,2200.110899,S,01756.359432,W,1,12,0.7,-2.76,M,4.67,M,,*6C",
    "$INVTG,215.11,T,239.79,M,9.1,N,16.9,K,A*05",
    "$INRMC,000000.16,A,2200.110899,S,01756.359432,W,9.1,215.11,010814,24.7,W,A*3B",
    "$INHDT,218.26,T*1A",
    "$PSXN,20,1,0,0,0*3A",
    "$PSXN,22,0.03,-0.80*1F",
    "$PSXN,23,0.35,-1.74,218.26,0.58*13",
};

std::vector<std::string> lex_all(Lexer& lx, const std::string& bytes, std::size_t chunk) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < bytes.size(); i += chunk)
    lx.feed(std::string_view(bytes).substr(i, chunk), ArrivalStamp{},
            [&](const Frame& f) { out.emplace_back(f.text()); });
  lx.flush([&](const Frame& f) { out.emplace_back(f.text()); });
  return out;
}

}  // namespace

TEST_CASE("The lexer cuts sentences whatever the chunking and line ends", "[driver]") {
  std::string stream;
  for (std::size_t i = 0; i < kSentences.size(); ++i)
    stream += kSentences[i] + (i % 3 == 0 ? "\r\n" : (i % 3 == 1 ? "\n" : "\r"));
  for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{4096}}) {
    Lexer lx;
    const auto frames = lex_all(lx, stream, chunk);
    CHECK(frames == kSentences);
    CHECK(lx.counters().garbage_bytes == 0);
    CHECK(lx.counters().frames[0] == kSentences.size());
  }
}

TEST_CASE("Random bytes between sentences are counted and every sentence is recovered",
          "[driver]") {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 40);
  std::string stream;
  std::size_t garbage = 0;
  constexpr int kRounds = 200;
  for (int r = 0; r < kRounds; ++r) {
    for (const std::string& s : kSentences) {
      const int n = len(rng);
      for (int i = 0; i < n; ++i) stream.push_back(static_cast<char>(byte(rng)));
      garbage += static_cast<std::size_t>(n);
      stream += s + "\r\n";
    }
  }
  Lexer lx;
  std::vector<std::string> good;
  std::size_t other = 0;
  lx.feed(stream, ArrivalStamp{}, [&](const Frame& f) {
    if (std::find(kSentences.begin(), kSentences.end(), f.text()) != kSentences.end())
      good.emplace_back(f.text());
    else
      ++other;
  });
  // Each real sentence begins with '$', which ends any garbage frame in progress; so all arrive.
  CHECK(good.size() == kRounds * kSentences.size());
  // Garbage that happened to contain '$', '!' or ':' and a line end became junk frames; the
  // rest was counted as garbage. Nothing was lost without a count.
  CHECK(lx.counters().garbage_bytes > 0);
  CHECK(lx.counters().garbage_bytes <= garbage);
  INFO("junk frames " << other);

  // The decoder accepts exactly the real ones and counts the junk as rejected.
  NavDecoderOptions opt;
  opt.date_from_arrival = false;
  NavDecoder dec(opt);
  dec.set_time_reference(1406851200LL * 1'000'000'000LL);
  dec.feed(std::span(reinterpret_cast<const std::uint8_t*>(stream.data()), stream.size()),
           ArrivalStamp{});
  CHECK(dec.counters().count(ParseStatus::ok) == kRounds * kSentences.size());
  CHECK(dec.counters().count(MessageType::gga, ParseStatus::ok) == kRounds);
}

TEST_CASE("A 1 MB line is dropped and counted, never buffered, and the next sentence is kept",
          "[driver]") {
  std::string stream = "$GPGGA," + std::string(1 << 20, 'A') + "\r\n" + kSentences[4] + "\r\n";
  Lexer lx;
  const auto frames = lex_all(lx, stream, 65536);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0] == kSentences[4]);
  CHECK(lx.counters().oversize_lines == 1);
  // A long line of garbage without any line end, followed directly by a sentence start.
  Lexer lx2;
  const auto frames2 = lex_all(lx2, "$" + std::string(1 << 20, 'x') + kSentences[0] + "\n", 1000);
  REQUIRE(frames2.size() == 1);
  CHECK(frames2[0] == kSentences[0]);
  CHECK(lx2.counters().oversize_lines == 1);
}

TEST_CASE("Truncated sentences, bad checksums and binary noise are counted per reason",
          "[driver]") {
  std::string stream;
  stream += kSentences[1].substr(0, 30);  // truncated: the next '$' cuts it
  stream += kSentences[4] + "\r\n";
  std::string bad = kSentences[4];
  bad[8] = '9';  // a changed digit: bad checksum
  stream += bad + "\r\n";
  stream += "$INHDT,218.26,T\r\n";  // no checksum
  stream += std::string("\x01\xff\xfe", 3) + kSentences[0] + "\r\n";
  stream += kSentences[0].substr(0, 10) + std::string("\x00\x90", 2) + "\r\n";  // corrupted
  stream += kSentences[5];  // no line end: flush() ends it
  NavDecoderOptions opt;
  NavDecoder dec(opt);
  dec.set_time_reference(1406851200LL * 1'000'000'000LL);
  dec.feed(std::span(reinterpret_cast<const std::uint8_t*>(stream.data()), stream.size()),
           ArrivalStamp{});
  dec.flush();
  const NavCounters& c = dec.counters();
  CHECK(c.count(ParseStatus::ok) == 3);  // HDT, ZDA, PSXN,20
  CHECK(c.count(ParseStatus::bad_checksum) == 1);
  CHECK(c.count(ParseStatus::missing_checksum) == 1);
  CHECK(dec.lexer_counters().interrupted == 1);
  CHECK(dec.lexer_counters().bad_chars == 1);
  CHECK(dec.lexer_counters().garbage_bytes >= 3);
}

TEST_CASE("EM3000 frames are found in noise and a false start gives its bytes back", "[driver]") {
  // Frame: status 0x90, sync 0x90, roll 429, pitch -680, heave -16, heading 21826.
  const std::string frame("\x90\x90\xAD\x01\x58\xFD\xF0\xFF\x42\x55", 10);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  std::string stream;
  for (int i = 0; i < 100; ++i) {
    // A false start right before the frame: status byte then a non-sync byte.
    stream += std::string("\x91\x01", 2);
    for (int k = 0; k < 5; ++k) {
      char b = static_cast<char>(byte(rng));
      // Keep noise from forming sync pairs so the count below is exact.
      if (b == '\x90' || b == '\x91' || b == '\x9a' || b == '\xa0' || b == '\0') b = 0x55;
      stream.push_back(b);
    }
    stream += frame;
  }
  LexerOptions lo;
  lo.nmea = false;
  lo.tss1 = false;
  lo.em3000 = true;
  Lexer lx(lo);
  int found = 0;
  lx.feed(stream, ArrivalStamp{}, [&](const Frame& f) {
    CHECK(f.kind == FrameKind::em3000);
    CHECK(f.text() == frame);
    ++found;
  });
  CHECK(found == 100);
  CHECK(lx.counters().rejected_binary == 100);
}

TEST_CASE("A binary candidate that fails its range check is rescanned from its second byte",
          "[driver]") {
  // 0x90 0x90 then a heading of 0xFFFF (invalid); the real frame starts at the second byte:
  // 0x90 0x90 ... is ambiguous, so build a stream where the real frame begins one byte later.
  const std::string frame("\x90\x90\xAD\x01\x58\xFD\xF0\xFF\x42\x55", 10);
  const std::string stream = std::string("\x90", 1) + frame;  // 0x90 0x90 0x90 0xAD ...
  LexerOptions lo;
  lo.nmea = false;
  lo.em3000 = true;
  Lexer lx(lo);
  std::vector<std::string> out;
  lx.feed(stream, ArrivalStamp{}, [&](const Frame& f) { out.emplace_back(f.text()); });
  // The first candidate (0x90 0x90 0x90 0xAD ...) has roll 0xAD90 = -21104: out of range, so it
  // is rejected and the scan restarts one byte later, where the real frame is.
  REQUIRE(out.size() == 1);
  CHECK(out[0] == frame);
}

TEST_CASE("KM binary frames are cut by their length field between NMEA sentences", "[driver]") {
  std::string kmb(132, '\0');
  kmb.replace(0, 4, "#KMB");
  kmb[4] = static_cast<char>(132);
  kmb[6] = 1;
  LexerOptions lo;
  lo.kmb = true;
  Lexer lx(lo);
  const std::string stream = "# comment\r\n" + kSentences[4] + "\r\n" + kmb + kSentences[0] + "\r\n";
  std::vector<FrameKind> kinds;
  lx.feed(stream, ArrivalStamp{}, [&](const Frame& f) { kinds.push_back(f.kind); });
  CHECK(kinds == std::vector<FrameKind>{FrameKind::nmea, FrameKind::kmb, FrameKind::nmea});
}

TEST_CASE("Frames carry the arrival time of their first byte", "[driver]") {
  Lexer lx;
  std::vector<std::int64_t> stamps;
  const std::string& s = kSentences[4];
  lx.feed(s.substr(0, 5), ArrivalStamp{100, 1}, [&](const Frame& f) { stamps.push_back(f.arrival.utc_ns); });
  lx.feed(s.substr(5) + "\r\n" + s.substr(0, 3), ArrivalStamp{200, 2},
          [&](const Frame& f) { stamps.push_back(f.arrival.utc_ns); });
  lx.feed(s.substr(3) + "\r\n", ArrivalStamp{300, 3},
          [&](const Frame& f) { stamps.push_back(f.arrival.utc_ns); });
  CHECK(stamps == std::vector<std::int64_t>{100, 200});
}

TEST_CASE("A bare time of day rolls over midnight against the stream's reference", "[driver]") {
  NavDecoderOptions opt;
  opt.date_from_arrival = false;
  std::vector<std::int64_t> t;
  NavHandlers h;
  h.position = [&](const mbemu::model::PositionSample& p) { t.push_back(p.t_utc_ns); };
  NavDecoder dec(opt, h);
  // Without any date the GGA cannot be placed.
  const std::string gga1 = "$GPGGA,235959.50,5000.0,N,00100.0,E,1,08,1.0,10.0,M,0.0,M,,";
  auto sum = [](const std::string& b) {
    unsigned x = 0;
    for (std::size_t i = 1; i < b.size(); ++i) x ^= static_cast<unsigned char>(b[i]);
    char buf[4];
    std::snprintf(buf, sizeof buf, "%02X", x);
    return b + "*" + buf + "\r\n";
  };
  const std::string s1 = sum(gga1);
  dec.feed(std::span(reinterpret_cast<const std::uint8_t*>(s1.data()), s1.size()), ArrivalStamp{});
  CHECK(dec.counters().count(ParseStatus::no_time) == 1);
  // A ZDA one second before midnight, then GGAs either side of midnight.
  const std::string z = sum("$GPZDA,235959.00,31,12,2023,,");
  const std::string s2 = sum("$GPGGA,000000.50,5000.0,N,00100.0,E,1,08,1.0,10.0,M,0.0,M,,");
  const std::string all = z + s1 + s2;
  dec.feed(std::span(reinterpret_cast<const std::uint8_t*>(all.data()), all.size()), ArrivalStamp{});
  // 2024-01-01T00:00:00Z = 1704067200 s.
  REQUIRE(t.size() == 2);
  CHECK(t[0] == 1704067200LL * 1'000'000'000LL - 500'000'000LL);
  CHECK(t[1] == 1704067200LL * 1'000'000'000LL + 500'000'000LL);
}

TEST_CASE("The counter summary lists nonzero counts by type, status and lexer reason",
          "[driver]") {
  NavDecoder dec;
  dec.set_time_reference(1406851200LL * 1'000'000'000LL);
  const std::string s = kSentences[4] + "\r\n" + kSentences[4] + "\r\n$INHDT,218.26,T*1B\r\n\x01\x02";
  dec.feed(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), ArrivalStamp{});
  std::string line;
  append_summary(line, dec.counters(), dec.lexer_counters());
  // A frame that fails its checksum is not trusted to say its type: it counts under "other".
  CHECK(line == "other bad_checksum=1; HDT ok=2; lexer garbage_bytes=2");
}

TEST_CASE("Random bytes with every frame kind enabled never crash and every frame is counted",
          "[driver]") {
  std::mt19937 rng(99);
  std::uniform_int_distribution<int> byte(0, 255);
  std::string noise(1 << 20, '\0');
  for (char& c : noise) c = static_cast<char>(byte(rng));
  // Sprinkle start characters and sync bytes so that every lexer state is visited often.
  const std::string starts("$!:#\x90\x91\x9a\xa0\n\r", 10);
  for (std::size_t i = 0; i < noise.size(); i += 17) noise[i] = starts[i % starts.size()];
  for (std::size_t i = 0; i + 4 < noise.size(); i += 4099) noise.replace(i, 4, "#KMB");
  NavDecoderOptions opt;
  opt.lexer.em3000 = true;
  opt.lexer.kmb = true;
  opt.lexer.max_line_bytes = 100;
  NavDecoder dec(opt);
  for (std::size_t i = 0; i < noise.size(); i += 1000)
    dec.feed(std::span(reinterpret_cast<const std::uint8_t*>(noise.data()) + i,
                       std::min<std::size_t>(1000, noise.size() - i)),
             ArrivalStamp{1, 1});
  dec.flush();
  std::uint64_t frames = 0, statuses = 0;
  for (auto n : dec.lexer_counters().frames) frames += n;
  for (auto n : dec.counters().by_status) statuses += n;
  CHECK(frames > 0);
  CHECK(statuses == frames);  // each frame the lexer cut got exactly one status
  CHECK(dec.lexer_counters().bytes == noise.size());
  CHECK(dec.lexer_counters().garbage_bytes > noise.size() / 2);
}
