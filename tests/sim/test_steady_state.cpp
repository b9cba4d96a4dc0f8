// Steady state: after the first pings, Sonar::ping allocates nothing (counted by replacing the
// global operator new in this test executable), and the engine's HASRM gives the same
// sub-millimetre flat-seabed result as the independent flat tracer.

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include "src/core/hasrm.hpp"
#include "src/core/synthetic_terrain.hpp"
#include "src/sim/sonar.hpp"
#include "tests/sim/sim_fixtures.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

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
