// The navigation/attitude byte lexer (drivers/lexer.cpp) with every frame kind on: NMEA, TSS1,
// EM3000 and KM binary. Byte 0 sets the feed chunk size (plus 1); the rest is the stream. Frames
// are never empty, text lines keep to max_line_bytes, binary frames to their sizes; every byte
// fed is counted.

#include <algorithm>

#include "drivers/attitude_binary.hpp"
#include "drivers/lexer.hpp"
#include "fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace drv = mbemu::drivers;
  if (size == 0) return 0;
  drv::LexerOptions options;
  options.em3000 = true;
  options.kmb = true;
  options.max_line_bytes = 96;  // small, so that oversize lines are reached
  drv::Lexer lexer(options);
  const auto check = [&](const drv::Frame& f) {
    MBEMU_FUZZ_REQUIRE(!f.bytes.empty());
    switch (f.kind) {
      case drv::FrameKind::nmea:
      case drv::FrameKind::tss1: MBEMU_FUZZ_REQUIRE(f.bytes.size() <= options.max_line_bytes); break;
      case drv::FrameKind::em3000: MBEMU_FUZZ_REQUIRE(f.bytes.size() == drv::binary::kEm3000Bytes); break;
      case drv::FrameKind::kmb: MBEMU_FUZZ_REQUIRE(f.bytes.size() <= drv::binary::kKmbMaxBytes); break;
      case drv::FrameKind::count_: MBEMU_FUZZ_REQUIRE(false);
    }
  };
  const auto bytes = mbemu::fuzz::bytes_of(data, size).subspan(1);
  const std::size_t chunk = 1U + data[0];
  for (std::size_t at = 0; at < bytes.size(); at += chunk)
    lexer.feed(bytes.subspan(at, std::min(chunk, bytes.size() - at)), drv::ArrivalStamp{}, check);
  lexer.flush(check);
  MBEMU_FUZZ_REQUIRE(lexer.counters().bytes == bytes.size());
  return 0;
}
