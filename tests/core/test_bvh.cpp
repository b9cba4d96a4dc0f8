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
#include "src/core/triangle_mesh.hpp"

using namespace mbemu::core;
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
