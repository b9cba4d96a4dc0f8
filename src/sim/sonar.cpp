#include "src/sim/sonar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "src/core/ray.hpp"
#include "src/model/config_error.hpp"
#include "src/sim/acoustics.hpp"
#include "src/sim/frames.hpp"

namespace mbemu::sim {

namespace {

// Stream ids of the random generators: fixed, so that a channel's noise does not depend on
// which other channels are active.
enum Stream : std::uint64_t {
  kRoll = 1, kPitch, kHeading, kMountRoll, kMountPitch, kMountHeading, kNorth, kEast, kHeight,
  kHeave, kSurfaceSpeed, kTwttNoise, kSpeckle,
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

model::InvalidReason reason_of(core::HitStatus s) noexcept {
  switch (s) {
    case core::HitStatus::hit: return model::InvalidReason::none;
    case core::HitStatus::turned: return model::InvalidReason::refracted;
    case core::HitStatus::out_of_grid: return model::InvalidReason::out_of_grid;
    case core::HitStatus::hole: return model::InvalidReason::hole;
  }
  return model::InvalidReason::no_bottom;
}

/// The sonar's view of (or the truth of) the vessel at one instant, in the grid frame.
struct VesselState {
  Eigen::Vector3d p_ref_ned = Eigen::Vector3d::Zero();  ///< reference point (z = its depth)
  Eigen::Matrix3d c_bn = Eigen::Matrix3d::Identity();   ///< body to grid-NED
  double heading_grid_rad = 0.0;
};

}  // namespace

struct Sonar::Impl {
  ErrorProcess roll, pitch, heading, mount_roll, mount_pitch, mount_heading, north, east, height,
      heave, surface_speed;
  std::mt19937_64 twtt_engine, speckle_engine;
  Normal twtt_normal;
  std::unique_ptr<core::TraceScratch> scratch;
  core::Ray sonar_ray;  // the sonar's own ray tracing (reused: no allocation)
  std::vector<core::RayLaunch> launches;  // beams * rays
  std::vector<core::Hit> hits;
  std::vector<double> prev_twtt_s;        // per beam, NaN = unknown
  std::vector<Eigen::Vector3d> intended_ned;  // per beam: the direction the sonar believes
  std::vector<double> steer_across_sin;   // per beam: commanded sin of the rx steering angle
  std::vector<std::uint8_t> beam_ok;      // per beam: its launch was possible
  std::vector<float> speckle_db;          // one beam's seabed-image samples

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
  Impl& m = *impl_;
  const ErrorConfig& e = config_.errors;
  const std::uint64_t seed = config_.seed;
  m.roll = ErrorProcess(e.roll_deg, seed, kRoll);
  m.pitch = ErrorProcess(e.pitch_deg, seed, kPitch);
  m.heading = ErrorProcess(e.heading_deg, seed, kHeading);
  m.mount_roll = ErrorProcess(e.mount_roll_deg, seed, kMountRoll);
  m.mount_pitch = ErrorProcess(e.mount_pitch_deg, seed, kMountPitch);
  m.mount_heading = ErrorProcess(e.mount_heading_deg, seed, kMountHeading);
  m.north = ErrorProcess(e.north_m, seed, kNorth);
  m.east = ErrorProcess(e.east_m, seed, kEast);
  m.height = ErrorProcess(e.height_m, seed, kHeight);
  m.heave = ErrorProcess(e.heave_m, seed, kHeave);
  m.surface_speed = ErrorProcess(e.surface_sound_speed_m_s, seed, kSurfaceSpeed);
  m.twtt_engine.seed(derive_seed(seed, kTwttNoise));
  m.speckle_engine.seed(derive_seed(seed, kSpeckle));
  m.scratch = tracer_->make_scratch();
  m.launches.resize(beams * rays);
  m.hits.resize(beams * rays);
  m.prev_twtt_s.assign(beams, kNaN);
  m.intended_ned.resize(beams);
  m.steer_across_sin.resize(beams);
  m.beam_ok.resize(beams);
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
  const SonarPreset& p = config_.preset;
  const model::Installation& inst = config_.installation;
  const ErrorConfig& err = config_.errors;
  const geo::Terrain& terrain = *terrain_;
  const core::HeightField& field = terrain.height_field();
  const std::size_t beams = beam_angles_.size();
  const std::size_t rays = rays_.size();

