#pragma once
// Teledyne RESON 7k framing (7k Data Format Definition v3.12, sections 2.5, 2.10, 5 and 6):
// the 7KTIME time tag, the 64-byte Data Record Frame (DRF) with its trailing u32 checksum, and the
// 36-byte network frame that carries records over TCP/UDP, split into packets of at most
// 60 000 bytes. Everything here is little-endian, works over byte spans and never throws on input.
// Functions are pure and thread safe; Reassembler is not thread safe (one per connection).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "protocols/codec.hpp"
#include "src/model/time.hpp"

namespace mbemu::protocols::s7k {

inline constexpr std::uint16_t kProtocolVersion = 5;   ///< DRF and network frame protocol version
inline constexpr std::uint32_t kSyncPattern = 0x0000FFFF;
inline constexpr std::size_t kDrfSize = 64;            ///< bytes of the DRF before the RTH
inline constexpr std::uint16_t kDrfRthOffset = 60;     ///< DRF "offset": sync pattern to RTH
/// The DRF "offset" MB-System's 7k client (r7kc) writes: the DRF size, counted from the record
/// start. A Teledyne sonar source accepts it in a 7500 (see RthAt::after_drf).
inline constexpr std::uint16_t kDrfRthOffsetMbSystem = 64;
inline constexpr std::size_t kChecksumSize = 4;
inline constexpr std::size_t kNetworkFrameSize = 36;
inline constexpr std::size_t kMaxPacketBytes = 60'000;  ///< network packet size limit incl. frame
/// Largest record we accept when decoding (a guard against absurd size fields, 64 MiB).
inline constexpr std::size_t kMaxRecordBytes = 64U << 20U;

/// DRF flags bits.
inline constexpr std::uint16_t kFlagChecksumValid = 0x0001;
inline constexpr std::uint16_t kFlagRecorded = 0x8000;  ///< 0 live data, 1 recorded data

/// 7KTIME (Table 3): UTC year, day of year 1-366, seconds 0-60 as f32, hours, minutes.
/// All-zero means "no time". The f32 seconds limit the resolution to about 4 microseconds.
struct Time7k {
  std::uint16_t year = 0;
  std::uint16_t day = 0;
  float seconds = 0.0F;
  std::uint8_t hours = 0;
  std::uint8_t minutes = 0;
};

[[nodiscard]] Time7k to_time7k(model::UtcNs t_utc_ns) noexcept;
/// 0 for the all-zero "no time" tag and for fields out of range (year outside 1900-2200, day
/// outside 1-366, hours > 23, minutes > 59, seconds outside 0-61 or NaN).
[[nodiscard]] model::UtcNs from_time7k(const Time7k& t) noexcept;

/// Sum of the bytes as unsigned values, modulo 2^32 (the DRF checksum).
[[nodiscard]] std::uint32_t byte_sum(std::span<const std::uint8_t> bytes) noexcept;

/// What the DRF says about its record (the fields we set or read).
struct RecordFrame {
  std::uint16_t protocol_version = kProtocolVersion;
  std::uint32_t size = 0;                  ///< whole record, DRF to checksum inclusive (bytes)
  std::uint32_t optional_data_offset = 0;  ///< from the record start; 0 = no optional data
  std::uint32_t optional_data_id = 0;
  model::UtcNs t_utc_ns = 0;               ///< 7KTIME, converted
  std::uint16_t record_version = 1;
  std::uint32_t record_type = 0;           ///< 7027, 1003, ...
  std::uint32_t device_id = 0;             ///< Appendix B identifier (7125, 50, 103 generic MBES)
  std::uint16_t enumerator = 0;            ///< system enumerator
  std::uint16_t flags = kFlagChecksumValid;
};

/// Writes one record into a byte vector: begin() puts the DRF, the caller appends RTH and RD,
/// optionally mark_optional_data() then the OD, and end() completes size and checksum.
/// The vector is appended to (records can be concatenated); nothing is allocated beyond its growth.
class RecordBuilder {
 public:
  explicit RecordBuilder(std::vector<std::uint8_t>& out) : out_(out) {}
  void begin(const RecordFrame& frame);
  /// Marks the start of the optional data section (here) with its identifier.
  void mark_optional_data(std::uint32_t optional_data_id);
  /// Writes size and checksum; returns the record's size in bytes.
  std::uint32_t end();
  [[nodiscard]] std::vector<std::uint8_t>& buffer() noexcept { return out_; }

