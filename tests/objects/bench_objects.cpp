// bench_objects: CPU cost of sim::Sonar::ping over the bundled wreck (not a test; timing never
// goes into tests). An EM 2040 (its preset's rays per beam) at 52 m over flat terrain with the
// wreck (data/objects/wreck.ply, 96 192 triangles) under the vessel, and far from it (2 km
// along the line), against the same pings with terrain only. CPU time, min of N pings:
// the machine is shared, and the minimum is the least disturbed. Reports the share of one core
// a 50 Hz ping rate needs. Usage: bench_objects [PINGS] [RATE_HZ]

#include <algorithm>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>

#include "src/core/hasrm.hpp"
#include "src/sim/frames.hpp"
#include "src/sim/preset.hpp"
#include "src/sim/scene_objects.hpp"
#include "src/sim/sonar.hpp"
#include "tests/objects/objects_fixtures.hpp"
#include "tests/sim/sim_fixtures.hpp"

using namespace mbemu;

namespace {
/// Process CPU time (s): the benchmark runs one thread (trace_threads = 1, no scene builds).
double thread_cpu_s() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

/// Min-of-N thread CPU seconds of one ping with the vessel at grid north x_m.
double min_ping_s(sim::Sonar& sonar, const geo::Terrain& terrain, double x_m, int pings) {
  constexpr model::UtcNs kT0 = 1'700'000'000LL * model::kNsPerSecond;
  sim::NavBuffer nav;
  for (int k = 0; k <= 40; ++k) {  // 2 s at rest at (x_m, 0), heading north
    model::PositionSample p;
    p.t_utc_ns = kT0 + k * 50'000'000LL;
    const Eigen::Vector2d g = terrain.to_geo(x_m, 0.0);
    p.lat_deg = g.x();
    p.lon_deg = g.y();
    nav.push(p);
    model::AttitudeSample a;
    a.t_utc_ns = p.t_utc_ns;
    nav.push(a);
  }
  model::Ping ping;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < pings; ++i) {
    const double t0 = thread_cpu_s();
    (void)sonar.ping(kT0 + model::kNsPerSecond + i * 1'000'000LL, nav, ping);
    best = std::min(best, thread_cpu_s() - t0);
  }
  return best;
}
}  // namespace

int main(int argc, char** argv) {
  const int pings = argc > 1 ? std::atoi(argv[1]) : 50;
  const double rate_hz = argc > 2 ? std::atof(argv[2]) : 50.0;
  sim::SonarConfig cfg;
  cfg.preset = sim::load_preset(sim::source_config_dir() + "/sonars/em2040.yaml");
  cfg.installation = test::plain_installation();
  const auto field = test::field_of([](double, double) { return 52.0; }, 1500.0, 2.0);
  const auto terrain = test::terrain_of(field);
  const std::string wreck = std::string(MBEMU_REPO_DATA_DIR) + "/objects/wreck.ply";
  const double t_load0 = thread_cpu_s();
  const sim::SceneConfig scene = test::scene_of(
      "    - {name: wreck, mesh_file: " + wreck + ", x_north_m: 0, y_east_m: 0, heading_deg: 35}\n");
  const auto placed = sim::place_all(scene, *terrain);
  const double load_s = thread_cpu_s() - t_load0;
  auto terrain_tracer = std::make_shared<const core::HasrmTracer>(field);
  const core::SvpLayers svp = core::SvpLayers::constant(1500.0);
  sim::Sonar plain(cfg, terrain_tracer, terrain, svp);
  sim::Sonar objects(cfg, sim::make_scene(terrain_tracer, placed), terrain, svp);
  const double over_plain = min_ping_s(plain, *terrain, 0.0, pings);
  const double over_wreck = min_ping_s(objects, *terrain, 0.0, pings);
  const double far_plain = min_ping_s(plain, *terrain, 1000.0, pings);
  const double far_wreck = min_ping_s(objects, *terrain, 1000.0, pings);
  std::printf("wreck: %zu triangles, loaded and placed in %.3f s CPU\n",
              placed[0].tracer->mesh().triangle_count(), load_s);
  std::printf("%d beams x %d rays, min of %d pings (thread CPU):\n", cfg.preset.beams_per_swath,
              cfg.preset.rays_per_beam, pings);
  std::printf("  over the wreck: %.3f ms/ping (terrain only %.3f ms), %.1f %% of a core at %.0f Hz\n",
              1e3 * over_wreck, 1e3 * over_plain, 100.0 * over_wreck * rate_hz, rate_hz);
  std::printf("  1 km from it:   %.3f ms/ping (terrain only %.3f ms), +%.1f %%\n", 1e3 * far_wreck,
              1e3 * far_plain, 100.0 * (far_wreck / far_plain - 1.0));
  return 0;
}
