#pragma once
// The check the recording-codec fuzz targets share (kmall, s7k): sniff, then decode the whole input;
// every report must lie inside the input and the walk must end (at most one report per byte, plus
// one). A KMALL re-joined partitioned datagram reports its joined size and is exempt.

#include <string>

#include "fuzz/fuzz_input.hpp"
#include "protocols/codec.hpp"

namespace mbemu::fuzz {

inline void walk_within_input(const protocols::Codec& codec, std::span<const std::uint8_t> bytes) {
  (void)codec.sniff(bytes);
  std::size_t reports = 0;
  codec.decode(bytes, [&](const protocols::Decoded& d) {
    ++reports;
    MBEMU_FUZZ_REQUIRE(d.info.offset <= bytes.size());
    const bool joined = d.info.detail.find("re-joined") != std::string::npos;
    MBEMU_FUZZ_REQUIRE(joined || d.info.size <= bytes.size() - d.info.offset);
  });
  MBEMU_FUZZ_REQUIRE(reports <= bytes.size() + 1);
}

}  // namespace mbemu::fuzz
