#include "src/sim/soundings_csv.hpp"

#include <cstdio>

namespace mbemu::sim {

const char* reason_name(model::InvalidReason r) noexcept {
  switch (r) {
    case model::InvalidReason::none: return "none";
    case model::InvalidReason::no_bottom: return "no_bottom";
    case model::InvalidReason::hole: return "hole";
    case model::InvalidReason::refracted: return "refracted";
    case model::InvalidReason::out_of_grid: return "out_of_grid";
    case model::InvalidReason::out_of_range: return "out_of_range";
    case model::InvalidReason::low_snr: return "low_snr";
    case model::InvalidReason::nav_invalid: return "nav_invalid";
  }
  return "unknown";
}

void append_soundings_csv(const model::Ping& ping, std::span<const BeamTruth> truth,
                          std::string& out) {
  char buf[512];
  const double t_s = static_cast<double>(ping.t_utc_ns / model::kNsPerSecond) +
                     static_cast<double>(ping.t_utc_ns % model::kNsPerSecond) * 1e-9;
  for (std::size_t i = 0; i < ping.soundings.size(); ++i) {
    const model::Sounding& s = ping.soundings[i];
    const bool valid = s.valid();
    int n = std::snprintf(buf, sizeof buf, "%u,%u,%.6f,%d,%s,", ping.ping_counter,
                          static_cast<unsigned>(s.beam_index), t_s, valid ? 1 : 0,
                          reason_name(s.invalid_reason));
    out.append(buf, static_cast<std::size_t>(n));
    if (valid) {
      n = std::snprintf(buf, sizeof buf, "%.9f,%.9f,%.4f,%.4f,%.4f,",
                        ping.lat_deg + static_cast<double>(s.delta_lat_deg),
                        ping.lon_deg + static_cast<double>(s.delta_lon_deg),
                        static_cast<double>(s.x_m), static_cast<double>(s.y_m),
                        static_cast<double>(s.z_m));
      out.append(buf, static_cast<std::size_t>(n));
    } else {
      out.append(",,,,,");
    }
    if (i < truth.size() && truth[i].valid) {
      n = std::snprintf(buf, sizeof buf, "%.4f,%.4f,%.4f,", truth[i].p_surface.x(),
                        truth[i].p_surface.y(), truth[i].p_surface.z());
      out.append(buf, static_cast<std::size_t>(n));
    } else {
      out.append(",,,");
    }
    if (valid) {
      n = std::snprintf(buf, sizeof buf, "%.7f,%.3f,%.2f\n", static_cast<double>(s.twtt_s),
                        static_cast<double>(s.beam_angle_re_vertical_deg),
                        static_cast<double>(s.reflectivity_db));
    } else {
      n = std::snprintf(buf, sizeof buf, ",%.3f,\n",
                        static_cast<double>(s.beam_angle_re_vertical_deg));
    }
    out.append(buf, static_cast<std::size_t>(n));
  }
}

}  // namespace mbemu::sim
