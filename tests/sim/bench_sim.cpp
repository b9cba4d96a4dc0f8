// bench_sim: CPU cost of sim::Sonar::ping (not a test; timing never goes into tests).
// Measures thread CPU time (robust against other processes on the machine) of pings of a
// preset over rough synthetic terrain with HASRM, and reports the share of one core the ping
// rate needs. Usage: bench_sim [PRESET.yaml] [RAYS] [DEPTH_M] [PINGS] [RATE_HZ] [SVP: const|thermo]
// [wc]: also the water column (default water_column section), timed apart: min of 5 rounds each
// of pings without and with it, interleaved, and the water column's samples and bytes per ping.

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "src/core/hasrm.hpp"
#include "src/core/synthetic_svp.hpp"
#include "src/core/synthetic_terrain.hpp"
#include "src/geo/terrain.hpp"
#include "src/sim/frames.hpp"
#include "src/sim/nav_buffer.hpp"
#include "src/sim/preset.hpp"
#include "src/sim/sonar.hpp"

using namespace mbemu;

namespace {
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string preset_path =
      argc > 1 && argv[1][0] != 0 ? argv[1] : sim::source_config_dir() + "/sonars/em2040.yaml";
  const int rays = argc > 2 ? std::atoi(argv[2]) : 25;
  const double depth_m = argc > 3 ? std::atof(argv[3]) : 50.0;
  const int pings = argc > 4 ? std::atoi(argv[4]) : 200;
  const double rate_hz = argc > 5 ? std::atof(argv[5]) : 50.0;
  const std::string svp_kind = argc > 6 ? argv[6] : "thermo";
  const bool with_wc = argc > 7 && std::string(argv[7]) == "wc";

  sim::SonarConfig cfg;
  cfg.preset = sim::load_preset(preset_path);
  cfg.preset.rays_per_beam = rays;
  cfg.errors.roll_deg.white_sigma = 0.01;
  cfg.errors.twtt_noise_scale = 1.0;
  cfg.errors.speckle = true;
  cfg.installation.rx.z_m = 1.5;
  cfg.installation.waterline_z_m = -0.5;

  core::GridSpec g;
  g.cell_m = std::max(1.0, depth_m / 50.0);
  const double half_m = 1.2 * depth_m * std::tan(sim::deg2rad(cfg.preset.half_swath_deg())) + 50.0;
  g.rows_north = static_cast<std::size_t>((2.0 * half_m + 400.0) / g.cell_m);
  g.cols_east = static_cast<std::size_t>(2.0 * half_m / g.cell_m);
  g.x0_m = -half_m;
  g.y0_m = -half_m;
  auto field = std::make_shared<const core::HeightField>(core::rough_terrain(g, depth_m, 0.1 * depth_m, 7));
  auto terrain = std::make_shared<const geo::Terrain>(geo::place_terrain(field, 50.0, 0.0, "bench"));
  auto tracer = std::make_shared<const core::HasrmTracer>(field);
  const core::SvpLayers svp = svp_kind == "const" ? core::SvpLayers::constant(1500.0)
                                                  : core::thermocline_svp(std::max(200.0, 4.0 * depth_m));

  constexpr model::UtcNs t0 = 1'700'000'000LL * model::kNsPerSecond;
  sim::NavBuffer nav(16384);
  for (int k = 0; k <= 20 * 60; ++k) {
    const double t_s = k / 20.0;
    const Eigen::Vector2d ll = terrain->to_geo(3.0 * t_s, 0.0);
    model::PositionSample p;
    p.t_utc_ns = t0 + model::seconds_to_ns(t_s);
    p.lat_deg = ll.x();
    p.lon_deg = ll.y();
    nav.push(p);
    model::AttitudeSample a;
    a.t_utc_ns = p.t_utc_ns;
    a.roll_deg = 3.0 * std::sin(t_s);
    a.pitch_deg = 1.0 * std::sin(0.7 * t_s);
    nav.push(a);
  }
  sim::Sonar sonar(cfg, tracer, terrain, svp);
  model::Ping ping;
  sonar.ping(t0 + model::kNsPerSecond, nav, ping);  // warm-up (first-ping allocation)
  std::size_t valid = 0;
  const double c0 = thread_cpu_s();
  for (int k = 0; k < pings; ++k) {
    sonar.ping(t0 + model::kNsPerSecond + k * 20'000'000LL, nav, ping);
    valid += ping.valid_soundings();
  }
  const double cpu_s = thread_cpu_s() - c0;
  const double ms = 1e3 * cpu_s / pings;
  if (with_wc) {
    // Rounds of `pings` without and with the water column, interleaved; the minimum of each
    // (the machine is shared: the least disturbed round is the cost).
    model::WaterColumn wc;
    double best_off = 1e30, best_on = 1e30;
    std::size_t samples = 0;
    for (int round = 0; round < 5; ++round) {
      for (const bool on : {false, true}) {
        const double r0 = thread_cpu_s();
        for (int k = 0; k < pings; ++k)
          sonar.ping(t0 + model::kNsPerSecond + k * 20'000'000LL, nav, ping, on ? &wc : nullptr);
        const double per_ping = (thread_cpu_s() - r0) / pings;
        (on ? best_on : best_off) = std::min(on ? best_on : best_off, per_ping);
        if (on) samples = wc.total_samples();
      }
    }
    const double interval_s = sonar.next_ping_interval_s();
    std::printf("water column: %zu beams x %zu samples (%.0f Hz), %.2f MB/ping as int16 (%.2f MB as "
                "#MWC 8-bit amplitude)\n",
                wc.beams.size(), wc.beams.empty() ? 0U : static_cast<std::size_t>(wc.beams.front().num_samples),
                static_cast<double>(wc.sample_rate_hz), 2e-6 * static_cast<double>(samples),
                1e-6 * static_cast<double>(samples));
    std::printf("min of 5: %.3f ms CPU per ping without, %.3f ms with (water column %.3f ms); at the "
                "physics-limited interval %.4f s (%.1f Hz): %.1f %% of one core with, %.1f %% without; "
                "%.1f MB/s of 8-bit samples\n",
                1e3 * best_off, 1e3 * best_on, 1e3 * (best_on - best_off), interval_s,
                1.0 / interval_s, 100.0 * best_on / interval_s, 100.0 * best_off / interval_s,
                1e-6 * static_cast<double>(samples) / interval_s);
  }
  std::printf("preset %s: %d beams x %d rays, depth %.0f m, svp %s (%zu points)\n",
              cfg.preset.model_name.c_str(), cfg.preset.beams_per_swath, rays, depth_m,
              svp_kind.c_str(), svp.depth_m().size());
  std::printf("%.3f ms CPU per ping (%.3f us per ray), %.1f %% valid; at %.0f Hz: %.1f %% of one core\n",
              ms, 1e3 * ms / (cfg.preset.beams_per_swath * rays),
              100.0 * static_cast<double>(valid) / (pings * cfg.preset.beams_per_swath), rate_hz,
              ms * rate_hz / 10.0);
  std::size_t reasons[8] = {};
  for (const model::Sounding& s : ping.soundings) ++reasons[static_cast<int>(s.invalid_reason) & 7];
  std::printf("last ping by reason: none %zu, no_bottom %zu, hole %zu, refracted %zu, out_of_grid %zu, "
              "out_of_range %zu, low_snr %zu, nav_invalid %zu\n",
              reasons[0], reasons[1], reasons[2], reasons[3], reasons[4], reasons[5], reasons[6], reasons[7]);
  return 0;
}
