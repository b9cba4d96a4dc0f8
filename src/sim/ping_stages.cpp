#include "src/sim/ping_stages.hpp"

#include "src/sim/scene_objects.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/sim/acoustics.hpp"
#include "src/sim/frames.hpp"

namespace mbemu::sim {

namespace {

// Stream ids of the error processes' generators: fixed, so that a channel's noise does not
// depend on which other channels are active (kTwttNoiseStream and kSpeckleStream follow them).
enum Stream : std::uint64_t {
  kRoll = 1, kPitch, kHeading, kMountRoll, kMountPitch, kMountHeading, kNorth, kEast, kHeight,
  kHeave, kSurfaceSpeed,
};
static_assert(kSurfaceSpeed + 1 == kTwttNoiseStream && kTwttNoiseStream + 1 == kSpeckleStream);

model::InvalidReason reason_of(core::HitStatus s) noexcept {
  switch (s) {
    case core::HitStatus::hit: return model::InvalidReason::none;
    case core::HitStatus::turned: return model::InvalidReason::refracted;
    case core::HitStatus::out_of_grid: return model::InvalidReason::out_of_grid;
    case core::HitStatus::hole: return model::InvalidReason::hole;
  }
  return model::InvalidReason::no_bottom;
}

// sin and cos of small offsets: within 0.1 rad (beams of a few degrees) from short series
// (error < 1e-15), wider ones from libm.
double small_sin(double x) noexcept {
  if (std::fabs(x) > 0.1) return std::sin(x);
  const double x2 = x * x;
  return x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0)));
}
double small_cos(double x) noexcept {
  if (std::fabs(x) > 0.1) return std::cos(x);
  const double x2 = x * x;
  return 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0)));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Sensor errors.

SensorErrorProcesses::SensorErrorProcesses(const ErrorConfig& e, std::uint64_t seed)
    : roll(e.roll_deg, seed, kRoll), pitch(e.pitch_deg, seed, kPitch),
      heading(e.heading_deg, seed, kHeading), mount_roll(e.mount_roll_deg, seed, kMountRoll),
      mount_pitch(e.mount_pitch_deg, seed, kMountPitch),
      mount_heading(e.mount_heading_deg, seed, kMountHeading), north(e.north_m, seed, kNorth),
      east(e.east_m, seed, kEast), height(e.height_m, seed, kHeight),
      heave(e.heave_m, seed, kHeave), surface_speed(e.surface_sound_speed_m_s, seed, kSurfaceSpeed) {}

SensorErrors sample_sensor_errors(SensorErrorProcesses& m, model::UtcNs t) noexcept {
  SensorErrors e;
  e.roll_deg = m.roll.sample(t);
  e.pitch_deg = m.pitch.sample(t);
  e.heading_deg = m.heading.sample(t);
  e.mount_roll_deg = m.mount_roll.sample(t);
  e.mount_pitch_deg = m.mount_pitch.sample(t);
  e.mount_heading_deg = m.mount_heading.sample(t);
  e.north_m = m.north.sample(t);
  e.east_m = m.east.sample(t);
  e.height_m = m.height.sample(t);
  e.heave_m = m.heave.sample(t);
  e.surface_sound_speed_m_s = m.surface_speed.sample(t);
  return e;
}

MeasuredAttitude measure_attitude(const NavAttitude& a, const ErrorConfig& config,
                                  const SensorErrors& e) noexcept {
  MeasuredAttitude m;
  m.roll_deg = a.roll_deg * (1.0 + config.roll_scale_factor) + e.roll_deg;
  m.pitch_deg = a.pitch_deg * (1.0 + config.pitch_scale_factor) + e.pitch_deg;
  m.heading_deg = wrap_360_deg(a.heading_deg + e.heading_deg);
  m.heave_up_m = a.heave_up_m + e.heave_m;
  return m;
}

// ---------------------------------------------------------------------------------------------
// Header, navigation and vessel state.

