// Steady state: after the first pings, Sonar::ping allocates nothing (counted by replacing the
// global operator new in this test executable), and the engine's HASRM gives the same
// sub-millimetre flat-seabed result as the independent flat tracer.

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include "src/core/hasrm.hpp"
#include "src/core/synthetic_terrain.hpp"
#include "src/geo/terrain.hpp"
#include "src/sim/sonar.hpp"
#include "tests/sim/sim_fixtures.hpp"
#include "tests/test_data.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// The replaced global operator new/delete pair is malloc/free; GCC cannot see that they match
// once inlined into callers.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace mbemu;

namespace {
constexpr model::UtcNs kT0 = 1'700'000'000LL * model::kNsPerSecond;

sim::SonarConfig noisy_config() {
  sim::SonarConfig c;
  c.preset = test::test_preset(101, 65.0, 9, sim::DetectionMode::automatic);
  c.installation = test::plain_installation();
  c.installation.rx.x_m = 1.0;
  c.installation.rx.z_m = 2.0;
  c.errors.roll_deg.white_sigma = 0.02;
  c.errors.heading_deg.gauss_markov_sigma = 0.05;
  c.errors.twtt_noise_scale = 1.0;
  c.errors.speckle = true;
  return c;
}

long allocations_of_pings(sim::Sonar& sonar, const sim::NavBuffer& nav, model::Ping& ping) {
  for (int k = 0; k < 3; ++k) sonar.ping(kT0 + model::kNsPerSecond + k * 100'000'000LL, nav, ping);
  const long before = g_allocations.load();
  for (int k = 3; k < 20; ++k) sonar.ping(kT0 + model::kNsPerSecond + k * 100'000'000LL, nav, ping);
  return g_allocations.load() - before;
}
}  // namespace

