// KMALL recordings and UDP payloads: protocols::kmall_codec() (framing, resynchronisation,
// partition re-joining, every datagram decoder). Every report lies inside the input, except a
// re-joined partitioned datagram (its size is the joined size); the walk ends.

#include "fuzz/codec_walk.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mbemu::fuzz::walk_within_input(mbemu::protocols::kmall_codec(), mbemu::fuzz::bytes_of(data, size));
  return 0;
}