void fill_ping_header(const SonarPreset& p, const model::Installation& inst, model::UtcNs t_tx,
                      std::uint32_t ping_counter, int swath, double absorption_db_per_km,
                      std::size_t beams, std::span<const TxSectorPreset> sectors,
                      model::Ping& out) noexcept {
  out.clear();
  out.soundings.reserve(beams);
  out.si_samples_cdb.reserve(beams * static_cast<std::size_t>(p.max_si_samples_per_beam));
  out.ping_counter = ping_counter;
  out.t_utc_ns = t_tx;
  out.model_number = inst.model_number;
  out.system_id = inst.system_id;
  out.serial_number = inst.serial_number;
  out.swaths_per_ping = static_cast<std::uint8_t>(p.swaths_per_ping);
  out.swath_along_position = static_cast<std::uint8_t>(swath);
  // Each swath of a multi-swath ping is its own receive fan under the same ping counter, which is
  // how KMALL readers count the #MRZ datagrams that make up one ping.
  out.rx_fans_per_ping = static_cast<std::uint8_t>(p.swaths_per_ping);
  out.rx_fan_index = static_cast<std::uint8_t>(swath);
  out.sample_rate_hz = static_cast<float>(p.sample_rate_hz);
  out.si_sample_rate_hz = static_cast<float>(p.si_sample_rate_hz);
  out.rx_beamwidth_deg = static_cast<float>(p.beam_width_across_deg);
  out.tx_beamwidth_deg = static_cast<float>(p.beam_width_along_deg);
  out.max_coverage_port_deg = static_cast<float>(p.half_swath_deg());
  out.max_coverage_stbd_deg = static_cast<float>(p.half_swath_deg());
  out.min_depth_m = static_cast<float>(p.min_depth_m);
  out.max_depth_m = static_cast<float>(p.max_depth_m);
  out.absorption_db_per_km = static_cast<float>(absorption_db_per_km);
  out.bs_normal_db = static_cast<float>(p.bs_normal_db);
  out.bs_oblique_db = static_cast<float>(p.bs_oblique_db);
  out.z_water_level_re_ref_m = static_cast<float>(inst.waterline_z_m);
  for (std::size_t k = 0; k < sectors.size(); ++k) {
    const TxSectorPreset& t = sectors[k];
    model::TxSector sector;
    sector.sector_index = static_cast<std::uint8_t>(k);
    sector.tilt_deg = static_cast<float>(t.tilt_deg);
    sector.centre_frequency_hz = static_cast<float>(t.centre_frequency_hz);
    sector.bandwidth_hz = static_cast<float>(t.bandwidth_hz);
    sector.signal_length_s = static_cast<float>(t.signal_length_s);
    sector.effective_signal_length_s = static_cast<float>(t.signal_length_s);
    sector.transmit_delay_s = static_cast<float>(t.transmit_delay_s);
    sector.source_level_db = static_cast<float>(p.source_level_db);
    sector.absorption_db_per_km = static_cast<float>(absorption_db_per_km);
    out.tx_sectors.push_back(sector);
  }
}

NavAtTransmit read_nav(const NavBuffer& nav, model::UtcNs t_tx, double latency_s) noexcept {
  NavAtTransmit n;
  n.latency_ns = model::seconds_to_ns(latency_s);
  n.pos_true = nav.position_at(t_tx);
  n.att_true = nav.attitude_at(t_tx);
  n.pos_meas = nav.position_at(t_tx - n.latency_ns);
  n.att_meas = nav.attitude_at(t_tx - n.latency_ns);
  const NavLimits limits = nav.limits();
  n.usable = nav_usability(n.pos_true, n.att_true, limits).usability != NavUsability::none &&
             nav_usability(n.pos_meas, n.att_meas, limits).usability != NavUsability::none;
  return n;
}

