#pragma once
// Helpers shared by the .all codec tests: file reading, decoding into a list, a synthetic ping.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "protocols/all/decoder.hpp"
#include "protocols/codec.hpp"
#include "src/model/ping.hpp"

namespace mbemu::test::all {

inline std::vector<std::uint8_t> read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline std::vector<protocols::Decoded> decode_all(std::span<const std::uint8_t> bytes) {
  std::vector<protocols::Decoded> out;
  protocols::all::decode_recording(bytes, [&](const protocols::Decoded& d) { out.push_back(d); });
  return out;
}

/// A ping with every field the .all datagrams carry set to a distinct, non-round value:
/// 3 sectors, `n` beams across +-65 deg, a few invalid and rejected beams.
inline model::Ping make_ping(std::size_t n = 256, model::UtcNs t_utc_ns = 1'589'272'201'123'000'000LL) {
  model::Ping p;
  p.ping_counter = 70'001;  // wraps to 4465 in the 16-bit .all counter
  p.t_utc_ns = t_utc_ns;
  p.model_number = 2040;
  p.serial_number = 217;
  p.lat_deg = 59.4287512;
  p.lon_deg = 10.4889013;
  p.ellipsoid_height_m = 41.25F;
  p.heading_deg = 123.45F;
  p.roll_deg = 2.37F;
  p.pitch_deg = -1.12F;
  p.heave_up_m = 0.31F;
  p.sog_m_s = 2.57F;
  p.cog_deg = 121.5F;
  p.sound_speed_at_tx_m_s = 1487.3F;
  p.tx_transducer_depth_m = 3.812F;
  p.z_water_level_re_ref_m = -1.25F;
  p.sample_rate_hz = 26'041.667F;
  p.tx_beamwidth_deg = 1.0F;
  p.rx_beamwidth_deg = 1.5F;
  p.max_coverage_port_deg = 65.0F;
  p.max_coverage_stbd_deg = 64.0F;
  p.min_depth_m = 3.0F;
  p.max_depth_m = 600.0F;
  p.absorption_db_per_km = 62.31F;
  p.depth_mode = 2;
  for (std::uint8_t s = 0; s < 3; ++s) {
    model::TxSector t;
    t.sector_index = static_cast<std::uint8_t>(2 - s);
    t.tilt_deg = -0.75F + 0.5F * s;
    t.centre_frequency_hz = 290'000.0F + 10'000.0F * s;
    t.bandwidth_hz = 11'250.0F;
    t.signal_length_s = 1.25e-4F;
    t.transmit_delay_s = 1.5e-4F * s;
    t.focus_range_m = 45.6F;
    t.absorption_db_per_km = 62.31F + s;
    t.waveform = s == 1 ? 1 : 0;
    p.tx_sectors.push_back(t);
  }
  for (std::size_t i = 0; i < n; ++i) {
    model::Sounding s;
    s.beam_index = static_cast<std::uint16_t>(i);
    const double a_deg = -65.0 + 130.0 * static_cast<double>(i) / static_cast<double>(n - 1);
    s.tx_sector = static_cast<std::uint8_t>(i * 3 / n);
    s.beam_angle_re_rx_deg = static_cast<float>(a_deg);
    const double depth_m = 52.0 + 0.01 * static_cast<double>(i);
    const double a = a_deg * 3.14159265358979 / 180.0;
    s.z_m = static_cast<float>(depth_m);
    s.y_m = static_cast<float>(depth_m * std::tan(a));
    s.x_m = static_cast<float>(0.3 - 0.001 * static_cast<double>(i));
    s.twtt_s = static_cast<float>(2.0 * depth_m / std::cos(a) / 1487.3);
    s.detection_method = i % 2 == 0 ? model::DetectionMethod::phase : model::DetectionMethod::amplitude;
    s.detection_window_s = static_cast<float>(40 + i % 7) / p.sample_rate_hz;
    s.quality_factor = 0.04F * static_cast<float>(i % 50);
    s.reflectivity_db = -20.0F - 0.1F * static_cast<float>(i % 100);
    s.incidence_angle_deg = static_cast<float>(std::fabs(a_deg));
    if (i % 97 == 5) {
      s.invalid_reason = model::InvalidReason::no_bottom;
      s.detection_method = model::DetectionMethod::none;
    }
    if (i % 89 == 7) {
      s.detection_type = model::DetectionType::rejected;
      s.detection_method = model::DetectionMethod::none;
    }
    p.soundings.push_back(s);
  }
  return p;
}

}  // namespace mbemu::test::all
