#pragma once
// sim::Sonar: one multibeam on one vessel over one terrain. Each ping() turns the vessel's
// motion (a NavBuffer), the true sound velocity profile and the terrain into the measurements a
// real sonar reports (paper section 2.1):
//   1. the sonar's view of its state: navigation and attitude at t - latency, plus the sensor
//      error processes (attitude, calibration scale, GNSS position, heave, surface sound speed);
//   2. the beam steering it commands to point each beam at its nominal angle (roll and pitch
//      stabilised, with the ASSUMED mounting angles and its measured attitude);
//   3. where that steering really points: the TRUE attitude (transmit plane at transmit, receive
//      cone at each beam's receive time) and TRUE mounting angles; a surface-sound-speed error
//      scales the steering sines (beam steering error);
//   4. rays spread evenly over each beam's cone (beam_fan.hpp: n fan rays of equal share plus
//      the axis ray), traced through the TRUE SVP to the terrain (a core::Tracer: HASRM, DASRM
//      or BVH);
//   5. bottom detection per beam (first arrival, energy-weighted mean with each ray weighted
//      by the sonar equation of the seabed it stands for, centre ray; amplitude inside, phase
//      outside by default), travel-time noise from SNR and echo spread;
//   6. the sounding as the sonar computes it: its nominal beam angle ray-traced through ITS SVP
//      for the detected travel time (core::point_at_time), from its believed transducer
//      position, reported re the reference point in the surface frame (x forward, y starboard,
//      z down, of its measured heading);
//   7. backscatter per sounding and seabed-image samples;
//   8. on request (ping()'s water_column), the water column of the fan from the same rays and
//      the soundings' travel times (water_column.hpp); the configured water-column targets take
//      part in step 5 always: one louder than a beam's seabed echo, in front of it, wins the
//      beam's detection.
// Each step is a stage of ping_stages.hpp (one free function each; docs/sim.md lists them);
// ping() runs them in order and keeps their per-ray and per-beam results in a PingWork.
// Beams with no seabed (holes, turning rays, out of grid, out of range, low SNR, no navigation)
// are invalid with a model::InvalidReason and zero coordinates, never fake depths.
//
// Frames: see frames.hpp. The terrain's grid frame is the navigation frame (x north, y east,
// z depth below the water surface); the heading is turned into grid heading with the terrain's
// convergence. The acoustic centre of both transmit and receive is the rx array's lever arm at
// transmit time (the tx-rx separation, decimetres, is not modelled); the tx array's mounting
// angles define the transmit plane, the rx array's the receive cone.
//
// Time: the receive time of beam i is predicted from that beam's travel time in the previous
// ping (the first ping: the depth under the vessel), so each ray is traced once.
// Sensor errors are sampled once per ping, at transmit. Live use: a receive time past the
// NavBuffer's extrapolation limit falls back to the attitude at transmit; a daemon that wants the
// full receive-time motion calls ping() for a transmit time at least one TWTT in the past.
//
// Determinism: for the same configuration, seed, terrain, SVP and sequence of ping() calls the
// output is identical bit for bit (trace_threads = 1, or any count: rays are independent).
// Thread safety: ping() mutates the sonar (error processes, scratch, travel-time memory); one
// thread at a time per Sonar. The tracer and terrain are shared read-only.
// Allocation: none per ping once the Ping passed in has held one ping of this sonar (its vectors
// keep their capacity) and with trace_threads == 1.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "src/core/svp_layers.hpp"
#include "src/core/tracer.hpp"
#include "src/geo/terrain.hpp"
#include "src/model/installation.hpp"
#include "src/model/ping.hpp"
#include "src/sim/beam_fan.hpp"
#include "src/sim/error_model.hpp"
#include "src/sim/nav_buffer.hpp"
#include "src/sim/preset.hpp"
#include "src/sim/water_column.hpp"