PingState vessel_states(const NavAtTransmit& nav, const SensorErrors& e, const ErrorConfig& config,
                        const geo::Terrain& terrain, const model::Installation& inst,
                        bool positions_at_antenna) noexcept {
  PingState s;
  const Eigen::Vector3d lever_antenna_b = lever_arm_b(inst.position_antenna);
  // True state at transmit, in the grid frame.
  VesselState& truth = s.truth;
  const Eigen::Vector2d xy_true = terrain.to_grid(nav.pos_true.lat_deg, nav.pos_true.lon_deg);
  truth.convergence_deg = terrain.convergence_deg(xy_true.x(), xy_true.y());
  truth.heading_grid_rad = deg2rad(nav.att_true.heading_deg - truth.convergence_deg);
  truth.c_bn = body_to_ned(deg2rad(nav.att_true.roll_deg), deg2rad(nav.att_true.pitch_deg),
                           truth.heading_grid_rad);
  truth.p_ref_ned = {xy_true.x(), xy_true.y(), -inst.waterline_z_m - nav.att_true.heave_up_m};
  if (positions_at_antenna) truth.p_ref_ned.head<2>() -= (truth.c_bn * lever_antenna_b).head<2>();

  // The sonar's belief at transmit.
  s.measured = measure_attitude(nav.att_meas, config, e);
  VesselState& belief = s.belief;
  const Eigen::Vector2d xy_meas = terrain.to_grid(nav.pos_meas.lat_deg, nav.pos_meas.lon_deg) +
                                  Eigen::Vector2d(e.north_m, e.east_m);
  belief.convergence_deg = terrain.convergence_deg(xy_meas.x(), xy_meas.y());
  belief.heading_grid_rad = deg2rad(s.measured.heading_deg - belief.convergence_deg);
  belief.c_bn = body_to_ned(deg2rad(s.measured.roll_deg), deg2rad(s.measured.pitch_deg),
                            belief.heading_grid_rad);
  belief.p_ref_ned = {xy_meas.x(), xy_meas.y(), -inst.waterline_z_m - s.measured.heave_up_m};
  if (positions_at_antenna)
    belief.p_ref_ned.head<2>() -= (belief.c_bn * lever_antenna_b).head<2>();
  return s;
}

