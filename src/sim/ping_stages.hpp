#pragma once
// The stages of one simulated ping. sim::Sonar::ping runs them in this order (docs/sim.md walks
// a ping through them):
//   fill_ping_header      the ping's header fields (preset, installation, counters)
//   sample_sensor_errors  every error process once, at transmit
//   read_nav              navigation and attitude at transmit: true (t) and measured (t - latency)
//   vessel_states         the true and the believed vessel state in the grid frame
//   report_vessel_state   the believed state into the ping (position, attitude, status)
//   array_geometry        mountings (assumed and true), acoustic centres, steering scale
//   launch_beams          per beam: commanded steering, true beam axis, the rays' launches
//   trace_rays            every ray through the TRUE SVP (core::Tracer)
//   seabed_echoes         per ray: incidence on the seabed and relative echo energy
//   detect_beam           per beam: the detection (time, range, position, incidence, method)
//   echo_level            per beam: sonar equation, SNR, echo spread, travel-time sigma
//   measure_sounding      per beam: the sonar's re-trace through ITS SVP, the reported sounding
//   seabed_image          per beam: the seabed-image samples (snippet)
//   ping_cycle_s          the ping's cycle from its longest travel time
// Per-ray results (launches, hits, echoes) and per-beam results (steering, detections) live in
// one PingWork for the whole ping, so that a later stage (e.g. water column: each ray's arrival
// time, incidence and echo energy, and the beam's detected range) reads them without re-tracing.
//
// Each stage is a free function of its explicit inputs; all are noexcept and allocate nothing
// (outputs go into spans or into vectors that keep their capacity). Thread safety: pure functions
// of their arguments; a PingWork belongs to one ping at a time. Frames and units as in
// frames.hpp and sonar.hpp: grid frame = north-east-down, metres, radians unless named _deg.

#include <array>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "src/core/height_field.hpp"
#include "src/core/ray.hpp"
#include "src/core/svp_layers.hpp"
#include "src/core/tracer.hpp"
#include "src/geo/terrain.hpp"
#include "src/model/installation.hpp"
#include "src/model/ping.hpp"
#include "src/sim/beam_fan.hpp"
#include "src/sim/error_model.hpp"
#include "src/sim/nav_buffer.hpp"
#include "src/sim/preset.hpp"

