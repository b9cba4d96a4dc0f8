#include "src/sim/water_column.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/geo/terrain.hpp"
#include "src/model/config_error.hpp"
#include "src/sim/acoustics.hpp"
#include "src/sim/error_model.hpp"
#include "src/sim/frames.hpp"

namespace mbemu::sim {

namespace {

// Stream ids of this stage's generators (sonar.cpp's end at 13).
enum WcStream : std::uint64_t { kWcSpeckle = 101, kWcPhase, kWcSchools, kWcPlume };

constexpr double kDbPerNeper10 = 10.0 / 2.302585092994046;  // 10 log10(x) = this * ln(x)
constexpr std::uint32_t kMaxSamples = 65535;                // #MWC numSampleData is 16-bit
constexpr std::size_t kMaxFishPerSchool = 20'000;
constexpr std::size_t kMaxBubblesPerPlume = 5'000;
constexpr std::size_t kTableNodes = 48;  // centre-ray positions per beam (interpolated between)

double db_to_lin(double db) noexcept { return std::pow(10.0, 0.1 * db); }

/// Uniform in [0, 1) from 53 bits of a 64-bit value.
double unit_of(std::uint64_t v) noexcept { return static_cast<double>(v >> 11) * 0x1.0p-53; }

/// SplitMix64 finaliser: a per-bubble hash (the same bubble looks the same in every ping).
std::uint64_t mix64(std::uint64_t z) noexcept {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

[[noreturn]] void fail(const std::string& file, int line, const std::string& key,
                       const std::string& message) {
  throw model::ConfigError(file, line, "water_column." + key, message);
}

}  // namespace

double water_column_sample_rate_hz(const SonarPreset& preset,
                                   const WaterColumnConfig& config) noexcept {
  return preset.sample_rate_hz / static_cast<double>(std::max(config.decimation, 1));
}

void validate_water_column(const WaterColumnConfig& c, const SonarPreset& preset,
                           const std::string& file) {
  const int l = c.line;
  if (c.decimation < 1 || c.decimation > 64) fail(file, l, "decimation", "must be in 1 .. 64");
  if (c.max_range_m < 0.0 || c.max_range_m > preset.max_range_m)
    fail(file, l, "max_range_m",
         "must be in 0 .. the preset's max_range_m (" + std::to_string(preset.max_range_m) + ")");
  if (c.range_after_bottom_percent < 0.0 || c.range_after_bottom_percent > 200.0)
    fail(file, l, "range_after_bottom_percent", "must be in 0 .. 200");
  if (c.tvg_function_x < 10 || c.tvg_function_x > 40)
    fail(file, l, "tvg_function_x", "must be in 10 .. 40");
  if (c.side_lobe_db > 0.0 || c.side_lobe_db < -80.0)
    fail(file, l, "side_lobe_db", "must be in -80 .. 0");
  if (c.tx_side_lobe_db > 0.0 || c.tx_side_lobe_db < -80.0)
    fail(file, l, "tx_side_lobe_db", "must be in -80 .. 0");
  if (c.sv_profile.empty()) fail(file, l, "sv_profile", "needs at least one point");
  for (std::size_t i = 0; i < c.sv_profile.size(); ++i) {
    const SvPoint& p = c.sv_profile[i];
    if (p.depth_m < 0.0 || p.depth_m > 12'000.0)
      fail(file, l, "sv_profile", "depth_m must be in 0 .. 12000");
    if (i > 0 && !(p.depth_m > c.sv_profile[i - 1].depth_m))
      fail(file, l, "sv_profile", "depths must increase");
    if (p.sv_db < -150.0 || p.sv_db > 0.0) fail(file, l, "sv_profile", "sv_db must be in -150 .. 0");
  }
  for (const PointTarget& t : c.points)
    if (t.depth_m < 0.0 || t.ts_db < -120.0 || t.ts_db > 40.0)
      fail(file, l, "points", "depth_m must be >= 0 and ts_db in -120 .. 40");
  for (const FishSchool& s : c.schools) {
    if (!(s.length_m > 0.0 && s.width_m > 0.0 && s.height_m > 0.0) || s.depth_m < 0.0)
      fail(file, l, "schools", "length_m, width_m, height_m must be positive, depth_m >= 0");
    if (!(s.density_per_m3 > 0.0) || s.density_per_m3 > 1000.0)
      fail(file, l, "schools", "density_per_m3 must be in (0, 1000]");
    if (s.ts_db < -120.0 || s.ts_db > 40.0) fail(file, l, "schools", "ts_db must be in -120 .. 40");
  }
  for (const GasPlume& g : c.plumes) {
    if (!(g.source_depth_m > g.top_depth_m) || g.top_depth_m < 0.0)
      fail(file, l, "plumes", "source_depth_m must be below top_depth_m >= 0");
    if (!(g.rise_speed_m_s > 0.0) || g.rise_speed_m_s > 10.0)
      fail(file, l, "plumes", "rise_speed_m_s must be in (0, 10]");
    if (!(g.bubbles_per_m > 0.0) || g.bubbles_per_m > 100.0)
      fail(file, l, "plumes", "bubbles_per_m must be in (0, 100]");
    if (g.radius_m < 0.0) fail(file, l, "plumes", "radius_m must not be negative");
    if (g.ts_db < -120.0 || g.ts_db > 40.0) fail(file, l, "plumes", "ts_db must be in -120 .. 40");
  }
}

WaterColumnSim::WaterColumnSim(WaterColumnConfig config, const SonarPreset& preset,
                               std::uint64_t seed)
    : config_(std::move(config)), preset_(preset), seed_(seed) {
  validate_water_column(config_, preset_, preset_.source);
  sample_rate_hz_ = water_column_sample_rate_hz(preset_, config_);
  speckle_engine_.seed(derive_seed(seed, kWcSpeckle));
  phase_engine_.seed(derive_seed(seed, kWcPhase));
  build_sv_table();
  for (const PointTarget& t : config_.points)
    fixed_.push_back(Scatterer{{t.lat_deg, t.lon_deg, t.depth_m}, t.ts_db});
  for (const GasPlume& g : config_.plumes)
    plume_sources_.push_back(PlaneSource{{g.lat_deg, g.lon_deg, g.source_depth_m}, g});
  place_schools(seed);
}

WaterColumnSim::WaterColumnSim(WaterColumnConfig config, const SonarPreset& preset,
                               const geo::Terrain& terrain, std::uint64_t seed,
                               const std::string& file)
    : WaterColumnSim([&] {
        validate_water_column(config, preset, file);
        // Geo positions to the grid frame once; the delegated constructor takes grid metres.
        for (PointTarget& t : config.points) {
          const Eigen::Vector2d xy = terrain.to_grid(t.lat_deg, t.lon_deg);
          t.lat_deg = xy.x();
          t.lon_deg = xy.y();
        }
        for (FishSchool& s : config.schools) {
          const Eigen::Vector2d xy = terrain.to_grid(s.lat_deg, s.lon_deg);
          s.lat_deg = xy.x();
          s.lon_deg = xy.y();
        }
        for (GasPlume& g : config.plumes) {
          const Eigen::Vector2d xy = terrain.to_grid(g.lat_deg, g.lon_deg);
          g.lat_deg = xy.x();
          g.lon_deg = xy.y();
        }
        return std::move(config);
      }(),
                     preset, seed) {}

void WaterColumnSim::build_sv_table() {
  // Sv by whole metre down to the deepest point the preset can reach.
  const auto depth_limit = static_cast<std::size_t>(
      std::ceil(std::max(preset_.max_depth_m, preset_.max_range_m)) + 2.0);
  sv_lin_per_m_.resize(depth_limit);
  const std::vector<SvPoint>& prof = config_.sv_profile;
  for (std::size_t i = 0; i < depth_limit; ++i) {
    const double z = static_cast<double>(i);
    double sv = prof.front().sv_db;
    if (z >= prof.back().depth_m) {
      sv = prof.back().sv_db;
    } else {
      for (std::size_t k = 1; k < prof.size(); ++k) {
        if (z < prof[k].depth_m) {
          const double f = z <= prof[k - 1].depth_m
                               ? 0.0
                               : (z - prof[k - 1].depth_m) / (prof[k].depth_m - prof[k - 1].depth_m);
          sv = prof[k - 1].sv_db + f * (prof[k].sv_db - prof[k - 1].sv_db);
          break;
        }
      }
    }
    sv_lin_per_m_[i] = static_cast<float>(db_to_lin(sv));
  }
}

void WaterColumnSim::place_schools(std::uint64_t seed) {
  std::mt19937_64 engine(derive_seed(seed, kWcSchools));
  for (const FishSchool& s : config_.schools) {
    const double a = 0.5 * s.length_m, b = 0.5 * s.width_m, c = 0.5 * s.height_m;
    const double volume_m3 = 4.0 / 3.0 * 3.141592653589793 * a * b * c;
    const auto fish = static_cast<std::size_t>(
        std::clamp(std::round(volume_m3 * s.density_per_m3), 1.0, static_cast<double>(kMaxFishPerSchool)));
    const double h = deg2rad(s.heading_deg);
    const double ch = std::cos(h), sh = std::sin(h);
    std::size_t placed = 0;
    // Uniform in the ellipsoid by rejection from its box (accepts pi/6 of the draws); bounded.
    for (std::size_t tries = 0; placed < fish && tries < 16 * fish; ++tries) {
      const double u = 2.0 * unit_of(engine()) - 1.0;
      const double v = 2.0 * unit_of(engine()) - 1.0;
      const double w = 2.0 * unit_of(engine()) - 1.0;
      if (u * u + v * v + w * w > 1.0) continue;
      const double along = u * a, across = v * b;
      fixed_.push_back(Scatterer{{s.lat_deg + along * ch - across * sh,
                                  s.lon_deg + along * sh + across * ch, s.depth_m + w * c},
                                 s.ts_db});
      ++placed;
    }
  }
}

std::span<const Scatterer> WaterColumnSim::scatterers_at(model::UtcNs t_utc_ns) noexcept {
  scatterers_.assign(fixed_.begin(), fixed_.end());
  const double t_s = static_cast<double>(t_utc_ns) * 1e-9;
  for (std::size_t i = 0; i < plume_sources_.size(); ++i) {
    const GasPlume& g = plume_sources_[i].plume;
    const Eigen::Vector3d& src = plume_sources_[i].p_source_ned;
    const double rate_per_s = g.bubbles_per_m * g.rise_speed_m_s;
    const double life_s = (g.source_depth_m - g.top_depth_m) / g.rise_speed_m_s;
    // Bubble j leaves the source at j / rate; those alive at t_s are the last life * rate.
    const auto newest = static_cast<std::int64_t>(std::floor(t_s * rate_per_s));
    const auto count = static_cast<std::int64_t>(
        std::min(std::floor(life_s * rate_per_s), static_cast<double>(kMaxBubblesPerPlume)));
    for (std::int64_t j = newest - count + 1; j <= newest; ++j) {
      const double age_s = t_s - static_cast<double>(j) / rate_per_s;
      const std::uint64_t hsh = mix64(seed_ ^ mix64(static_cast<std::uint64_t>(j) * 0x9E37U + i));
      const double r = g.radius_m * std::sqrt(unit_of(hsh));
      const double phi = 6.283185307179586 * unit_of(mix64(hsh));
      scatterers_.push_back(Scatterer{{src.x() + g.drift_north_m_s * age_s + r * std::cos(phi),
                                       src.y() + g.drift_east_m_s * age_s + r * std::sin(phi),
                                       src.z() - g.rise_speed_m_s * age_s},
                                      g.ts_db});
    }
  }
  return scatterers_;
}

double WaterColumnSim::one_way_db(double x, double side_lobe_db) noexcept {
  // Main lobe: a Gaussian, -3 dB at x = 1 (x in half widths). Side lobes: side_lobe_db from
  // their start (x = 3) falling as 1 / x^2 (an aperture's side-lobe envelope).
  const double ax = std::fabs(x);
  const double side = side_lobe_db - 20.0 * std::log10(std::max(ax / 3.0, 1.0));
  return std::max(-3.0103 * ax * ax, side);
}

double WaterColumnSim::pattern_db(const Eigen::Vector3d& u_target, const Eigen::Vector3d& u_axis,
                                  const Eigen::Vector3d& along_axis) const noexcept {
  // Along: transmit pattern on the angle re the transmit plane; across: receive pattern on the
  // angle within the plane normal to the along axis. One-way Gaussians, -3 dB at the half widths.
  const double s_t = std::clamp(u_target.dot(along_axis), -1.0, 1.0);
  const double s_x = std::clamp(u_axis.dot(along_axis), -1.0, 1.0);
  const double g_along = std::asin(s_t) - std::asin(s_x);
  const Eigen::Vector3d pt = u_target - s_t * along_axis;
  const Eigen::Vector3d px = u_axis - s_x * along_axis;
  const double npt = pt.norm(), npx = px.norm();
  double g_across = 0.0;
  if (npt > 1e-12 && npx > 1e-12)
    g_across = std::acos(std::clamp(pt.dot(px) / (npt * npx), -1.0, 1.0));
  // The receive beam widens by 1 / cos of its steering (the angle of the axis from vertical in
  // the across plane).
  const double widen = 1.0 / std::max(npx > 1e-12 ? std::fabs(px.z()) / npx : 1.0, 0.1);
  const double half_along = 0.5 * deg2rad(preset_.beam_width_along_deg);
  const double half_across = 0.5 * deg2rad(preset_.beam_width_across_deg) * widen;
  const double xa = g_along / half_along, xc = g_across / half_across;
  return one_way_db(xa, config_.tx_side_lobe_db) + one_way_db(xc, config_.side_lobe_db);
}

void WaterColumnSim::add_seabed(const WaterColumnInput& in, const WaterColumnBeamInput& b,
                                double rays_per_beam, std::span<float> intensity) noexcept {
  const std::size_t n = intensity.size();
  diff_.assign(n + 1, 0.0);
  const double fs = sample_rate_hz_;
  const double tau = preset_.pulse_length_s;
  const double w_al = deg2rad(preset_.beam_width_along_deg);
  const double w_ac = deg2rad(preset_.beam_width_across_deg);
  const double rays = std::max(rays_per_beam, 1.0);
  const double patch_rad = std::sqrt(w_al * w_ac / rays);  // angular size of one ray's patch
  const double sl_lin = db_to_lin(preset_.source_level_db);
  const double alpha_np_per_m = 2.0 * in.absorption_db_per_km * 2.302585092994046 * 1e-4;
  for (std::uint32_t k = 0; k < b.num_echoes; ++k) {
    const SeabedArrival& e = in.echoes[b.first_echo + k];
    if (!(e.twtt_s > 0.0) || !std::isfinite(e.twtt_s)) continue;
    const double r = std::max(e.path_m, 1.0);
    const double c_mean = 2.0 * r / e.twtt_s;
    const double cos_i = std::max(std::cos(e.incidence_rad), 0.1);
    const double tan_i = std::min(std::tan(e.incidence_rad), 10.0);
    const double area_m2 = r * r * w_al * w_ac / (rays * cos_i);
    // Energy of the patch's echo (intensity x time), spread over pulse + the patch's range
    // extent in time.
    const double level = sl_lin * e.weight * e.backscatter_lin * area_m2 *
                         std::exp(-alpha_np_per_m * r) / (r * r * r * r);
    const double spread_s = tau + 2.0 * r * patch_rad * tan_i / c_mean;
    const double energy = level * tau;
    // Sample i is the instant i / fs: the box is centred on the arrival, at least one sample.
    const double width = std::max(1.0, spread_s * fs);
    auto n0 = static_cast<std::int64_t>(std::lround(e.twtt_s * fs - 0.5 * (width - 1.0)));
    auto n1 = n0 + std::max<std::int64_t>(1, std::lround(width));
    if (n0 >= static_cast<std::int64_t>(n) || n1 <= 0) continue;
    const double per_sample = energy * fs / static_cast<double>(n1 - n0);
    n0 = std::max<std::int64_t>(n0, 0);
    n1 = std::min<std::int64_t>(n1, static_cast<std::int64_t>(n));
    diff_[static_cast<std::size_t>(n0)] += per_sample;
    diff_[static_cast<std::size_t>(n1)] -= per_sample;
  }
  double run = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    run += diff_[i];
    intensity[i] += static_cast<float>(std::max(run, 0.0));
  }
}

void WaterColumnSim::compute(const WaterColumnInput& in, model::WaterColumn& out) noexcept {
  out.clear();
  if (in.ping == nullptr || in.svp == nullptr) return;
  const model::Ping& p = *in.ping;
  out.ping_counter = p.ping_counter;
  out.t_utc_ns = p.t_utc_ns;
  out.model_number = p.model_number;
  out.system_id = p.system_id;
  out.serial_number = p.serial_number;
  out.swaths_per_ping = p.swaths_per_ping;
  out.swath_along_position = p.swath_along_position;
  out.rx_fans_per_ping = p.rx_fans_per_ping;
  out.rx_fan_index = p.rx_fan_index;
  out.sample_rate_hz = static_cast<float>(sample_rate_hz_);
  out.sound_speed_at_tx_m_s = p.sound_speed_at_tx_m_s;
  out.heave_up_m = p.heave_up_m;
  out.tx_transducer_depth_m = p.tx_transducer_depth_m;
  out.tvg_function_x = config_.tvg_function_x;
  out.tvg_offset_db = static_cast<float>(config_.tvg_offset_db - preset_.source_level_db);
  out.absorption_db_per_km = static_cast<float>(in.absorption_db_per_km);
  out.phase = config_.phase;
  out.tx_sectors.assign(p.tx_sectors.begin(), p.tx_sectors.end());
  out.tx_beamwidth_along_deg = static_cast<float>(preset_.beam_width_along_deg);

  const double fs = sample_rate_hz_;
  const double c_tx = p.sound_speed_at_tx_m_s > 0.0F ? static_cast<double>(p.sound_speed_at_tx_m_s)
                                                     : 1500.0;
  const double tau = preset_.pulse_length_s;
  // Receive window: to the longest bottom plus the margin, within the range limit.
  const double max_range_m = config_.max_range_m > 0.0 ? config_.max_range_m : preset_.max_range_m;
  const double max_twtt_s = 2.0 * max_range_m / c_tx;
  double longest_s = 0.0;
  for (const WaterColumnBeamInput& b : in.beams)
    if (b.detected_twtt_s > 0.0 && std::isfinite(b.detected_twtt_s))
      longest_s = std::max(longest_s, b.detected_twtt_s);
  const double window_s =
      longest_s > 0.0
          ? std::min(max_twtt_s, longest_s * (1.0 + 0.01 * config_.range_after_bottom_percent) + tau)
          : max_twtt_s;
  const auto n = static_cast<std::size_t>(
      std::clamp(std::ceil(window_s * fs), 1.0, static_cast<double>(kMaxSamples)));

  // Per-sample tables common to every beam: TVG, and the volume term without Sv
  // (SL - 2 TL + 10 log10(c tau / 2 psi r^2), at r = c_tx t / 2).
  const double alpha = in.absorption_db_per_km;
  const double alpha_np_per_m = 2.0 * alpha * 2.302585092994046 * 1e-4;
  const double tvg_offset_db = static_cast<double>(out.tvg_offset_db);
  if (tvg_db_.size() != n || tvg_for_alpha_ != alpha || tvg_for_c_ != c_tx) {
    tvg_db_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double r = std::max(0.5 * c_tx * static_cast<double>(i) / fs, 1.0);
      tvg_db_[i] = static_cast<float>(static_cast<double>(config_.tvg_function_x) * std::log10(r) +
                                      2.0 * alpha * r * 1e-3 + tvg_offset_db);
    }
    // The volume term without Sv, at the straight range of the sample (the curved ray's
    // distance differs by parts per thousand; the depth, which sets Sv, follows the ray).
    volume_lin_.resize(n);
    const double sl = db_to_lin(preset_.source_level_db);
    const double psi = deg2rad(preset_.beam_width_along_deg) * deg2rad(preset_.beam_width_across_deg);
    for (std::size_t i = 0; i < n; ++i) {
      const double r = std::max(0.5 * c_tx * static_cast<double>(i) / fs, 1.0);
      volume_lin_[i] = static_cast<float>(sl * 0.5 * c_tx * preset_.pulse_length_s * psi *
                                          std::exp(-alpha_np_per_m * r) / (r * r));
    }
    tvg_for_alpha_ = alpha;
    tvg_for_c_ = c_tx;
  }
  const double sl_lin = db_to_lin(preset_.source_level_db);
  const auto noise_lin = static_cast<float>(db_to_lin(preset_.noise_level_db));

