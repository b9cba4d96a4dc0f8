#pragma once
// The water-column dump of `mbemu simulate --water-column` (DIR/water_column.mbwc) and its reader
// for `mbemu plot --water-column`: model::WaterColumn fans as they are, little-endian, so the
// picture can be drawn before (and independently of) the vendor water-column files.
//   file:  "MBWCDUMP" (8 bytes), u32 version (1), then fans
//   fan:   u32 byte length of the rest, u32 ping_counter, i64 t_utc_ns, u8 rx_fan_index,
//          u8 rx_fans_per_ping, u8 phase (model::WaterColumnPhase), u8 tvg_function_x,
//          f32 sample_rate_hz, f32 sound_speed_at_tx_m_s, f32 tvg_offset_db,
//          f32 absorption_db_per_km, u32 beams; per beam f32 beam_angle_re_vertical_deg,
//          u32 start_range_samples, u32 detected_range_samples, u32 num_samples; then every
//          beam's i16 amplitude_cdb in turn, then (phase not off) the i16 phase_cdeg.
// Not thread safe (one writer per file).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "src/model/water_column.hpp"

namespace mbemu::tools {

/// Appends one fan's bytes to `out`.
void append_water_column_dump(const model::WaterColumn& fan, std::vector<std::uint8_t>& out);
/// The file header (written once at the start).
[[nodiscard]] std::vector<std::uint8_t> water_column_dump_header();
/// Reads every fan of a dump. Returns false with `error` set (naming the byte offset) for a file
/// that is not a dump or is cut short; the fans read before stay in `fans`.
[[nodiscard]] bool read_water_column_dump(const std::filesystem::path& path,
                                          std::vector<model::WaterColumn>& fans,
                                          std::string& error);

}  // namespace mbemu::tools
