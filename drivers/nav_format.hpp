#pragma once
// Formatting of navigation output: NMEA 0183 GGA, RMC, VTG, HDT, ZDA (upper-case checksums,
// CR LF), Seapath $PSXN,23, TSS1 and EM Attitude 3000 binary, and the translation of recorded
// sentences to another place (lat/lon shift) with a new checksum. The inverse of the parsers:
// each output converts from the model's sign conventions to the format's.
//
// The append_* functions append to `out` (reuse one string: no allocation once it has grown).
// All functions are thread safe (no shared state).

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "src/model/nav.hpp"

namespace mbemu::drivers::format {

/// Appends "$" + body + "*HH\r\n" (the checksum of body).
void append_sentence(std::string& out, std::string_view body);

/// GGA from a position (time of day from t_utc_ns, ellipsoid height written as altitude with a
/// geoid separation of 0, quality and satellites from the sample, hdop 1.0). talker e.g. "GP".
void append_gga(std::string& out, std::string_view talker, const model::PositionSample& p);
/// RMC (status A, speed in knots, course, date, no magnetic variation, mode A).
void append_rmc(std::string& out, std::string_view talker, const model::PositionSample& p);
/// VTG (true course, no magnetic course, knots and km/h, mode A).
void append_vtg(std::string& out, std::string_view talker, double cog_deg, double sog_m_s);
void append_hdt(std::string& out, std::string_view talker, double heading_deg);
/// ZDA with local zone 00,00.
void append_zda(std::string& out, std::string_view talker, model::UtcNs t_utc_ns);
/// $PSXN,23: roll (+ port up), pitch (+ bow up), heading, heave (+ down).
void append_psxn23(std::string& out, const model::AttitudeSample& a);
/// TSS1 line + CR LF; accelerations written as 0; status 'F' (or 'f' when status != 0).
void append_tss1(std::string& out, const model::AttitudeSample& a);
/// EM Attitude 3000 frame, 10 bytes; status byte 0x90 (valid) or 0x9A when a.status != 0.
void append_em3000(std::string& out, const model::AttitudeSample& a);

/// The sentence with its latitude/longitude fields moved by (dlat_deg, dlon_deg) and a new
/// checksum, for GGA, RMC, GLL and GNS (any talker); any other input is returned unchanged.
/// The number of decimals of each field is kept. Longitude wraps to [-180, 180]; latitude is
/// clamped to +-90. No CR LF is added or kept.
[[nodiscard]] std::string translate_sentence(std::string_view sentence, double dlat_deg,
                                             double dlon_deg);
/// The sentence with its time moved by `shift_ns` (and a new checksum): the time of day of GGA,
/// RMC, ZDA, GST, GNS, GLL and $PASHR, and the date of RMC and ZDA. Fields keep their number of
/// decimals (digits beyond them are truncated, so shift by whole seconds for exact results);
/// a time of day without a date wraps around midnight. Other input is returned unchanged.
[[nodiscard]] std::string retime_sentence(std::string_view sentence, std::int64_t shift_ns);
/// Moves the times (UTC and delayed-heave time) in a KM binary frame in place.
void retime_kmb(std::span<std::uint8_t> frame, std::int64_t shift_ns) noexcept;

/// Moves the position in a KM binary frame (132+ bytes) in place.
void translate_kmb(std::span<std::uint8_t> frame, double dlat_deg, double dlon_deg) noexcept;

/// "ddmm.mmmm" / "dddmm.mmmm" with the given decimals of minutes, plus ",N"/",S" or ",E"/",W".
void append_angle(std::string& out, double angle_deg, bool longitude, int decimals);

}  // namespace mbemu::drivers::format
