// The 7k network-frame stream (protocols/s7k/frame.cpp): s7k::Reassembler fed as a TCP stream in
// chunks, or as UDP datagrams. Input: byte 0 picks the mode (bit 0: 0 stream, 1 datagrams) and the
// stream chunk size (bits 1..7, plus 1); in datagram mode each datagram is a 2-byte little-endian
// length and that many bytes. Every delivered record fits the limit and parses or is reported
// with a status; the delivered count equals the counter.

#include <algorithm>

#include "fuzz/fuzz_input.hpp"
#include "protocols/s7k/frame.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace s7k = mbemu::protocols::s7k;
  if (size == 0) return 0;
  const auto bytes = mbemu::fuzz::bytes_of(data, size).subspan(1);
  std::uint64_t delivered = 0;
  s7k::Reassembler joiner([&](const s7k::NetworkFrame&, std::span<const std::uint8_t> record) {
    ++delivered;
    MBEMU_FUZZ_REQUIRE(record.size() <= s7k::kMaxRecordBytes);
    s7k::RecordView view;
    (void)s7k::parse_record(record, 0, view);
  });
  if ((data[0] & 1U) == 0) {
    const std::size_t chunk = 1U + (data[0] >> 1U);
    for (std::size_t at = 0; at < bytes.size(); at += chunk)
      joiner.feed_stream(bytes.subspan(at, std::min(chunk, bytes.size() - at)));
    MBEMU_FUZZ_REQUIRE(joiner.pending_bytes() <= bytes.size());
  } else {
    std::size_t at = 0;
    while (bytes.size() - at >= 2) {
      const std::size_t n = std::min<std::size_t>(bytes[at] | (std::size_t{bytes[at + 1]} << 8U),
                                                  bytes.size() - at - 2);
      joiner.feed_packet(bytes.subspan(at + 2, n));
      at += 2 + n;
    }
  }
  MBEMU_FUZZ_REQUIRE(delivered == joiner.counters().records);
  return 0;
}
