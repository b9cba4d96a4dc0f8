#pragma once
// KMALL (Kongsberg SIS 5 / K-Controller, EM datagram format 410224 rev H/I): the framing shared by
// every datagram and the constants of the datagrams mbemu writes.
//
// Framing: little-endian, 4-byte aligned. Every datagram = 20-byte header {u32 numBytesDgm,
// char[4] "#XYZ", u8 dgmVersion, u8 systemID, u16 echoSounderID, u32 time_sec, u32 time_nanosec}
// + body + u32 numBytesDgm again (both length fields count the whole datagram). Header times are
// UTC seconds and nanoseconds since the Unix epoch, no leap seconds.
// All functions here are pure and thread safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "protocols/byte_io.hpp"
#include "src/model/time.hpp"

namespace mbemu::protocols::kmall {

inline constexpr std::size_t kHeaderBytes = 20;
inline constexpr std::size_t kTrailerBytes = 4;
inline constexpr std::size_t kMinDatagramBytes = kHeaderBytes + kTrailerBytes;
/// Largest datagram a decoder accepts (a KMALL file may hold M datagrams above the UDP limit).
inline constexpr std::size_t kMaxDatagramBytes = 16U << 20U;
/// Largest UDP payload the PU sends; bigger M datagrams are partitioned (EMdgmMpartition).
inline constexpr std::size_t kMaxUdpDatagramBytes = 64'000;
/// Most partitions of one datagram a receiver accepts (MAX_NUM_MWC_DGMS; MRZ uses at most 32).
inline constexpr std::uint16_t kMaxPartitions = 256;
/// Offset of EMdgmMpartition {u16 numOfDgms, u16 dgmNum} in every M datagram.
inline constexpr std::size_t kPartitionOffset = kHeaderBytes;
/// Offset of the M body (EMdgmMbody) and so of everything a partition slices.
inline constexpr std::size_t kMBodyOffset = kHeaderBytes + 4;

/// The KMALL format revision written (EMdgmFormat.h "Rev F" .. "Rev I"); readers such as Qinsy
/// gate on it. Only #MRZ changes between them as mbemu writes it: version 0 (rev F: pingInfo 144
/// bytes, tx sector 36), 1 (G), 2 (H) and 3 (I), the last three with pingInfo 152 and tx sector
/// 48. The other datagrams are written at the versions below for every revision.
enum class Revision : std::uint8_t { F, G, H, I };
/// The newest revision that MB-System (format 261) and kmall.py both read: the default.
inline constexpr Revision kDefaultRevision = Revision::I;

/// #MRZ dgmVersion of a revision (F 0, G 1, H 2, I 3).
[[nodiscard]] constexpr std::uint8_t mrz_version(Revision r) noexcept {
  return static_cast<std::uint8_t>(r);
}
/// The revision's letter, e.g. 'I'.
[[nodiscard]] constexpr char revision_letter(Revision r) noexcept {
  return static_cast<char>('F' + static_cast<int>(r));
}
/// Parses "F", "G", "H" or "I"; false for anything else (out unchanged).
[[nodiscard]] constexpr bool parse_revision(std::string_view text, Revision& out) noexcept {
  if (text.size() != 1 || text[0] < 'F' || text[0] > 'I') return false;
  out = static_cast<Revision>(text[0] - 'F');
  return true;
}

// Datagram versions mbemu writes (rev I numbering).
inline constexpr std::uint8_t kIipVersion = 0;
inline constexpr std::uint8_t kIopVersion = 0;
inline constexpr std::uint8_t kSpoVersion = 0;
inline constexpr std::uint8_t kSkmVersion = 1;
inline constexpr std::uint8_t kSvpVersion = 1;
inline constexpr std::uint8_t kSvtVersion = 0;
inline constexpr std::uint8_t kSclVersion = 0;
inline constexpr std::uint8_t kMrzVersion = mrz_version(kDefaultRevision);

// Struct sizes of the versions written (the numBytes... fields; decoders honour the fields).
inline constexpr std::uint16_t kMBodyBytes = 12;
inline constexpr std::uint16_t kPingInfoBytes = 152;     ///< MRZ v1+
inline constexpr std::uint16_t kPingInfoBytesV0 = 144;   ///< MRZ v0 (rev F)
inline constexpr std::uint16_t kTxSectorBytes = 48;      ///< MRZ v1+
inline constexpr std::uint16_t kTxSectorBytesV0 = 36;    ///< MRZ v0 (rev F)
inline constexpr std::uint16_t kRxInfoBytes = 32;
inline constexpr std::uint16_t kExtraDetClassBytes = 4;
inline constexpr std::uint16_t kSoundingBytes = 120;
inline constexpr std::uint16_t kKmBinaryBytes = 120;     ///< KMbinary without delayed heave
inline constexpr std::uint16_t kSkmSampleBytes = 132;    ///< KMbinary + KMdelayedHeave
inline constexpr std::uint16_t kSkmInfoBytes = 12;
inline constexpr std::uint16_t kSvtInfoBytes = 20;
inline constexpr std::uint16_t kSvtSampleBytes = 24;
inline constexpr std::uint16_t kSvpCommonBytes = 28;
inline constexpr std::uint16_t kSvpPointBytes = 20;
inline constexpr std::uint16_t kSensorCommonBytes = 8;
inline constexpr std::size_t kMaxSkmSamples = 148;       ///< MAX_ATT_SAMPLES
inline constexpr std::size_t kMaxSpoRawBytes = 250;      ///< MAX_SPO_DATALENGTH
inline constexpr std::size_t kMaxSclRawBytes = 64;       ///< MAX_SCL_DATALENGTH

// "Unavailable" values of the format.
inline constexpr double kUnavailableLatLon_deg = 200.0;
inline constexpr float kUnavailableSpeed_m_s = -1.0F;
inline constexpr float kUnavailableCourse_deg = -4.0F;
inline constexpr float kUnavailableHeight_m = -999.0F;

/// A datagram type as its four characters, e.g. "#MRZ".
using TypeCode = std::array<char, 4>;

[[nodiscard]] constexpr TypeCode type_code(std::string_view s) noexcept {
  return {s[0], s[1], s[2], s[3]};
}

/// The 20-byte header, times converted to UTC nanoseconds.
struct Header {
  std::uint32_t num_bytes = 0;
  TypeCode type{};
  std::uint8_t version = 0;
  std::uint8_t system_id = 0;
  std::uint16_t echo_sounder_id = 0;
  model::UtcNs t_utc_ns = 0;

