// Kongsberg .all recordings: protocols::all_codec() (STX/ETX framing, checksum, resynchronisation,
// every datagram decoder). The reports tile the input: in order, each at least one byte, together
// every byte exactly once.

#include "fuzz/fuzz_input.hpp"
#include "protocols/codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto bytes = mbemu::fuzz::bytes_of(data, size);
  (void)mbemu::protocols::all_codec().sniff(bytes);
  std::size_t next = 0;
  mbemu::protocols::all_codec().decode(bytes, [&](const mbemu::protocols::Decoded& d) {
    MBEMU_FUZZ_REQUIRE(d.info.offset == next);
    MBEMU_FUZZ_REQUIRE(d.info.size > 0 && d.info.size <= size - d.info.offset);
    next = d.info.offset + d.info.size;
  });
  MBEMU_FUZZ_REQUIRE(next == size);
  return 0;
}
