#pragma once
// Sonar model presets (config/sonars/*.yaml): what a multibeam is, independent of where it is
// installed and how wrong its sensors are. Every key names its unit (`swath_deg`,
// `max_ping_rate_hz`). Loading errors throw model::ConfigError with the file, the line
// (yaml-cpp's mark, 1-based) and the key. Plain value type; loading is not on the hot path.

#include <cstdint>
#include <string>
#include <vector>

namespace mbemu::sim {

enum class BeamSpacing : std::uint8_t {
  equiangular,  ///< equal angle steps across the swath
  equidistant,  ///< equal steps of tan(angle): equal spacing on a flat seabed
};

enum class DetectionMode : std::uint8_t {
  automatic,        ///< amplitude (energy-weighted) inside phase_detection_from_deg, phase outside
  first_arrival,    ///< the earliest ray of the beam
  energy_weighted,  ///< energy-weighted mean travel time of the beam's rays (amplitude)
  centre_ray,       ///< the beam axis' travel time (phase: the zero crossing on the axis)
};

/// Who makes the sonar: decides which vendor formats it may be written in. Kongsberg's formats
/// (KMALL, .all) name the sonar by a Kongsberg model number that readers check (MB-System reads
/// no .all record of model 50), so a Teledyne sonar is offered only the 7k output.
enum class Vendor : std::uint8_t { kongsberg, teledyne };

/// True when `v`'s sonars may be written as KMALL and .all (Kongsberg's own formats).
[[nodiscard]] constexpr bool writes_kongsberg_formats(Vendor v) noexcept {
  return v == Vendor::kongsberg;
}

/// One transmit sector of a swath: the beams it serves (by nominal pointing angle), its signal,
/// its along-track steering and its transmit time. Beams of a swath are assigned to sectors by
/// angle, port to starboard, as the real EM 2040 files map them (contiguous beam ranges).
struct TxSectorPreset {
  double across_from_deg = -90.0;  ///< port edge: beams pointing at >= this (deg re vertical, stbd +)
  double across_to_deg = 90.0;     ///< starboard edge: beams pointing below this (the last sector
                                   ///< includes it)
  double centre_frequency_hz = 0.0;  ///< 0 = the preset's frequency_hz
  double bandwidth_hz = 0.0;         ///< 0 = the preset's bandwidth_hz
  double signal_length_s = 0.0;      ///< 0 = the preset's pulse_length_s
  double tilt_deg = 0.0;             ///< along-track steering re vertical (forward +), nominal
  double transmit_delay_s = 0.0;     ///< its transmit after the first sector's (s, >= 0)
};

struct SonarPreset {
  std::string key;                    ///< short name (file stem), e.g. "em2040"
  std::string source;                 ///< file it came from ("" when built in code)
  std::string model_name = "EM2040";  ///< as the datagrams name it
  std::uint16_t model_number = 2040;
  Vendor vendor = Vendor::kongsberg;  ///< `vendor: kongsberg | teledyne`
  int beams_per_swath = 256;          ///< 1 .. 1024
  int swaths_per_ping = 1;            ///< 1 or 2 (dual swath)
  double swath_deg = 130.0;           ///< total opening, symmetric about nadir, (0, 180)
  double beam_width_along_deg = 1.0;  ///< transmit (along-track) -3 dB width
  double beam_width_across_deg = 1.0; ///< receive (across-track) -3 dB width at broadside
  BeamSpacing spacing = BeamSpacing::equidistant;
  double frequency_hz = 300'000.0;    ///< centre frequency used (within min/max)
  double min_frequency_hz = 200'000.0;
  double max_frequency_hz = 400'000.0;
  double bandwidth_hz = 10'000.0;
  double pulse_length_s = 1.0e-4;
  double source_level_db = 210.0;     ///< re 1 uPa at 1 m
  double noise_level_db = -30.0;      ///< effective noise in the beam after array and processing
                                      ///< gain (dB re 1 uPa): calibrates the coverage
  double detection_threshold_db = 10.0;  ///< minimum SNR of a valid detection
  double max_ping_rate_hz = 50.0;
  double ping_overhead_s = 0.005;     ///< processing/transmit overhead added to the longest TWTT
  double max_range_m = 1000.0;        ///< slant range gate
  double min_depth_m = 0.5;
  double max_depth_m = 600.0;
  int rays_per_beam = 25;             ///< rays spread over each beam's cone, 1 .. 1024
  DetectionMode detection = DetectionMode::automatic;
  double phase_detection_from_deg = 30.0;  ///< automatic: |beam angle| beyond this uses phase
  double sample_rate_hz = 30'000.0;
  double si_sample_rate_hz = 30'000.0;
  int max_si_samples_per_beam = 64;   ///< seabed-image samples per beam, 0 = none
  double bs_normal_db = -15.0;        ///< seabed backscatter at normal incidence (dB)
  double bs_oblique_db = -30.0;       ///< Lambert coefficient (dB) of the oblique part
  double specular_width_deg = 10.0;   ///< width of the near-normal (specular) lobe
  /// `tx_sectors`: the transmit sectors of a swath, port to starboard, contiguous, covering the
  /// swath. Empty (the default): one sector of the preset's frequency, bandwidth and pulse.
  std::vector<TxSectorPreset> tx_sectors;

  [[nodiscard]] double half_swath_deg() const noexcept { return 0.5 * swath_deg; }
  /// The sectors with every 0 ("the preset's") resolved; one sector when none is configured.
  [[nodiscard]] std::vector<TxSectorPreset> resolved_tx_sectors() const;
  /// Index into resolved_tx_sectors() of the sector serving a beam pointing at beam_angle_deg.
  [[nodiscard]] std::size_t tx_sector_of(double beam_angle_deg) const noexcept;
};

/// Loads a preset file. Throws model::ConfigError (file, line, key) on bad YAML, unknown keys,
/// wrong types and values out of range.
[[nodiscard]] SonarPreset load_preset(const std::string& path);
/// Parses preset YAML text; `name` stands for the file in messages.
[[nodiscard]] SonarPreset parse_preset(const std::string& text, const std::string& name);
/// Checks ranges; throws model::ConfigError naming `name` and the key.
void validate_preset(const SonarPreset& preset, const std::string& name);

/// The preset file for a name or path: a path (with '/' or ending in .yaml) as given; a name
/// ("em2040") looked up as <dir>/sonars/<name>.yaml in each of `config_dirs`, then in the
/// installed config/ (installed_config_dir), then in the source tree's config/. Throws
/// model::ConfigError (file = `referrer`) when not found.
[[nodiscard]] std::string find_preset(const std::string& name_or_path,
                                      const std::vector<std::string>& config_dirs,
                                      const std::string& referrer = "");
/// The source tree's config directory (for the built-in lookup).
[[nodiscard]] std::string source_config_dir();
/// The installed config directory of the running program: <its bin/>/../share/mbemu/config
/// (cmake --install, docs/install.md), or "" when there is none (a build tree).
[[nodiscard]] std::string installed_config_dir();

[[nodiscard]] const char* to_string(BeamSpacing s) noexcept;
[[nodiscard]] const char* to_string(DetectionMode m) noexcept;
[[nodiscard]] const char* to_string(Vendor v) noexcept;

}  // namespace mbemu::sim
