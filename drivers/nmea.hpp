#pragma once
// NMEA 0183 sentence parsing: checksum, field splitting, and a table of sentence decoders
// (GGA, RMC, VTG, HDT, HDG, THS, ZDA, GST, $PSXN 20/22/23, $PASHR). Decoders match the
// three-letter sentence type and ignore the talker ("$INGGA", "$GPGGA" and "$24GGA" are all GGA).
// A checksum is required; upper- and lower-case hex digits are accepted.
//
// All functions are pure, noexcept, allocation free and thread safe.
//
// Sign conventions converted here (see docs/inputs.md):
//   $PSXN,23  roll + port up (= model starboard down +), pitch + bow up, heave + DOWN -> negated.
//   $PASHR    roll + starboard down, pitch + bow up, heave + up: taken as is.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "drivers/nav_message.hpp"

namespace mbemu::drivers::nmea {

constexpr std::size_t kMaxFields = 40;

/// The XOR of every byte of `body` (the characters strictly between '$'/'!' and '*').
[[nodiscard]] constexpr std::uint8_t checksum(std::string_view body) noexcept {
  std::uint8_t c = 0;
  for (char ch : body) c = static_cast<std::uint8_t>(c ^ static_cast<std::uint8_t>(ch));
  return c;
}

/// The value of one hex digit of either case, or -1.
[[nodiscard]] constexpr int hex_digit(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

/// A sentence split into its fields: fields[0] is the tag ("GPGGA", "PSXN"), no '$', no checksum.
struct Fields {
  std::array<std::string_view, kMaxFields> f{};
  std::size_t n = 0;
  [[nodiscard]] std::string_view operator[](std::size_t i) const noexcept {
    return i < n ? f[i] : std::string_view{};
  }
};

/// Checks framing and checksum of one sentence ("$...*hh", optional trailing CR/LF) and splits it.
/// Returns ok, bad_frame, missing_checksum or bad_checksum. Sentences with more than kMaxFields
/// fields keep the first kMaxFields - 1 and the rest in the last one.
[[nodiscard]] ParseStatus split(std::string_view sentence, Fields& out) noexcept;

/// The three-letter sentence type of a tag: the last three letters of a talker sentence
/// ("GPGGA" -> "GGA"), or the whole tag of a proprietary one ("PSXN").
[[nodiscard]] std::string_view sentence_type(std::string_view tag) noexcept;

/// Parses one NMEA sentence (with '$' or '!', checksum, optional CR/LF) into `out`.
/// Returns ok when `out` holds data; see ParseStatus for the rest. `out` is reset first.
[[nodiscard]] ParseStatus parse(std::string_view sentence, NavMessage& out) noexcept;

// Field parsers, exposed for tests and the log translator. Each returns nullopt on a bad or empty
// field.
/// "hhmmss" or "hhmmss.sss": nanoseconds since midnight.
[[nodiscard]] std::optional<std::int64_t> parse_time_of_day(std::string_view s) noexcept;
/// "ddmm.mmmm" + "N"/"S" (or "dddmm.mmmm" + "E"/"W"): signed degrees.
[[nodiscard]] std::optional<double> parse_angle(std::string_view value, std::string_view hemi,
                                                bool longitude) noexcept;
[[nodiscard]] std::optional<double> parse_double(std::string_view s) noexcept;
[[nodiscard]] std::optional<long> parse_int(std::string_view s) noexcept;

constexpr double kKnotToMS = 1852.0 / 3600.0;

}  // namespace mbemu::drivers::nmea
