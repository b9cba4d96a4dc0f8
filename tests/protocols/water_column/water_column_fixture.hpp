#pragma once
// A synthetic, plausible receive fan of water column for codec and daemon tests until (and
// beside) the physics of src/sim: beams equiangular from -60 to +60 deg (starboard positive), a
// flat seabed at `seabed_samples` below the transducer (the echo at seabed / cos(angle), a 0 dB
// peak with a tail), a -30 dB noise floor with deterministic +-3 dB speckle, and a phase ramp.
// Every beam ends 20 samples after its echo (or at max_samples), starts at `start_samples`.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "src/model/water_column.hpp"

namespace mbemu::test {

struct WaterColumnShape {
  std::size_t beams = 64;
  std::uint32_t seabed_samples = 200;
  std::uint32_t max_samples = 600;
  std::uint32_t start_samples = 0;
  model::WaterColumnPhase phase = model::WaterColumnPhase::off;
  std::uint32_t seed = 1;
  std::uint32_t ping_counter = 17;
};

inline model::WaterColumn synthetic_water_column(const WaterColumnShape& shape = {}) {
  model::WaterColumn wc;
  wc.ping_counter = shape.ping_counter;
  wc.t_utc_ns = 1'700'000'000'123'000'000LL;
  wc.model_number = 2040;
  wc.serial_number = 101;
  wc.sample_rate_hz = 15'000.0F;
  wc.sound_speed_at_tx_m_s = 1'500.5F;
  wc.heave_up_m = 0.25F;
  wc.tvg_function_x = 30;
  wc.tvg_offset_db = -12.0F;
  wc.tx_beamwidth_along_deg = 1.0F;
  wc.phase = shape.phase;
  model::TxSector tx;
  tx.sector_index = 0;
  tx.tilt_deg = 0.5F;
  tx.centre_frequency_hz = 300'000.0F;
  wc.tx_sectors.push_back(tx);
  std::uint32_t rng = shape.seed * 2654435761U + 1U;
  auto next = [&rng]() {
    rng = rng * 1664525U + 1013904223U;
    return static_cast<double>(rng >> 8U) / static_cast<double>(1U << 24U);  // [0, 1)
  };
  for (std::size_t i = 0; i < shape.beams; ++i) {
    model::WaterColumnBeam b;
    const double angle_deg =
        shape.beams > 1 ? -60.0 + 120.0 * static_cast<double>(i) / static_cast<double>(shape.beams - 1) : 0.0;
    b.beam_angle_re_vertical_deg = static_cast<float>(angle_deg);
    const auto echo = static_cast<std::uint32_t>(
        std::lround(shape.seabed_samples / std::cos(angle_deg * 3.14159265358979 / 180.0)));
    const std::uint32_t end = std::min(shape.max_samples, echo + 20);
    b.start_range_samples = shape.start_samples;
    b.detected_range_samples = echo < shape.max_samples ? echo : 0;
    b.first_sample = static_cast<std::uint32_t>(wc.amplitude_cdb.size());
    b.num_samples = end > shape.start_samples ? end - shape.start_samples : 0;
    for (std::uint32_t k = 0; k < b.num_samples; ++k) {
      const std::uint32_t s = shape.start_samples + k;
      double db = -30.0 + 6.0 * (next() - 0.5);
      if (s >= echo) db = std::max(db, -3.0 * static_cast<double>(s - echo));  // 0 dB peak, tail
      wc.amplitude_cdb.push_back(static_cast<std::int16_t>(std::lround(db * 100.0)));
      if (shape.phase != model::WaterColumnPhase::off) {
        const double deg = std::remainder(7.0 * static_cast<double>(s) + 3.0 * static_cast<double>(i), 360.0);
        wc.phase_cdeg.push_back(static_cast<std::int16_t>(std::lround(std::clamp(deg, -180.0, 179.99) * 100.0)));
      }
    }
    wc.beams.push_back(b);
  }
  return wc;
}

}  // namespace mbemu::test