  // The side-lobe leak: the seabed echo of the whole fan (every beam's rays), received through
  // the side lobes of each beam: the arc at the minimum slant range, its tail behind it.
  std::size_t beams_with_echoes = 0;
  for (const WaterColumnBeamInput& b : in.beams) beams_with_echoes += b.num_echoes > 0 ? 1 : 0;
  leak_.assign(n, 0.0F);
  if (beams_with_echoes > 0) {
    WaterColumnBeamInput all;
    all.num_echoes = static_cast<std::uint32_t>(in.echoes.size());
    add_seabed(in, all,
               static_cast<double>(in.echoes.size()) / static_cast<double>(beams_with_echoes), leak_);
    const auto leak_gain = static_cast<float>(db_to_lin(config_.side_lobe_db));
    for (float& v : leak_) v *= leak_gain;
  }

  // Scatterers that can show: a best case (receive main lobe, transmit pattern on their angle to
  // the fan's plane) at least as loud as the weakest volume echo at their range less 30 dB.
  const std::span<const Scatterer> all_targets = scatterers_at(p.t_utc_ns);
  active_.clear();
  double min_sv_db = 0.0;
  for (const SvPoint& sp : config_.sv_profile) min_sv_db = std::min(min_sv_db, sp.sv_db);
  const double vol_db = 10.0 * std::log10(0.5 * c_tx * tau * deg2rad(preset_.beam_width_along_deg) *
                                          deg2rad(preset_.beam_width_across_deg));
  const double half_along = 0.5 * deg2rad(preset_.beam_width_along_deg);
  for (const Scatterer& sc : all_targets) {
    const Eigen::Vector3d d = sc.p_ned - in.origin_ned;
    const double dist = d.norm();
    if (!(dist > 1.0)) continue;
    const double along_rad = std::asin(std::clamp(d.dot(in.along_axis_ned) / dist, -1.0, 1.0));
    const double tl2_db = 40.0 * std::log10(dist) + 2.0 * alpha * dist * 1e-3;
    const double best_db = preset_.source_level_db - tl2_db + sc.ts_db +
                           one_way_db(along_rad / half_along, config_.tx_side_lobe_db);
    const double floor_db = preset_.source_level_db + min_sv_db + vol_db - 20.0 * std::log10(dist) -
                            2.0 * alpha * dist * 1e-3 - 30.0;
    if (best_db >= floor_db) active_.push_back(sc);
  }
  const std::span<const Scatterer> targets = active_;
  const double t_end_oneway_s = 0.5 * static_cast<double>(n) / fs;
  const auto pulse_samples = static_cast<std::size_t>(std::max(1L, std::lround(tau * fs)));
  out.beams.reserve(in.beams.size());
  out.amplitude_cdb.reserve(in.beams.size() * n);
  if (config_.phase != model::WaterColumnPhase::off) out.phase_cdeg.reserve(in.beams.size() * n);
  intensity_.resize(n);
  speckle_.resize(n);

