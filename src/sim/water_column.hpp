#pragma once
// sim::WaterColumnSim: the water column of one receive fan, sample by sample, computed from the
// same rays as the bathymetry (a stage after the sonar's trace and detection).
//
// Per beam, at every sample of the water-column rate from transmit (sample 0) to the end of the
// receive window, the received intensity (linear, re 1 uPa^2) is accumulated in one 1-D buffer:
//   - seabed echo: each ray of the beam's fan (its two-way time, incidence, backscatter and
//     two-way beam-pattern weight) adds a box of the sonar equation's level, as long as the
//     transmit pulse plus the range extent of the patch of seabed the ray stands for (its energy
//     is kept: level x duration = that of the pulse on the patch);
//   - side-lobe return: the seabed echo of the whole fan leaks into every beam through the
//     receive side lobes (side_lobe_db): the arc at the minimum slant range and its tail;
//   - volume reverberation below the transducer and above the beam's seabed, Sv from the depth of
//     each sample on the beam's curved centre ray (a table of positions by time, traced once per
//     beam through the SVP with core::Ray::at_time and interpolated linearly);
//   - targets (point scatterers, fish-school scatterers, plume bubbles): each adds the pulse at
//     the time where the beam's centre ray is as far from the transducer as the target,
//     weighted by the transmit (along) and receive (across) one-way Gaussian patterns, floored at
//     the side-lobe levels (falling as 1 / x^2 beyond three half widths);
//   - noise: the preset's effective in-beam noise level.
// Then speckle (sim::speckle_db, one draw per sample, in order) and the TVG the datagram states:
// amplitude_cdb = 100 (10 log10 I + speckle + X log10 r + 2 alpha r / 1000 + tvg_offset_db),
// r = c_tx t / 2 (model/water_column.hpp). The bottom detection of each beam is the sounding's
// two-way time in samples (lround(twtt fs)), so both agree to the sample.
//
// Frames: grid NED (x north, y east, z depth below the water surface), metres; beam angles re
// vertical, starboard positive. Determinism: identical output for identical inputs, seed and
// sequence of calls. Thread safety: compute() mutates scratch and the speckle generator: one
// thread at a time. Allocation: none per call once `out` and the scratch hold one ping's sizes.

#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "src/core/ray.hpp"
#include "src/core/svp_layers.hpp"
#include "src/model/time.hpp"
#include "src/model/water_column.hpp"
#include "src/sim/preset.hpp"

namespace mbemu::geo {
class Terrain;
}