  // Header.
  out.clear();
  out.soundings.reserve(beams);
  out.si_samples_cdb.reserve(beams * static_cast<std::size_t>(p.max_si_samples_per_beam));
  const int swath = static_cast<int>(swath_counter_ % static_cast<std::uint64_t>(p.swaths_per_ping));
  if (swath == 0 && swath_counter_ > 0) ++ping_counter_;
  ++swath_counter_;
  out.ping_counter = ping_counter_;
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
  out.absorption_db_per_km = static_cast<float>(absorption_db_per_km_);
  out.bs_normal_db = static_cast<float>(p.bs_normal_db);
  out.bs_oblique_db = static_cast<float>(p.bs_oblique_db);
  out.z_water_level_re_ref_m = static_cast<float>(inst.waterline_z_m);
  model::TxSector sector;
  sector.centre_frequency_hz = static_cast<float>(p.frequency_hz);
  sector.bandwidth_hz = static_cast<float>(p.bandwidth_hz);
  sector.signal_length_s = static_cast<float>(p.pulse_length_s);
  sector.effective_signal_length_s = static_cast<float>(p.pulse_length_s);
  sector.source_level_db = static_cast<float>(p.source_level_db);
  sector.absorption_db_per_km = static_cast<float>(absorption_db_per_km_);
  out.tx_sectors.push_back(sector);

  // Sensor errors, once per ping (see sonar.hpp).
  const double e_roll_deg = m.roll.sample(t_tx);
  const double e_pitch_deg = m.pitch.sample(t_tx);
  const double e_heading_deg = m.heading.sample(t_tx);
  const double e_mroll_deg = m.mount_roll.sample(t_tx);
  const double e_mpitch_deg = m.mount_pitch.sample(t_tx);
  const double e_mheading_deg = m.mount_heading.sample(t_tx);
  const double e_north_m = m.north.sample(t_tx);
  const double e_east_m = m.east.sample(t_tx);
  const double e_height_m = m.height.sample(t_tx);
  const double e_heave_m = m.heave.sample(t_tx);
  const double e_ssv_m_s = m.surface_speed.sample(t_tx);
  const model::UtcNs latency_ns = model::seconds_to_ns(err.latency_s);

  const NavPosition pos_true = nav.position_at(t_tx);
  const NavAttitude att_true = nav.attitude_at(t_tx);
  const NavPosition pos_meas = nav.position_at(t_tx - latency_ns);
  const NavAttitude att_meas = nav.attitude_at(t_tx - latency_ns);

  const auto invalidate_all = [&](model::InvalidReason reason) {
    for (std::size_t b = 0; b < beams; ++b) {
      model::Sounding s;
      s.beam_index = static_cast<std::uint16_t>(b);
      s.detection_type = model::DetectionType::rejected;
      s.detection_method = model::DetectionMethod::none;
      s.invalid_reason = reason;
      s.beam_angle_re_vertical_deg = static_cast<float>(rad2deg(beam_angles_[b]));
      out.soundings.push_back(s);
      truth_[b] = BeamTruth{};
    }
  };
  const NavLimits nav_limits = nav.limits();
  if (nav_usability(pos_true, att_true, nav_limits).usability == NavUsability::none ||
      nav_usability(pos_meas, att_meas, nav_limits).usability == NavUsability::none) {
    out.position_status = 1;
    out.attitude_status = 1;
    invalidate_all(model::InvalidReason::nav_invalid);
    // Nothing was learnt about the depth: the interval stays the previous ping's (the first
    // ping's is the one of the maximum range).
    out.ping_rate_hz = static_cast<float>(1.0 / next_interval_s_);
    return PingStatus::nav_invalid;
  }

