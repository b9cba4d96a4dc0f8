// DASRM against analytic answers and the dense references, on the engine's terrain families.
//
// DASRM intersects the *triangulated* seabed, HASRM and the engine's reference the *bilinear*
// one. Where every cell is planar (flat, slope; the canyon wall and the thin ridge vary along one
// axis only, so z00 + z11 - z01 - z10 = 0 in every cell) the two surfaces are the same and DASRM
// is compared with the engine's independent reference. On curved terrain (rough relief, the
// Gaussian seamount) it is compared with a dense reference marched on the triangles
// (test_mesh_reference.hpp), and its hits are checked to lie on the triangles and within the
// bilinear/triangle gap (|z00 + z11 - z01 - z10| / 4 per cell) of the bilinear surface.

#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "src/core/dasrm.hpp"
#include "src/core/fixed_step.hpp"
#include "src/core/synthetic_svp.hpp"
#include "src/core/synthetic_terrain.hpp"
#include "src/core/tracer_factory.hpp"
#include "tests/core/reference_tracer.hpp"
#include "tests/core/test_dasrm_cases.hpp"
#include "tests/core/test_mesh_reference.hpp"

using namespace mbemu::core;
using namespace mbemu::test;
using Eigen::Vector3d;

namespace {
constexpr double kPi = std::numbers::pi;
}  // namespace

TEST_CASE("DASRM agrees with the dense references to 1 cm and 1e-6 of travel time on every "
          "terrain family", "[core]") {
  const auto svps = baseline_svps();
  for (const TerrainCase& terrain : baseline_terrains()) {
    const DasrmTracer dasrm(terrain.field);
    auto scratch = dasrm.make_scratch();
    for (const SvpCase& svp : svps) {
      int hits = 0;
      const auto rays = baseline_fan(*terrain.field);
      for (std::size_t k = 0; k < rays.size(); ++k) {
        INFO(terrain.name << ", " << svp.name << ", ray " << k);
        const Hit want = terrain.cell_planar ? reference_trace(*terrain.field, svp.svp, rays[k])
                                             : triangulated_reference(*terrain.field, svp.svp, rays[k]);
        const Hit got = dasrm.trace(rays[k], svp.svp, *scratch);
        REQUIRE(static_cast<int>(got.status) == static_cast<int>(want.status));
        if (!want.ok()) continue;
        ++hits;
        CHECK((got.p_ned - want.p_ned).norm() < 0.01);
        CHECK(std::abs(got.t_oneway_s - want.t_oneway_s) < 1e-6 * want.t_oneway_s);
        CHECK(std::abs(got.path_m - want.path_m) < 0.01);
        CHECK(std::abs(got.theta.rad() - want.theta.rad()) < 1e-5);
      }
      INFO(terrain.name << ", " << svp.name);
      CHECK(hits >= 20);
    }
  }
}

TEST_CASE("The triangulated-surface reference agrees with the engine's reference where the "
          "surfaces coincide", "[core]") {
  // Validates the reference used on curved terrain against the fully independent one.
  const SvpLayers svp = munk_svp(51, 5000.0);
  for (const TerrainCase& terrain : baseline_terrains()) {
    if (!terrain.cell_planar) continue;
    const auto rays = baseline_fan(*terrain.field);
    for (std::size_t k = 0; k < rays.size(); k += 3) {
      INFO(terrain.name << ", ray " << k);
      const Hit a = reference_trace(*terrain.field, svp, rays[k]);
      const Hit b = triangulated_reference(*terrain.field, svp, rays[k]);
      REQUIRE(static_cast<int>(a.status) == static_cast<int>(b.status));
      if (!a.ok()) continue;
      CHECK((a.p_ned - b.p_ned).norm() < 1e-3);
      CHECK(std::abs(a.t_oneway_s - b.t_oneway_s) < 1e-7 * a.t_oneway_s);
    }
  }
}

TEST_CASE("On curved terrain DASRM hits lie on the triangles, within the bilinear gap", "[core]") {
  const SvpLayers svp = thermocline_svp(3000.0);
  for (const TerrainCase& terrain : baseline_terrains()) {
    if (terrain.cell_planar) continue;
    const HeightField& f = *terrain.field;
    double gap_m = 0.0;
    for (std::size_t i = 0; i + 1 < f.rows(); ++i)
      for (std::size_t j = 0; j + 1 < f.cols(); ++j) {
        auto z = [&](std::size_t a, std::size_t b) { return static_cast<double>(f.node(a, b)); };
        const double twist = z(i, j) + z(i + 1, j + 1) - z(i + 1, j) - z(i, j + 1);
        gap_m = std::max(gap_m, 0.25 * std::abs(twist));
      }
    const DasrmTracer dasrm(terrain.field);
    auto scratch = dasrm.make_scratch();
    int hits = 0;
    for (const RayLaunch& ray : baseline_fan(f)) {
      const Hit h = dasrm.trace(ray, svp, *scratch);
      if (!h.ok()) continue;
      ++hits;
      HitStatus st = HitStatus::hit;
      INFO(terrain.name);
      CHECK(h.p_ned.z() == Approx(triangulated_depth(f, h.p_ned.x(), h.p_ned.y(), st)).margin(1e-6));
      CHECK(std::abs(h.p_ned.z() - f.depth_at(h.p_ned.x(), h.p_ned.y())) <= gap_m + 1e-6);
    }
    CHECK(hits > 20);
  }
}