  for (const WaterColumnBeamInput& b : in.beams) {
    std::copy(leak_.begin(), leak_.end(), intensity_.begin());
    add_seabed(in, b, static_cast<double>(b.num_echoes), intensity_);

    // Centre-ray table: positions at even one-way times over the window (curved through the SVP).
    table_.clear();
    if (ray_.init(*in.svp, in.origin_ned, b.axis_dir_ned)) {
      for (std::size_t k = 0; k < kTableNodes; ++k) {
        const double t = t_end_oneway_s * static_cast<double>(k) / static_cast<double>(kTableNodes - 1);
        core::RayPoint pt;
        if (!ray_.at_time(t, pt)) break;
        const Eigen::Vector3d q = ray_.position(pt);
        table_.push_back(TablePoint{t, (q - in.origin_ned).norm(), q});
      }
    }

    // Seabed of this beam: its first arrival (the volume ends there).
    double first_s = std::numeric_limits<double>::infinity();
    for (std::uint32_t k = 0; k < b.num_echoes; ++k)
      first_s = std::min(first_s, in.echoes[b.first_echo + k].twtt_s);
    const std::size_t n_bottom =
        std::isfinite(first_s) ? std::min(n, static_cast<std::size_t>(std::max(0.0, first_s * fs)))
                               : n;

    // Volume reverberation along the curved centre ray (depth interpolated between nodes).
    if (table_.size() >= 2) {
      const double node_dt_s = table_[1].t_oneway_s - table_[0].t_oneway_s;
      for (std::size_t i = 1; i < n_bottom; ++i) {
        const double t1 = 0.5 * static_cast<double>(i) / fs;
        const double u = t1 / node_dt_s;
        const auto k = std::min(static_cast<std::size_t>(u), table_.size() - 2);
        const double f = std::min(u - static_cast<double>(k), 1.0);
        const double z = table_[k].p_ned.z() + f * (table_[k + 1].p_ned.z() - table_[k].p_ned.z());
        const auto zi = static_cast<std::size_t>(std::max(z, 0.0));
        intensity_[i] += sv_lin_per_m_[std::min(zi, sv_lin_per_m_.size() - 1)] * volume_lin_[i];
      }
    }

    // Targets: the pulse at the time the centre ray is as far out as the target.
    if (table_.size() >= 2) {
      for (const Scatterer& s : targets) {
        const Eigen::Vector3d d = s.p_ned - in.origin_ned;
        const double dist = d.norm();
        if (!(dist > 1.0) || dist > table_.back().dist_m) continue;
        const auto it = std::lower_bound(table_.begin(), table_.end(), dist,
                                         [](const TablePoint& a, double v) { return a.dist_m < v; });
        if (it == table_.begin() || it == table_.end()) continue;
        const TablePoint& hi = *it;
        const TablePoint& lo = *(it - 1);
        const double f = (dist - lo.dist_m) / std::max(hi.dist_m - lo.dist_m, 1e-9);
        const double t1 = lo.t_oneway_s + f * (hi.t_oneway_s - lo.t_oneway_s);
        const Eigen::Vector3d q = lo.p_ned + f * (hi.p_ned - lo.p_ned) - in.origin_ned;
        const double g_db = pattern_db(d / dist, q.normalized(), in.along_axis_ned);
        const double level = sl_lin * db_to_lin(s.ts_db + g_db) *
                             std::exp(-alpha_np_per_m * dist) / (dist * dist * dist * dist);
        const auto n0 = static_cast<std::size_t>(std::max(
            0L, std::lround(2.0 * t1 * fs - 0.5 * static_cast<double>(pulse_samples - 1))));
        for (std::size_t i = n0; i < std::min(n, n0 + pulse_samples); ++i)
          intensity_[i] += static_cast<float>(level);
      }
    }

    // Level in dB with speckle and TVG.
    if (config_.speckle) {
      speckle_db(speckle_engine_, speckle_);
    } else {
      std::fill(speckle_.begin(), speckle_.end(), 0.0F);
    }
    model::WaterColumnBeam wb;
    wb.beam_angle_re_vertical_deg = b.beam_angle_re_vertical_deg;
    wb.tx_sector = b.tx_sector;
    wb.start_range_samples = 0;
    wb.detected_range_samples =
        b.detected_twtt_s > 0.0 && std::isfinite(b.detected_twtt_s)
            ? static_cast<std::uint32_t>(std::max(1L, std::lround(b.detected_twtt_s * fs)))
            : 0U;
    wb.first_sample = static_cast<std::uint32_t>(out.amplitude_cdb.size());
    wb.num_samples = static_cast<std::uint32_t>(n);
    for (std::size_t i = 0; i < n; ++i) {
      const float level_db =
          static_cast<float>(kDbPerNeper10) * ln_single(intensity_[i] + noise_lin) + speckle_[i] +
          tvg_db_[i];
      out.amplitude_cdb.push_back(
          static_cast<std::int16_t>(std::clamp(std::lround(level_db * 100.0F), -32768L, 32767L)));
    }
    if (config_.phase != model::WaterColumnPhase::off) {
      // Split-aperture phase: a ramp through zero at the detection over the echo, noise-like
      // (uniform) elsewhere.
      const double echo_samples = std::max(2.0, 4.0 * tau * fs);
      const auto det = static_cast<double>(wb.detected_range_samples);
      for (std::size_t i = 0; i < n; ++i) {
        double phase_deg = 0.0;
        const double off = static_cast<double>(i) - det;
        if (wb.detected_range_samples > 0 && std::fabs(off) <= echo_samples) {
          phase_deg = 180.0 * off / echo_samples;
        } else {
          phase_deg = 360.0 * unit_of(phase_engine_()) - 180.0;
        }
        out.phase_cdeg.push_back(static_cast<std::int16_t>(std::lround(phase_deg * 100.0)));
      }
    }
    out.beams.push_back(wb);
  }
}

double WaterColumnSim::strongest_target_twtt_s(const Eigen::Vector3d& origin_ned,
                                               const Eigen::Vector3d& axis_dir_ned,
                                               const Eigen::Vector3d& along_axis_ned,
                                               double seabed_twtt_s, double seabed_level_db,
                                               double c_mean_m_s,
                                               double absorption_db_per_km) const noexcept {
  double best_db = seabed_level_db;
  double best_twtt = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d u_axis = axis_dir_ned.normalized();
  for (const Scatterer& s : scatterers_) {
    const Eigen::Vector3d d = s.p_ned - origin_ned;
    const double dist = d.norm();
    if (!(dist > 1.0)) continue;
    const double twtt = 2.0 * dist / c_mean_m_s;
    if (!(twtt < seabed_twtt_s)) continue;
    // Only inside the beam's main lobe (two-way pattern above -6 dB): a detector gates out
    // side-lobe echoes.
    const double g_db = pattern_db(d / dist, u_axis, along_axis_ned);
    if (g_db < -6.0) continue;
    const double level_db = preset_.source_level_db - 2.0 * transmission_loss_db(dist, absorption_db_per_km) +
                            s.ts_db + g_db;
    if (level_db > best_db) {
      best_db = level_db;
      best_twtt = twtt;
    }
  }
  return best_twtt;
}

}  // namespace mbemu::sim
