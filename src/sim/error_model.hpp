#pragma once
// Error models of the simulation (paper section 2.1: sensor calibration, installation and
// attitude errors enter C_b^n; the rest where physics puts them).
// An ErrorProcess is a sum of components, each optional: a constant bias, white noise, a first-
// order Gauss-Markov process, a random walk and a sinusoid. Its unit is the unit of the channel
// it is attached to (ErrorConfig names each channel with its unit). Deterministic for a seed:
// each process draws from its own generator (seeded from the simulation seed and the channel
// id), so adding samples to one channel never changes another.
// Not thread safe (state advances with each sample): one per Sonar.

#include <cstdint>
#include <random>

#include "src/model/time.hpp"

namespace mbemu::sim {

/// Parameters of one error channel, in the channel's unit (u). All zero = no error.
struct ErrorSpec {
  double bias = 0.0;                    ///< constant (u)
  double white_sigma = 0.0;             ///< white noise standard deviation per sample (u)
  double gauss_markov_sigma = 0.0;      ///< steady-state standard deviation (u)
  double gauss_markov_tau_s = 60.0;     ///< correlation time (s), > 0
  double random_walk_sigma_per_sqrt_s = 0.0;  ///< random walk density (u / sqrt(s))
  double sine_amplitude = 0.0;          ///< (u)
  double sine_period_s = 10.0;          ///< (s), > 0
  double sine_phase_deg = 0.0;          ///< phase at the Unix epoch (1970-01-01T00:00:00Z)
  [[nodiscard]] bool active() const noexcept {
    return bias != 0.0 || white_sigma != 0.0 || gauss_markov_sigma != 0.0 ||
           random_walk_sigma_per_sqrt_s != 0.0 || sine_amplitude != 0.0;
  }
};

/// splitmix64: derives independent generator seeds from one seed and a stream id.
[[nodiscard]] std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) noexcept;

/// A standard normal deviate from a 64-bit engine, the same on every platform (the standard
/// library's distributions are implementation-defined; this is Box-Muller on 53-bit uniforms).
class Normal {
 public:
  [[nodiscard]] double operator()(std::mt19937_64& engine) noexcept;
  void reset() noexcept { has_spare_ = false; }

 private:
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// A uniform deviate in [0, 1) with 53 bits, platform independent.
[[nodiscard]] double uniform01(std::mt19937_64& engine) noexcept;

class ErrorProcess {
 public:
  ErrorProcess() = default;
  ErrorProcess(const ErrorSpec& spec, std::uint64_t seed, std::uint64_t channel);
  /// The error at a time. Times should not decrease; the stateful parts (Gauss-Markov, random
  /// walk) advance from the previous sample's time (a decrease counts as no elapsed time).
  double sample(model::UtcNs t_utc_ns) noexcept;
  [[nodiscard]] bool active() const noexcept { return active_; }
  [[nodiscard]] const ErrorSpec& spec() const noexcept { return spec_; }

 private:
  ErrorSpec spec_;
  bool active_ = false;
  std::mt19937_64 engine_;
  Normal normal_;
  double gm_ = 0.0;
  double rw_ = 0.0;
  model::UtcNs last_t_ = 0;
  bool started_ = false;
};

/// Every error channel of the simulation. Units in the names.
struct ErrorConfig {
  // Attitude sensor: measured = true * (1 + scale) + error.
  ErrorSpec roll_deg, pitch_deg, heading_deg;
  double roll_scale_factor = 0.0;    ///< sensor calibration: fraction (0.001 = 0.1 %)
  double pitch_scale_factor = 0.0;
  // Installation: the true mounting angles of the rx/tx arrays minus the ones the sonar assumes.
  ErrorSpec mount_roll_deg, mount_pitch_deg, mount_heading_deg;
  // Position (GNSS) of the reference point: measured minus true, north/east/up.
  ErrorSpec north_m, east_m, height_m;
  ErrorSpec heave_m;                ///< measured minus true heave (up)
  double latency_s = 0.0;           ///< the sonar uses nav/attitude of t - latency_s as of t
  // The sonar's own SVP: c_sonar(z) = c_true(z) + offset + gradient * z.
  double svp_offset_m_s = 0.0;
  double svp_gradient_per_s = 0.0;
  ErrorSpec surface_sound_speed_m_s;  ///< probe at the transducer: measured minus true
  // Travel-time noise: sigma = scale * sqrt(pulse^2 + echo_spread^2) / sqrt(SNR), see sonar.cpp.
  double twtt_noise_scale = 0.0;      ///< 0 = off; 1 = the nominal model
  bool speckle = false;               ///< Rayleigh speckle on backscatter and seabed image
};

}  // namespace mbemu::sim
