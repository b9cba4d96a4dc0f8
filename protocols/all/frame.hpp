#pragma once
// Kongsberg EM .all (SIS 4) datagram framing, after the EM datagram formats manual 850-160692/R:
//
//   [u32 length]  STX(02h) type u16 model u32 date(yyyymmdd) u32 ms-since-midnight u16 counter
//                 u16 serial  body...  [spare 0]  ETX(03h)  u16 checksum
//
// The length counts the bytes after itself (STX through checksum) and is present in files only;
// UDP packets start at STX. The checksum is the 16-bit sum of the bytes strictly between STX and
// ETX; a spare zero byte before ETX makes the length even. All values little-endian.
// Pure functions over byte spans; thread safe; nothing here throws.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "protocols/byte_io.hpp"
#include "protocols/codec.hpp"
#include "src/model/time.hpp"

namespace mbemu::protocols::all {

constexpr std::uint8_t kStx = 0x02;
constexpr std::uint8_t kEtx = 0x03;
/// STX .. serial number: the common header in front of every body (bytes).
constexpr std::size_t kHeaderBytes = 16;
/// Bytes of the smallest possible datagram (header, ETX, checksum, made even), STX based.
constexpr std::size_t kMinDatagramBytes = 20;
/// Largest datagram accepted by the decoders (bytes from STX): a 'N' of 1024 beams and 20
/// sectors is 17 kB, seabed image and water column stay far below this bound.
constexpr std::size_t kMaxDatagramBytes = 1u << 20;

/// Where a datagram begins: files carry the 4-byte length first, UDP packets start at STX.
enum class Framing : std::uint8_t { file, udp };

/// The common header of every datagram. t_utc_ns is derived from date and time_ms.
struct Header {
  std::uint8_t type = 0;         ///< 'X', 'N', 'P' ...
  std::uint16_t model = 0;       ///< EM model number (120, 710, 2040 ...)
  std::uint32_t date = 0;        ///< year*10000 + month*100 + day
  std::uint32_t time_ms = 0;     ///< ms since midnight, 0 .. 86 399 999
  std::uint16_t counter = 0;     ///< ping / sample counter (the survey line number in 'I')
  std::uint16_t serial = 0;      ///< system serial number
  model::UtcNs t_utc_ns = 0;     ///< UTC of date + time_ms; 0 when the date is impossible
};

/// Date and time fields of a UTC time, rounded to the nearest millisecond.
struct DateTimeMs {
  std::uint32_t date = 0;
  std::uint32_t time_ms = 0;
};
[[nodiscard]] DateTimeMs to_date_time_ms(model::UtcNs t_utc_ns) noexcept;
/// UTC of a date (yyyymmdd) and ms since midnight; false when the date is not a calendar date
/// between 1970 and 2200 or the time is beyond a day.
[[nodiscard]] bool from_date_time_ms(std::uint32_t date, std::uint32_t time_ms,
                                     model::UtcNs& t_utc_ns) noexcept;

/// The 16-bit sum of the bytes (mod 65536).
[[nodiscard]] std::uint16_t checksum16(std::span<const std::uint8_t> bytes) noexcept;

/// Writes one datagram into a reused byte vector: begin() writes the (length and) header,
/// the caller appends the body through writer(), end() adds the spare, ETX, checksum and length.
/// Not thread safe; does not allocate once the vector has grown to the largest datagram.
class DatagramBuilder {
 public:
  DatagramBuilder(std::vector<std::uint8_t>& out, Framing framing) noexcept
      : out_(out), w_(out), framing_(framing) {}
  void begin(std::uint8_t type, std::uint16_t model, model::UtcNs t_utc_ns,
             std::uint16_t counter, std::uint16_t serial);
  [[nodiscard]] ByteWriter& writer() noexcept { return w_; }
  /// Completes the datagram; returns its bytes (from the length or STX to the checksum).
  std::span<const std::uint8_t> end();

 private:
  std::vector<std::uint8_t>& out_;
  ByteWriter w_;
  Framing framing_;
  std::size_t start_ = 0;  ///< where the datagram begins in out_
  std::size_t stx_ = 0;    ///< offset of STX in out_
};

/// Checks one datagram given from STX to the end of its checksum: STX, ETX, checksum, length.
/// The checksum is checked first: a datagram whose tail is damaged reports bad_checksum.
[[nodiscard]] DecodeStatus check_datagram(std::span<const std::uint8_t> stx_to_end) noexcept;

/// Reads the header of a datagram given from STX (bounds checked; false when too short).
[[nodiscard]] bool read_header(std::span<const std::uint8_t> stx_to_end, Header& h) noexcept;

/// True when a valid file-framed datagram (length, STX, ETX, checksum all consistent) starts at
/// `at`. Used to resynchronise after corrupt bytes.
[[nodiscard]] bool valid_file_datagram_at(std::span<const std::uint8_t> bytes,
                                          std::size_t at) noexcept;

/// True when a file-framed datagram plausibly starts at `at`: a length in range that fits the
/// input, STX and an alphanumeric type (its ETX and checksum are not checked).
[[nodiscard]] bool plausible_file_datagram_at(std::span<const std::uint8_t> bytes,
                                              std::size_t at) noexcept;

/// The datagram type as a printable name: "X", "N" ... or "0x1f" for a non-printable byte.
[[nodiscard]] std::string type_name(std::uint8_t type);

}  // namespace mbemu::protocols::all