TEST_CASE("A ping allocates nothing in steady state", "[sim]") {
  auto field = test::flat_field(80.0);
  auto terrain = test::place(field);
  auto tracer = std::make_shared<test::FlatTracer>(80.0, field);
  sim::NavBuffer nav;
  test::fill_track(nav, *terrain, kT0, 10.0, 2.0, [](double t) { return std::sin(t); });
  sim::Sonar sonar(noisy_config(), tracer, terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  CHECK(allocations_of_pings(sonar, nav, ping) == 0);
  CHECK(ping.valid_soundings() == 101);
}

TEST_CASE("A ping over HASRM allocates nothing in steady state", "[sim]") {
  core::GridSpec g;
  g.rows_north = g.cols_east = 201;
  g.cell_m = 5.0;
  g.x0_m = g.y0_m = -500.0;
  auto field = std::make_shared<const core::HeightField>(core::rough_terrain(g, 80.0, 5.0, 3));
  auto terrain = test::place(field);
  auto tracer = std::make_shared<core::HasrmTracer>(field);
  sim::NavBuffer nav;
  test::fill_track(nav, *terrain, kT0, 10.0, 2.0, [](double t) { return std::sin(t); });
  sim::Sonar sonar(noisy_config(), tracer, terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  CHECK(allocations_of_pings(sonar, nav, ping) == 0);
}

TEST_CASE("Over HASRM a centre ray measures a flat seabed to under 1 mm", "[sim]") {
  core::GridSpec g;
  g.rows_north = g.cols_east = 401;
  g.cell_m = 5.0;
  g.x0_m = g.y0_m = -1000.0;
  auto field = std::make_shared<const core::HeightField>(core::flat_terrain(g, 150.0));
  auto terrain = test::place(field);
  auto tracer = std::make_shared<core::HasrmTracer>(field);
  sim::NavBuffer nav;
  test::fill_track(nav, *terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  sim::SonarConfig c;
  c.preset = test::test_preset(81, 70.0, 1);
  c.installation = test::plain_installation();
  const std::vector<double> z{0.0, 50.0, 400.0};
  const std::vector<double> v{1510.0, 1490.0, 1495.0};
  sim::Sonar sonar(c, tracer, terrain, core::SvpLayers(z, v));
  model::Ping ping;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, nav, ping) == sim::PingStatus::ok);
  REQUIRE(ping.valid_soundings() == 81);
  for (std::size_t b = 0; b < ping.soundings.size(); ++b) {
    CHECK(std::fabs(static_cast<double>(ping.soundings[b].z_m) - 150.0) < 1e-3);
    CHECK(std::fabs(static_cast<double>(ping.soundings[b].y_m) - sonar.last_truth()[b].p_surface.y()) < 1e-3);
  }
}

TEST_CASE("The incidence angle on a sloping seabed is the beam angle plus the slope", "[sim]") {
  core::GridSpec g;
  g.rows_north = g.cols_east = 401;
  g.cell_m = 5.0;
  g.x0_m = g.y0_m = -1000.0;
  const double slope = 0.1;  // deepening towards the east (starboard of a vessel heading north)
  auto field = std::make_shared<const core::HeightField>(core::slope_terrain(g, 150.0, 0.0, slope));
  auto terrain = test::place(field);
  auto tracer = std::make_shared<core::HasrmTracer>(field);
  sim::NavBuffer nav;
  test::fill_track(nav, *terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  sim::SonarConfig c;
  c.preset = test::test_preset(21, 60.0, 1);
  c.installation = test::plain_installation();
  sim::Sonar sonar(c, tracer, terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, nav, ping) == sim::PingStatus::ok);
  const double alpha_deg = sim::rad2deg(std::atan(slope));
  for (const model::Sounding& s : ping.soundings) {
    REQUIRE(s.valid());
    const double beta_deg = static_cast<double>(s.beam_angle_re_vertical_deg);
    CHECK(static_cast<double>(s.incidence_angle_deg) == Approx(std::fabs(beta_deg + alpha_deg)).margin(1e-3));
  }
}

TEST_CASE("Over a real survey grid the sonar's soundings lie on the terrain, holes stay holes",
          "[sim]") {
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  auto terrain = std::make_shared<const geo::Terrain>(geo::load_terrain(bag.string()));
  const core::HeightField& f = terrain->height_field();
  auto tracer = std::make_shared<core::HasrmTracer>(terrain->shared_height_field());
  // Vessel over the grid's centre, heading north, level; no errors, centre rays.
  const double xc = f.x0_m() + 0.5 * f.cell_m() * static_cast<double>(f.rows() - 1);
  const double yc = f.y0_m() + 0.5 * f.cell_m() * static_cast<double>(f.cols() - 1);
  const std::vector<double> z{0.0, 20.0, 60.0};
  const std::vector<double> c{1462.0, 1445.0, 1443.0};
  sim::SonarConfig cfg;
  cfg.preset = test::test_preset(201, 70.0, 1);
  cfg.installation = test::plain_installation();
  sim::Sonar sonar(cfg, tracer, terrain, core::SvpLayers(z, c));
  std::size_t valid = 0, holes = 0;
  for (int line = 0; line < 6; ++line) {
    const double x = xc + 400.0 * (line - 3);
    sim::NavBuffer nav;
    for (int k = 0; k <= 40; ++k) {
      const model::UtcNs t = kT0 + k * 50'000'000LL;
      const Eigen::Vector2d ll = terrain->to_geo(x, yc);
      model::PositionSample p;
      p.t_utc_ns = t;
      p.lat_deg = ll.x();
      p.lon_deg = ll.y();
      nav.push(p);
      model::AttitudeSample a;
      a.t_utc_ns = t;
      a.heading_deg = terrain->convergence_deg(x, yc);  // grid north
      nav.push(a);
    }
    model::Ping ping;
    sonar.ping(kT0 + model::kNsPerSecond, nav, ping);
    for (std::size_t b = 0; b < ping.soundings.size(); ++b) {
      const model::Sounding& s = ping.soundings[b];
      if (s.valid()) {
        ++valid;
        // The measured point, back in the grid frame (heading = grid north: x forward = north).
        const double d = f.depth_at(x + static_cast<double>(s.x_m), yc + static_cast<double>(s.y_m));
        CHECK(static_cast<double>(s.z_m) == Approx(d).margin(1e-3));
      } else {
        CHECK((s.invalid_reason == model::InvalidReason::hole ||
               s.invalid_reason == model::InvalidReason::out_of_grid));
        holes += s.invalid_reason == model::InvalidReason::hole ? 1 : 0;
      }
    }
  }
  // The grid is about half no-data: both kinds of beams occur.
  CHECK(valid > 100);
  CHECK(holes > 10);
}
