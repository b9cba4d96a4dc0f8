// The attitude decoders (drivers/attitude_binary.cpp): the input as a TSS1 line, an EM3000 frame
// and a KM binary frame (each decoder checks its own size and sync).

#include "drivers/attitude_binary.hpp"
#include "fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace bin = mbemu::drivers::binary;
  mbemu::drivers::NavMessage msg;
  (void)bin::parse_tss1(mbemu::fuzz::text_of(data, size), msg);
  (void)bin::parse_em3000(mbemu::fuzz::bytes_of(data, size), msg);
  (void)bin::parse_kmb(mbemu::fuzz::bytes_of(data, size), msg);
  return 0;
}
