// The BVH against a brute-force loop over all triangles, and the fixed-step BVH + AABB tracer's
// structure (20 m steps, the D_limit rule, statuses).

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "src/core/bvh.hpp"
#include "src/core/fixed_step.hpp"
#include "src/core/moller_trumbore.hpp"
#include "src/core/synthetic_terrain.hpp"
#include "src/core/triangle_mesh.hpp"
#include "tests/core/reference_tracer.hpp"
#include "tests/core/test_dasrm_cases.hpp"
#include "tests/core/test_mesh_reference.hpp"

using namespace mbemu::core;
using namespace mbemu::test;
using Eigen::Vector3d;

namespace {

/// A rough terrain plus a cloud of random triangles above it: a mesh with overlapping boxes.
TriangleMesh test_mesh(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> Z(90.0F, 110.0F);
  const std::size_t n = 30;
  std::vector<float> z(n * n);
  for (auto& d : z) d = Z(rng);
  TriangleMesh mesh = TriangleMesh::from_height_field(HeightField(n, n, 0.0, 0.0, 10.0, z));
  std::uniform_real_distribution<double> P(0.0, 290.0);
  std::uniform_real_distribution<double> D(-8.0, 8.0);
  std::vector<Vector3d> v;
  std::vector<TriangleIndices> t;
  for (std::uint32_t k = 0; k < 300; ++k) {
    const Vector3d c(P(rng), P(rng), 40.0 + 0.2 * P(rng));
    v.push_back(c + Vector3d(D(rng), D(rng), D(rng)));
    v.push_back(c + Vector3d(D(rng), D(rng), D(rng)));
    v.push_back(c + Vector3d(D(rng), D(rng), D(rng)));
    t.push_back({3 * k, 3 * k + 1, 3 * k + 2});
  }
  mesh.append(TriangleMesh(std::move(v), std::move(t)));
  return mesh;
}

bool brute_force(const TriangleMesh& mesh, const Vector3d& o, const Vector3d& d, double t_max,
                 double& best_t) {
  best_t = std::numeric_limits<double>::infinity();
  for (std::uint32_t t = 0; t < mesh.triangle_count(); ++t) {
    TriangleHit h;
    if (moller_trumbore(o, d, mesh.vertex(t, 0), mesh.vertex(t, 1), mesh.vertex(t, 2), t_max, h))
      best_t = std::min(best_t, h.t);
  }
  return std::isfinite(best_t);
}

}  // namespace

TEST_CASE("The BVH finds the same nearest hit as a loop over all triangles", "[core]") {
  const TriangleMesh mesh = test_mesh(5);
  const Bvh bvh(mesh);
  CHECK(bvh.depth() < Bvh::kMaxDepth);
  CHECK(bvh.bounds().lo.isApprox(mesh.bounds_lo()));
  CHECK(bvh.bounds().hi.isApprox(mesh.bounds_hi()));
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> P(-20.0, 310.0);
  std::uniform_real_distribution<double> Z(0.0, 130.0);
  std::uniform_real_distribution<double> L(1.0, 150.0);
  int hits = 0;
  int misses = 0;
  for (int k = 0; k < 3000; ++k) {
    const Vector3d o(P(rng), P(rng), Z(rng));
    Vector3d d(P(rng) - 150.0, P(rng) - 150.0, Z(rng) - 65.0);
    d = d.normalized() * L(rng);
    // Some exactly axis-aligned directions (zero components in the slab test).
    if (k % 10 == 0) d = Vector3d(0.0, 0.0, L(rng));
    if (k % 10 == 1) d = Vector3d(L(rng), 0.0, 0.0);
    double expected_t = 0.0;
    const bool expected = brute_force(mesh, o, d, 1.0, expected_t);
    BvhHit h;
    const bool got = bvh.intersect(o, d, 1.0, h);
    REQUIRE(got == expected);
    if (got) {
      CHECK(h.t == Approx(expected_t).margin(1e-12));
      ++hits;
    } else {
      ++misses;
    }
  }
  CHECK(hits > 300);
  CHECK(misses > 300);
}

TEST_CASE("An empty BVH finds nothing", "[core]") {
  const TriangleMesh empty;
  const Bvh bvh(empty);
  BvhHit h;
  CHECK_FALSE(bvh.intersect(Vector3d::Zero(), Vector3d::UnitZ(), 1.0, h));
  CHECK(bvh.node_count() == 0);
}

TEST_CASE("The point-to-box distance of the D_limit rule", "[core]") {
  Aabb box;
  box.lo = Vector3d(0, 0, 100);
  box.hi = Vector3d(10, 20, 110);
  CHECK(box.distance_m({5, 5, 105}) == 0.0);
  CHECK(box.distance_m({5, 5, 40}) == Approx(60.0));
  CHECK(box.distance_m({13, 24, 110}) == Approx(5.0));
}

