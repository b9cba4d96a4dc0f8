#include "src/sim/soundings_csv.hpp"

#include <charconv>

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

namespace {

/// Appends a number (fixed notation, `decimals` digits) and a separator. std::to_chars: no
/// locale, no printf parsing, exact round-trip of what it prints.
void put(std::string& out, double v, int decimals, char sep = ',') {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  out.append(buf, r.ptr);
  out.push_back(sep);
}

void put(std::string& out, unsigned long v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
  out.push_back(',');
}

}  // namespace

void append_soundings_csv(const model::Ping& ping, std::span<const BeamTruth> truth,
                          std::string& out) {
  // Transmit time as seconds.micro: integer and fractional parts apart (no rounding of 1e9).
  char tbuf[48];
  const model::UtcNs sec = ping.t_utc_ns / model::kNsPerSecond;
  const model::UtcNs us = (ping.t_utc_ns % model::kNsPerSecond) / 1000;
  auto r = std::to_chars(tbuf, tbuf + 24, sec);
  *r.ptr++ = '.';
  for (model::UtcNs d = 100000; d > 0; d /= 10) *r.ptr++ = static_cast<char>('0' + (us / d) % 10);
  const std::string_view t_text(tbuf, static_cast<std::size_t>(r.ptr - tbuf));
  for (std::size_t i = 0; i < ping.soundings.size(); ++i) {
    const model::Sounding& s = ping.soundings[i];
    const bool valid = s.valid();
    put(out, static_cast<unsigned long>(ping.ping_counter));
    put(out, static_cast<unsigned long>(s.beam_index));
    out.append(t_text);
    out.append(valid ? ",1," : ",0,");
    out.append(reason_name(s.invalid_reason));
    out.push_back(',');
    if (valid) {
      put(out, ping.lat_deg + static_cast<double>(s.delta_lat_deg), 9);
      put(out, ping.lon_deg + static_cast<double>(s.delta_lon_deg), 9);
      put(out, static_cast<double>(s.x_m), 4);
      put(out, static_cast<double>(s.y_m), 4);
      put(out, static_cast<double>(s.z_m), 4);
    } else {
      out.append(",,,,,");
    }
    if (i < truth.size() && truth[i].valid) {
      put(out, truth[i].p_surface.x(), 4);
      put(out, truth[i].p_surface.y(), 4);
      put(out, truth[i].p_surface.z(), 4);
    } else {
      out.append(",,,");
    }
    if (valid) {
      put(out, static_cast<double>(s.twtt_s), 7);
      put(out, static_cast<double>(s.beam_angle_re_vertical_deg), 3);
      put(out, static_cast<double>(s.reflectivity_db), 2, '\n');
    } else {
      out.push_back(',');
      put(out, static_cast<double>(s.beam_angle_re_vertical_deg), 3);
      out.push_back('\n');
    }
  }
}

}  // namespace mbemu::sim
