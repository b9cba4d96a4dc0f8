#pragma once
// Sensor records implied by a ping: the position and attitude of the reference point at
// transmit, as a ping carries them. Used where a recording must hold separate position and
// attitude datagrams but only pings are at hand (the .all writer over UDP, `mbemu convert`,
// `mbemu simulate`). Pure functions, thread safe.

#include "src/model/nav.hpp"
#include "src/model/ping.hpp"

namespace mbemu::protocols {

/// The ping's position fix at its transmit time (no raw sentence; status from position_status).
[[nodiscard]] inline model::PositionSample position_of(const model::Ping& p) {
  model::PositionSample f;
  f.t_utc_ns = p.t_utc_ns;
  f.t_received_utc_ns = p.t_utc_ns;
  f.lat_deg = p.lat_deg;
  f.lon_deg = p.lon_deg;
  f.ellipsoid_height_m = static_cast<double>(p.ellipsoid_height_m);
  f.sog_m_s = p.sog_m_s;
  f.cog_deg = p.cog_deg;
  f.gga_quality = p.position_status == 0 ? 1 : 0;
  return f;
}

/// The ping's attitude at its transmit time.
[[nodiscard]] inline model::AttitudeSample attitude_of(const model::Ping& p) {
  model::AttitudeSample a;
  a.t_utc_ns = p.t_utc_ns;
  a.roll_deg = static_cast<double>(p.roll_deg);
  a.pitch_deg = static_cast<double>(p.pitch_deg);
  a.heading_deg = static_cast<double>(p.heading_deg);
  a.heave_up_m = static_cast<double>(p.heave_up_m);
  a.status = p.attitude_status;
  return a;
}

}  // namespace mbemu::protocols