TEST_CASE("The fixed-step BVH caster finds every hit the references find, within its chord "
          "error", "[core]") {
  // The caster reports the hit on a 20 m chord of the arc. The chord sags from the arc by at
  // most L^2 kappa / 8 (kappa = p |g|, the arc's curvature), and on a surface met at grazing
  // angle psi that moves the hit by at most sag / sin(psi): that is the tolerance, per ray.
  for (const TerrainCase& terrain : baseline_terrains()) {
    const HeightField& f = *terrain.field;
    double z_min = 1e9;
    double z_max = -1e9;
    for (float z : f.nodes()) {
      z_min = std::min(z_min, static_cast<double>(z));
      z_max = std::max(z_max, static_cast<double>(z));
    }
    const FixedStepBvhTracer bvh(terrain.field);
    CHECK(bvh.step_m() == 20.0);
    auto scratch = bvh.make_scratch();
    for (const SvpCase& svp : baseline_svps()) {
      const double g_max = max_gradient_per_s(svp.svp, z_min - 20.0, z_max);
      double worst_m = 0.0;
      int hits = 0;
      for (const RayLaunch& ray : baseline_fan(f)) {
        INFO(terrain.name << ", " << svp.name);
        const Hit want = terrain.cell_planar ? reference_trace(f, svp.svp, ray)
                                             : triangulated_reference(f, svp.svp, ray);
        const Hit got = bvh.trace(ray, svp.svp, *scratch);
        REQUIRE(static_cast<int>(got.status) == static_cast<int>(want.status));
        if (!want.ok()) continue;
        ++hits;
        // Grazing angle from the ray's direction at the hit and the surface normal (central
        // differences of the triangulated depth over 5 cm).
        const Vector3d dir = ray.dir_ned.normalized();
        const double az = std::atan2(dir.y(), dir.x());
        const Vector3d u(std::sin(want.theta.rad()) * std::cos(az),
                         std::sin(want.theta.rad()) * std::sin(az), std::cos(want.theta.rad()));
        HitStatus st = HitStatus::hit;
        const double e = 0.05;
        const double x = want.p_ned.x();
        const double y = want.p_ned.y();
        const double dzdx = (triangulated_depth(f, x + e, y, st) - triangulated_depth(f, x - e, y, st)) / (2 * e);
        const double dzdy = (triangulated_depth(f, x, y + e, st) - triangulated_depth(f, x, y - e, st)) / (2 * e);
        const Vector3d n = Vector3d(-dzdx, -dzdy, 1.0).normalized();
        const double sin_psi = std::max(std::abs(u.dot(n)), 0.1);
        const double p = std::sin(std::atan2(std::hypot(dir.x(), dir.y()), dir.z())) /
                         svp.svp.speed_at(ray.p0_ned.z());
        const double sag_m = 20.0 * 20.0 * p * g_max / 8.0;
        const double err_m = (got.p_ned - want.p_ned).norm();
        worst_m = std::max(worst_m, err_m);
        CHECK(err_m <= sag_m / sin_psi + 1e-6);
        // Travel time: that error at the local sound speed, plus the error of interpolating t
        // linearly along the step while 1/c changes (at most L^2 |g| / (8 c^2)).
        const double c_min = 1400.0;
        CHECK(std::abs(got.t_oneway_s - want.t_oneway_s) <=
              (sag_m / sin_psi + 1e-6) / c_min + 20.0 * 20.0 * g_max / (8.0 * c_min * c_min) +
                  1e-9 * want.t_oneway_s);
      }
      CHECK(hits >= 20);
      INFO(terrain.name << ", " << svp.name << ": worst position error " << worst_m << " m");
      CHECK(worst_m < 0.05);
    }
  }
}

TEST_CASE("The fixed-step BVH caster reports holes, rays leaving the grid and turning rays as "
          "the reference does", "[core]") {
  StatusCase sc = status_case();
  const FixedStepBvhTracer bvh(sc.field);
  auto scratch = bvh.make_scratch();
  int seen[4] = {0, 0, 0, 0};
  for (const RayLaunch& ray : sc.rays) {
    const Hit want = reference_trace(*sc.field, sc.svp, ray);
    const Hit got = bvh.trace(ray, sc.svp, *scratch);
    REQUIRE(static_cast<int>(got.status) == static_cast<int>(want.status));
    ++seen[static_cast<int>(want.status)];
  }
  for (int k = 0; k < 4; ++k) CHECK(seen[k] > 0);
}

TEST_CASE("The fixed-step caster skips the water column far from the scene box", "[core]") {
  // D_limit rule: on a flat seabed at 1000 m, a vertical ray walks 50 steps of 20 m but queries
  // the BVH only on the one step that starts within D_limit = 20 m of the box (the box is the
  // seabed plane itself).
  GridSpec grid;
  grid.rows_north = 21;
  grid.cols_east = 21;
  const FixedStepBvhTracer bvh(std::make_shared<const HeightField>(flat_terrain(grid, 1000.0)));
  auto scratch = bvh.make_scratch();
  RayLaunch ray;
  ray.p0_ned = Vector3d(100.0, 100.0, 0.0);
  const Hit h = bvh.trace(ray, SvpLayers::constant(1500.0), *scratch);
  REQUIRE(h.ok());
  CHECK(h.p_ned.z() == Approx(1000.0).margin(1e-9));
  const auto& fs = static_cast<const FixedStepScratch&>(*scratch);
  CHECK(fs.steps == 50);
  CHECK(fs.bvh_queries == 1);  // only the step starting at 980 m, 20 m = D_limit from the box
  CHECK_THROWS_AS(FixedStepBvhTracer(TriangleMesh(), 0.0), std::invalid_argument);
}