void report_vessel_state(const PingState& state, const NavAtTransmit& nav, const SensorErrors& e,
                         const geo::Terrain& terrain, model::Ping& out) noexcept {
  const Eigen::Vector2d ping_geo =
      terrain.to_geo(state.belief.p_ref_ned.x(), state.belief.p_ref_ned.y());
  out.lat_deg = ping_geo.x();
  out.lon_deg = ping_geo.y();
  out.ellipsoid_height_m = static_cast<float>(nav.pos_meas.ellipsoid_height_m + e.height_m);
  out.heading_deg = static_cast<float>(state.measured.heading_deg);
  out.roll_deg = static_cast<float>(state.measured.roll_deg);
  out.pitch_deg = static_cast<float>(state.measured.pitch_deg);
  out.heave_up_m = static_cast<float>(state.measured.heave_up_m);
  out.sog_m_s = static_cast<float>(nav.pos_meas.sog_m_s);
  out.cog_deg = static_cast<float>(nav.pos_meas.cog_deg);
  // Degraded only past the prediction horizon (NavLimits::predicts), not for a few ms of
  // prediction past the newest sample.
  out.position_status = nav.pos_meas.within_horizon() ? 0 : 1;
  out.attitude_status = nav.att_meas.within_horizon() ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------
// Arrays and beam launches.

ArrayGeometry array_geometry(const model::Installation& inst, const SensorErrors& e,
                             const PingState& state, const core::SvpLayers& true_svp) noexcept {
  ArrayGeometry g;
  // Assumed mounting (what the sonar is told) and true mounting (plus the errors).
  g.tx_assumed = array_to_body(inst.tx);
  g.rx_assumed = array_to_body(inst.rx);
  model::Offsets tx_true_mount = inst.tx, rx_true_mount = inst.rx;
  tx_true_mount.roll_deg += e.mount_roll_deg;
  tx_true_mount.pitch_deg += e.mount_pitch_deg;
  tx_true_mount.heading_deg += e.mount_heading_deg;
  rx_true_mount.roll_deg += e.mount_roll_deg;
  rx_true_mount.pitch_deg += e.mount_pitch_deg;
  rx_true_mount.heading_deg += e.mount_heading_deg;
  g.tx_true = array_to_body(tx_true_mount);
  g.rx_true = array_to_body(rx_true_mount);
  const Eigen::Vector3d lever_b = lever_arm_b(inst.rx);

  // Acoustic centre: true and believed.
  g.origin_true_ned = state.truth.p_ref_ned + state.truth.c_bn * lever_b;
  g.origin_meas_ned = state.belief.p_ref_ned + state.belief.c_bn * lever_b;
  g.c_surface_true_m_s = true_svp.speed_at(g.origin_true_ned.z());
  g.c_surface_probe_m_s = g.c_surface_true_m_s + e.surface_sound_speed_m_s;
  g.steer_scale = g.c_surface_true_m_s / g.c_surface_probe_m_s;

  // Transmit plane axes (along axis of the tx array) at transmit.
  g.along_axis_true_ned = state.truth.c_bn * g.tx_true * Eigen::Vector3d::UnitX();
  g.along_axis_meas_ned = state.belief.c_bn * g.tx_assumed * Eigen::Vector3d::UnitX();
  g.tilt_rad = 0.0;
  return g;
}

double depth_below_m(const core::HeightField& field, const Eigen::Vector3d& origin) noexcept {
  const double d = field.depth_at(origin.x(), origin.y()) - origin.z();
  return std::isfinite(d) && d > 0.0 ? d : 0.0;
}

void launch_beams(const LaunchInputs& in, std::span<const double> beam_angles,
                  std::span<const RayOffset> rays, std::span<const double> prev_twtt_s,
                  std::span<BeamSteering> steering, std::span<core::RayLaunch> launches) noexcept {
  const NavBuffer& nav = *in.nav;
  const NavAtTransmit& at_tx = *in.at_tx;
  const PingState& state = *in.state;
  const ArrayGeometry& g = *in.arrays;
  const std::size_t n_rays = rays.size();
  for (std::size_t b = 0; b < beam_angles.size(); ++b) {
    const double beta = beam_angles[b];
    BeamSteering& st = steering[b];
    // The direction the sonar wants (its belief), in the grid frame.
    const Eigen::Vector3d d_n =
        surface_to_ned(steered_direction(g.tilt_rad, beta), state.belief.heading_grid_rad);
    st.intended_ned = d_n;
    double twtt_pred = prev_twtt_s[b];
    if (!std::isfinite(twtt_pred))
      twtt_pred = 2.0 * in.depth_below_m / (g.c_surface_true_m_s * std::max(std::cos(beta), 0.05));
    const model::UtcNs t_rx = in.t_tx_utc_ns + model::seconds_to_ns(twtt_pred);
    // Receive cone axis (across axis of the rx array) at the receive time: true and believed.
    const NavAttitude att_rx_true = nav.attitude_at(t_rx);
    const NavAttitude att_rx_meas = nav.attitude_at(t_rx - at_tx.latency_ns);
    const NavAttitude& art = att_rx_true.usable() ? att_rx_true : at_tx.att_true;
    const NavAttitude& arm = att_rx_meas.usable() ? att_rx_meas : at_tx.att_meas;
    const Eigen::Matrix3d c_true_rx =
        body_to_ned(deg2rad(art.roll_deg), deg2rad(art.pitch_deg),
                    deg2rad(art.heading_deg - state.truth.convergence_deg));
    const MeasuredAttitude mrx = measure_attitude(arm, *in.config, *in.errors);
    const Eigen::Matrix3d c_meas_rx =
        body_to_ned(deg2rad(mrx.roll_deg), deg2rad(mrx.pitch_deg),
                    deg2rad(mrx.heading_deg - state.belief.convergence_deg));
    const Eigen::Vector3d b_true = c_true_rx * g.rx_true * Eigen::Vector3d::UnitY();
    const Eigen::Vector3d b_meas = c_meas_rx * g.rx_assumed * Eigen::Vector3d::UnitY();
    // Commanded steering (array angles), then what the water and the true attitude make of it.
    const double sin_along_cmd = d_n.dot(g.along_axis_meas_ned);
    const double sin_across_cmd = d_n.dot(b_meas);
    st.steer_across_sin = sin_across_cmd;
    const double along_arr = std::asin(std::clamp(sin_along_cmd * g.steer_scale, -1.0, 1.0));
    const double across_arr = std::asin(std::clamp(sin_across_cmd * g.steer_scale, -1.0, 1.0));
    const double widen = 1.0 / std::max(std::cos(across_arr), 0.1);
    bool ok = true;
    // sin(angle + offset) by the addition formula.
    const double s_al = std::sin(along_arr), c_al = std::cos(along_arr);
    const double s_ac = std::sin(across_arr), c_ac = std::cos(across_arr);
    const PlaneCone cone(g.along_axis_true_ned, b_true);
    for (std::size_t k = 0; k < n_rays; ++k) {
      const RayOffset& o = rays[k];
      const double da = o.along_rad, dc = o.across_rad * widen;
      Eigen::Vector3d u;
      const bool dir_ok = cone.direction(s_al * small_cos(da) + c_al * small_sin(da),
                                         s_ac * small_cos(dc) + c_ac * small_sin(dc), u);
      core::RayLaunch& l = launches[b * n_rays + k];
      l.p0_ned = g.origin_true_ned;
      l.dir_ned = dir_ok ? u : Eigen::Vector3d::UnitZ();
      if (!dir_ok && k == 0) ok = false;
    }
    st.launched = ok;
  }
}

// ---------------------------------------------------------------------------------------------
// Trace and echoes.

void trace_rays(const core::Tracer& tracer, const core::SvpLayers& svp,
                std::span<const core::RayLaunch> launches, std::span<core::Hit> hits,
                unsigned threads, core::TraceScratch& scratch) {
  if (threads > 1) {
    core::trace_batch(tracer, svp, launches, hits, threads);
  } else {
    tracer.trace_many(launches, svp, hits, scratch);
  }
}

EchoModel echo_model(const SonarPreset& p, double absorption_db_per_km) noexcept {
  EchoModel m;
  m.bs_normal_lin = std::pow(10.0, 0.1 * p.bs_normal_db);
  m.bs_oblique_lin = std::pow(10.0, 0.1 * p.bs_oblique_db);
  const double spec_w = deg2rad(p.specular_width_deg);
  m.inv_two_w2_per_rad2 = 1.0 / (2.0 * spec_w * spec_w);
  m.beam_solid_angle_sr = deg2rad(p.beam_width_along_deg) * deg2rad(p.beam_width_across_deg);
  m.absorption_db_per_km = absorption_db_per_km;
  for (std::size_t k = 0; k < m.surfaces.size(); ++k) {
    const BackscatterClass c = surface_backscatter(static_cast<std::uint16_t>(k), p);
    const double w = deg2rad(c.specular_width_deg);
    m.surfaces[k] = {std::pow(10.0, 0.1 * c.bs_normal_db), std::pow(10.0, 0.1 * c.bs_oblique_db),
                     1.0 / (2.0 * w * w)};
  }
  m.surfaces[0] = {m.bs_normal_lin, m.bs_oblique_lin, m.inv_two_w2_per_rad2};
  return m;
}

double cos_incidence(const core::HeightField& field, const core::Hit& h,
                     const Eigen::Vector3d& launch_dir) noexcept {
  const double horiz = std::sqrt(launch_dir.x() * launch_dir.x() + launch_dir.y() * launch_dir.y());
  const double ca = horiz > 1e-12 ? launch_dir.x() / horiz : 1.0;
  const double sa = horiz > 1e-12 ? launch_dir.y() / horiz : 0.0;
  const double st = h.theta.sin, ct = h.theta.cos;
  if (h.object != core::Hit::kTerrain && h.normal_ned.allFinite()) {
    // An object: the struck triangle's normal, whichever side the ray met.
    const Eigen::Vector3d arrival(st * ca, st * sa, ct);
    return std::min(1.0, std::abs(arrival.dot(h.normal_ned)));
  }
  // Seabed normal (up) from the slope of the bilinear surface in the hit's cell (exact for the
  // surface the tracers intersect; a cell touching no-data counts as flat).
  double dx = 0.0, dy = 0.0;
  if (field.rows() >= 2 && field.cols() >= 2) {
    const double cell = field.cell_m();
    const double u = (h.p_ned.x() - field.x0_m()) / cell;
    const double v = (h.p_ned.y() - field.y0_m()) / cell;
    const double ui = std::clamp(std::floor(u), 0.0, static_cast<double>(field.rows() - 2));
    const double vj = std::clamp(std::floor(v), 0.0, static_cast<double>(field.cols() - 2));
    const auto i = static_cast<std::size_t>(ui);
    const auto j = static_cast<std::size_t>(vj);
    const double fx = std::clamp(u - ui, 0.0, 1.0), fy = std::clamp(v - vj, 0.0, 1.0);
    const double d00 = field.node(i, j), d10 = field.node(i + 1, j);
    const double d01 = field.node(i, j + 1), d11 = field.node(i + 1, j + 1);
    dx = ((1.0 - fy) * (d10 - d00) + fy * (d11 - d01)) / cell;
    dy = ((1.0 - fx) * (d01 - d00) + fx * (d11 - d10)) / cell;
    if (!std::isfinite(dx) || !std::isfinite(dy)) dx = dy = 0.0;
  }
  // cos(incidence) = -arrival . n_up with n_up = (dx, dy, -1) / |.|.
  return std::clamp((ct - st * (ca * dx + sa * dy)) / std::sqrt(1.0 + dx * dx + dy * dy), -1.0, 1.0);
}

void seabed_echoes(const core::HeightField& field, const EchoModel& model,
                   std::span<const RayOffset> pattern, std::span<const core::RayLaunch> launches,
                   std::span<const core::Hit> hits, std::span<RayEcho> echoes) noexcept {
  const std::size_t n_rays = pattern.size();
  for (std::size_t i = 0; i < hits.size(); ++i) {
    RayEcho& echo = echoes[i];
    const core::Hit& h = hits[i];
    if (!h.ok()) {
      echo = RayEcho{};
      continue;
    }
    const double ci = cos_incidence(field, h, launches[i].dir_ned);
    const double inc = std::acos(ci);
    echo.cos_incidence = ci;
    echo.incidence_rad = inc;
    // The backscatter law of backscatter_db for the surface struck, linear.
    const SurfaceLaw& law = model.surfaces[h.surface_class < kSurfaceLaws ? h.surface_class : 0];
    echo.bs_lin = law.bs_normal_lin * std::exp(-inc * inc * law.inv_two_w2_per_rad2) +
                  law.bs_oblique_lin * ci * ci;
    const RayOffset& ray = pattern[i % n_rays];
    const double area_m2 = seabed_patch_area_m2(h.path_m, ci, ray.share * model.beam_solid_angle_sr);
    echo.energy = ray.weight * echo_re_source(echo.bs_lin, area_m2, h.path_m, model.absorption_db_per_km);
  }
}

// ---------------------------------------------------------------------------------------------
// Detection and the sounding.

DetectionMode detection_mode(const SonarPreset& p, double beam_angle_rad) noexcept {
  if (p.detection != DetectionMode::automatic) return p.detection;
  return std::fabs(rad2deg(beam_angle_rad)) > p.phase_detection_from_deg
             ? DetectionMode::centre_ray
             : DetectionMode::energy_weighted;
}

BeamDetection detect_beam(DetectionMode mode, bool launched, std::span<const core::Hit> hits,
                          std::span<const RayEcho> echoes) noexcept {
  BeamDetection d;
  if (!launched) {
    d.status = DetectionStatus::no_launch;
    return d;
  }
  const std::size_t rays = hits.size();
  std::size_t first = rays;  // the first arrival among the rays that hit
  for (std::size_t k = 0; k < rays; ++k)
    if (hits[k].ok() && (first == rays || hits[k].t_oneway_s < hits[first].t_oneway_s)) first = k;
  if (first == rays) {
    d.status = DetectionStatus::no_hit;
    d.miss_reason = reason_of(hits[0].status);
    return d;
  }
  d.status = DetectionStatus::detected;
  if (mode == DetectionMode::centre_ray && !hits[0].ok()) mode = DetectionMode::energy_weighted;
  const auto take_ray = [&](std::size_t k) {
    d.t_oneway_s = hits[k].t_oneway_s;
    d.path_m = hits[k].path_m;
    d.p_hit_ned = hits[k].p_ned;
    d.incidence_rad = echoes[k].incidence_rad;
    d.surface_class = hits[k].surface_class;
  };
  if (mode == DetectionMode::centre_ray || mode == DetectionMode::first_arrival) {
    take_ray(mode == DetectionMode::centre_ray ? 0 : first);
    d.method = mode == DetectionMode::centre_ray ? model::DetectionMethod::phase
                                                 : model::DetectionMethod::amplitude;
    return d;
  }
  // Energy-weighted mean over the rays.
  double sum_e = 0.0, t_oneway = 0.0, path_m = 0.0, inc_rad = 0.0, strongest = 0.0;
  Eigen::Vector3d p_hit = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < rays; ++k) {
    if (!hits[k].ok()) continue;
    const double e = echoes[k].energy;
    if (e == 0.0) continue;
    if (e > strongest) {
      strongest = e;
      d.surface_class = hits[k].surface_class;
    }
    sum_e += e;
    t_oneway += e * hits[k].t_oneway_s;
    path_m += e * hits[k].path_m;
    p_hit += e * hits[k].p_ned;
    inc_rad += e * echoes[k].incidence_rad;
  }
  if (!(sum_e > 0.0)) {  // every echo below double precision: the first arrival's
    take_ray(first);
  } else {
    const double inv_sum = 1.0 / sum_e;
    d.t_oneway_s = t_oneway * inv_sum;
    d.path_m = path_m * inv_sum;
    d.p_hit_ned = p_hit * inv_sum;
    d.incidence_rad = inc_rad * inv_sum;
  }
  d.method = model::DetectionMethod::amplitude;
  return d;
}

