#pragma once
// Format-neutral navigation, attitude, clock and sound-speed samples. Drivers produce them,
// the simulation consumes them, codecs translate them to and from vendor datagrams.
// Plain value types; not synchronised (copy them between threads).

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "src/model/time.hpp"

namespace mbemu::model {

/// A position fix of the reference point (or of the antenna, where stated), WGS 84.
struct PositionSample {
  UtcNs t_utc_ns = 0;              ///< time of validity of the fix
  UtcNs t_received_utc_ns = 0;     ///< time the fix arrived at mbemu (0 = unknown)
  double lat_deg = 0.0;            ///< latitude (degrees, north positive)
  double lon_deg = 0.0;            ///< longitude (degrees, east positive)
  double ellipsoid_height_m = 0.0; ///< height above the WGS 84 ellipsoid (m, up)
  float fix_quality_m = 1.0F;      ///< horizontal 1-sigma uncertainty (m)
  float sog_m_s = 0.0F;            ///< speed over ground (m/s); negative = unknown
  float cog_deg = 0.0F;            ///< course over ground (degrees true, 0..360)
  std::uint8_t gga_quality = 1;    ///< GGA fix quality indicator (0 invalid .. 8 simulator)
  std::uint8_t satellites = 12;
  std::string raw_sentence;        ///< the input sentence it came from (e.g. "$GPGGA,..."), no CRLF
};

/// Vessel attitude. Frames: body forward-right-down, navigation north-east-down.
/// roll positive starboard down (port up), pitch positive bow up, heading clockwise from true north,
/// heave positive up (the vessel above its mean level).
struct AttitudeSample {
  UtcNs t_utc_ns = 0;
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double heading_deg = 0.0;  ///< 0..360
  double heave_up_m = 0.0;
  double roll_rate_deg_s = 0.0;
  double pitch_rate_deg_s = 0.0;
  double yaw_rate_deg_s = 0.0;
  std::uint32_t status = 0;  ///< 0 = valid; nonzero = the sensor flagged the sample
  /// The sensor's own position at t_utc_ns (WGS 84 degrees, ellipsoid height m up), when it sends
  /// one with its attitude as an INS does (KM binary, the built-in navigation); NaN otherwise.
  /// KMALL #SKM samples carry it, so a reader interpolates position and attitude alike.
  double lat_deg = std::numeric_limits<double>::quiet_NaN();
  double lon_deg = std::numeric_limits<double>::quiet_NaN();
  double ellipsoid_height_m = std::numeric_limits<double>::quiet_NaN();
  [[nodiscard]] bool has_position() const noexcept {
    return std::isfinite(lat_deg) && std::isfinite(lon_deg);
  }
};

/// An external clock message (ZDA), with the offset of the sonar clock from it.
struct ClockSample {
  UtcNs t_utc_ns = 0;           ///< the time the clock message states
  UtcNs t_received_utc_ns = 0;  ///< the sonar's time when it arrived
  bool pps_in_use = false;
  std::string raw_sentence;
};

/// Surface sound speed at the transducer (a probe on the hull).
struct SurfaceSoundSpeed {
  UtcNs t_utc_ns = 0;
  double speed_m_s = 1500.0;
  double temperature_c = 10.0;
  double salinity_psu = 35.0;
  double pressure_pa = 0.0;
};

}  // namespace mbemu::model
