#pragma once
// Synthetic records for the KMALL tests: deterministic, with every field the codec carries set to
// a distinct, non-default value so that a dropped or swapped field shows up.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

#include "protocols/codec.hpp"
#include "src/model/installation.hpp"
#include "src/model/nav.hpp"
#include "src/model/ping.hpp"
#include "src/model/svp.hpp"
#include "src/model/time.hpp"

namespace mbemu::test {

inline constexpr model::UtcNs kT0 = 1'700'000'000LL * model::kNsPerSecond + 123'456'789LL;

/// A ping of `n` soundings across a flat seabed 50 m down, with `si_per_beam` seabed-image
/// samples per beam and two tx sectors (port half, starboard half).
inline model::Ping make_ping(std::size_t n, std::uint16_t si_per_beam, std::uint32_t counter = 7) {
  model::Ping p;
  p.ping_counter = counter;
  p.t_utc_ns = kT0 + static_cast<model::UtcNs>(counter) * 250'000'000LL;
  p.model_number = 2040;
  p.system_id = 3;
  p.lat_deg = 59.4518976;
  p.lon_deg = 10.4830397;
  p.ellipsoid_height_m = 37.5F;
  p.heading_deg = 187.25F;
  p.sound_speed_at_tx_m_s = 1457.5F;
  p.tx_transducer_depth_m = 2.75F;
  p.z_water_level_re_ref_m = -1.25F;
  p.ping_rate_hz = 4.5F;
  p.sample_rate_hz = 6127.5F;
  p.si_sample_rate_hz = 15318.5F;
  p.rx_beamwidth_deg = 0.7F;
  p.tx_beamwidth_deg = 0.4F;
  p.max_coverage_port_deg = 65.0F;
  p.max_coverage_stbd_deg = 62.5F;
  p.absorption_db_per_km = 83.5F;
  p.bs_normal_db = -19.5F;
  p.bs_oblique_db = -29.25F;
  p.depth_mode = 2;
  p.position_status = 0;
  p.attitude_status = 0;
  for (std::uint8_t k = 0; k < 2; ++k) {
    model::TxSector t;
    t.sector_index = k;
    t.tilt_deg = k == 0 ? -1.5F : 2.25F;
    t.centre_frequency_hz = k == 0 ? 285'000.0F : 315'000.0F;
    t.bandwidth_hz = 1930.0F + k;
    t.signal_length_s = 6.0e-4F;
    t.effective_signal_length_s = 4.11e-4F;
    t.transmit_delay_s = k * 1.0e-4F;
    t.focus_range_m = 40.0F + k;
    t.source_level_db = 221.0F - k;
    t.absorption_db_per_km = 80.0F + 3.0F * k;
    t.waveform = 0;
    p.tx_sectors.push_back(t);
  }
  const double depth_m = 50.0;
  for (std::size_t i = 0; i < n; ++i) {
    model::Sounding s;
    const double a_deg = -65.0 + 130.0 * static_cast<double>(i) / static_cast<double>(n > 1 ? n - 1 : 1);
    const double a_rad = a_deg * std::numbers::pi / 180.0;
    s.beam_index = static_cast<std::uint16_t>(i);
    s.tx_sector = a_deg < 0.0 ? 0 : 1;
    s.detection_method = i % 3 == 0 ? model::DetectionMethod::phase : model::DetectionMethod::amplitude;
    s.twtt_s = static_cast<float>(2.0 * depth_m / std::cos(a_rad) / 1480.0);
    s.beam_angle_re_rx_deg = static_cast<float>(a_deg);
    s.beam_angle_re_vertical_deg = static_cast<float>(a_deg + 0.5);
    s.along_angle_deg = p.tx_sectors[s.tx_sector].tilt_deg;
    s.x_m = static_cast<float>(0.01 * static_cast<double>(i));
    s.y_m = static_cast<float>(depth_m * std::tan(a_rad));
    s.z_m = static_cast<float>(depth_m);
    s.delta_lat_deg = static_cast<float>(1e-7 * static_cast<double>(i));
    s.delta_lon_deg = static_cast<float>(-2e-7 * static_cast<double>(i));
    s.reflectivity_db = static_cast<float>(-20.0 - 0.01 * static_cast<double>(i));
    s.quality_factor = 0.25F;
    s.uncertainty_vertical_m = 0.125F;
    s.uncertainty_horizontal_m = 0.375F;
    s.detection_window_s = 0.002F;
    s.echo_length_s = 0.001F;
    if (i % 17 == 5) {  // a few beams without a bottom
      s.invalid_reason = model::InvalidReason::out_of_range;
      s.detection_type = model::DetectionType::rejected;
      s.detection_method = model::DetectionMethod::none;
    }
    s.si_first_sample = static_cast<std::uint32_t>(p.si_samples_cdb.size());
    s.si_num_samples = si_per_beam;
    s.si_centre_sample = static_cast<std::uint16_t>(si_per_beam / 2);
    for (std::uint16_t k = 0; k < si_per_beam; ++k)
      p.si_samples_cdb.push_back(static_cast<std::int16_t>(-200 - static_cast<int>((i * 7 + k) % 150)));
    p.soundings.push_back(s);
  }
  return p;
}

inline model::Installation make_installation() {
  model::Installation in;
  in.model_number = 2040;
  in.model_name = "EM2040";
  in.system_id = 3;
  in.serial_number = 10234;
  in.secondary_serial = 10235;
  in.software_version = "mbemu 0.1";
  in.tx = {0.512, -0.25, 1.875, 0.125, -0.25, 359.5, 0.0};
  in.rx = {0.625, 0.125, 1.9, -0.05, 0.1, 0.25, 0.0};
  in.motion_sensor = {-1.0, 0.5, -2.25, 0.03, -0.02, 0.5, 0.005};
  in.position_antenna = {-3.5, 1.25, -12.0, 0.0, 0.0, 0.0, 0.1};
  in.waterline_z_m = -1.25;
  return in;
}

}  // namespace mbemu::test
