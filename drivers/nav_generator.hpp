#pragma once
// The built-in navigation source: a vessel running survey lines through waypoints at a constant
// speed, with roll, pitch, heave and yaw motion made of sums of sinusoids with seeded random
// phases (deterministic for a seed); and NavStream, which turns it into the byte stream a real
// INS would send: NMEA GGA/RMC/VTG/HDT at the position rate, ZDA once a second on the second,
// attitude ($PSXN,23, TSS1 or EM3000 binary) at the attitude rate, all on absolute epochs
// (start + k / rate, no drift).
//
// Path: legs between consecutive waypoints, flown there and back (A-B-C-B-A-B...) when `loop`
// is on, or stopping at the last waypoint. Within a leg lat/lon change linearly (a rhumb line,
// accurate for legs of a few tens of km); distances use the WGS 84 radii of curvature at the
// leg's mid latitude. Heading = course over ground + yaw motion; turns at waypoints are
// instantaneous in course (the motion is continuous).
//
// NavGenerator is immutable after construction and thread safe; NavStream is not thread safe.

#include <cstdint>
#include <string>
#include <vector>

#include "src/model/nav.hpp"

namespace mbemu::drivers {

struct Waypoint {
  double lat_deg = 0.0;  ///< WGS 84, -90..90
  double lon_deg = 0.0;  ///< WGS 84, -180..180
};

/// One motion channel: the main period and amplitude; two further components at 1.37x and
/// 0.61x the period with 45 % and 30 % of the amplitude give an irregular sea.
struct MotionChannel {
  double amplitude = 0.0;  ///< deg for roll/pitch/yaw, m for heave (amplitude of the main term)
  double period_s = 8.0;   ///< > 0
};

struct MotionSpec {
  MotionChannel roll_deg{2.5, 9.0};
  MotionChannel pitch_deg{1.0, 6.5};
  MotionChannel heave_m{0.4, 7.5};
  MotionChannel yaw_deg{0.6, 21.0};
};

struct NavGeneratorConfig {
  std::vector<Waypoint> waypoints;  ///< at least 2, consecutive ones distinct
  double speed_m_s = 2.5;           ///< > 0
  model::UtcNs start_utc_ns = 0;    ///< the vessel is at the first waypoint at this time
  double ellipsoid_height_m = 0.0;  ///< of the reference point
  bool loop = true;                 ///< run the lines back and forth forever
  std::uint64_t seed = 1;           ///< motion phases
  MotionSpec motion;
};

class NavGenerator {
 public:
  /// Throws std::invalid_argument naming the field when the configuration is unusable.
  explicit NavGenerator(NavGeneratorConfig config);

  [[nodiscard]] model::PositionSample position_at(model::UtcNs t_utc_ns) const noexcept;
  [[nodiscard]] model::AttitudeSample attitude_at(model::UtcNs t_utc_ns) const noexcept;
  /// Length of the waypoint path, one way (m).
  [[nodiscard]] double path_length_m() const noexcept { return legs_.back().end_m; }
  [[nodiscard]] const NavGeneratorConfig& config() const noexcept { return config_; }

 private:
  struct Leg {
    Waypoint from, to;
    double start_m = 0.0, end_m = 0.0;  ///< along the one-way path
    double course_deg = 0.0;
  };
  struct Term {
    double amplitude = 0.0, omega_rad_s = 0.0, phase_rad = 0.0;
  };
  struct Channel {
    Term terms[3];
    [[nodiscard]] double value(double t_s) const noexcept;
    [[nodiscard]] double rate(double t_s) const noexcept;
  };
  /// Position along the path: leg index, distance into it, and whether it is flown backwards.
  void locate(double s_m, std::size_t& leg, double& into_m, bool& reverse) const noexcept;

  NavGeneratorConfig config_;
  std::vector<Leg> legs_;
  Channel roll_, pitch_, heave_, yaw_;
};

/// What NavStream writes.
enum class AttitudeFormat : std::uint8_t { none, psxn23, tss1, em3000 };

struct NavStreamConfig {
  double position_rate_hz = 1.0;  ///< GGA/RMC/VTG/HDT epochs; 0 = none
  double attitude_rate_hz = 20.0; ///< attitude epochs; 0 = none
  bool gga = true, rmc = true, vtg = true, hdt = true, zda = true;
  AttitudeFormat attitude = AttitudeFormat::psxn23;
  std::string talker = "GP";      ///< two characters
};

/// One epoch's output: the bytes (sentences with CR LF, binary frames as is) valid at `t_utc_ns`.
struct NavChunk {
  model::UtcNs t_utc_ns = 0;
  std::string bytes;
  bool binary = false;  ///< an EM3000 frame
};

class NavStream {
 public:
  NavStream(const NavGenerator& generator, NavStreamConfig config);
  /// The next chunk in time order (ties: clock, then position, then attitude). Never ends.
  const NavChunk& next();

 private:
  struct Schedule {
    std::int64_t period_ns = 0;  ///< 0 = off
    std::int64_t k = 0;
    [[nodiscard]] model::UtcNs at(model::UtcNs t0) const noexcept { return t0 + k * period_ns; }
  };
  const NavGenerator& gen_;
  NavStreamConfig config_;
  model::UtcNs t0_utc_ns_ = 0;
  model::UtcNs zda_origin_shift_ns_ = 0;  ///< start -> first whole second
  Schedule zda_, position_, attitude_;
  NavChunk chunk_;
};

}  // namespace mbemu::drivers
