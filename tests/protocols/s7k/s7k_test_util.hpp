#pragma once
// Shared inputs for the 7k tests: a plausible ping, sensor samples and an installation, all
// derived from a seed so that each test states what it feeds in.

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "protocols/codec.hpp"
#include "src/model/installation.hpp"
#include "src/model/nav.hpp"
#include "src/model/ping.hpp"
#include "src/model/time.hpp"

namespace mbemu::test7k {

// 2020-05-12T08:30:01.5Z: day of year 133 (31+29+31+30+12, a leap year).
inline const model::UtcNs kT0 = model::from_civil(2020, 5, 12, 8, 30, 1, 500'000'000);

/// A ping with `beams` soundings from port to starboard over a flat 50 m seabed; every 7th beam
/// has no detection and every 11th is rejected.
inline model::Ping make_ping(std::uint32_t counter, std::size_t beams, std::uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> jitter(-0.01F, 0.01F);
  model::Ping p;
  p.ping_counter = counter;
  p.t_utc_ns = kT0 + static_cast<model::UtcNs>(counter) * 250'000'000;
  p.model_number = 7125;
  p.serial_number = 4242;
  p.lat_deg = 43.123456789;
  p.lon_deg = -70.987654321;
  p.heading_deg = 271.5F;
  p.roll_deg = 2.25F;
  p.pitch_deg = -1.5F;
  p.heave_up_m = 0.35F;
  p.sound_speed_at_tx_m_s = 1497.5F;
  p.tx_transducer_depth_m = 3.2F;
  p.z_water_level_re_ref_m = -1.1F;
  p.ping_rate_hz = 4.0F;
  p.sample_rate_hz = 34'482.758F;
  p.rx_beamwidth_deg = 0.5F;
  p.tx_beamwidth_deg = 1.0F;
  p.max_coverage_port_deg = 65.0F;
  p.max_coverage_stbd_deg = 65.0F;
  p.min_depth_m = 1.0F;
  p.max_depth_m = 300.0F;
  p.absorption_db_per_km = 80.0F;
  model::TxSector tx;
  tx.centre_frequency_hz = 400'000.0F;
  tx.bandwidth_hz = 20'000.0F;
  tx.signal_length_s = 5e-5F;
  tx.effective_signal_length_s = 5e-5F;
  tx.tilt_deg = 1.25F;
  tx.focus_range_m = 0.0F;
  tx.source_level_db = 220.0F;
  tx.absorption_db_per_km = 80.0F;
  p.tx_sectors.push_back(tx);
  const double depth = 50.0;
  for (std::size_t i = 0; i < beams; ++i) {
    model::Sounding s;
    s.beam_index = static_cast<std::uint16_t>(i);
    const double a_deg = -64.0 + 128.0 * static_cast<double>(i) / static_cast<double>(beams - 1);
    s.beam_angle_re_rx_deg = static_cast<float>(a_deg) + jitter(rng);
    s.beam_angle_re_vertical_deg = static_cast<float>(a_deg) + p.roll_deg;
    s.along_angle_deg = 0.5F + jitter(rng);
    const double a = static_cast<double>(s.beam_angle_re_vertical_deg) * 3.14159265358979323846 / 180.0;
    const double range = depth / std::cos(a);
    s.twtt_s = static_cast<float>(2.0 * range / static_cast<double>(p.sound_speed_at_tx_m_s));
    s.x_m = 0.4F + jitter(rng);
    s.y_m = static_cast<float>(depth * std::tan(a));
    s.z_m = static_cast<float>(depth) + p.z_water_level_re_ref_m;
    s.reflectivity_db = -25.0F + static_cast<float>(i % 10);
    s.uncertainty_vertical_m = 0.05F + 0.001F * static_cast<float>(i % 20);
    s.detection_window_s = 2e-4F;
    s.detection_method = (i % 3 == 0) ? model::DetectionMethod::amplitude : model::DetectionMethod::phase;
    if (i % 7 == 3) {
      s.invalid_reason = model::InvalidReason::no_bottom;
      s.detection_method = model::DetectionMethod::none;
    } else if (i % 11 == 5) {
      s.detection_type = model::DetectionType::rejected;
    }
    p.soundings.push_back(s);
  }
  return p;
}

inline model::Installation make_installation() {
  model::Installation inst;
  inst.model_number = 7125;
  inst.model_name = "SeaBat 7125";
  inst.serial_number = 4242;
  inst.software_version = "mbemu 0.1";
  inst.tx = {0.1, 0.2, 1.5, 0.01, -0.02, 0.03, 0.0};
  inst.rx = {0.3, -0.2, 1.6, 0.04, 0.05, -0.06, 0.0};
  inst.motion_sensor = {-1.0, 0.5, -0.25, 0.1, 0.2, 0.3, 0.005};
  inst.position_antenna = {-2.0, 1.0, -12.0, 0.0, 0.0, 0.0, 0.12};
  inst.waterline_z_m = -1.1;
  return inst;
}

inline model::PositionSample make_position(model::UtcNs t) {
  model::PositionSample p;
  p.t_utc_ns = t;
  p.lat_deg = 43.1234567;
  p.lon_deg = -70.9876543;
  p.ellipsoid_height_m = -28.75;
  p.fix_quality_m = 0.8F;
  p.sog_m_s = 2.5F;
  p.cog_deg = 271.0F;
  p.gga_quality = 4;
  p.satellites = 14;
  return p;
}

/// n samples at 50 Hz from t: a rolling, pitching, heaving vessel.
inline protocols::AttitudeBlock make_attitude(model::UtcNs t, std::size_t n) {
  protocols::AttitudeBlock block;
  for (std::size_t i = 0; i < n; ++i) {
    model::AttitudeSample a;
    a.t_utc_ns = t + static_cast<model::UtcNs>(i) * 20'000'000;
    const double ph = 0.3 * static_cast<double>(i);
    a.roll_deg = 3.0 * std::sin(ph);
    a.pitch_deg = -1.0 * std::cos(ph);
    a.heading_deg = 90.0 + 0.1 * static_cast<double>(i);
    a.heave_up_m = 0.4 * std::sin(0.5 * ph);
    block.push_back(a);
  }
  return block;
}

}  // namespace mbemu::test7k