  [[nodiscard]] std::string_view type_name() const noexcept { return {type.data(), type.size()}; }
  /// M datagrams (#MRZ, #MWC) are the ones that carry a partition struct.
  [[nodiscard]] bool is_m_datagram() const noexcept { return type[1] == 'M'; }
};

/// True when the four bytes look like a KMALL type code: '#' and three upper-case letters.
[[nodiscard]] bool plausible_type(std::span<const std::uint8_t> four) noexcept;

/// Reads a header at `at` (no checks beyond bounds); false when fewer than 20 bytes remain.
[[nodiscard]] bool read_header(std::span<const std::uint8_t> bytes, std::size_t at,
                               Header& out) noexcept;

/// Splits a UTC time into the header's seconds and nanoseconds (times before 1970 clamp to 0).
void split_time(model::UtcNs t_utc_ns, std::uint32_t& sec, std::uint32_t& nanosec) noexcept;
[[nodiscard]] model::UtcNs join_time(std::uint32_t sec, std::uint32_t nanosec) noexcept;

/// Starts a datagram in `w`: writes the header with a zero length; returns its start offset.
std::size_t begin_datagram(ByteWriter& w, std::string_view type, std::uint8_t version,
                           std::uint8_t system_id, std::uint16_t echo_sounder_id,
                           model::UtcNs t_utc_ns);
/// Completes the datagram begun at `start`: pads the body to 4 bytes, appends the trailing
/// length and patches the leading one. Returns the datagram's size.
std::size_t end_datagram(ByteWriter& w, std::size_t start);

}  // namespace mbemu::protocols::kmall