TEST_CASE("DASRM in isovelocity water follows straight lines to a flat seabed", "[core]") {
  GridSpec grid;
  grid.rows_north = 101;
  grid.cols_east = 101;
  const auto field = std::make_shared<const HeightField>(flat_terrain(grid, 200.0));
  const DasrmTracer dasrm(field);
  auto scratch = dasrm.make_scratch();
  const SvpLayers svp = SvpLayers::constant(1500.0);
  const Vector3d p0(500.0, 500.0, 10.0);
  for (const double theta_deg : {0.0, 10.0, 30.0, 45.0, 60.0, 66.0}) {
    for (const double az_deg : {0.0, 33.0, 90.0, 200.0}) {
      const double th = theta_deg * kPi / 180.0;
      const double az = az_deg * kPi / 180.0;
      RayLaunch ray;
      ray.p0_ned = p0;
      ray.dir_ned = Vector3d(std::sin(th) * std::cos(az), std::sin(th) * std::sin(az), std::cos(th));
      const Hit h = dasrm.trace(ray, svp, *scratch);
      INFO(theta_deg << " deg, azimuth " << az_deg);
      REQUIRE(h.ok());
      const double range = 190.0 / std::cos(th);
      const Vector3d want = p0 + range * ray.dir_ned;
      CHECK((h.p_ned - want).norm() < 1e-6);
      CHECK(h.path_m == Approx(range).epsilon(1e-9));
      CHECK(h.t_oneway_s == Approx(range / 1500.0).epsilon(1e-9));
      CHECK(h.theta.rad() == Approx(th).margin(1e-9));
    }
  }
}

TEST_CASE("DASRM in one constant-gradient layer follows a circular arc", "[core]") {
  // c = 1480 + 0.05 z from 0 to 1000 m: Snell p = sin(theta0)/c0; at depth z:
  // h = (cos theta0 - cos theta) / (p g), t = ln(tan(theta/2) / tan(theta0/2)) / g.
  const std::vector<double> depth = {0.0, 1000.0};
  const std::vector<double> speed = {1480.0, 1530.0};
  const SvpLayers svp(depth, speed);
  GridSpec grid;
  grid.rows_north = 201;
  grid.cols_east = 201;
  const auto field = std::make_shared<const HeightField>(flat_terrain(grid, 400.0));
  const DasrmTracer dasrm(field);
  auto scratch = dasrm.make_scratch();
  const double g = 0.05;
  for (const double theta_deg : {5.0, 25.0, 45.0, 55.0}) {
    const double th0 = theta_deg * kPi / 180.0;
    RayLaunch ray;
    ray.p0_ned = Vector3d(1000.0, 1000.0, 0.0);
    ray.dir_ned = Vector3d(0.0, std::sin(th0), std::cos(th0));
    const double p = std::sin(th0) / 1480.0;
    const double c = 1480.0 + g * 400.0;
    const double th = std::asin(p * c);
    const double h_want = (std::cos(th0) - std::cos(th)) / (p * g);
    const double t_want = std::log(std::tan(th / 2.0) / std::tan(th0 / 2.0)) / g;
    const Hit h = dasrm.trace(ray, svp, *scratch);
    INFO(theta_deg << " deg");
    REQUIRE(h.ok());
    CHECK(h.p_ned.z() == Approx(400.0).margin(1e-6));
    CHECK(h.p_ned.y() - 1000.0 == Approx(h_want).margin(1e-5));
    CHECK(h.t_oneway_s == Approx(t_want).epsilon(1e-9));
    CHECK(h.theta.rad() == Approx(th).margin(1e-9));
  }
}

TEST_CASE("DASRM reports holes, rays leaving the grid and turning rays as the reference does",
          "[core]") {
  StatusCase sc = status_case();
  const DasrmTracer dasrm(sc.field);
  auto scratch = dasrm.make_scratch();
  int seen[4] = {0, 0, 0, 0};
  for (const RayLaunch& ray : sc.rays) {
    const Hit want = reference_trace(*sc.field, sc.svp, ray);
    const Hit got = dasrm.trace(ray, sc.svp, *scratch);
    REQUIRE(static_cast<int>(got.status) == static_cast<int>(want.status));
    ++seen[static_cast<int>(want.status)];
    if (got.ok()) CHECK((got.p_ned - want.p_ned).norm() < 0.01);
    if (!got.ok()) CHECK(std::isnan(got.t_oneway_s));
  }
  CHECK(seen[static_cast<int>(HitStatus::hit)] > 0);
  CHECK(seen[static_cast<int>(HitStatus::turned)] > 0);
  CHECK(seen[static_cast<int>(HitStatus::out_of_grid)] > 0);
  CHECK(seen[static_cast<int>(HitStatus::hole)] > 0);
}

