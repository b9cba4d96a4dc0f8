#pragma once
// Acoustic models of the echo: absorption (Francois & Garrison 1982), transmission loss,
// seabed backscatter (a Lambert law plus a near-normal specular lobe), ensonified area and
// speckle. Pure functions (speckle: of its generator), thread safe. Units in the names; angles
// in radians unless named _deg.

#include <random>
#include <span>

namespace mbemu::sim {

/// Sea water absorption (dB/km) by Francois & Garrison (1982): boric acid, magnesium sulphate
/// and pure water relaxations. frequency_hz 100 Hz .. 1 MHz, temperature_c -2 .. 30,
/// salinity_psu 0 .. 40, depth_m 0 .. 7000, ph 7.5 .. 8.5. Returns NaN for a non-positive
/// frequency.
[[nodiscard]] double francois_garrison_db_per_km(double frequency_hz, double temperature_c,
                                                 double salinity_psu, double depth_m,
                                                 double ph) noexcept;

/// One-way transmission loss (dB): spherical spreading plus absorption over range_m.
[[nodiscard]] double transmission_loss_db(double range_m, double absorption_db_per_km) noexcept;

/// Seabed backscatter strength (dB) at an incidence angle from the seabed normal:
/// 10 log10(10^(bs_normal/10) exp(-theta^2 / (2 w^2)) + 10^(bs_oblique/10) cos^2 theta).
[[nodiscard]] double backscatter_db(double incidence_rad, double bs_normal_db,
                                    double bs_oblique_db, double specular_width_rad) noexcept;

/// The seabed area (m^2) a solid angle solid_angle_sr of the beam stands for at slant range
/// range_m (at least 1 m) and incidence of cosine cos_incidence (at least 1e-3):
/// r^2 Omega / cos i.
[[nodiscard]] double seabed_patch_area_m2(double range_m, double cos_incidence,
                                          double solid_angle_sr) noexcept;

/// The sonar equation of a patch of seabed: its echo intensity re the source level (linear,
/// 10 log10 of it = BS + 10 log A - 2 TL): bs_lin A r^-4 10^(-2 alpha r / 10^4), with bs_lin the
/// linear backscatter strength, A = area_m2, r = range_m (at least 1 m, as transmission_loss_db)
/// and alpha = absorption_db_per_km. Used for each ray's echo (its patch: seabed_patch_area_m2
/// of its share of the beam) and for the beam's (ensonified_area_m2).
[[nodiscard]] double echo_re_source(double bs_lin, double area_m2, double range_m,
                                    double absorption_db_per_km) noexcept;

/// Ensonified seabed area (m^2) of one beam: the smaller of the beam-limited footprint
/// (seabed_patch_area_m2 of the beam's width_along x width_across) and the pulse-limited one,
/// at slant range range_m and incidence incidence_rad.
[[nodiscard]] double ensonified_area_m2(double range_m, double incidence_rad, double width_along_rad,
                                        double width_across_rad, double pulse_length_s,
                                        double sound_speed_m_s) noexcept;

/// Fewest seabed-image samples a beam carries: 3, as every beam of the real EM 2040 #MRZ sample
/// at 4.6 m (data/vendor, version F) and the nadir beams of the one at 39 m (version H).
inline constexpr int kMinSiSamplesPerBeam = 3;

/// Seabed-image samples of one beam (its "snippet"): the range extent of its share of the
/// footprint, two-way time twtt_s tan(incidence_rad) beam_spacing_rad (snippets of adjacent
/// beams tile the image without overlap), at si_sample_rate_hz, rounded; at least
/// kMinSiSamplesPerBeam, at most max_samples (0 = none). Incidence is capped at 80 deg. Checked
/// against both real EM 2040 samples: 1 200 of their 1 218 samples and 1 454 of 1 518.
[[nodiscard]] int si_samples_per_beam(double twtt_s, double incidence_rad, double beam_spacing_rad,
                                      double si_sample_rate_hz, int max_samples) noexcept;

/// Speckle of echo samples (dB, zero mean), one per element of out: 10 log10 of an
/// exponentially distributed intensity (a Rayleigh amplitude), less its mean
/// -10 gamma / ln 10 = -2.5066 dB; standard deviation 10 pi / (ln 10 sqrt 6) = 5.57 dB.
/// Single precision (every sample of the seabed image takes one; the datagrams carry 0.1 dB),
/// logarithms by ln_single below: from 23 random bits each, the intensity's quantiles
/// 2^-24 .. 1 - 2^-24, so values lie in -69.7 .. +14.7 dB. One draw of the engine per sample,
/// in order.
void speckle_db(std::mt19937_64& engine, std::span<float> out) noexcept;
[[nodiscard]] inline float speckle_db(std::mt19937_64& engine) noexcept {
  float v = 0.0f;
  speckle_db(engine, std::span(&v, 1));
  return v;
}

/// Natural logarithm of a positive normal float, branch free so that loops over arrays
/// vectorise: x = 2^e m with m in [sqrt(1/2), sqrt(2)), ln m = 2 atanh(y) with
/// y = (m - 1) / (m + 1), |y| < 0.1716, by its series to y^9 (truncation below 1e-9).
/// Relative error within a few float roundings (tested against std::log).
[[nodiscard]] float ln_single(float x) noexcept;

}  // namespace mbemu::sim
