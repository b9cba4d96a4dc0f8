#pragma once
// Kongsberg's sound velocity profile input sentences (the text SIS / K-Controller take on their
// profile port, and what Sound Speed Manager transmits), checked and split into a profile:
//
//   $ttSnn,iiiii,nnnn,hhmmss,dd,mm,yyyy,<nnnn points>,lat,N|S,lon,E|W,<more fields>,*hh[\]CR LF
//
// tt: any two-letter talker ("MV" from SSM); iiiii: profile identifier (ignored); nnnn: number of
// points; the cast's UTC time and date; each point is four fields depth (m, down from the
// surface), sound speed (m/s), temperature (deg C), salinity (psu), whose layout depends on nn:
//   S00, S10: depth, speed, empty, empty
//   S01, S12: depth, speed, temperature, salinity
//   S02, S22: depth, empty, temperature, salinity -> `unsupported` (no speed given; we compute none)
// Points may be followed by CR LF before the next depth (SSM writes one point per line). lat/lon
// are "ddmm.mm"/"dddmm.mm" with hemisphere letters; empty = unknown (0). Fields after them
// (atmospheric pressure, comment) are ignored. The checksum is the XOR of every byte between '$'
// and '*', two hex digits of either case; it is required. Anything after it may only be '\',
// CR, LF or blanks.
// The "1x"/"2x" variants mean "for the operator to apply" in SIS; `apply_now` tells them apart.
// Semantic checks (depth increasing, speed range) are the profile loader's (geo::validate_svp).
//
// Pure, noexcept (allocation failure returns bad_field), thread safe.

#include <string_view>

#include "drivers/nav_message.hpp"
#include "src/model/svp.hpp"

namespace mbemu::drivers {

struct KongsbergSvp {
  char format[4] = {0, 0, 0, 0};  ///< "S01" ...
  bool apply_now = true;          ///< S00/S01/S02; false for S10/S12/S22
  model::SoundVelocityProfile profile;  ///< t_utc_ns from the header (0 when the date is empty)
};

/// True when `text` (leading blanks skipped) starts like a Kongsberg profile sentence
/// ("$" + two talker letters + 'S' + two digits + ','), whether or not it is valid.
[[nodiscard]] bool looks_like_kongsberg_svp(std::string_view text) noexcept;

/// Parses one sentence into `out` (reset first). Returns ok, bad_frame (not such a sentence),
/// missing_checksum, bad_checksum, unsupported (S02/S22 or an unknown Snn), too_few_fields (fewer
/// fields than nnnn points need) or bad_field (a number, date or position that does not parse).
[[nodiscard]] ParseStatus parse_kongsberg_svp(std::string_view text, KongsbergSvp& out) noexcept;

/// `text` without leading and trailing blanks, tabs, CR and LF.
[[nodiscard]] std::string_view trim_blanks(std::string_view text) noexcept;

/// Checks "$<body>*hh" framing of a Kongsberg text sentence with the trailer rules above; on ok
/// `body` is the text between '$' and '*'.
[[nodiscard]] ParseStatus check_kongsberg_sentence(std::string_view text,
                                                   std::string_view& body) noexcept;

}  // namespace mbemu::drivers