 private:
  std::vector<std::uint8_t>& out_;
  std::size_t start_ = 0;
};

/// A validated record inside some bytes (spans point into the input).
struct RecordView {
  RecordFrame frame;
  std::span<const std::uint8_t> record;  ///< the whole record
  std::span<const std::uint8_t> body;    ///< RTH + RD (from the RTH to the OD or the checksum)
  std::span<const std::uint8_t> optional_data;  ///< OD (empty when absent)
  bool checksum_checked = false;         ///< flags bit 0 was set and the sum matched
};

/// Where parse_record() finds the record type header (RTH).
enum class RthAt : std::uint8_t {
  /// At 4 + the DRF offset field (the DFD: offset from the sync pattern, 60 for a 64-byte DRF).
  offset_field,
  /// Right after the 64-byte DRF, as a Teledyne 7k sonar source reads a 7500 it receives (and
  /// MB-System's emu7k does). The offset field must be 60 (the DFD's value) or 64 (what
  /// MB-System's r7kc writes: the DRF size); anything else is bad_length.
  after_drf,
};

/// Parses the record starting at `at`. ok: `out` is filled. On failure `out.frame.size` holds the
/// size field when it could be read (0 otherwise). Checks: sync, version 1..5, size bounds,
/// RTH and OD offsets inside the record, checksum when flags bit 0 says it is valid.
[[nodiscard]] DecodeStatus parse_record(std::span<const std::uint8_t> bytes, std::size_t at,
                                        RecordView& out, RthAt rth_at = RthAt::offset_field) noexcept;

/// The offset of the next plausible record start after `from` (a sync pattern preceded by a
/// protocol version 1..5), or bytes.size() when there is none. Always > from.
[[nodiscard]] std::size_t find_next_record(std::span<const std::uint8_t> bytes,
                                           std::size_t from) noexcept;

/// The network frame (Table 6). total_records is always 1.
struct NetworkFrame {
  std::uint16_t protocol_version = kProtocolVersion;
  std::uint16_t offset = kNetworkFrameSize;  ///< to the data, from the packet start
  std::uint32_t total_packets = 1;
  std::uint16_t total_records = 1;
  std::uint16_t transmission_id = 0;
  std::uint32_t packet_size = 0;             ///< this packet incl. the frame (bytes)
  std::uint32_t total_size = 0;              ///< all packets' data, frames excluded (bytes)
  std::uint32_t sequence_number = 0;         ///< 0 .. total_packets-1
  std::uint32_t destination_device = 0;      ///< 0 unspecified
  std::uint16_t destination_enumerator = 0;
  std::uint16_t source_enumerator = 0;
  std::uint32_t source_device = 0;
};

void write_network_frame(std::vector<std::uint8_t>& out, const NetworkFrame& nf);
/// Reads a network frame at the start of `packet`; checks version, offset and sizes. On bad_sync
/// (a version out of range) only `out.protocol_version` is set.
[[nodiscard]] DecodeStatus read_network_frame(std::span<const std::uint8_t> packet,
                                              NetworkFrame& out) noexcept;

/// Addressing of the packets of one transmission.
struct Addressing {
  std::uint32_t source_device = 0;
  std::uint16_t source_enumerator = 0;
  std::uint32_t destination_device = 0;
  std::uint16_t destination_enumerator = 0;
};

/// Splits one record into network packets of at most `max_packet_bytes` (incl. the 36-byte
/// frame); all but the last carry the same amount of data. Packets are appended to `out`
/// back to back; returns the number of packets. The DRF travels only in the first packet
/// (it is the start of the record's bytes).
std::size_t fragment(std::span<const std::uint8_t> record, std::uint16_t transmission_id,
                     const Addressing& addressing, std::vector<std::uint8_t>& out,
                     std::size_t max_packet_bytes = kMaxPacketBytes);

/// Joins network packets back into records. Feed it bytes as they arrive from a stream (TCP) with
/// feed_stream(), or one datagram at a time (UDP) with feed_packet(). Complete records go to the
/// callback (the span is valid during the call). Bad frames, out-of-order or foreign packets are
/// counted and dropped; the stream resynchronises on the next plausible frame. Not thread safe.
class Reassembler {
 public:
  using OnRecord = std::function<void(const NetworkFrame& first, std::span<const std::uint8_t> record)>;
  explicit Reassembler(OnRecord on_record, std::size_t max_record_bytes = kMaxRecordBytes)
      : on_record_(std::move(on_record)), max_record_bytes_(max_record_bytes) {}

  void feed_stream(std::span<const std::uint8_t> bytes);
  void feed_packet(std::span<const std::uint8_t> packet);
  /// Forgets a partly received record and buffered stream bytes.
  void reset() noexcept;

  struct Counters {
    std::uint64_t records = 0;        ///< complete records delivered
    std::uint64_t bad_frames = 0;     ///< packets with an impossible network frame
    std::uint64_t sequence_errors = 0;///< missing, repeated or foreign fragments (record dropped)
    std::uint64_t resync_bytes = 0;   ///< stream bytes skipped while looking for a frame
    std::uint64_t oversize = 0;       ///< records larger than the limit (dropped)
  };
  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }
  /// Bytes waiting in the stream buffer (an incomplete packet).
  [[nodiscard]] std::size_t pending_bytes() const noexcept { return stream_.size() - stream_pos_; }

 private:
  void accept_packet(const NetworkFrame& nf, std::span<const std::uint8_t> data);

  OnRecord on_record_;
  std::size_t max_record_bytes_;
  std::vector<std::uint8_t> stream_;
  std::size_t stream_pos_ = 0;
  std::vector<std::uint8_t> record_;
  NetworkFrame first_{};
  bool in_record_ = false;
  bool resyncing_ = false;
  std::uint32_t next_sequence_ = 0;
  Counters counters_{};
};

}  // namespace mbemu::protocols::s7k
