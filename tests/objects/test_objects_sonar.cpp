// The sonar over objects: soundings against the analytic geometry of a box on a flat seabed.

#include <catch2/catch.hpp>

#include <cmath>

#include "src/core/hasrm.hpp"
#include "src/sim/acoustics.hpp"
#include "src/sim/sonar.hpp"
#include "tests/objects/objects_fixtures.hpp"
#include "tests/sim/sim_fixtures.hpp"

using namespace mbemu;

namespace {

constexpr model::UtcNs kT0 = 1'700'000'000LL * model::kNsPerSecond;

double dbl(float v) { return static_cast<double>(v); }

sim::SonarConfig error_free(const sim::SonarPreset& p) {
  sim::SonarConfig c;
  c.preset = p;
  c.installation = test::plain_installation();
  c.seed = 3;
  return c;
}

}  // namespace

TEST_CASE("An error-free sonar over a box on a flat seabed sounds its top and side to 1 cm",
          "[sim]") {
  // Flat 50 m seabed; a box 20 m long (north), 10 m wide (east 5..15), 3 m high under the
  // starboard swath of a vessel at the origin heading north.
  const auto field = test::field_of([](double, double) { return 50.0; }, 400.0, 2.0);
  const test::ObjectScene s(field, test::scene_of(
      "    - {name: c1, box_m: [20, 10, 3], x_north_m: 0, y_east_m: 10, heading_deg: 0}\n"));
  sim::NavBuffer nav;
  test::fill_track(nav, *s.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  sim::Sonar sonar(error_free(test::test_preset(201, 45.0, 1)), s.scene, s.terrain,
                   core::SvpLayers::constant(1500.0));
  model::Ping ping;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, nav, ping) == sim::PingStatus::ok);
  REQUIRE(ping.valid_soundings() == 201);
  int top = 0, side = 0, seabed = 0;
  for (const model::Sounding& snd : ping.soundings) {
    const double tan_b = std::tan(static_cast<double>(snd.beam_angle_re_vertical_deg) * M_PI / 180.0);
    // The straight ray from the reference point at the surface: y = z tan(beta).
    double y_m = 0.0, z_m = 0.0;
    if (47.0 * tan_b > 5.0 + 0.05 && 47.0 * tan_b < 15.0 - 0.05) {
      z_m = 47.0;  // the top
      y_m = z_m * tan_b;
      ++top;
    } else if (47.0 * tan_b < 5.0 - 0.05 && 50.0 * tan_b > 5.0 + 0.05) {
      y_m = 5.0;  // the near side wall
      z_m = y_m / tan_b;
      ++side;
    } else if (50.0 * tan_b < 5.0 - 0.05 || 47.0 * tan_b > 15.0 + 0.05) {
      z_m = 50.0;  // the seabed beside it
      y_m = z_m * tan_b;
      ++seabed;
    } else {
      continue;  // within 5 cm of an edge
    }
    INFO("beam angle " << snd.beam_angle_re_vertical_deg);
    // Backscatter: the object's class (steel) on it, the preset's seabed beside it; incidence
    // on the flat top and seabed = the ray's angle, on the side wall its complement.
    const double beta = std::atan(tan_b);
    const sim::BackscatterClass law =
        sim::surface_backscatter(z_m == 50.0 ? 0 : sim::surface_class_of("steel"), sonar.config().preset);
    const double inc = y_m == 5.0 ? M_PI / 2.0 - beta : beta;
    CHECK(dbl(snd.reflectivity_db) ==
          Approx(sim::backscatter_db(inc, law.bs_normal_db, law.bs_oblique_db,
                                     law.specular_width_deg * M_PI / 180.0)).margin(0.01));
    CHECK(std::abs(dbl(snd.x_m)) < 0.01);
    CHECK(std::abs(dbl(snd.y_m) - y_m) < 0.01);
    CHECK(std::abs(dbl(snd.z_m) - z_m) < 0.01);
  }
  CHECK(top > 10);
  CHECK(side >= 1);
  CHECK(seabed > 100);
}
