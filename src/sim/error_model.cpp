#include "src/sim/error_model.hpp"

#include <cmath>
#include <cstdint>

#include "src/sim/frames.hpp"

namespace mbemu::sim {

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double uniform01(std::mt19937_64& engine) noexcept {
  return static_cast<double>(engine() >> 11) * 0x1.0p-53;
}

double Normal::operator()(std::mt19937_64& engine) noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = uniform01(engine);
  while (u1 <= 0.0) u1 = uniform01(engine);
  const double u2 = uniform01(engine);
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return r * std::cos(2.0 * kPi * u2);
}

ErrorProcess::ErrorProcess(const ErrorSpec& spec, std::uint64_t seed, std::uint64_t channel)
    : spec_(spec), active_(spec.active()), engine_(derive_seed(seed, channel)) {}

double ErrorProcess::sample(model::UtcNs t_utc_ns) noexcept {
  if (!active_) return 0.0;
  double e = spec_.bias;
  if (spec_.sine_amplitude != 0.0 && spec_.sine_period_s > 0.0) {
    // Phase from the Unix epoch, continuous at every instant: whole seconds reduced modulo the
    // period (fmod of an integer-valued double below 2^53 is exact), then the fraction added.
    std::int64_t whole_s = t_utc_ns / model::kNsPerSecond;
    std::int64_t frac_ns = t_utc_ns % model::kNsPerSecond;
    if (frac_ns < 0) {
      frac_ns += model::kNsPerSecond;
      --whole_s;
    }
    const double cycles =
        (std::fmod(static_cast<double>(whole_s), spec_.sine_period_s) + static_cast<double>(frac_ns) * 1e-9) /
        spec_.sine_period_s;
    e += spec_.sine_amplitude * std::sin(2.0 * kPi * cycles + deg2rad(spec_.sine_phase_deg));
  }
  const bool gm = spec_.gauss_markov_sigma != 0.0 && spec_.gauss_markov_tau_s > 0.0;
  const bool rw = spec_.random_walk_sigma_per_sqrt_s != 0.0;
  if (gm || rw) {
    if (!started_) {
      // The Gauss-Markov process starts in its steady state; the random walk at zero.
      if (gm) gm_ = spec_.gauss_markov_sigma * normal_(engine_);
      started_ = true;
    } else {
      const double dt_s = t_utc_ns > last_t_ ? model::seconds_between(last_t_, t_utc_ns) : 0.0;
      if (gm) {
        const double phi = std::exp(-dt_s / spec_.gauss_markov_tau_s);
        gm_ = phi * gm_ + spec_.gauss_markov_sigma * std::sqrt(1.0 - phi * phi) * normal_(engine_);
      }
      if (rw) rw_ += spec_.random_walk_sigma_per_sqrt_s * std::sqrt(dt_s) * normal_(engine_);
    }
    if (t_utc_ns > last_t_) last_t_ = t_utc_ns;
    e += gm_ + rw_;
  }
  if (spec_.white_sigma != 0.0) e += spec_.white_sigma * normal_(engine_);
  return e;
}

}  // namespace mbemu::sim