EchoLevel echo_level(const SonarPreset& p, double absorption_db_per_km,
                     const BeamDetection& d) noexcept {
  EchoLevel l;
  const double w_along = deg2rad(p.beam_width_along_deg);
  const double w_across = deg2rad(p.beam_width_across_deg);
  l.c_mean_m_s = d.path_m / std::max(d.t_oneway_s, 1e-9);
  const double area = ensonified_area_m2(d.path_m, d.incidence_rad, w_along, w_across,
                                         p.pulse_length_s, l.c_mean_m_s);
  const BackscatterClass surface = surface_backscatter(d.surface_class, p);
  l.bs_db = backscatter_db(d.incidence_rad, surface.bs_normal_db, surface.bs_oblique_db,
                           deg2rad(surface.specular_width_deg));
  const double echo_lin =
      echo_re_source(std::pow(10.0, 0.1 * l.bs_db), area, d.path_m, absorption_db_per_km);
  const double el_db = p.source_level_db + 10.0 * std::log10(echo_lin);
  l.snr_db = el_db - p.noise_level_db;
  // Echo spread: the across-track footprint seen in range, plus the pulse.
  l.spread_s = 2.0 * d.path_m * w_across * std::tan(std::min(d.incidence_rad, 1.4)) / l.c_mean_m_s;
  l.echo_s = p.pulse_length_s + l.spread_s;
  // Travel-time noise: amplitude detection suffers the whole echo spread, phase a tenth.
  const double snr_lin = std::pow(10.0, 0.1 * l.snr_db);
  const double k_det = d.method == model::DetectionMethod::phase ? 0.1 : 1.0;
  l.sigma_twtt_s =
      std::sqrt(p.pulse_length_s * p.pulse_length_s + k_det * k_det * l.spread_s * l.spread_s) /
      std::sqrt(2.0 * snr_lin);
  return l;
}