  // The measured attitude of any time: nav at t - latency, calibration scale, errors.
  const auto measured_attitude = [&](const NavAttitude& a, double& roll_deg, double& pitch_deg,
                                     double& heading_deg, double& heave_m) {
    roll_deg = a.roll_deg * (1.0 + err.roll_scale_factor) + e_roll_deg;
    pitch_deg = a.pitch_deg * (1.0 + err.pitch_scale_factor) + e_pitch_deg;
    heading_deg = wrap_360_deg(a.heading_deg + e_heading_deg);
    heave_m = a.heave_up_m + e_heave_m;
  };

  // True state at transmit, in the grid frame.
  VesselState truth;
  const Eigen::Vector2d xy_true = terrain.to_grid(pos_true.lat_deg, pos_true.lon_deg);
  const double conv_true_deg = terrain.convergence_deg(xy_true.x(), xy_true.y());
  truth.heading_grid_rad = deg2rad(att_true.heading_deg - conv_true_deg);
  truth.c_bn = body_to_ned(deg2rad(att_true.roll_deg), deg2rad(att_true.pitch_deg),
                           truth.heading_grid_rad);
  truth.p_ref_ned = {xy_true.x(), xy_true.y(), -inst.waterline_z_m - att_true.heave_up_m};
  const Eigen::Vector3d lever_antenna_b = lever_arm_b(inst.position_antenna);
  if (config_.positions_at_antenna)
    truth.p_ref_ned.head<2>() -= (truth.c_bn * lever_antenna_b).head<2>();

  // The sonar's belief at transmit.
  double m_roll_deg = 0, m_pitch_deg = 0, m_heading_deg = 0, m_heave_m = 0;
  measured_attitude(att_meas, m_roll_deg, m_pitch_deg, m_heading_deg, m_heave_m);
  VesselState belief;
  const Eigen::Vector2d xy_meas =
      terrain.to_grid(pos_meas.lat_deg, pos_meas.lon_deg) + Eigen::Vector2d(e_north_m, e_east_m);
  const double conv_meas_deg = terrain.convergence_deg(xy_meas.x(), xy_meas.y());
  belief.heading_grid_rad = deg2rad(m_heading_deg - conv_meas_deg);
  belief.c_bn = body_to_ned(deg2rad(m_roll_deg), deg2rad(m_pitch_deg), belief.heading_grid_rad);
  belief.p_ref_ned = {xy_meas.x(), xy_meas.y(), -inst.waterline_z_m - m_heave_m};
  if (config_.positions_at_antenna)
    belief.p_ref_ned.head<2>() -= (belief.c_bn * lever_antenna_b).head<2>();
  const Eigen::Vector2d ping_geo = terrain.to_geo(belief.p_ref_ned.x(), belief.p_ref_ned.y());
  out.lat_deg = ping_geo.x();
  out.lon_deg = ping_geo.y();
  out.ellipsoid_height_m = static_cast<float>(pos_meas.ellipsoid_height_m + e_height_m);
  out.heading_deg = static_cast<float>(m_heading_deg);
  out.roll_deg = static_cast<float>(m_roll_deg);
  out.pitch_deg = static_cast<float>(m_pitch_deg);
  out.heave_up_m = static_cast<float>(m_heave_m);
  out.sog_m_s = static_cast<float>(pos_meas.sog_m_s);
  out.cog_deg = static_cast<float>(pos_meas.cog_deg);
  // Degraded only past the prediction horizon (NavLimits::predicts), not for a few ms of
  // prediction past the newest sample.
  out.position_status = pos_meas.within_horizon() ? 0 : 1;
  out.attitude_status = att_meas.within_horizon() ? 0 : 1;

