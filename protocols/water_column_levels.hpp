#pragma once
// Sample-level conversions between model::WaterColumn (amplitude in 0.01 dB, phase in 0.01 deg)
// and the quantities the water-column datagrams carry, shared by the KMALL #MWC, .all 'k' and 7k
// 7018 / 7042 codecs so that each conversion is written once:
//  - Kongsberg amplitude: int8 in 0.5 dB steps (#MWC sampleAmplitude05dB_p, 'k' amplitudes),
//    -64 dB .. +63.5 dB; values outside are clamped.
//  - Kongsberg phase: int8 in 180/128 deg steps (#MWC phaseFlag 1), int16 in 0.01 deg (flag 2).
//  - 7k magnitude: u16 linear. The 7k DFD leaves the magnitude's reference open (raw beamformer
//    counts); mbemu writes level_dB = 20 log10(magnitude) - kMagnitudeOffsetDb, so that the
//    Kongsberg range (-64 dB and up) maps onto 1 .. 65535 (-64 dB .. +32.3 dB; clamped).
//  - 7k phase: i16 in radians scaled by 10430 (7018 Table 65), i.e. 1/10430 rad per count.
//  - 7042 8-bit magnitude: floor(40 log10(magnitude) + 0.5) (DFD Appendix I, factor 40 when
//    flags bit 13 is clear); 8-bit phase: the 16-bit phase's high byte.
// constexpr / inline pure functions; thread safe; never throw.

#include <cmath>
#include <cstdint>
#include <numbers>

namespace mbemu::protocols::wc_levels {

inline constexpr double kMagnitudeOffsetDb = 64.0;
inline constexpr double kPhase7kCountsPerRad = 10430.0;
inline constexpr double kCompressionFactor7042 = 40.0;

[[nodiscard]] inline long round_clamp(double v, long lo, long hi) noexcept {
  if (std::isnan(v)) return 0;
  if (v <= static_cast<double>(lo)) return lo;
  if (v >= static_cast<double>(hi)) return hi;
  return std::lround(v);
}

// ---- Kongsberg ----
[[nodiscard]] inline std::int8_t cdb_to_half_db(std::int16_t amplitude_cdb) noexcept {
  return static_cast<std::int8_t>(round_clamp(amplitude_cdb / 50.0, -128, 127));
}
[[nodiscard]] constexpr std::int16_t half_db_to_cdb(std::int8_t amplitude_05db) noexcept {
  return static_cast<std::int16_t>(amplitude_05db * 50);
}
/// Phase in 0.01 deg wrapped into [-180, 180) deg.
[[nodiscard]] inline double wrapped_phase_deg(std::int16_t phase_cdeg) noexcept {
  double deg = std::remainder(phase_cdeg / 100.0, 360.0);
  if (deg >= 180.0) deg -= 360.0;
  return deg;
}
[[nodiscard]] inline std::int8_t cdeg_to_phase8(std::int16_t phase_cdeg) noexcept {
  const long counts = std::lround(wrapped_phase_deg(phase_cdeg) * 128.0 / 180.0);
  return static_cast<std::int8_t>(counts >= 128 ? counts - 256 : counts);  // +180 deg is -180
}
[[nodiscard]] inline std::int16_t phase8_to_cdeg(std::int8_t phase8) noexcept {
  return static_cast<std::int16_t>(std::lround(phase8 * 18000.0 / 128.0));
}

// ---- 7k ----
[[nodiscard]] inline std::uint16_t cdb_to_magnitude(std::int16_t amplitude_cdb) noexcept {
  const double db = amplitude_cdb / 100.0 + kMagnitudeOffsetDb;
  return static_cast<std::uint16_t>(round_clamp(std::pow(10.0, db / 20.0), 1, 65535));
}
[[nodiscard]] inline std::int16_t magnitude_to_cdb(double magnitude) noexcept {
  if (!(magnitude >= 1.0)) magnitude = 1.0;  // 0 (no signal) reads as the floor
  const double db = 20.0 * std::log10(magnitude) - kMagnitudeOffsetDb;
  return static_cast<std::int16_t>(round_clamp(db * 100.0, -32768, 32767));
}
[[nodiscard]] inline std::int16_t cdeg_to_phase7k(std::int16_t phase_cdeg) noexcept {
  const double rad = wrapped_phase_deg(phase_cdeg) * (std::numbers::pi / 180.0);
  return static_cast<std::int16_t>(round_clamp(rad * kPhase7kCountsPerRad, -32768, 32767));
}
[[nodiscard]] inline std::int16_t phase7k_to_cdeg(std::int16_t phase7k) noexcept {
  return static_cast<std::int16_t>(
      std::lround(phase7k / kPhase7kCountsPerRad * (180.0 / std::numbers::pi) * 100.0));
}
/// 7042 flags bit 2: a u16 magnitude as 8-bit dB (factor 40).
[[nodiscard]] inline std::uint8_t magnitude_to_db8(std::uint16_t magnitude) noexcept {
  if (magnitude == 0) return 0;
  return static_cast<std::uint8_t>(
      round_clamp(std::floor(kCompressionFactor7042 * std::log10(magnitude) + 0.5), 0, 255));
}
[[nodiscard]] inline double db8_to_magnitude(std::uint8_t db8) noexcept {
  return std::pow(10.0, db8 / kCompressionFactor7042);
}

}  // namespace mbemu::protocols::wc_levels