bool within_gates(const SonarPreset& p, const BeamDetection& d,
                  const Eigen::Vector3d& origin_true) noexcept {
  const double depth_re_tx = d.p_hit_ned.z() - origin_true.z();
  return !(d.path_m > p.max_range_m || depth_re_tx > p.max_depth_m || depth_re_tx < p.min_depth_m);
}

bool measure_sounding(core::Ray& sonar_ray, const core::SvpLayers& sonar_svp,
                      const ArrayGeometry& arrays, const VesselState& belief,
                      const Eigen::Vector3d& d_n, double twtt_meas_s, const geo::Terrain& terrain,
                      const model::Ping& out, model::Sounding& s, double& z_surface_m) noexcept {
  core::RayPoint pt;
  if (!sonar_ray.init(sonar_svp, arrays.origin_meas_ned, d_n) ||
      !sonar_ray.at_time(0.5 * twtt_meas_s, pt))
    return false;
  const Eigen::Vector3d p_meas = sonar_ray.position(pt);
  const Eigen::Vector3d rel_s = ned_to_surface(p_meas - belief.p_ref_ned, belief.heading_grid_rad);
  s.twtt_s = static_cast<float>(twtt_meas_s);
  s.x_m = static_cast<float>(rel_s.x());
  s.y_m = static_cast<float>(rel_s.y());
  s.z_m = static_cast<float>(rel_s.z());
  const Eigen::Vector2d geo = terrain.to_geo(p_meas.x(), p_meas.y());
  s.delta_lat_deg = static_cast<float>(geo.x() - out.lat_deg);
  s.delta_lon_deg = static_cast<float>(wrap_180_deg(geo.y() - out.lon_deg));
  z_surface_m = rel_s.z();
  return true;
}