TEST_CASE("DASRM's D_limit is the longest triangle edge and its near chord half of it", "[core]") {
  GridSpec grid;
  grid.rows_north = 11;
  grid.cols_east = 11;
  grid.cell_m = 10.0;
  const DasrmTracer dasrm(std::make_shared<const HeightField>(flat_terrain(grid, 50.0)));
  CHECK(dasrm.d_limit_m() == Approx(10.0 * std::sqrt(2.0)));
  CHECK(dasrm.near_chord_m() == Approx(5.0 * std::sqrt(2.0)));
  CHECK(std::string(dasrm.name()) == "dasrm");
  CHECK_THROWS_AS(DasrmTracer(std::shared_ptr<const HeightField>()), std::invalid_argument);
}

TEST_CASE("DASRM's approximate far-phase search changes no result", "[core]") {
  const SvpLayers svp = munk_svp(51, 5000.0);
  DasrmOptions exact;
  exact.kd_eps = 0.0;
  for (const TerrainCase& terrain : baseline_terrains()) {
    const DasrmTracer fast(terrain.field);
    const DasrmTracer slow(terrain.field, exact);
    auto a = fast.make_scratch();
    auto b = slow.make_scratch();
    for (const RayLaunch& ray : baseline_fan(*terrain.field)) {
      const Hit x = fast.trace(ray, svp, *a);
      const Hit y = slow.trace(ray, svp, *b);
      INFO(terrain.name);
      REQUIRE(static_cast<int>(x.status) == static_cast<int>(y.status));
      if (x.ok()) CHECK((x.p_ned - y.p_ned).norm() < 1e-6);
    }
  }
}

TEST_CASE("The baselines report a ray that starts below the seabed as a hit at its start, as the "
          "references do", "[core]") {
  GridSpec grid;
  grid.rows_north = 41;
  grid.cols_east = 41;
  const auto field = std::make_shared<const HeightField>(rough_terrain(grid, 60.0, 5.0, 9));
  const SvpLayers svp = munk_svp(51, 5000.0);
  const DasrmTracer dasrm(field);
  const FixedStepBvhTracer bvh(field);
  auto sd = dasrm.make_scratch();
  auto sb = bvh.make_scratch();
  int below = 0;
  int above = 0;
  for (int k = 0; k < 40; ++k) {
    RayLaunch ray;
    ray.p0_ned = Vector3d(37.0 + 8.3 * k, 300.0 - 5.1 * k, 52.0 + 0.4 * k);
    ray.dir_ned = Vector3d(0.3, -0.2, 1.0);
    const Hit want = triangulated_reference(*field, svp, ray);
    REQUIRE(want.ok());
    (want.path_m == 0.0 ? below : above) += 1;
    for (const Hit& got : {dasrm.trace(ray, svp, *sd), bvh.trace(ray, svp, *sb)}) {
      INFO("ray " << k);
      REQUIRE(got.ok());
      if (want.path_m == 0.0) {
        CHECK(got.path_m == 0.0);
        CHECK(got.t_oneway_s == 0.0);
        CHECK(got.p_ned == ray.p0_ned);
      } else {
        CHECK((got.p_ned - want.p_ned).norm() < 0.01);
      }
    }
  }
  CHECK(below > 5);
  CHECK(above > 5);
}

TEST_CASE("Every method gives the same hits in batches as one ray at a time", "[core]") {
  // trace_batch hands chunks to trace_many, which builds the rays' tables together: the hits
  // must not depend on it (nor on which rays share a bundle), bit for bit.
  GridSpec g;
  g.rows_north = 121;
  g.cols_east = 121;
  const auto field = std::make_shared<const HeightField>(rough_terrain(g, 150.0, 20.0, 3));
  const SvpLayers svp = thermocline_svp();
  std::vector<RayLaunch> rays;
  for (int k = 0; k < 150; ++k) {
    const double theta = (-65.0 + 130.0 * k / 149.0) * kPi / 180.0;
    const double z0 = k % 9 == 0 ? 12.0 : 4.0;  // bundles with two start depths
    rays.push_back({Vector3d(g.centre_x_m(), g.centre_y_m(), z0),
                    Vector3d(0.01 * (k % 3 - 1), std::sin(theta), std::cos(theta))});
  }
  rays[7].dir_ned.z() = -1.0;  // refused launch
  for (const auto method : kTracerMethods) {
    const auto tracer = make_tracer(method, field);
    auto scratch = tracer->make_scratch();
    std::vector<Hit> batch(rays.size());
    trace_batch(*tracer, svp, rays, batch, 2);
    std::size_t hits = 0;
    for (std::size_t k = 0; k < rays.size(); ++k) {
      const Hit one = tracer->trace(rays[k], svp, *scratch);
      INFO(method << " ray " << k);
      REQUIRE(batch[k].status == one.status);
      if (!one.ok()) continue;
      ++hits;
      CHECK(batch[k].p_ned == one.p_ned);
      CHECK(batch[k].t_oneway_s == one.t_oneway_s);
    }
    CHECK(hits > 120);
    CHECK_FALSE(batch[7].ok());
  }
}
