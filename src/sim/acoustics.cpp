#include "src/sim/acoustics.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "src/core/simd.hpp"

namespace mbemu::sim {

double francois_garrison_db_per_km(double frequency_hz, double temperature_c, double salinity_psu,
                                   double depth_m, double ph) noexcept {
  if (!(frequency_hz > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const double f = frequency_hz * 1e-3;  // kHz
  const double f2 = f * f;
  const double t = temperature_c;
  const double s = salinity_psu;
  const double z = std::max(0.0, depth_m);
  const double theta_k = 273.0 + t;
  const double c = 1412.0 + 3.21 * t + 1.19 * s + 0.0167 * z;
  // Boric acid.
  const double a1 = 8.86 / c * std::pow(10.0, 0.78 * ph - 5.0);
  const double p1 = 1.0;
  const double f1 = 2.8 * std::sqrt(s / 35.0) * std::pow(10.0, 4.0 - 1245.0 / theta_k);
  // Magnesium sulphate.
  const double a2 = 21.44 * s / c * (1.0 + 0.025 * t);
  const double p2 = 1.0 - 1.37e-4 * z + 6.2e-9 * z * z;
  const double fr2 = 8.17 * std::pow(10.0, 8.0 - 1990.0 / theta_k) / (1.0 + 0.0018 * (s - 35.0));
  // Pure water.
  const double a3 = t <= 20.0
                        ? 4.937e-4 - 2.59e-5 * t + 9.11e-7 * t * t - 1.50e-8 * t * t * t
                        : 3.964e-4 - 1.146e-5 * t + 1.45e-7 * t * t - 6.5e-10 * t * t * t;
  const double p3 = 1.0 - 3.83e-5 * z + 4.9e-10 * z * z;
  return a1 * p1 * f1 * f2 / (f1 * f1 + f2) + a2 * p2 * fr2 * f2 / (fr2 * fr2 + f2) + a3 * p3 * f2;
}

double transmission_loss_db(double range_m, double absorption_db_per_km) noexcept {
  const double r = std::max(range_m, 1.0);
  return 20.0 * std::log10(r) + absorption_db_per_km * r * 1e-3;
}

double backscatter_db(double incidence_rad, double bs_normal_db, double bs_oblique_db,
                      double specular_width_rad) noexcept {
  const double th = std::min(std::fabs(incidence_rad), 1.5607963);  // keep cos^2 > 0
  const double spec = std::pow(10.0, 0.1 * bs_normal_db) *
                      std::exp(-th * th / (2.0 * specular_width_rad * specular_width_rad));
  const double cth = std::cos(th);
  const double lambert = std::pow(10.0, 0.1 * bs_oblique_db) * cth * cth;
  return 10.0 * std::log10(spec + lambert);
}

double seabed_patch_area_m2(double range_m, double cos_incidence, double solid_angle_sr) noexcept {
  const double r = std::max(range_m, 1.0);
  return r * r * solid_angle_sr / std::max(cos_incidence, 1e-3);
}

double echo_re_source(double bs_lin, double area_m2, double range_m,
                      double absorption_db_per_km) noexcept {
  const double r = std::max(range_m, 1.0);
  const double r2 = r * r;
  // Two-way absorption: 10^(-2 alpha r / 10^4) = exp(-(2 alpha ln 10 / 10^4) r).
  return bs_lin * area_m2 / (r2 * r2) * std::exp(-2.0 * absorption_db_per_km * std::log(10.0) * 1e-4 * r);
}

double ensonified_area_m2(double range_m, double incidence_rad, double width_along_rad,
                          double width_across_rad, double pulse_length_s,
                          double sound_speed_m_s) noexcept {
  const double r = std::max(range_m, 1.0);
  const double th = std::min(std::fabs(incidence_rad), 1.55);
  const double beam_limited = seabed_patch_area_m2(r, std::cos(th), width_along_rad * width_across_rad);
  const double s = std::sin(th);
  if (s < 1e-6) return beam_limited;
  const double pulse_limited = r * width_along_rad * sound_speed_m_s * pulse_length_s / (2.0 * s);
  return std::min(beam_limited, pulse_limited);
}

float ln_single(float x) noexcept {
  // Integer arithmetic only (no selects): the loops of it vectorise.
  const auto bits = std::bit_cast<std::uint32_t>(x);
  const std::uint32_t mantissa = bits & 0x007fffffu;
  const std::uint32_t high = mantissa > 0x3504f3u ? 1u : 0u;  // 1.mantissa > sqrt(2)
  // m = 1.mantissa, halved when high: [sqrt(1/2), sqrt(2)), exact.
  const float m = std::bit_cast<float>(mantissa | ((127u - high) << 23));
  const auto e = static_cast<std::int32_t>((bits >> 23) + high) - 127;
  const float y = (m - 1.0f) / (m + 1.0f);  // m - 1 exact (Sterbenz)
  const float y2 = y * y;
  const float series =
      y * (2.0f + y2 * (2.0f / 3.0f + y2 * (2.0f / 5.0f + y2 * (2.0f / 7.0f + y2 * (2.0f / 9.0f)))));
  return static_cast<float>(e) * 0.693147180559945f + series;
}

namespace {
/// The transform of speckle_db over drawn uniforms (in place), kept apart so it vectorises.
MBEMU_SIMD_CLONES
void speckle_from_uniform(float* v, std::size_t n) noexcept {
  constexpr float kDbPerNeper = 4.34294481903252f;  // 10 / ln 10
  constexpr float kMeanOfDb = -2.5066f;
  for (std::size_t k = 0; k < n; ++k) v[k] = kDbPerNeper * ln_single(-ln_single(v[k])) - kMeanOfDb;
}
}  // namespace

void speckle_db(std::mt19937_64& engine, std::span<float> out) noexcept {
  // u = (k + 1/2) 2^-23 for k < 2^23: exact in single precision, never 0 or 1, so -ln u > 0
  // and both logarithms take normal numbers.
  for (float& u : out) u = (static_cast<float>(engine() >> 41) + 0.5f) * 0x1.0p-23f;
  speckle_from_uniform(out.data(), out.size());
}

int si_samples_per_beam(double twtt_s, double incidence_rad, double beam_spacing_rad,
                        double si_sample_rate_hz, int max_samples) noexcept {
  if (max_samples <= 0) return 0;
  const double extent_s = twtt_s * std::tan(std::clamp(incidence_rad, 0.0, 1.396)) * beam_spacing_rad;
  const double n = extent_s * si_sample_rate_hz;
  const int samples = std::isfinite(n) && n < 1e6 ? static_cast<int>(std::lround(n)) : max_samples;
  return std::clamp(samples, std::min(kMinSiSamplesPerBeam, max_samples), max_samples);
}

}  // namespace mbemu::sim
