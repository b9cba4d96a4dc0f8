// Teledyne .s7k recordings: protocols::s7k_codec() (record frame, checksum, resynchronisation on
// the sync pattern, every record decoder). Every report lies inside the input; the walk ends.

#include "fuzz/codec_walk.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mbemu::fuzz::walk_within_input(mbemu::protocols::s7k_codec(), mbemu::fuzz::bytes_of(data, size));
  return 0;
}