  // Arrays: assumed mounting (what the sonar is told) and true mounting (plus the errors).
  const Eigen::Matrix3d tx_assumed = array_to_body(inst.tx);
  const Eigen::Matrix3d rx_assumed = array_to_body(inst.rx);
  model::Offsets tx_true_mount = inst.tx, rx_true_mount = inst.rx;
  tx_true_mount.roll_deg += e_mroll_deg;
  tx_true_mount.pitch_deg += e_mpitch_deg;
  tx_true_mount.heading_deg += e_mheading_deg;
  rx_true_mount.roll_deg += e_mroll_deg;
  rx_true_mount.pitch_deg += e_mpitch_deg;
  rx_true_mount.heading_deg += e_mheading_deg;
  const Eigen::Matrix3d tx_true = array_to_body(tx_true_mount);
  const Eigen::Matrix3d rx_true = array_to_body(rx_true_mount);
  const Eigen::Vector3d lever_b = lever_arm_b(inst.rx);

  // Acoustic centre: true and believed.
  const Eigen::Vector3d origin_true = truth.p_ref_ned + truth.c_bn * lever_b;
  const Eigen::Vector3d origin_meas = belief.p_ref_ned + belief.c_bn * lever_b;
  const double c_surface_true = true_svp_.speed_at(origin_true.z());
  const double c_surface_probe = c_surface_true + e_ssv_m_s;
  const double steer_scale = c_surface_true / c_surface_probe;
  out.sound_speed_at_tx_m_s = static_cast<float>(c_surface_probe);
  out.tx_transducer_depth_m = static_cast<float>(origin_meas.z());

  // Transmit plane axes (along axis of the tx array) at transmit.
  const Eigen::Vector3d a_true = truth.c_bn * tx_true * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d a_meas = belief.c_bn * tx_assumed * Eigen::Vector3d::UnitX();
  const double tilt_rad = 0.0;  // along-track steering re vertical (pitch stabilised)

  // First ping: predict receive times from the depth under the vessel.
  double depth_below_m = field.depth_at(origin_true.x(), origin_true.y()) - origin_true.z();
  if (!std::isfinite(depth_below_m) || depth_below_m <= 0.0) depth_below_m = 0.0;
  // Absorption of this ping's water column: Francois-Garrison at half the depth under the vessel.
  if (depth_below_m > 0.0) {
    absorption_db_per_km_ = francois_garrison_db_per_km(
        p.frequency_hz, config_.water.temperature_c, config_.water.salinity_psu,
        origin_true.z() + 0.5 * depth_below_m, config_.water.ph);
    out.absorption_db_per_km = static_cast<float>(absorption_db_per_km_);
    out.tx_sectors.front().absorption_db_per_km = static_cast<float>(absorption_db_per_km_);
  }