namespace mbemu::sim {

/// One point of the volume-backscatter profile: Sv (dB re 1 m^-1) at a depth (m below the
/// surface); linear in dB between points, constant beyond the ends.
struct SvPoint {
  double depth_m = 0.0;
  double sv_db = -90.0;
  bool operator==(const SvPoint&) const = default;
};

/// A point scatterer (a wreck's mast, a mooring float, an ROV), geo-referenced.
struct PointTarget {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double depth_m = 0.0;  ///< below the water surface
  double ts_db = -20.0;  ///< target strength (dB re 1 m^2)
  bool operator==(const PointTarget&) const = default;
};

/// A fish school: an ellipsoid of scatterers (fish) at a density, placed once from the seed.
struct FishSchool {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double depth_m = 0.0;           ///< centre, below the surface
  double length_m = 20.0;         ///< extent along heading_deg
  double width_m = 10.0;          ///< extent across it
  double height_m = 5.0;          ///< vertical extent
  double heading_deg = 0.0;       ///< of the long axis, grid north = 0, clockwise
  double density_per_m3 = 0.5;    ///< fish per cubic metre (at most 20 000 fish per school)
  double ts_db = -45.0;           ///< one fish
  bool operator==(const FishSchool&) const = default;
};

/// A gas seep: bubbles leave the source at a steady rate, rise at rise_speed_m_s and drift with
/// the current, to top_depth_m, so the column bends and moves from ping to ping.
struct GasPlume {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double source_depth_m = 50.0;   ///< where the bubbles leave the seabed
  double top_depth_m = 5.0;       ///< where they dissolve
  double rise_speed_m_s = 0.25;
  double drift_north_m_s = 0.05;  ///< current
  double drift_east_m_s = 0.0;
  double bubbles_per_m = 4.0;     ///< along the column (release rate = this x rise speed)
  double radius_m = 0.5;          ///< horizontal spread of the bubbles about the column
  double ts_db = -50.0;           ///< one bubble
  bool operator==(const GasPlume&) const = default;
};

/// The `water_column:` section (daemon and simulate configuration; config/schema.md).
struct WaterColumnConfig {
  bool enabled = false;
  model::WaterColumnPhase phase = model::WaterColumnPhase::off;
  int decimation = 4;                  ///< sample rate = preset sample_rate_hz / decimation, 1..64
  double max_range_m = 0.0;            ///< receive window limit, 0 = the preset's max_range_m
  double range_after_bottom_percent = 10.0;  ///< window = longest bottom range x (1 + this/100)
  std::uint8_t tvg_function_x = 30;    ///< X of X log R, 10..40
  double tvg_offset_db = 60.0;         ///< added to the TVG, less the preset's source level
  double side_lobe_db = -30.0;         ///< receive side-lobe level (one-way, dB re the main lobe,
                                       ///< from 3 half widths out, falling as 1 / x^2 beyond)
  double tx_side_lobe_db = -25.0;      ///< transmit side-lobe level (one-way, along track, likewise)
  bool speckle = true;
  /// Default: a weak deep scattering layer, -72 dB at 300..400 m over a -95 dB background.
  std::vector<SvPoint> sv_profile{{0.0, -95.0}, {250.0, -95.0}, {300.0, -72.0}, {400.0, -72.0},
                                  {450.0, -95.0}};
  std::vector<PointTarget> points;
  std::vector<FishSchool> schools;
  std::vector<GasPlume> plumes;
  int line = 0;  ///< line of the section in its file (messages)
  bool operator==(const WaterColumnConfig&) const = default;
};

/// The water-column sample rate of a preset under a configuration (Hz).
[[nodiscard]] double water_column_sample_rate_hz(const SonarPreset& preset,
                                                 const WaterColumnConfig& config) noexcept;
/// Checks ranges against the preset; throws model::ConfigError naming `file`, the section's line
/// and the key (water_column.<key>).
void validate_water_column(const WaterColumnConfig& config, const SonarPreset& preset,
                           const std::string& file);

/// One ray's seabed arrival, as the sonar's trace and echo stages found it.
struct SeabedArrival {
  double twtt_s = 0.0;          ///< two-way travel time (s)
  double path_m = 0.0;          ///< one-way arc length (m)
  double incidence_rad = 0.0;   ///< from the seabed normal
  double backscatter_lin = 1e-3; ///< seabed backscatter strength, linear (10^(BS/10))
  double weight = 1.0;          ///< two-way beam-pattern power weight (1 on the axis)
};

/// One beam of the fan, as the sonar steered and detected it.
struct WaterColumnBeamInput {
  float beam_angle_re_vertical_deg = 0.0F;
  std::uint8_t tx_sector = 0;    ///< the sounding's transmit sector
  Eigen::Vector3d axis_dir_ned = Eigen::Vector3d::UnitZ();  ///< the centre ray's launch (true)
  double detected_twtt_s = 0.0;  ///< the sounding's two-way time; <= 0 or NaN: no detection
  std::uint32_t first_echo = 0;  ///< its rays in WaterColumnInput::echoes
  std::uint32_t num_echoes = 0;  ///< rays that met the seabed
};

/// Everything one fan needs besides the configuration.
struct WaterColumnInput {
  const model::Ping* ping = nullptr;      ///< identity, heading, sound speed, heave (required)
  const core::SvpLayers* svp = nullptr;   ///< the true profile (required)
  Eigen::Vector3d origin_ned = Eigen::Vector3d::Zero();  ///< acoustic centre at transmit (true)
  Eigen::Vector3d along_axis_ned = Eigen::Vector3d::UnitX();  ///< transmit array's along axis
  double absorption_db_per_km = 60.0;
  std::span<const WaterColumnBeamInput> beams;
  std::span<const SeabedArrival> echoes;
};

/// A scatterer in the grid frame at the time of a ping.
struct Scatterer {
  Eigen::Vector3d p_ned = Eigen::Vector3d::Zero();
  double ts_db = 0.0;
};

class WaterColumnSim {
 public:
  /// Resolves the targets' geo positions through `terrain` (to_grid) and places the school
  /// scatterers from `seed`. Throws model::ConfigError (validate_water_column).
  WaterColumnSim(WaterColumnConfig config, const SonarPreset& preset, const geo::Terrain& terrain,
                 std::uint64_t seed, const std::string& file = "");
  /// The same with targets already in the grid frame (tests): lat_deg = x north (m),
  /// lon_deg = y east (m).
  WaterColumnSim(WaterColumnConfig config, const SonarPreset& preset, std::uint64_t seed);