namespace mbemu::sim {

// ---------------------------------------------------------------------------------------------
// Sensor errors.

/// Every error process of one sonar (ErrorConfig's channels), each with its own generator.
struct SensorErrorProcesses {
  SensorErrorProcesses() = default;
  SensorErrorProcesses(const ErrorConfig& errors, std::uint64_t seed);
  ErrorProcess roll, pitch, heading, mount_roll, mount_pitch, mount_heading, north, east, height,
      heave, surface_speed;
};

/// Stream ids of the noise generators that are not error processes (travel time, speckle).
inline constexpr std::uint64_t kTwttNoiseStream = 12;
inline constexpr std::uint64_t kSpeckleStream = 13;

/// The error of every channel at one instant (units in the names; see ErrorConfig).
struct SensorErrors {
  double roll_deg = 0.0, pitch_deg = 0.0, heading_deg = 0.0;
  double mount_roll_deg = 0.0, mount_pitch_deg = 0.0, mount_heading_deg = 0.0;
  double north_m = 0.0, east_m = 0.0, height_m = 0.0, heave_m = 0.0;
  double surface_sound_speed_m_s = 0.0;
};

/// Samples every process once at t_utc_ns (advances their state), in a fixed order.
[[nodiscard]] SensorErrors sample_sensor_errors(SensorErrorProcesses& processes,
                                                model::UtcNs t_utc_ns) noexcept;

/// The attitude the sonar measures for a true attitude: calibration scale plus errors.
struct MeasuredAttitude {
  double roll_deg = 0.0, pitch_deg = 0.0, heading_deg = 0.0, heave_up_m = 0.0;
};
[[nodiscard]] MeasuredAttitude measure_attitude(const NavAttitude& a, const ErrorConfig& config,
                                                const SensorErrors& e) noexcept;

// ---------------------------------------------------------------------------------------------
// Header, navigation and vessel state.

/// The header fields of a ping: everything that does not depend on the seabed, and one
/// model::TxSector per sector (SonarPreset::resolved_tx_sectors, index = position). Clears `out`
/// (capacity kept), reserves for `beams` soundings and their seabed image.
void fill_ping_header(const SonarPreset& preset, const model::Installation& installation,
                      model::UtcNs t_tx_utc_ns, std::uint32_t ping_counter, int swath,
                      double absorption_db_per_km, std::size_t beams,
                      std::span<const TxSectorPreset> sectors, model::Ping& out) noexcept;

/// Navigation and attitude at transmit: true (at t) and as the sonar stamps them (t - latency).
struct NavAtTransmit {
  NavPosition pos_true, pos_meas;
  NavAttitude att_true, att_meas;
  model::UtcNs latency_ns = 0;
  bool usable = false;  ///< both are usable (nav_usability): otherwise the ping has no beams
};
[[nodiscard]] NavAtTransmit read_nav(const NavBuffer& nav, model::UtcNs t_tx_utc_ns,
                                     double latency_s) noexcept;

/// The sonar's view of (or the truth of) the vessel at one instant, in the grid frame.
struct VesselState {
  Eigen::Vector3d p_ref_ned = Eigen::Vector3d::Zero();  ///< reference point (z = its depth)
  Eigen::Matrix3d c_bn = Eigen::Matrix3d::Identity();   ///< body to grid-NED
  double heading_grid_rad = 0.0;
  double convergence_deg = 0.0;  ///< grid convergence at the position (heading - grid heading)
};

/// The truth and the sonar's belief at transmit.
struct PingState {
  VesselState truth, belief;
  MeasuredAttitude measured;  ///< the sonar's attitude at transmit
};
[[nodiscard]] PingState vessel_states(const NavAtTransmit& nav, const SensorErrors& e,
                                      const ErrorConfig& config, const geo::Terrain& terrain,
                                      const model::Installation& installation,
                                      bool positions_at_antenna) noexcept;

/// The believed state into the ping: lat/lon of the reference point, height, attitude, speed,
/// position and attitude status.
void report_vessel_state(const PingState& state, const NavAtTransmit& nav, const SensorErrors& e,
                         const geo::Terrain& terrain, model::Ping& out) noexcept;

// ---------------------------------------------------------------------------------------------
// Arrays and beam launches.

/// Mountings, acoustic centres and the transmit plane of one ping.
struct ArrayGeometry {
  Eigen::Matrix3d tx_assumed, rx_assumed;  ///< array to body, the installation the sonar is told
  Eigen::Matrix3d tx_true, rx_true;        ///< array to body, plus the mounting errors
  Eigen::Vector3d origin_true_ned, origin_meas_ned;  ///< acoustic centre (rx lever arm)
  double c_surface_true_m_s = 0.0;   ///< true sound speed at the transducer
  double c_surface_probe_m_s = 0.0;  ///< what the sonar's probe reads
  double steer_scale = 1.0;          ///< c_true / c_probe: scales the steering sines
  Eigen::Vector3d along_axis_true_ned, along_axis_meas_ned;  ///< tx array's along axis
  double tilt_rad = 0.0;  ///< along-track steering re vertical (pitch stabilised)
};
[[nodiscard]] ArrayGeometry array_geometry(const model::Installation& installation,
                                           const SensorErrors& e, const PingState& state,
                                           const core::SvpLayers& true_svp) noexcept;

/// Depth of the seabed under the true acoustic centre (m, 0 when unknown or above it).
[[nodiscard]] double depth_below_m(const core::HeightField& field,
                                   const Eigen::Vector3d& origin_true_ned) noexcept;

/// What launch_beams needs besides the fan.
struct LaunchInputs {
  const NavBuffer* nav = nullptr;
  const NavAtTransmit* at_tx = nullptr;
  const PingState* state = nullptr;
  const ArrayGeometry* arrays = nullptr;
  const ErrorConfig* config = nullptr;
  const SensorErrors* errors = nullptr;
  model::UtcNs t_tx_utc_ns = 0;
  double depth_below_m = 0.0;  ///< predicts the first ping's receive times
};

/// Per-beam steering of one ping (index: beam).
struct BeamSteering {
  Eigen::Vector3d intended_ned = Eigen::Vector3d::UnitZ();  ///< the direction the sonar wants
  double steer_across_sin = 0.0;  ///< commanded sine of the rx steering angle
  bool launched = false;          ///< the beam's axis exists (its launch was possible)
};

/// Per beam b: the direction the sonar wants, its commanded steering, the true beam axis (true
/// attitude and mountings, transmit plane at transmit, receive cone at the receive time
/// predicted from prev_twtt_s[b]), and the launches of its rays into
/// launches[b * rays .. (b + 1) * rays).
void launch_beams(const LaunchInputs& in, std::span<const double> beam_angles_rad,
                  std::span<const RayOffset> rays, std::span<const double> prev_twtt_s,
                  std::span<BeamSteering> steering, std::span<core::RayLaunch> launches) noexcept;

// ---------------------------------------------------------------------------------------------
// Trace and echoes.

/// Traces launches into hits through the svp: on the calling thread with `scratch` for
/// threads <= 1 (no allocation), else core::trace_batch.
void trace_rays(const core::Tracer& tracer, const core::SvpLayers& svp,
                std::span<const core::RayLaunch> launches, std::span<core::Hit> hits,
                unsigned threads, core::TraceScratch& scratch);

/// One surface's backscatter (acoustics.hpp's law, linear).
struct SurfaceLaw {
  double bs_normal_lin = 0.0;    ///< 10^(bs_normal_db / 10)
  double bs_oblique_lin = 0.0;   ///< 10^(bs_oblique_db / 10)
  double inv_two_w2_per_rad2 = 0.0;  ///< 1 / (2 specular_width^2)
};
/// Surface classes an echo model knows: the seabed (0) and the objects' built-in classes.
inline constexpr std::size_t kSurfaceLaws = 8;

/// The seabed's echo law for one ping: the backscatter law (acoustics.hpp's, linear), the beam's
/// solid angle and the absorption; objects' surfaces (Hit::surface_class, scene_objects.hpp) have
/// their own backscatter laws.
struct EchoModel {
  double bs_normal_lin = 0.0;    ///< 10^(bs_normal_db / 10)
  double bs_oblique_lin = 0.0;   ///< 10^(bs_oblique_db / 10)
  double inv_two_w2_per_rad2 = 0.0;  ///< 1 / (2 specular_width^2)
  double beam_solid_angle_sr = 0.0;  ///< beam_width_along x beam_width_across
  double absorption_db_per_km = 0.0;
  std::array<SurfaceLaw, kSurfaceLaws> surfaces{};  ///< by Hit::surface_class ([0]: the above)
};
[[nodiscard]] EchoModel echo_model(const SonarPreset& preset, double absorption_db_per_km) noexcept;

/// One ray's echo (index as its hit). Defined for rays whose hit is ok(); zero otherwise.
struct RayEcho {
  double cos_incidence = 0.0;  ///< cos of the incidence on the seabed (bilinear cell normal)
  double incidence_rad = 0.0;
  double bs_lin = 0.0;         ///< backscatter strength at the incidence (linear)
  /// Echo intensity re the source level (linear) of the seabed the ray stands for: the sonar
  /// equation (echo_re_source) of its patch, seabed_patch_area_m2 of its share of the beam's
  /// solid angle (so proportional to r^2 / cos i), times its two-way pattern weight. The
  /// amplitude detection's weight; the rays' sum is the beam-limited echo of the beam.
  double energy = 0.0;
};

/// cos(incidence) of a ray's arrival at its hit on the bilinear surface of the hit's cell (a
/// cell touching no-data counts as flat), clamped to [-1, 1]; on an object (Hit::object), on the
/// struck triangle (Hit::normal_ned, either side), in [0, 1].
[[nodiscard]] double cos_incidence(const core::HeightField& field, const core::Hit& hit,
                                   const Eigen::Vector3d& launch_dir_ned) noexcept;

/// The echoes of every ray of the ping (rays per beam = pattern.size(); ray k of each beam has
/// the pattern weight pattern[k].weight and the share pattern[k].share of the beam).
void seabed_echoes(const core::HeightField& field, const EchoModel& model,
                   std::span<const RayOffset> pattern, std::span<const core::RayLaunch> launches,
                   std::span<const core::Hit> hits, std::span<RayEcho> echoes) noexcept;

// ---------------------------------------------------------------------------------------------
// Detection and the sounding.

enum class DetectionStatus : std::uint8_t { detected, no_launch, no_hit };

/// One beam's detection (noise free).
struct BeamDetection {
  DetectionStatus status = DetectionStatus::no_launch;
  model::InvalidReason miss_reason = model::InvalidReason::no_bottom;  ///< for no_hit
  model::DetectionMethod method = model::DetectionMethod::none;
  double t_oneway_s = 0.0;
  double path_m = 0.0;  ///< detected slant path length (range)
  Eigen::Vector3d p_hit_ned = Eigen::Vector3d::Zero();
  double incidence_rad = 0.0;
  /// The surface the beam detected (Hit::surface_class of the ray taken, or of the strongest
  /// echo for the energy-weighted mean): 0 the seabed, else an object's backscatter class.
  std::uint16_t surface_class = 0;
  [[nodiscard]] double twtt_s() const noexcept { return 2.0 * t_oneway_s; }
};

/// The detection mode of a beam at nominal angle beam_angle_rad: `auto` resolved by
/// phase_detection_from_deg.
[[nodiscard]] DetectionMode detection_mode(const SonarPreset& preset, double beam_angle_rad) noexcept;

/// Detects one beam from its rays' hits and echoes (ray 0 = the centre ray): first arrival,
/// energy-weighted mean (falls back to the first arrival when every echo is zero) or centre ray
/// (falls back to energy-weighted when the centre ray misses).
[[nodiscard]] BeamDetection detect_beam(DetectionMode mode, bool launched,
                                        std::span<const core::Hit> hits,
                                        std::span<const RayEcho> echoes) noexcept;

/// The sonar equation on a detection: echo_re_source of the beam's ensonified area
/// (ensonified_area_m2) at the detected range and incidence.
struct EchoLevel {
  double c_mean_m_s = 0.0;  ///< mean sound speed along the path
  double bs_db = 0.0;       ///< backscatter strength at the incidence
  double snr_db = 0.0;
  double spread_s = 0.0;    ///< the footprint seen in range
  double echo_s = 0.0;      ///< pulse + spread
  double sigma_twtt_s = 0.0;  ///< travel-time noise standard deviation (before scaling)
};
[[nodiscard]] EchoLevel echo_level(const SonarPreset& preset, double absorption_db_per_km,
                                   const BeamDetection& d) noexcept;

/// The range gate (slant path) and depth gate re the transducer: true when inside.
[[nodiscard]] bool within_gates(const SonarPreset& preset, const BeamDetection& d,
                                const Eigen::Vector3d& origin_true_ned) noexcept;

/// The sonar's measurement of one beam: its intended direction traced through ITS svp for half
/// the measured TWTT from its believed acoustic centre, reported into s (twtt, x/y/z re the
/// reference point in the surface frame of its heading, lat/lon offsets re out's position) and
/// z_surface_m (its depth re the reference point, double). False when its ray cannot reach that
/// time (s untouched).
[[nodiscard]] bool measure_sounding(core::Ray& sonar_ray, const core::SvpLayers& sonar_svp,
                                    const ArrayGeometry& arrays, const VesselState& belief,
                                    const Eigen::Vector3d& intended_ned, double twtt_meas_s,
                                    const geo::Terrain& terrain, const model::Ping& out,
                                    model::Sounding& s, double& z_surface_m) noexcept;

/// The sounding's quality fields from its detection and echo level: incidence, echo length,
/// detection window, uncertainties and quality factor (z_surface_m from measure_sounding).
void sounding_quality(const BeamDetection& d, const EchoLevel& level, double twtt_noise_scale,
                      const Eigen::Vector3d& intended_ned, double z_surface_m,
                      model::Sounding& s) noexcept;

/// The beam's seabed-image samples (backscatter level with speckle when `speckle`) appended to
/// out.si_samples_cdb, and s's snippet fields. speckle_scratch keeps its capacity.
void seabed_image(const SonarPreset& preset, double twtt_meas_s, double incidence_rad,
                  double bs_db, double si_beam_spacing_rad, bool speckle,
                  std::mt19937_64& speckle_engine, std::vector<float>& speckle_scratch,
                  model::Sounding& s, model::Ping& out) noexcept;

/// The ping's cycle (s): its longest TWTT plus overhead (no beam: the maximum range's), at least
/// 1 / max_ping_rate_hz.
[[nodiscard]] double ping_cycle_s(const SonarPreset& preset, double longest_twtt_s,
                                  double c_surface_m_s) noexcept;

// ---------------------------------------------------------------------------------------------
// The per-ping work arrays.

/// Every per-ray and per-beam array of a ping, sized once for the sonar's fan. Per ray (index
/// b * rays + k): launches, hits, echoes. Per beam: steering, detections, prev_twtt_s (the
/// detected TWTT of the beam in the previous ping, NaN = unknown).
struct PingWork {
  void resize(std::size_t beams, std::size_t rays_per_beam);
  std::size_t beams = 0, rays_per_beam = 0;
  std::vector<core::RayLaunch> launches;
  std::vector<core::Hit> hits;
  std::vector<RayEcho> echoes;
  std::vector<BeamSteering> steering;
  std::vector<BeamDetection> detections;
  std::vector<double> prev_twtt_s;
  std::vector<float> speckle_db;  ///< one beam's seabed-image samples
  [[nodiscard]] std::span<const core::Hit> beam_hits(std::size_t b) const noexcept {
    return {hits.data() + b * rays_per_beam, rays_per_beam};
  }
  [[nodiscard]] std::span<const RayEcho> beam_echoes(std::size_t b) const noexcept {
    return {echoes.data() + b * rays_per_beam, rays_per_beam};
  }
};

}  // namespace mbemu::sim
