#pragma once
// What one decoded input frame says, before it is turned into model samples: the parsers'
// common output. Every format's sign convention is already converted to the model's here
// (roll positive starboard down, pitch positive bow up, heave positive up, heading clockwise
// from true north). Plain value type, no allocation; not synchronised.

#include <array>
#include <cstdint>
#include <string_view>

#include "src/model/time.hpp"

namespace mbemu::drivers {

/// Why a frame was accepted or dropped. Wire input never throws: parsers return one of these and
/// the caller counts it (see ParseCounters).
enum class ParseStatus : std::uint8_t {
  ok,                ///< decoded; the message's fields are valid
  no_data,           ///< well formed, but the sensor sent empty fields or flagged it invalid
  unsupported,       ///< well formed (checksum passes) but a type we do not decode (GSV, AIS ...)
  bad_checksum,      ///< the checksum does not match
  missing_checksum,  ///< an NMEA sentence without "*hh"
  too_few_fields,    ///< fewer fields than the sentence type needs
  bad_field,         ///< a field that does not parse or is out of its range
  bad_frame,         ///< wrong length, bad start or sync bytes, characters outside ASCII
  no_time,           ///< decoded, but no date or time could be attached (decoder level)
  implausible_time,  ///< decoded, but its time is too far from its arrival (decoder level)
  rate_limited,      ///< not decoded: over the input's frame rate limit (decoder level)
  count_
};

constexpr std::size_t kParseStatusCount = static_cast<std::size_t>(ParseStatus::count_);

/// Short stable name of a status ("bad_checksum"), for counters and logs.
[[nodiscard]] std::string_view to_string(ParseStatus s) noexcept;

/// True when the frame itself was intact (its checksum or framing passed), whether or not we
/// decode its type: ok, no_data, unsupported, no_time, implausible_time.
[[nodiscard]] constexpr bool frame_intact(ParseStatus s) noexcept {
  return s == ParseStatus::ok || s == ParseStatus::no_data || s == ParseStatus::unsupported ||
         s == ParseStatus::no_time || s == ParseStatus::implausible_time;
}

/// True for the intact frames an input ignores by design rather than rejects: the sensor said
/// it has no data (a no-fix GGA, an empty HDT), or a type we do not decode.
[[nodiscard]] constexpr bool frame_ignored(ParseStatus s) noexcept {
  return s == ParseStatus::no_data || s == ParseStatus::unsupported;
}

/// The message types the parsers decode (plus `other` for intact frames of other types).
enum class MessageType : std::uint8_t {
  other,
  gga,     ///< NMEA GGA: fix data
  rmc,     ///< NMEA RMC: recommended minimum (position, speed, course, date)
  vtg,     ///< NMEA VTG: course and speed over ground
  hdt,     ///< NMEA HDT: true heading
  hdg,     ///< NMEA HDG: magnetic heading with deviation and variation (true = mag + dev + var)
  ths,     ///< NMEA THS: true heading with a mode
  zda,     ///< NMEA ZDA: time and date
  gst,     ///< NMEA GST: position error statistics
  psxn20,  ///< Seapath $PSXN,20: quality of position, height, heading, roll/pitch
  psxn22,  ///< Seapath $PSXN,22: gyro calibration (carried, not used)
  psxn23,  ///< Seapath $PSXN,23: roll, pitch, heading, heave
  pashr,   ///< $PASHR (POS MV / OxTS form): time, heading, roll, pitch, heave, accuracies
  tss1,    ///< TSS1 ASCII attitude ":XXAAAA MHHHHQMRRRR MPPPP"
  em3000,  ///< Kongsberg EM Attitude 3000 binary (10 bytes)
  kmb,     ///< Kongsberg KM binary "#KMB" (132 bytes)
  count_
};

constexpr std::size_t kMessageTypeCount = static_cast<std::size_t>(MessageType::count_);

[[nodiscard]] std::string_view to_string(MessageType t) noexcept;

/// Bits of NavMessage::fields saying which members hold data.
namespace field {
constexpr std::uint32_t kTimeOfDay = 1U << 0;   ///< time_of_day_ns
constexpr std::uint32_t kUtc = 1U << 1;         ///< t_utc_ns (a full date and time)
constexpr std::uint32_t kPosition = 1U << 2;    ///< lat_deg, lon_deg
constexpr std::uint32_t kHeight = 1U << 3;      ///< ellipsoid_height_m (and altitude_msl_m)
constexpr std::uint32_t kVelocity = 1U << 4;    ///< sog_m_s, cog_deg
constexpr std::uint32_t kHeading = 1U << 5;     ///< heading_deg
constexpr std::uint32_t kRollPitch = 1U << 6;   ///< roll_deg, pitch_deg
constexpr std::uint32_t kHeave = 1U << 7;       ///< heave_up_m
constexpr std::uint32_t kRates = 1U << 8;       ///< roll/pitch/yaw rates
constexpr std::uint32_t kPositionSigma = 1U << 9;  ///< lat/lon/height sigma
constexpr std::uint32_t kAttitudeSigma = 1U << 10; ///< roll/pitch/heading sigma
constexpr std::uint32_t kQuality = 1U << 11;    ///< psxn20 quality codes
constexpr std::uint32_t kFixQuality = 1U << 12; ///< gga_quality, satellites, hdop
}  // namespace field

/// One decoded frame. Units and frames as in the model (see the file comment); angles in degrees.
struct NavMessage {
  MessageType type = MessageType::other;
  std::uint32_t fields = 0;            ///< field:: bits
  std::int64_t time_of_day_ns = 0;     ///< since the preceding UTC midnight, 0 .. 86 400 s
  model::UtcNs t_utc_ns = 0;           ///< full UTC time (ZDA, RMC, KMB)
  double lat_deg = 0.0;                ///< WGS 84, north positive
  double lon_deg = 0.0;                ///< WGS 84, east positive
  double ellipsoid_height_m = 0.0;     ///< above the ellipsoid, up (GGA: altitude + separation)
  double altitude_msl_m = 0.0;         ///< GGA antenna altitude above the geoid
  double sog_m_s = 0.0;                ///< speed over ground
  double cog_deg = 0.0;                ///< course over ground, true, 0..360
  double heading_deg = 0.0;            ///< true heading, 0..360
  double roll_deg = 0.0;               ///< starboard down positive
  double pitch_deg = 0.0;              ///< bow up positive
  double heave_up_m = 0.0;             ///< up positive
  double roll_rate_deg_s = 0.0;
  double pitch_rate_deg_s = 0.0;
  double yaw_rate_deg_s = 0.0;
  double lat_sigma_m = 0.0;            ///< 1-sigma errors (GST, KMB)
  double lon_sigma_m = 0.0;
  double height_sigma_m = 0.0;
  double roll_sigma_deg = 0.0;         ///< 1-sigma attitude errors (PASHR, KMB)
  double pitch_sigma_deg = 0.0;
  double heading_sigma_deg = 0.0;
  float hdop = 0.0F;                   ///< GGA horizontal dilution of precision
  std::uint8_t gga_quality = 0;        ///< GGA fix quality 0..8
  std::uint8_t satellites = 0;
  /// PSXN,20 quality codes (0 normal, 1 reduced, 2 invalid): horizontal, height, heading,
  /// roll/pitch.
  std::array<std::uint8_t, 4> quality{};
  /// Sensor status in the sample's own coding: EM3000 status byte, KMB status word, TSS1 status
  /// character, PASHR INS status; 0 where the format has none.
  std::uint32_t sensor_status = 0;
  bool status_invalid = false;         ///< the sensor flagged the sample invalid
  bool status_reduced = false;         ///< the sensor flagged reduced accuracy

  [[nodiscard]] bool has(std::uint32_t bits) const noexcept { return (fields & bits) == bits; }
};

}  // namespace mbemu::drivers