void sounding_quality(const BeamDetection& d, const EchoLevel& level, double twtt_noise_scale,
                      const Eigen::Vector3d& d_n, double z_surface_m, model::Sounding& s) noexcept {
  const double cos_theta0 = std::clamp(d_n.z(), 0.0, 1.0);
  const double sin_theta0 = std::sqrt(1.0 - cos_theta0 * cos_theta0);
  s.incidence_angle_deg = static_cast<float>(rad2deg(d.incidence_rad));
  s.echo_length_s = static_cast<float>(level.echo_s);
  s.detection_window_s = static_cast<float>(2.0 * level.echo_s);
  const double sigma_r_m = 0.5 * level.c_mean_m_s * level.sigma_twtt_s * std::max(twtt_noise_scale, 1.0);
  s.uncertainty_vertical_m = static_cast<float>(sigma_r_m * cos_theta0);
  s.uncertainty_horizontal_m = static_cast<float>(sigma_r_m * sin_theta0);
  s.quality_factor = static_cast<float>(100.0 * sigma_r_m * cos_theta0 / std::max(1.0, z_surface_m));
}

void seabed_image(const SonarPreset& p, double twtt_meas_s, double incidence_rad, double bs_db,
                  double si_beam_spacing_rad, bool speckle, std::mt19937_64& speckle_engine,
                  std::vector<float>& speckle_scratch, model::Sounding& s,
                  model::Ping& out) noexcept {
  if (p.max_si_samples_per_beam <= 0) return;
  const int n_si = si_samples_per_beam(twtt_meas_s, incidence_rad, si_beam_spacing_rad,
                                       p.si_sample_rate_hz, p.max_si_samples_per_beam);
  s.si_first_sample = static_cast<std::uint32_t>(out.si_samples_cdb.size());
  s.si_num_samples = static_cast<std::uint16_t>(n_si);
  s.si_centre_sample = static_cast<std::uint16_t>(n_si / 2);
  speckle_scratch.assign(static_cast<std::size_t>(n_si), 0.0f);
  if (speckle) speckle_db(speckle_engine, speckle_scratch);
  for (const float v : speckle_scratch) {
    const double v_db = bs_db + static_cast<double>(v);
    out.si_samples_cdb.push_back(
        static_cast<std::int16_t>(std::clamp(std::lround(v_db * 10.0), -32768L, 32767L)));
  }
}

double ping_cycle_s(const SonarPreset& p, double longest_twtt_s, double c_surface_m_s) noexcept {
  const double cycle_s = longest_twtt_s > 0.0 ? longest_twtt_s + p.ping_overhead_s
                                              : 2.0 * p.max_range_m / c_surface_m_s + p.ping_overhead_s;
  return std::max(cycle_s, 1.0 / p.max_ping_rate_hz);
}

// ---------------------------------------------------------------------------------------------

void PingWork::resize(std::size_t n_beams, std::size_t n_rays) {
  beams = n_beams;
  rays_per_beam = n_rays;
  launches.resize(n_beams * n_rays);
  hits.resize(n_beams * n_rays);
  echoes.resize(n_beams * n_rays);
  steering.resize(n_beams);
  detections.resize(n_beams);
  prev_twtt_s.assign(n_beams, std::numeric_limits<double>::quiet_NaN());
}

}  // namespace mbemu::sim
