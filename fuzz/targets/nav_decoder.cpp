// A whole navigation input (drivers/nav_decoder.cpp): lexer, every parser, time resolution and
// merging, with every frame kind on. Byte 0: bit 0 feeds datagrams (else a stream), bit 1 stamps
// arrivals with a UTC time (else none, as file input), bits 2..7 the chunk size (plus 1). Every
// frame gets exactly one status count.

#include <algorithm>

#include "drivers/nav_decoder.hpp"
#include "fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace drv = mbemu::drivers;
  if (size == 0) return 0;
  drv::NavDecoderOptions options;
  options.lexer.em3000 = true;
  options.lexer.kmb = true;
  std::uint64_t frames = 0;
  drv::NavHandlers handlers;
  handlers.frame = [&](const drv::Frame&, const drv::DecodeResult&) { ++frames; };
  drv::NavDecoder decoder(options, std::move(handlers));
  const bool datagrams = (data[0] & 1U) != 0;
  const bool stamped = (data[0] & 2U) != 0;
  const std::size_t chunk = 1U + (data[0] >> 2U);
  const auto bytes = mbemu::fuzz::bytes_of(data, size).subspan(1);
  drv::ArrivalStamp t;
  for (std::size_t at = 0; at < bytes.size(); at += chunk) {
    if (stamped) {
      t.utc_ns = 1'700'000'000'000'000'000LL + static_cast<std::int64_t>(at) * 1'000'000;
      t.steady_ns = static_cast<std::int64_t>(at) * 1'000'000;
    }
    const auto piece = bytes.subspan(at, std::min(chunk, bytes.size() - at));
    if (datagrams) decoder.feed_datagram(piece, t);
    else decoder.feed(piece, t);
  }
  decoder.flush();
  std::uint64_t counted = 0;
  for (const std::uint64_t n : decoder.counters().by_status) counted += n;
  MBEMU_FUZZ_REQUIRE(counted == frames);
  return 0;
}
