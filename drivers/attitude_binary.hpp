#pragma once
// Attitude formats that are not NMEA sentences: TSS1 (ASCII, fixed columns), Kongsberg EM
// Attitude 1000/3000 (10-byte binary) and Kongsberg KM binary "#KMB" (132-byte binary, little
// endian). Pure, noexcept, allocation free, thread safe.
//
// Sign conventions converted here (see docs/inputs.md):
//   TSS1    roll + port up, pitch + bow up, heave + up     -> all as the model.
//   EM3000  roll + port up, pitch + bow up, heave + up     -> all as the model.
//   KMB     roll + port up, pitch + bow up, heave + DOWN   -> heave negated.
// "Port up" is the same rotation as the model's "starboard down".

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "drivers/nav_message.hpp"

namespace mbemu::drivers::binary {

constexpr std::size_t kTss1Chars = 25;       ///< ":XXAAAA MHHHHQMRRRR MPPPP", without CR LF
constexpr std::size_t kEm3000Bytes = 10;
constexpr std::size_t kKmbBytes = 132;       ///< version 1
constexpr std::size_t kKmbMaxBytes = 512;    ///< larger length fields are treated as garbage
constexpr std::uint8_t kEm3000Sync = 0x90;

/// True for a first byte of an EM attitude frame: 0x00 (EM1000 sync) or an EM3000 status
/// (0x90 valid, 0x91 reduced, 0x9A invalid, 0xA0 sensor error).
[[nodiscard]] constexpr bool em3000_status_byte(std::uint8_t b) noexcept {
  return b == 0x00 || b == 0x90 || b == 0x91 || b == 0x9A || b == 0xA0;
}

/// TSS1 line (25 characters, trailing CR/LF allowed). Sets roll, pitch, heave; status character
/// in sensor_status; lower-case status (unstable) sets status_reduced.
[[nodiscard]] ParseStatus parse_tss1(std::string_view line, NavMessage& out) noexcept;

/// EM Attitude 1000/3000 frame of exactly 10 bytes. Ranges are checked (no checksum exists).
[[nodiscard]] ParseStatus parse_em3000(std::span<const std::uint8_t> frame,
                                       NavMessage& out) noexcept;

/// KM binary frame (length from its header, at least 132 bytes). Sets time, position, height,
/// attitude, rates, velocity and sigmas; invalid bits of the status word set status_invalid.
[[nodiscard]] ParseStatus parse_kmb(std::span<const std::uint8_t> frame, NavMessage& out) noexcept;

}  // namespace mbemu::drivers::binary