namespace mbemu::sim {

struct ArrayGeometry;  // ping_stages.hpp
struct BeamDetection;

/// Sea water properties for absorption (Francois-Garrison).
struct WaterProperties {
  double temperature_c = 10.0;
  double salinity_psu = 35.0;
  double ph = 8.0;
};

/// Everything that defines one simulated sonar.
struct SonarConfig {
  SonarPreset preset;
  model::Installation installation;  ///< the installation the sonar is told (and reports)
  ErrorConfig errors;                 ///< how reality differs from what the sonar is told
  WaterProperties water;
  std::uint64_t seed = 1;
  unsigned trace_threads = 1;  ///< 1: trace on the calling thread (no allocation); >1: core::trace_batch
  /// True: NavBuffer positions are the GNSS antenna's (as a receiver reports them); the
  /// reference point is found with the installation's position_antenna lever arm rotated by
  /// the attitude (true attitude for the truth, measured for the sonar). False: they are the
  /// reference point's.
  bool positions_at_antenna = false;
  /// The water column (sim/water_column.hpp): its targets and how its samples are made. Whether
  /// a ping computes it is the caller's choice per ping (ping()'s water_column argument).
  WaterColumnConfig water_column;
};

/// The truth behind one beam of the last ping: where the detection really was.
struct BeamTruth {
  bool valid = false;                ///< the beam met the seabed (its detection is defined)
  Eigen::Vector3d p_surface = Eigen::Vector3d::Zero();  ///< re the TRUE reference point at
                                     ///< transmit, surface frame of the TRUE heading (m)
  Eigen::Vector3d p_ned = Eigen::Vector3d::Zero();      ///< grid frame (x north, y east, depth)
  double twtt_s = 0.0;               ///< noise-free detected two-way travel time
  double incidence_rad = 0.0;        ///< incidence on the seabed (from the seabed normal)
};

enum class PingStatus : std::uint8_t {
  ok = 0,
  nav_invalid,  ///< no usable navigation or attitude at transmit: every beam is invalid
};

class Sonar {
 public:
  /// Throws std::invalid_argument for a null tracer or terrain; the preset is validated again
  /// (model::ConfigError naming the preset's source). The sonar's own SVP is the true one with
  /// the configured offset and gradient errors (see ErrorConfig) unless set_sonar_svp is called.
  Sonar(SonarConfig config, std::shared_ptr<const core::Tracer> tracer,
        std::shared_ptr<const geo::Terrain> terrain, core::SvpLayers true_svp);
  ~Sonar();
  Sonar(const Sonar&) = delete;
  Sonar& operator=(const Sonar&) = delete;

  /// Simulates the ping whose first transmit pulse is at t_utc_ns into `out` (cleared first,
  /// capacity kept). Never throws.
  /// With `water_column` not null, also computes the ping's water column (one receive fan) into
  /// it (sim/water_column.hpp; cleared first, capacity kept); it stays empty for nav_invalid.
  PingStatus ping(model::UtcNs t_utc_ns, const NavBuffer& nav, model::Ping& out,
                  model::WaterColumn* water_column = nullptr) noexcept;

  /// Seconds from the last ping to the next: the longest two-way travel time of the last ping
  /// plus the preset's overhead, at least 1 / max_ping_rate_hz; divided by the swath count for
  /// dual swath (the swaths of a ping cycle are issued as consecutive pings). Before the first
  /// ping: from the depth gate.
  [[nodiscard]] double next_ping_interval_s() const noexcept { return next_interval_s_; }

  /// The truth of each beam of the last ping (same order as Ping::soundings).
  [[nodiscard]] std::span<const BeamTruth> last_truth() const noexcept { return truth_; }
  /// Replaces the true SVP (e.g. the scenario changes); the sonar's SVP follows it unless set.
  void set_true_svp(core::SvpLayers svp);
  /// Replaces the sonar's own SVP (an operator loads a new cast).
  void set_sonar_svp(core::SvpLayers svp);
  [[nodiscard]] const core::SvpLayers& true_svp() const noexcept { return true_svp_; }
  [[nodiscard]] const core::SvpLayers& sonar_svp() const noexcept { return sonar_svp_; }
  [[nodiscard]] const SonarConfig& config() const noexcept { return config_; }
  [[nodiscard]] std::span<const double> beam_angles_rad() const noexcept { return beam_angles_; }
  [[nodiscard]] std::span<const RayOffset> ray_offsets() const noexcept { return rays_; }
  /// Absorption used for the echo levels of the last ping (dB/km): Francois-Garrison from the
  /// water properties at half the depth under the vessel (before the first ping: a quarter of
  /// the preset's max_depth_m).
  [[nodiscard]] double absorption_db_per_km() const noexcept { return absorption_db_per_km_; }

 private:
  struct Impl;
  void rebuild_sonar_svp();
  /// A strong target in front of beam b's seabed takes its detection (water_column targets).
  void detect_target(BeamDetection& d, std::size_t b, const ArrayGeometry& arrays) noexcept;
  /// The ping's water column from this ping's rays and soundings.
  void fill_water_column(const model::Ping& ping, const ArrayGeometry& arrays,
                         model::WaterColumn& out) noexcept;

  SonarConfig config_;
  std::shared_ptr<const core::Tracer> tracer_;
  std::shared_ptr<const geo::Terrain> terrain_;
  core::SvpLayers true_svp_;
  core::SvpLayers sonar_svp_;
  bool sonar_svp_explicit_ = false;
  std::vector<double> beam_angles_;
  std::vector<TxSectorPreset> sectors_;      // the preset's, resolved (at least one)
  std::vector<std::size_t> sector_first_beam_;  // sector k serves beams [first[k], first[k + 1])
  std::vector<RayOffset> rays_;
  std::vector<BeamTruth> truth_;
  std::unique_ptr<Impl> impl_;  // error processes, scratch, per-ray buffers
  double absorption_db_per_km_ = 0.0;
  double next_interval_s_ = 1.0;
  // Counters start at 1: MB-System's KMALL reader (mbsys_kmbes_extract) divides by zero on a first
  // ping whose counter equals its initial 0.
  std::uint32_t ping_counter_ = 1;
  std::uint64_t swath_counter_ = 0;
};

}  // namespace mbemu::sim
