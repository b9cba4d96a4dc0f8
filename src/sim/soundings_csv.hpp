#pragma once
// soundings.csv of `mbemu simulate`: one row per beam per ping, the measured sounding and the
// truth behind it, so that errors can be studied with any tool. Columns (header exactly):
//   ping,beam,t_utc_s,valid,reason,lat_deg,lon_deg,x_m,y_m,z_m,true_x_m,true_y_m,true_z_m,
//   twtt_s,beam_angle_deg,reflectivity_db
// ping: the ping counter; t_utc_s: transmit time (s since the epoch); valid 1/0; reason: the
// model::InvalidReason name ("none" when valid); lat/lon: the measured sounding position (deg);
// x/y/z: measured, forward/starboard/down re the reference point (m, the sonar's surface frame);
// true_*: where the beam really met the seabed, re the true reference point in the true surface
// frame; twtt_s: measured two-way travel time; beam_angle_deg: nominal angle re vertical
// (starboard +); reflectivity_db: backscatter. Fields without a value (invalid beams) are empty.
// Not thread safe (appends to a caller's string).

#include <span>
#include <string>
#include <string_view>

#include "src/model/ping.hpp"
#include "src/sim/sonar.hpp"

namespace mbemu::sim {

inline constexpr std::string_view kSoundingsCsvHeader =
    "ping,beam,t_utc_s,valid,reason,lat_deg,lon_deg,x_m,y_m,z_m,true_x_m,true_y_m,true_z_m,"
    "twtt_s,beam_angle_deg,reflectivity_db";

[[nodiscard]] const char* reason_name(model::InvalidReason r) noexcept;

/// Appends the rows of one ping (with its truth, same order as the soundings; may be empty).
void append_soundings_csv(const model::Ping& ping, std::span<const BeamTruth> truth,
                          std::string& out);

}  // namespace mbemu::sim