  // Beam launches.
  for (std::size_t b = 0; b < beams; ++b) {
    const double beta = beam_angles_[b];
    // The direction the sonar wants (its belief), in the grid frame.
    const Eigen::Vector3d d_n =
        surface_to_ned(steered_direction(tilt_rad, beta), belief.heading_grid_rad);
    m.intended_ned[b] = d_n;
    double twtt_pred = m.prev_twtt_s[b];
    if (!std::isfinite(twtt_pred))
      twtt_pred = 2.0 * depth_below_m / (c_surface_true * std::max(std::cos(beta), 0.05));
    const model::UtcNs t_rx = t_tx + model::seconds_to_ns(twtt_pred);
    // Receive cone axis (across axis of the rx array) at the receive time: true and believed.
    const NavAttitude att_rx_true = nav.attitude_at(t_rx);
    const NavAttitude att_rx_meas = nav.attitude_at(t_rx - latency_ns);
    const NavAttitude& art = att_rx_true.usable() ? att_rx_true : att_true;
    const NavAttitude& arm = att_rx_meas.usable() ? att_rx_meas : att_meas;
    const Eigen::Matrix3d c_true_rx =
        body_to_ned(deg2rad(art.roll_deg), deg2rad(art.pitch_deg),
                    deg2rad(art.heading_deg - conv_true_deg));
    double r_deg = 0, pt_deg = 0, h_deg = 0, hv = 0;
    measured_attitude(arm, r_deg, pt_deg, h_deg, hv);
    const Eigen::Matrix3d c_meas_rx =
        body_to_ned(deg2rad(r_deg), deg2rad(pt_deg), deg2rad(h_deg - conv_meas_deg));
    const Eigen::Vector3d b_true = c_true_rx * rx_true * Eigen::Vector3d::UnitY();
    const Eigen::Vector3d b_meas = c_meas_rx * rx_assumed * Eigen::Vector3d::UnitY();
    // Commanded steering (array angles), then what the water and the true attitude make of it.
    const double sin_along_cmd = d_n.dot(a_meas);
    const double sin_across_cmd = d_n.dot(b_meas);
    m.steer_across_sin[b] = sin_across_cmd;
    const double along_arr = std::asin(std::clamp(sin_along_cmd * steer_scale, -1.0, 1.0));
    const double across_arr = std::asin(std::clamp(sin_across_cmd * steer_scale, -1.0, 1.0));
    const double widen = 1.0 / std::max(std::cos(across_arr), 0.1);
    bool ok = true;
    // sin(angle + offset) by the addition formula; offsets within 0.1 rad (beams of a few
    // degrees) take their sine and cosine from short series (error < 1e-15), wider ones libm.
    const double s_al = std::sin(along_arr), c_al = std::cos(along_arr);
    const double s_ac = std::sin(across_arr), c_ac = std::cos(across_arr);
    const auto small_sin = [](double x) {
      if (std::fabs(x) > 0.1) return std::sin(x);
      const double x2 = x * x;
      return x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0)));
    };
    const auto small_cos = [](double x) {
      if (std::fabs(x) > 0.1) return std::cos(x);
      const double x2 = x * x;
      return 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0)));
    };
    const PlaneCone cone(a_true, b_true);
    for (std::size_t k = 0; k < rays; ++k) {
      const RayOffset& o = rays_[k];
      const double da = o.along_rad, dc = o.across_rad * widen;
      Eigen::Vector3d u;
      const bool dir_ok = cone.direction(s_al * small_cos(da) + c_al * small_sin(da),
                                         s_ac * small_cos(dc) + c_ac * small_sin(dc), u);
      core::RayLaunch& l = m.launches[b * rays + k];
      l.p0_ned = origin_true;
      l.dir_ned = dir_ok ? u : Eigen::Vector3d::UnitZ();
      if (!dir_ok && k == 0) ok = false;
    }
    m.beam_ok[b] = ok ? 1 : 0;
  }

  // Trace every ray through the true SVP.
  if (config_.trace_threads > 1) {
    core::trace_batch(*tracer_, true_svp_, m.launches, m.hits, config_.trace_threads);
  } else {
    tracer_->trace_many(m.launches, true_svp_, m.hits, *m.scratch);
  }

  // Seabed normal (up) from the slope of the bilinear surface in the hit's cell (exact for the
  // surface the tracers intersect; a cell touching no-data counts as flat).
  const double cell = field.cell_m();
  const auto cos_incidence_of = [&](const core::Hit& h, const Eigen::Vector3d& launch_dir) {
    double dx = 0.0, dy = 0.0;
    if (field.rows() >= 2 && field.cols() >= 2) {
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
    const double horiz = std::sqrt(launch_dir.x() * launch_dir.x() + launch_dir.y() * launch_dir.y());
    const double ca = horiz > 1e-12 ? launch_dir.x() / horiz : 1.0;
    const double sa = horiz > 1e-12 ? launch_dir.y() / horiz : 0.0;
    const double st = h.theta.sin, ct = h.theta.cos;
    // cos(incidence) = -arrival . n_up with n_up = (dx, dy, -1) / |.|.
    return std::clamp((ct - st * (ca * dx + sa * dy)) / std::sqrt(1.0 + dx * dx + dy * dy), -1.0, 1.0);
  };

  const double bs_normal_lin = std::pow(10.0, 0.1 * p.bs_normal_db);
  const double bs_oblique_lin = std::pow(10.0, 0.1 * p.bs_oblique_db);
  const double spec_w = deg2rad(p.specular_width_deg);
  const double inv_two_w2 = 1.0 / (2.0 * spec_w * spec_w);
  // Two-way absorption as an exponent: 10^(-2 a r / 10^4) = exp(-(2 a ln 10 / 10^4) r).
  const double absorption_np_per_m2 = 2.0 * absorption_db_per_km_ * std::log(10.0) * 1e-4;
  const double w_along = deg2rad(p.beam_width_along_deg);
  const double w_across = deg2rad(p.beam_width_across_deg);
  // Mean angle between adjacent beams: each beam's share of the seabed image.
  const double si_beam_spacing_rad =
      deg2rad(p.swath_deg) / static_cast<double>(std::max(1, p.beams_per_swath - 1));
  double longest_twtt_s = 0.0;

  for (std::size_t b = 0; b < beams; ++b) {
    model::Sounding s;
    s.beam_index = static_cast<std::uint16_t>(b);
    s.beam_angle_re_vertical_deg = static_cast<float>(rad2deg(beam_angles_[b]));
    s.beam_angle_re_rx_deg = static_cast<float>(
        rad2deg(std::asin(std::clamp(m.steer_across_sin[b], -1.0, 1.0))));
    s.along_angle_deg = static_cast<float>(rad2deg(tilt_rad));
    BeamTruth& tr = truth_[b];
    tr = BeamTruth{};
    const auto reject = [&](model::InvalidReason why) {
      s.invalid_reason = why;
      s.detection_type = model::DetectionType::rejected;
      s.detection_method = model::DetectionMethod::none;
      out.soundings.push_back(s);
      m.prev_twtt_s[b] = kNaN;
    };
    if (!m.beam_ok[b]) {
      reject(model::InvalidReason::no_bottom);
      continue;
    }
    const core::Hit* hits = &m.hits[b * rays];
    std::size_t first = rays;  // the first arrival among the rays that hit
    for (std::size_t k = 0; k < rays; ++k)
      if (hits[k].ok() && (first == rays || hits[k].t_oneway_s < hits[first].t_oneway_s)) first = k;
    if (first == rays) {
      reject(reason_of(hits[0].status));
      continue;
    }
    // Detection.
    DetectionMode mode = p.detection;
    if (mode == DetectionMode::automatic)
      mode = std::fabs(rad2deg(beam_angles_[b])) > p.phase_detection_from_deg
                 ? DetectionMode::centre_ray
                 : DetectionMode::energy_weighted;
    if (mode == DetectionMode::centre_ray && !hits[0].ok()) mode = DetectionMode::energy_weighted;
    const auto incidence_rad_of = [&](std::size_t k, double& cos_incidence) {
      cos_incidence = cos_incidence_of(hits[k], m.launches[b * rays + k].dir_ned);
      return std::acos(cos_incidence);
    };
    double t_oneway = 0.0, path_m = 0.0, inc_rad = 0.0;
    Eigen::Vector3d p_hit;
    if (mode == DetectionMode::centre_ray || mode == DetectionMode::first_arrival) {
      const std::size_t k = mode == DetectionMode::centre_ray ? 0 : first;
      t_oneway = hits[k].t_oneway_s;
      path_m = hits[k].path_m;
      p_hit = hits[k].p_ned;
      double ci = 0.0;
      inc_rad = incidence_rad_of(k, ci);
      s.detection_method = mode == DetectionMode::centre_ray ? model::DetectionMethod::phase
                                                             : model::DetectionMethod::amplitude;
    } else {
      // Energy-weighted mean over the rays. Per-ray energy (linear, relative): beam pattern,
      // backscatter (the same law as backscatter_db), two-way spherical spreading r^-4 and
      // absorption.
      double sum_e = 0.0;
      p_hit.setZero();
      for (std::size_t k = 0; k < rays; ++k) {
        if (!hits[k].ok()) continue;
        double ci = 0.0;
        const double inc = incidence_rad_of(k, ci);
        const double bs_lin = bs_normal_lin * std::exp(-inc * inc * inv_two_w2) + bs_oblique_lin * ci * ci;
        const double r = std::max(hits[k].path_m, 1.0);
        const double r2 = r * r;
        const double e = rays_[k].weight * bs_lin * std::exp(-absorption_np_per_m2 * r) / (r2 * r2);
        if (e == 0.0) continue;
        sum_e += e;
        t_oneway += e * hits[k].t_oneway_s;
        path_m += e * hits[k].path_m;
        p_hit += e * hits[k].p_ned;
        inc_rad += e * inc;
      }
      if (!(sum_e > 0.0)) {  // every echo below double precision: the first arrival's
        t_oneway = hits[first].t_oneway_s;
        path_m = hits[first].path_m;
        p_hit = hits[first].p_ned;
        double ci = 0.0;
        inc_rad = incidence_rad_of(first, ci);
      } else {
        const double inv_sum = 1.0 / sum_e;
        t_oneway *= inv_sum;
        path_m *= inv_sum;
        p_hit *= inv_sum;
        inc_rad *= inv_sum;
      }
      s.detection_method = model::DetectionMethod::amplitude;
    }
    const double twtt_true = 2.0 * t_oneway;
    m.prev_twtt_s[b] = twtt_true;
    // Range gate and depth gate.
    const double depth_re_tx = p_hit.z() - origin_true.z();
    if (path_m > p.max_range_m || depth_re_tx > p.max_depth_m || depth_re_tx < p.min_depth_m) {
      reject(model::InvalidReason::out_of_range);
      continue;
    }
    // Echo level and SNR (sonar equation on the detection).
    const double c_mean = path_m / std::max(t_oneway, 1e-9);
    const double area = ensonified_area_m2(path_m, inc_rad, w_along, w_across, p.pulse_length_s, c_mean);
    const double bs_db = backscatter_db(inc_rad, p.bs_normal_db, p.bs_oblique_db,
                                        deg2rad(p.specular_width_deg));
    const double el_db = p.source_level_db - 2.0 * transmission_loss_db(path_m, absorption_db_per_km_) +
                         bs_db + 10.0 * std::log10(area);
    const double snr_db = el_db - p.noise_level_db;
    // Echo spread: the across-track footprint seen in range, plus the pulse.
    const double spread_s = 2.0 * path_m * w_across * std::tan(std::min(inc_rad, 1.4)) / c_mean;
    const double echo_s = p.pulse_length_s + spread_s;
    if (snr_db < p.detection_threshold_db) {
      reject(model::InvalidReason::low_snr);
      continue;
    }
    // Travel-time noise: amplitude detection suffers the whole echo spread, phase a tenth.
    const double snr_lin = std::pow(10.0, 0.1 * snr_db);
    const double k_det = s.detection_method == model::DetectionMethod::phase ? 0.1 : 1.0;
    const double sigma_t_s =
        std::sqrt(p.pulse_length_s * p.pulse_length_s + k_det * k_det * spread_s * spread_s) /
        std::sqrt(2.0 * snr_lin);
    double twtt_meas = twtt_true;
    if (err.twtt_noise_scale != 0.0)
      twtt_meas += err.twtt_noise_scale * sigma_t_s * m.twtt_normal(m.twtt_engine);

    // The sonar's measurement: its intended beam through its SVP for the detected time.
    const Eigen::Vector3d& d_n = m.intended_ned[b];  // unit
    const double cos_theta0 = std::clamp(d_n.z(), 0.0, 1.0);
    const double sin_theta0 = std::sqrt(1.0 - cos_theta0 * cos_theta0);
    core::RayPoint pt;
    if (!m.sonar_ray.init(sonar_svp_, origin_meas, d_n) ||
        !m.sonar_ray.at_time(0.5 * twtt_meas, pt)) {
      reject(model::InvalidReason::refracted);
      continue;
    }
    const Eigen::Vector3d p_meas = m.sonar_ray.position(pt);
    const Eigen::Vector3d rel_s = ned_to_surface(p_meas - belief.p_ref_ned, belief.heading_grid_rad);
    s.twtt_s = static_cast<float>(twtt_meas);
    s.x_m = static_cast<float>(rel_s.x());
    s.y_m = static_cast<float>(rel_s.y());
    s.z_m = static_cast<float>(rel_s.z());
    const Eigen::Vector2d geo = terrain.to_geo(p_meas.x(), p_meas.y());
    s.delta_lat_deg = static_cast<float>(geo.x() - out.lat_deg);
    s.delta_lon_deg = static_cast<float>(wrap_180_deg(geo.y() - out.lon_deg));
    s.incidence_angle_deg = static_cast<float>(rad2deg(inc_rad));
    s.echo_length_s = static_cast<float>(echo_s);
    s.detection_window_s = static_cast<float>(2.0 * echo_s);
    const double sigma_r_m = 0.5 * c_mean * sigma_t_s * std::max(err.twtt_noise_scale, 1.0);
    s.uncertainty_vertical_m = static_cast<float>(sigma_r_m * cos_theta0);
    s.uncertainty_horizontal_m = static_cast<float>(sigma_r_m * sin_theta0);
    s.quality_factor = static_cast<float>(100.0 * sigma_r_m * cos_theta0 / std::max(1.0, rel_s.z()));
    double refl_db = bs_db;
    if (err.speckle) refl_db += static_cast<double>(speckle_db(m.speckle_engine));
    s.reflectivity_db = static_cast<float>(refl_db);
    // Seabed image: samples over the echo, the backscatter level with speckle.
    if (p.max_si_samples_per_beam > 0) {
      const int n_si = si_samples_per_beam(twtt_meas, inc_rad, si_beam_spacing_rad,
                                           p.si_sample_rate_hz, p.max_si_samples_per_beam);
      s.si_first_sample = static_cast<std::uint32_t>(out.si_samples_cdb.size());
      s.si_num_samples = static_cast<std::uint16_t>(n_si);
      s.si_centre_sample = static_cast<std::uint16_t>(n_si / 2);
      m.speckle_db.assign(static_cast<std::size_t>(n_si), 0.0f);
      if (err.speckle) speckle_db(m.speckle_engine, m.speckle_db);
      for (const float speckle : m.speckle_db) {
        const double v_db = bs_db + static_cast<double>(speckle);
        out.si_samples_cdb.push_back(
            static_cast<std::int16_t>(std::clamp(std::lround(v_db * 10.0), -32768L, 32767L)));
      }
    }
    out.soundings.push_back(s);
    tr.valid = true;
    tr.p_ned = p_hit;
    tr.p_surface = ned_to_surface(p_hit - truth.p_ref_ned, truth.heading_grid_rad);
    tr.twtt_s = twtt_true;
    tr.incidence_rad = inc_rad;
    longest_twtt_s = std::max(longest_twtt_s, twtt_meas);
  }

  // Ping timing from the physics: the longest beam's travel time plus overhead.
  double cycle_s = longest_twtt_s > 0.0 ? longest_twtt_s + p.ping_overhead_s
                                        : 2.0 * p.max_range_m / c_surface_true + p.ping_overhead_s;
  cycle_s = std::max(cycle_s, 1.0 / p.max_ping_rate_hz);
  next_interval_s_ = cycle_s / static_cast<double>(p.swaths_per_ping);
  out.ping_rate_hz = static_cast<float>(1.0 / cycle_s);
  return PingStatus::ok;
}

}  // namespace mbemu::sim