  /// Computes the fan into `out` (cleared first, capacity kept). Never throws; a missing
  /// ping or svp gives an empty fan.
  void compute(const WaterColumnInput& in, model::WaterColumn& out) noexcept;

  /// The scatterers in the water at time t (points, schools, plume bubbles), grid frame.
  /// Valid until the next call. Used for the picture's truth and by the bathymetry, where a
  /// strong target may win a beam's detection (strongest_target_twtt_s).
  [[nodiscard]] std::span<const Scatterer> scatterers_at(model::UtcNs t_utc_ns) noexcept;

  /// The two-way time of the strongest target echo inside a beam's main lobe (two-way pattern
  /// above -6 dB) that is louder than
  /// `seabed_level_db` (received level, dB re 1 uPa, of the beam's seabed echo) and arrives before
  /// `seabed_twtt_s`; NaN when none. Uses the scatterers of the last scatterers_at() call and the
  /// straight slant range at the mean sound speed c_mean_m_s (a detector's view).
  [[nodiscard]] double strongest_target_twtt_s(const Eigen::Vector3d& origin_ned,
                                               const Eigen::Vector3d& axis_dir_ned,
                                               const Eigen::Vector3d& along_axis_ned,
                                               double seabed_twtt_s, double seabed_level_db,
                                               double c_mean_m_s,
                                               double absorption_db_per_km) const noexcept;

  [[nodiscard]] const WaterColumnConfig& config() const noexcept { return config_; }
  [[nodiscard]] double sample_rate_hz() const noexcept { return sample_rate_hz_; }

 private:
  struct TablePoint {
    double t_oneway_s;
    double dist_m;  ///< straight distance from the acoustic centre
    Eigen::Vector3d p_ned;
  };
  void build_sv_table();
  void place_schools(std::uint64_t seed);
  /// One-way pattern (dB) at x half widths off the axis, floored by the side lobes.
  [[nodiscard]] static double one_way_db(double x, double side_lobe_db) noexcept;
  [[nodiscard]] double pattern_db(const Eigen::Vector3d& u_target, const Eigen::Vector3d& u_axis,
                                  const Eigen::Vector3d& along_axis) const noexcept;
  /// Adds the seabed echo of b's rays (each standing for 1 / rays_per_beam of a beam's
  /// footprint) to intensity.
  void add_seabed(const WaterColumnInput& in, const WaterColumnBeamInput& b, double rays_per_beam,
                  std::span<float> intensity) noexcept;

  WaterColumnConfig config_;
  SonarPreset preset_;
  double sample_rate_hz_ = 10'000.0;
  std::uint64_t seed_ = 1;
  std::mt19937_64 speckle_engine_;
  std::mt19937_64 phase_engine_;
  std::vector<Scatterer> fixed_;      ///< points and school fish (grid frame)
  struct PlaneSource {
    Eigen::Vector3d p_source_ned;
    GasPlume plume;
  };
  std::vector<PlaneSource> plume_sources_;
  std::vector<Scatterer> scatterers_;  ///< fixed_ plus the bubbles of the last call
  std::vector<float> sv_lin_per_m_;   ///< Sv (linear) by whole metre of depth
  // Scratch, reused.
  core::Ray ray_;
  std::vector<TablePoint> table_;
  std::vector<float> intensity_, leak_, speckle_;
  std::vector<double> diff_;  ///< seabed boxes as differences (double: levels 1e12 apart cancel)
  std::vector<float> tvg_db_;
  std::vector<float> volume_lin_;     ///< per sample: SL (c tau / 2) psi e^(-2 alpha r) / r^2
  std::vector<Scatterer> active_;     ///< the scatterers of this ping that can show
  double tvg_for_alpha_ = -1.0;
  double tvg_for_c_ = -1.0;
};

}  // namespace mbemu::sim
