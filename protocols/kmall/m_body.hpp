#pragma once
// The part every KMALL M datagram (#MRZ, #MWC) starts with after its header: EMdgmMpartition and
// EMdgmMbody, written and read once for both. Pure functions; never throw on wire bytes.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "protocols/byte_io.hpp"
#include "protocols/codec.hpp"
#include "protocols/kmall/format.hpp"

namespace mbemu::protocols::kmall {

/// The identity of a ping's fan that EMdgmMbody carries.
struct MBody {
  std::uint32_t ping_counter = 0;  ///< written modulo 65536
  std::uint8_t rx_fans_per_ping = 1;
  std::uint8_t rx_fan_index = 0;
  std::uint8_t swaths_per_ping = 1;
  std::uint8_t swath_along_position = 0;
};

/// Sets the fan identity of a decoded Ping or WaterColumn (the members of the same names).
template <typename T>
void set_fan_identity(const MBody& b, T& out) noexcept {
  out.ping_counter = b.ping_counter;
  out.rx_fans_per_ping = b.rx_fans_per_ping;
  out.rx_fan_index = b.rx_fan_index;
  out.swaths_per_ping = b.swaths_per_ping;
  out.swath_along_position = b.swath_along_position;
}

/// Writes partition 1/1 and the 12-byte EMdgmMbody (transducer 0 / 0, one rx transducer,
/// algorithm 0).
inline void put_m_body(ByteWriter& w, const MBody& b) {
  w.put<std::uint16_t>(1);
  w.put<std::uint16_t>(1);
  w.put<std::uint16_t>(kMBodyBytes);
  w.put<std::uint16_t>(static_cast<std::uint16_t>(b.ping_counter & 0xFFFFU));
  w.put<std::uint8_t>(b.rx_fans_per_ping);
  w.put<std::uint8_t>(b.rx_fan_index);
  w.put<std::uint8_t>(b.swaths_per_ping);
  w.put<std::uint8_t>(b.swath_along_position);
  w.put<std::uint8_t>(0);  // txTransducerInd: TRAI_TX1
  w.put<std::uint8_t>(0);  // rxTransducerInd: TRAI_RX1
  w.put<std::uint8_t>(1);  // numRxTransducers
  w.put<std::uint8_t>(0);  // algorithmType
}

/// Reads the partition (must be 1/1: bad_partition otherwise, with `why`) and EMdgmMbody of a
/// whole datagram; `body_end` is the offset after EMdgmMbody (its numBytesCmnPart honoured).
[[nodiscard]] inline DecodeStatus read_m_body(std::span<const std::uint8_t> d, MBody& out,
                                              std::size_t& body_end, std::string& why) noexcept {
  ByteReader r(d);
  if (r.peek_at<std::uint16_t>(kPartitionOffset) != 1 ||
      r.peek_at<std::uint16_t>(kPartitionOffset + 2) != 1) {
    why = "partition is not 1/1 (a UDP part: re-join before decoding)";
    return DecodeStatus::bad_partition;
  }
  const std::size_t body_bytes = r.peek_at<std::uint16_t>(kMBodyOffset);
  out.ping_counter = r.peek_at<std::uint16_t>(kMBodyOffset + 2);
  out.rx_fans_per_ping = r.peek_at<std::uint8_t>(kMBodyOffset + 4);
  out.rx_fan_index = r.peek_at<std::uint8_t>(kMBodyOffset + 5);
  out.swaths_per_ping = r.peek_at<std::uint8_t>(kMBodyOffset + 6);
  out.swath_along_position = r.peek_at<std::uint8_t>(kMBodyOffset + 7);
  body_end = kMBodyOffset + body_bytes;
  if (!r.ok() || body_bytes < kMBodyBytes) {
    why = "common part size " + std::to_string(body_bytes);
    return DecodeStatus::bad_field;
  }
  return DecodeStatus::ok;
}

}  // namespace mbemu::protocols::kmall
