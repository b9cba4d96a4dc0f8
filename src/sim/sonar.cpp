#include "src/sim/sonar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "src/core/ray.hpp"
#include "src/model/config_error.hpp"
#include "src/sim/acoustics.hpp"
#include "src/sim/frames.hpp"
#include "src/sim/ping_stages.hpp"

namespace mbemu::sim {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

struct Sonar::Impl {
  SensorErrorProcesses errors;
  std::mt19937_64 twtt_engine, speckle_engine;
  Normal twtt_normal;
  std::unique_ptr<core::TraceScratch> scratch;
  core::Ray sonar_ray;  // the sonar's own ray tracing (reused: no allocation)
  PingWork work;        // per-ray and per-beam arrays of the ping
  // Per transmit sector: navigation, vessel state and arrays at its own transmit (sized once).
  std::vector<NavAtTransmit> sector_nav;
  std::vector<PingState> sector_state;
  std::vector<ArrayGeometry> sector_arrays;
  std::unique_ptr<WaterColumnSim> water_column;  // its targets also meet the detection
  bool has_targets = false;
  std::vector<WaterColumnBeamInput> wc_beams;    // the water column's inputs (reused)
  std::vector<SeabedArrival> wc_arrivals;
};

Sonar::Sonar(SonarConfig config, std::shared_ptr<const core::Tracer> tracer,
             std::shared_ptr<const geo::Terrain> terrain, core::SvpLayers true_svp)
    : config_(std::move(config)), tracer_(std::move(tracer)), terrain_(std::move(terrain)),
      true_svp_(std::move(true_svp)), impl_(std::make_unique<Impl>()) {
  if (!tracer_) throw std::invalid_argument("sim::Sonar: no tracer");
  if (!terrain_) throw std::invalid_argument("sim::Sonar: no terrain");
  validate_preset(config_.preset, config_.preset.source);
  const SonarPreset& p = config_.preset;
  beam_angles_ = sim::beam_angles_rad(p.beams_per_swath, deg2rad(p.half_swath_deg()), p.spacing);
  rays_ = sim::ray_offsets(p.rays_per_beam, deg2rad(0.5 * p.beam_width_along_deg),
                           deg2rad(0.5 * p.beam_width_across_deg));
  const std::size_t beams = beam_angles_.size();
  const std::size_t rays = rays_.size();
  truth_.resize(beams);
  // Transmit sectors: beams by angle, port to starboard, so each sector serves one beam range.
  sectors_ = p.resolved_tx_sectors();
  sector_first_beam_.assign(sectors_.size() + 1, beams);
  for (std::size_t b = beams; b-- > 0;)
    sector_first_beam_[p.tx_sector_of(rad2deg(beam_angles_[b]))] = b;
  for (std::size_t k = sectors_.size(); k-- > 0;)  // a sector without beams: an empty range
    sector_first_beam_[k] = std::min(sector_first_beam_[k], sector_first_beam_[k + 1]);
  Impl& m = *impl_;
  m.sector_nav.resize(sectors_.size());
  m.sector_state.resize(sectors_.size());
  m.sector_arrays.resize(sectors_.size());
  m.errors = SensorErrorProcesses(config_.errors, config_.seed);
  m.twtt_engine.seed(derive_seed(config_.seed, kTwttNoiseStream));
  m.speckle_engine.seed(derive_seed(config_.seed, kSpeckleStream));
  m.scratch = tracer_->make_scratch();
  m.work.resize(beams, rays);
  const WaterColumnConfig& wcc = config_.water_column;
  m.water_column = std::make_unique<WaterColumnSim>(wcc, p, *terrain_, config_.seed, p.source);
  m.has_targets = !wcc.points.empty() || !wcc.schools.empty() || !wcc.plumes.empty();
  m.wc_beams.reserve(beams);
  m.wc_arrivals.reserve(beams * rays);
  // Absorption at mid-water of the depth gate, for the echo levels and the datagrams.
  absorption_db_per_km_ =
      francois_garrison_db_per_km(p.frequency_hz, config_.water.temperature_c,
                                  config_.water.salinity_psu, 0.25 * p.max_depth_m, config_.water.ph);
  rebuild_sonar_svp();
  next_interval_s_ = std::max(1.0 / p.max_ping_rate_hz, 2.0 * p.max_range_m / 1500.0 + p.ping_overhead_s) /
                     static_cast<double>(p.swaths_per_ping);
}

Sonar::~Sonar() = default;

void Sonar::set_true_svp(core::SvpLayers svp) {
  true_svp_ = std::move(svp);
  if (!sonar_svp_explicit_) rebuild_sonar_svp();
}

void Sonar::set_sonar_svp(core::SvpLayers svp) {
  sonar_svp_ = std::move(svp);
  sonar_svp_explicit_ = true;
}

void Sonar::rebuild_sonar_svp() {
  const ErrorConfig& e = config_.errors;
  const auto z = true_svp_.depth_m();
  const auto c = true_svp_.speed_m_s();
  if (z.empty()) {
    sonar_svp_ = true_svp_;
    return;
  }
  std::vector<double> depth(z.begin(), z.end());
  std::vector<double> speed(c.begin(), c.end());
  for (std::size_t i = 0; i < speed.size(); ++i)
    speed[i] += e.svp_offset_m_s + e.svp_gradient_per_s * depth[i];
  sonar_svp_ = depth.size() >= 2 ? core::SvpLayers(depth, speed)
                                 : core::SvpLayers::constant(speed.front());
}

PingStatus Sonar::ping(model::UtcNs t_tx, const NavBuffer& nav, model::Ping& out,
                       model::WaterColumn* water_column) noexcept {
  if (water_column != nullptr) water_column->clear();
  Impl& m = *impl_;
  PingWork& w = m.work;
  const SonarPreset& p = config_.preset;
  const model::Installation& inst = config_.installation;
  const ErrorConfig& err = config_.errors;
  const geo::Terrain& terrain = *terrain_;
  const core::HeightField& field = terrain.height_field();
  const std::size_t beams = beam_angles_.size();

  // Header.
  const int swath = static_cast<int>(swath_counter_ % static_cast<std::uint64_t>(p.swaths_per_ping));
  if (swath == 0 && swath_counter_ > 0) ++ping_counter_;
  ++swath_counter_;
  fill_ping_header(p, inst, t_tx, ping_counter_, swath, absorption_db_per_km_, beams, sectors_,
                   out);

  // Sensor errors, once per ping (see sonar.hpp); navigation at transmit.
  const SensorErrors errors = sample_sensor_errors(m.errors, t_tx);
  const NavAtTransmit at_tx = read_nav(nav, t_tx, err.latency_s);
  if (!at_tx.usable) {
    out.position_status = 1;
    out.attitude_status = 1;
    std::size_t k = 0;
    for (std::size_t b = 0; b < beams; ++b) {
      while (b >= sector_first_beam_[k + 1]) ++k;
      model::Sounding s;
      s.beam_index = static_cast<std::uint16_t>(b);
      s.tx_sector = static_cast<std::uint8_t>(k);
      s.detection_type = model::DetectionType::rejected;
      s.detection_method = model::DetectionMethod::none;
      s.invalid_reason = model::InvalidReason::nav_invalid;
      s.beam_angle_re_vertical_deg = static_cast<float>(rad2deg(beam_angles_[b]));
      out.soundings.push_back(s);
      truth_[b] = BeamTruth{};
    }
    // Nothing was learnt about the depth: the interval stays the previous ping's (the first
    // ping's is the one of the maximum range).
    out.ping_rate_hz = static_cast<float>(1.0 / next_interval_s_);
    return PingStatus::nav_invalid;
  }

  // True and believed state; arrays and acoustic centres.
  const PingState state =
      vessel_states(at_tx, errors, err, terrain, inst, config_.positions_at_antenna);
  report_vessel_state(state, at_tx, errors, terrain, out);
  const ArrayGeometry arrays = array_geometry(inst, errors, state, true_svp_);
  out.sound_speed_at_tx_m_s = static_cast<float>(arrays.c_surface_probe_m_s);
  out.tx_transducer_depth_m = static_cast<float>(arrays.origin_meas_ned.z());

  // Depth under the vessel: predicts the first ping's receive times and sets the absorption of
  // this ping's water column (Francois-Garrison at half that depth).
  const double depth_below = depth_below_m(field, arrays.origin_true_ned);
  if (depth_below > 0.0) {
    absorption_db_per_km_ = francois_garrison_db_per_km(
        p.frequency_hz, config_.water.temperature_c, config_.water.salinity_psu,
        arrays.origin_true_ned.z() + 0.5 * depth_below, config_.water.ph);
    out.absorption_db_per_km = static_cast<float>(absorption_db_per_km_);
    for (std::size_t k = 0; k < sectors_.size(); ++k)
      out.tx_sectors[k].absorption_db_per_km = static_cast<float>(francois_garrison_db_per_km(
          sectors_[k].centre_frequency_hz, config_.water.temperature_c,
          config_.water.salinity_psu, arrays.origin_true_ned.z() + 0.5 * depth_below,
          config_.water.ph));
  }

  // Each sector transmits at its own time (transmit_delay_s after the first), from where the
  // vessel then is, steered along track by its tilt. Soundings stay re the ping's reference point.
  for (std::size_t k = 0; k < sectors_.size(); ++k) {
    const model::UtcNs dt_ns = model::seconds_to_ns(sectors_[k].transmit_delay_s);
    if (dt_ns == 0) {
      m.sector_nav[k] = at_tx;
      m.sector_state[k] = state;
      m.sector_arrays[k] = arrays;
    } else {
      m.sector_nav[k] = read_nav(nav, t_tx + dt_ns, err.latency_s);
      if (!m.sector_nav[k].usable) m.sector_nav[k] = at_tx;  // past the horizon: the first's
      m.sector_state[k] = vessel_states(m.sector_nav[k], errors, err, terrain, inst,
                                        config_.positions_at_antenna);
      m.sector_arrays[k] = array_geometry(inst, errors, m.sector_state[k], true_svp_);
    }
    m.sector_arrays[k].tilt_rad += deg2rad(sectors_[k].tilt_deg);
  }

  // Launches (sector by sector, each at its transmit), trace, echoes.
  const std::size_t n_rays = rays_.size();
  for (std::size_t k = 0; k < sectors_.size(); ++k) {
    const std::size_t b0 = sector_first_beam_[k];
    const std::size_t nb = sector_first_beam_[k + 1] - b0;
    if (nb == 0) continue;
    LaunchInputs launch_in;
    launch_in.nav = &nav;
    launch_in.at_tx = &m.sector_nav[k];
    launch_in.state = &m.sector_state[k];
    launch_in.arrays = &m.sector_arrays[k];
    launch_in.config = &err;
    launch_in.errors = &errors;
    launch_in.t_tx_utc_ns = t_tx + model::seconds_to_ns(sectors_[k].transmit_delay_s);
    launch_in.depth_below_m = depth_below;
    launch_beams(launch_in, std::span<const double>(beam_angles_).subspan(b0, nb), rays_,
                 std::span<const double>(w.prev_twtt_s).subspan(b0, nb),
                 std::span<BeamSteering>(w.steering).subspan(b0, nb),
                 std::span<core::RayLaunch>(w.launches).subspan(b0 * n_rays, nb * n_rays));
  }
  trace_rays(*tracer_, true_svp_, w.launches, w.hits, config_.trace_threads, *m.scratch);
  const EchoModel echoes = echo_model(p, absorption_db_per_km_);
  seabed_echoes(field, echoes, rays_, w.launches, w.hits, w.echoes);
  // Targets in the water where this ping sees them (a strong one can win a beam's detection).
  if (m.has_targets) (void)m.water_column->scatterers_at(t_tx);

  // Per beam: detection, gates, sonar equation, the sonar's measurement, seabed image.
  // Mean angle between adjacent beams: each beam's share of the seabed image.
  const double si_beam_spacing_rad =
      deg2rad(p.swath_deg) / static_cast<double>(std::max(1, p.beams_per_swath - 1));
  double longest_twtt_s = 0.0;  // re the first sector's transmit
  std::size_t k = 0;             // the beam's sector
  for (std::size_t b = 0; b < beams; ++b) {
    while (b >= sector_first_beam_[k + 1]) ++k;
    const ArrayGeometry& sector_arrays = m.sector_arrays[k];
    const BeamSteering& steer = w.steering[b];
    model::Sounding s;
    s.beam_index = static_cast<std::uint16_t>(b);
    s.tx_sector = static_cast<std::uint8_t>(k);
    s.beam_angle_re_vertical_deg = static_cast<float>(rad2deg(beam_angles_[b]));
    s.beam_angle_re_rx_deg = static_cast<float>(
        rad2deg(std::asin(std::clamp(steer.steer_across_sin, -1.0, 1.0))));
    s.along_angle_deg = static_cast<float>(rad2deg(sector_arrays.tilt_rad));
    BeamTruth& tr = truth_[b];
    tr = BeamTruth{};
    const auto reject = [&](model::InvalidReason why) {
      s.invalid_reason = why;
      s.detection_type = model::DetectionType::rejected;
      s.detection_method = model::DetectionMethod::none;
      out.soundings.push_back(s);
      w.prev_twtt_s[b] = kNaN;
    };
    BeamDetection& d = w.detections[b] = detect_beam(
        detection_mode(p, beam_angles_[b]), steer.launched, w.beam_hits(b), w.beam_echoes(b));
    if (d.status != DetectionStatus::detected) {
      reject(d.status == DetectionStatus::no_launch ? model::InvalidReason::no_bottom : d.miss_reason);
      continue;
    }
    if (m.has_targets) detect_target(d, b, sector_arrays);
    s.detection_method = d.method;
    const double twtt_true = d.twtt_s();
    w.prev_twtt_s[b] = twtt_true;
    if (!within_gates(p, d, sector_arrays.origin_true_ned)) {
      reject(model::InvalidReason::out_of_range);
      continue;
    }
    const EchoLevel level = echo_level(p, absorption_db_per_km_, d);
    if (level.snr_db < p.detection_threshold_db) {
      reject(model::InvalidReason::low_snr);
      continue;
    }
    double twtt_meas = twtt_true;
    if (err.twtt_noise_scale != 0.0)
      twtt_meas += err.twtt_noise_scale * level.sigma_twtt_s * m.twtt_normal(m.twtt_engine);

    // The sonar's measurement: its intended beam through its SVP for the detected time.
    double z_surface_m = 0.0;
    if (!measure_sounding(m.sonar_ray, sonar_svp_, sector_arrays, state.belief,
                          steer.intended_ned, twtt_meas, terrain, out, s, z_surface_m)) {
      reject(model::InvalidReason::refracted);
      continue;
    }
    sounding_quality(d, level, err.twtt_noise_scale, steer.intended_ned, z_surface_m, s);
    double refl_db = level.bs_db;
    if (err.speckle) refl_db += static_cast<double>(speckle_db(m.speckle_engine));
    s.reflectivity_db = static_cast<float>(refl_db);
    seabed_image(p, twtt_meas, d.incidence_rad, level.bs_db, si_beam_spacing_rad, err.speckle,
                 m.speckle_engine, w.speckle_db, s, out);
    out.soundings.push_back(s);
    tr.valid = true;
    tr.p_ned = d.p_hit_ned;
    tr.p_surface = ned_to_surface(d.p_hit_ned - state.truth.p_ref_ned, state.truth.heading_grid_rad);
    tr.twtt_s = twtt_true;
    tr.incidence_rad = d.incidence_rad;
    longest_twtt_s = std::max(longest_twtt_s, sectors_[k].transmit_delay_s + twtt_meas);
  }

  if (water_column != nullptr) fill_water_column(out, arrays, *water_column);

  // Ping timing from the physics: the longest beam's travel time plus overhead.
  const double cycle_s = ping_cycle_s(p, longest_twtt_s, arrays.c_surface_true_m_s);
  next_interval_s_ = cycle_s / static_cast<double>(p.swaths_per_ping);
  out.ping_rate_hz = static_cast<float>(1.0 / cycle_s);
  return PingStatus::ok;
}

void Sonar::detect_target(BeamDetection& d, std::size_t b, const ArrayGeometry& arrays) noexcept {
  // A target in front of the seabed and louder than its echo takes the beam's (amplitude)
  // detection, at its straight range on the beam's mean sound speed.
  const SonarPreset& p = config_.preset;
  const EchoLevel seabed = echo_level(p, absorption_db_per_km_, d);
  const Eigen::Vector3d& axis = impl_->work.launches[b * rays_.size()].dir_ned;
  const double twtt_s = impl_->water_column->strongest_target_twtt_s(
      arrays.origin_true_ned, axis, arrays.along_axis_true_ned, d.twtt_s(),
      seabed.snr_db + p.noise_level_db, seabed.c_mean_m_s, absorption_db_per_km_);
  if (!std::isfinite(twtt_s)) return;
  d.t_oneway_s = 0.5 * twtt_s;
  d.path_m = seabed.c_mean_m_s * d.t_oneway_s;
  d.p_hit_ned = arrays.origin_true_ned + axis.normalized() * d.path_m;
  d.incidence_rad = 0.0;  // a target echoes back along the beam
  d.method = model::DetectionMethod::amplitude;
}

void Sonar::fill_water_column(const model::Ping& ping, const ArrayGeometry& arrays,
                              model::WaterColumn& out) noexcept {
  // The water column's inputs from this ping's work: each ray's arrival and backscatter (the
  // seabed_echoes law), each beam's axis and the sounding's two-way time.
  Impl& m = *impl_;
  const PingWork& w = m.work;
  const std::size_t rays = rays_.size();
  m.wc_beams.clear();
  m.wc_arrivals.clear();
  for (std::size_t b = 0; b < ping.soundings.size(); ++b) {
    const model::Sounding& s = ping.soundings[b];
    WaterColumnBeamInput in;
    in.beam_angle_re_vertical_deg = s.beam_angle_re_vertical_deg;
    in.tx_sector = s.tx_sector;
    in.axis_dir_ned = w.launches[b * rays].dir_ned;
    in.detected_twtt_s = s.valid() ? static_cast<double>(s.twtt_s) : kNaN;
    in.first_echo = static_cast<std::uint32_t>(m.wc_arrivals.size());
    if (w.steering[b].launched) {
      const auto hits = w.beam_hits(b);
      const auto ray_echoes = w.beam_echoes(b);
      for (std::size_t k = 0; k < rays; ++k) {
        // The phase detection's extra axis ray stands for no seabed (share 0): the others each
        // stand for an equal share of the cone, as the water column assumes.
        if (!hits[k].ok() || !(rays_[k].share > 0.0)) continue;
        SeabedArrival a;
        a.twtt_s = 2.0 * hits[k].t_oneway_s;
        a.path_m = hits[k].path_m;
        a.incidence_rad = ray_echoes[k].incidence_rad;
        a.backscatter_lin = ray_echoes[k].bs_lin;  // the seabed_echoes law at this incidence
        a.weight = rays_[k].weight;
        m.wc_arrivals.push_back(a);
      }
    }
    in.num_echoes = static_cast<std::uint32_t>(m.wc_arrivals.size()) - in.first_echo;
    m.wc_beams.push_back(in);
  }
  WaterColumnInput in;
  in.ping = &ping;
  in.svp = &true_svp_;
  in.origin_ned = arrays.origin_true_ned;
  in.along_axis_ned = arrays.along_axis_true_ned;
  in.absorption_db_per_km = absorption_db_per_km_;
  in.beams = m.wc_beams;
  in.echoes = m.wc_arrivals;
  m.water_column->compute(in, out);
}

}  // namespace mbemu::sim
