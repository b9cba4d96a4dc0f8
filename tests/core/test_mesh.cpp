// Moller-Trumbore on analytic triangles, the KD-tree against brute force, and the seabed meshes
// (height-field triangulation, box wreck, pipeline) against hand-computed geometry.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <vector>

#include <Eigen/Dense>

#include "src/core/height_field.hpp"
#include "src/core/kd_tree.hpp"
#include "src/core/moller_trumbore.hpp"
#include "src/core/triangle_mesh.hpp"

using namespace mbemu::core;
using Eigen::Vector3d;

namespace {

const Vector3d kA(0.0, 0.0, 10.0);
const Vector3d kB(10.0, 0.0, 10.0);
const Vector3d kC(0.0, 10.0, 10.0);

bool hits(const Vector3d& o, const Vector3d& d, double t_max, TriangleHit& h) {
  return moller_trumbore(o, d, kA, kB, kC, t_max, h);
}

HeightField flat_field(std::size_t rows, std::size_t cols, double cell_m, float depth_m) {
  return HeightField(rows, cols, 0.0, 0.0, cell_m, std::vector<float>(rows * cols, depth_m));
}

}  // namespace

TEST_CASE("Moller-Trumbore finds a vertical hit with its barycentric weights", "[core]") {
  TriangleHit h;
  REQUIRE(hits({2.0, 3.0, 0.0}, {0.0, 0.0, 1.0}, 100.0, h));
  CHECK(h.t == Approx(10.0).margin(1e-12));
  CHECK(h.u == Approx(0.2).margin(1e-12));  // weight of kB: x / 10
  CHECK(h.v == Approx(0.3).margin(1e-12));  // weight of kC: y / 10
  // A non-normalised oblique direction: t is in units of |dir|. (1, 0.5, 2) * 5 = (5, 2.5, 10).
  REQUIRE(hits({0.0, 0.0, 0.0}, {1.0, 0.5, 2.0}, 100.0, h));
  CHECK(h.t == Approx(5.0).margin(1e-12));
  CHECK(h.u == Approx(0.5).margin(1e-12));
  CHECK(h.v == Approx(0.25).margin(1e-12));
  // Double sided: from below too.
  REQUIRE(hits({2.0, 3.0, 20.0}, {0.0, 0.0, -1.0}, 100.0, h));
  CHECK(h.t == Approx(10.0).margin(1e-12));
}

TEST_CASE("Moller-Trumbore misses outside the triangle, behind the origin and past t_max",
          "[core]") {
  TriangleHit h;
  CHECK_FALSE(hits({8.0, 8.0, 0.0}, {0.0, 0.0, 1.0}, 100.0, h));   // u + v = 1.6
  CHECK_FALSE(hits({-1.0, 3.0, 0.0}, {0.0, 0.0, 1.0}, 100.0, h));  // u < 0
  CHECK_FALSE(hits({3.0, -1.0, 0.0}, {0.0, 0.0, 1.0}, 100.0, h));  // v < 0
  CHECK_FALSE(hits({2.0, 3.0, 20.0}, {0.0, 0.0, 1.0}, 100.0, h));  // plane behind
  CHECK_FALSE(hits({2.0, 3.0, 0.0}, {0.0, 0.0, 1.0}, 9.999, h));   // plane beyond t_max
  CHECK(hits({2.0, 3.0, 0.0}, {0.0, 0.0, 1.0}, 10.0, h));          // exactly at t_max
}

TEST_CASE("Moller-Trumbore counts edges and corners as hits", "[core]") {
  TriangleHit h;
  CHECK(hits({5.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 100.0, h));  // edge A-B
  CHECK(hits({0.0, 5.0, 0.0}, {0.0, 0.0, 1.0}, 100.0, h));  // edge A-C
  CHECK(hits({5.0, 5.0, 0.0}, {0.0, 0.0, 1.0}, 100.0, h));  // edge B-C
  CHECK(h.u + h.v == Approx(1.0).margin(1e-12));
  CHECK(hits({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 100.0, h));   // corner A
  CHECK(hits({10.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 100.0, h));  // corner B
  // A square split along its diagonal: rays along the diagonal hit at least one half.
  const Vector3d d(10.0, 10.0, 10.0);
  for (double s = 0.0; s <= 10.0; s += 0.37) {
    const Vector3d o(s, s, 0.0);
    TriangleHit h1;
    TriangleHit h2;
    const bool a = moller_trumbore(o, {0.0, 0.0, 1.0}, kA, kB, d, 100.0, h1);
    const bool b = moller_trumbore(o, {0.0, 0.0, 1.0}, kA, d, kC, 100.0, h2);
    CHECK((a || b));
  }
}

TEST_CASE("Moller-Trumbore rejects segments parallel to the triangle and degenerate triangles",
          "[core]") {
  TriangleHit h;
  CHECK_FALSE(hits({-5.0, 2.0, 10.0}, {1.0, 0.0, 0.0}, 100.0, h));  // in the plane
  CHECK_FALSE(hits({-5.0, 2.0, 5.0}, {1.0, 1.0, 0.0}, 100.0, h));   // parallel above it
  CHECK_FALSE(moller_trumbore({1.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, kA, kB, kB, 100.0, h));
  CHECK_FALSE(moller_trumbore({1.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, kA, kB, 0.5 * (kA + kB), 100.0, h));
}

TEST_CASE("Moller-Trumbore agrees with a linear solve of the plane and barycentric equations",
          "[core]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-10.0, 10.0);
  int agreed = 0;
  int hit_count = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vector3d a(U(rng), U(rng), U(rng));
    const Vector3d b(U(rng), U(rng), U(rng));
    const Vector3d c(U(rng), U(rng), U(rng));
    const Vector3d o(U(rng), U(rng), U(rng));
    const Vector3d d(U(rng), U(rng), U(rng));
    // o + t d = a + u (b - a) + v (c - a)  <=>  [ -d, b - a, c - a ] (t, u, v) = o - a.
    Eigen::Matrix3d m;
    m << -d, b - a, c - a;
    const Vector3d x = m.colPivHouseholderQr().solve(o - a);
    const double t = x[0];
    const double u = x[1];
    const double v = x[2];
    const double margin = 1e-6;  // skip cases on an edge or at t = 0/1 where rounding decides
    if (std::abs(m.determinant()) < 1e-6 || std::abs(u) < margin || std::abs(v) < margin ||
        std::abs(1.0 - u - v) < margin || std::abs(t) < margin || std::abs(t - 1.0) < margin)
      continue;
    const bool expected = t >= 0.0 && t <= 1.0 && u >= 0.0 && v >= 0.0 && u + v <= 1.0;
    TriangleHit h;
    const bool got = moller_trumbore(o, d, a, b, c, 1.0, h);
    CHECK(got == expected);
    if (got && expected) {
      CHECK(h.t == Approx(t).margin(1e-9));
      CHECK(h.u == Approx(u).margin(1e-9));
      CHECK(h.v == Approx(v).margin(1e-9));
      ++hit_count;
    }
    ++agreed;
  }
  CHECK(agreed > 1900);
  CHECK(hit_count > 50);
}

TEST_CASE("KD-tree nearest point and radius query match brute force", "[core]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-500.0, 500.0);
  std::vector<Vector3d> pts(4000);
  for (auto& p : pts) p = Vector3d(U(rng), U(rng), 0.1 * U(rng));
  const KdTree3 tree(pts);
  REQUIRE(tree.size() == pts.size());
  std::vector<std::uint32_t> found;
  for (int q = 0; q < 300; ++q) {
    const Vector3d p(1.2 * U(rng), 1.2 * U(rng), U(rng));
    double best = std::numeric_limits<double>::infinity();
    for (const auto& x : pts) best = std::min(best, (x - p).norm());
    const KdTree3::Nearest n = tree.nearest(p);
    CHECK(n.distance_m == Approx(best).margin(1e-9));
    CHECK((pts[n.index] - p).norm() == Approx(best).margin(1e-9));

    const double r = 5.0 + 60.0 * (q % 7);
    tree.within(p, r, found);
    std::set<std::uint32_t> got(found.begin(), found.end());
    CHECK(got.size() == found.size());  // no duplicates
    std::set<std::uint32_t> want;
    for (std::uint32_t i = 0; i < pts.size(); ++i)
      if ((pts[i] - p).norm() <= r) want.insert(i);
    CHECK(got == want);
  }
  // Approximate search: never closer than the truth, never farther than sqrt(1 + eps) times it.
  for (int q = 0; q < 300; ++q) {
    const Vector3d p(U(rng), U(rng), 2000.0 * (q % 3));
    double best = std::numeric_limits<double>::infinity();
    for (const auto& x : pts) best = std::min(best, (x - p).norm());
    for (const double eps : {0.5, 1.0, 3.0}) {
      const KdTree3::Nearest n = tree.nearest(p, eps);
      CHECK(n.distance_m >= best - 1e-9);
      CHECK(n.distance_m / std::sqrt(1.0 + eps) <= best * (1.0 + 1e-6));
      CHECK((pts[n.index] - p).norm() == Approx(n.distance_m).margin(1e-9));
    }
  }
  const KdTree3 empty(std::span<const Vector3d>{});
  CHECK(std::isinf(empty.nearest(Vector3d::Zero()).distance_m));
}

TEST_CASE("A height field becomes two triangles per cell, without its hole cells", "[core]") {
  // 4 x 5 nodes, 10 m cells; node (1, 3) is no-data: the 4 cells around it are holes.
  std::vector<float> z(20);
  for (std::size_t i = 0; i < 4; ++i)
    for (std::size_t j = 0; j < 5; ++j) z[i * 5 + j] = 100.0F + static_cast<float>(i + 2 * j);
  z[1 * 5 + 3] = std::numeric_limits<float>::quiet_NaN();
  const HeightField field(4, 5, 1000.0, 2000.0, 10.0, z);
  const TriangleMesh mesh = TriangleMesh::from_height_field(field);
  CHECK(mesh.triangle_count() == 2 * (3 * 4 - 4));
  CHECK(mesh.vertex_count() == 16);  // nodes (0,3), (0,4), (1,4) touch only hole cells
  // Node (2, 1) is interior and away from the hole: 6 incident triangles.
  std::uint32_t v21 = 0;
  for (std::uint32_t v = 0; v < mesh.vertex_count(); ++v)
    if (mesh.vertices()[v].isApprox(Vector3d(1020.0, 2010.0, 104.0))) v21 = v;
  CHECK(mesh.vertices()[v21].isApprox(Vector3d(1020.0, 2010.0, 104.0)));
  CHECK(mesh.triangles_of_vertex(v21).size() == 6);
  for (std::uint32_t t : mesh.triangles_of_vertex(v21)) {
    const auto& tri = mesh.triangles()[t];
    CHECK(std::find(tri.begin(), tri.end(), v21) != tri.end());
  }
  // Bounds.
  CHECK(mesh.bounds_lo().x() == 1000.0);
  CHECK(mesh.bounds_hi().y() == 2040.0);
  CHECK(mesh.bounds_lo().z() == 100.0);
  CHECK(mesh.bounds_hi().z() == 111.0);
}

TEST_CASE("A flat grid's triangles have the diagonal as longest edge and half of it as cover "
          "radius", "[core]") {
  const TriangleMesh mesh = TriangleMesh::from_height_field(flat_field(5, 6, 10.0, 50.0F));
  CHECK(mesh.triangle_count() == 2 * 4 * 5);
  CHECK(mesh.longest_edge_m() == Approx(10.0 * std::sqrt(2.0)));
  CHECK(mesh.cover_radius_m() == Approx(5.0 * std::sqrt(2.0)));
  // An equilateral triangle: cover radius = circumradius = edge / sqrt(3).
  const TriangleMesh eq({{0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2.0, 0}}, {{0, 1, 2}});
  CHECK(eq.cover_radius_m() == Approx(1.0 / std::sqrt(3.0)));
  // An obtuse one: half its longest edge.
  const TriangleMesh ob({{0, 0, 0}, {4, 0, 0}, {2, 0.5, 0}}, {{0, 1, 2}});
  CHECK(ob.cover_radius_m() == Approx(2.0));
  CHECK_THROWS_AS(TriangleMesh({{0, 0, 0}}, {{0, 0, 1}}), std::invalid_argument);
}

TEST_CASE("The triangulated surface is the two-plane interpolation of each cell", "[core]") {
  // Random nodes; vertical segments through random points must hit the mesh at the depth of the
  // cell's triangle: z00 + u (z10 - z00) + v (z11 - z10) where u >= v, else
  // z00 + v (z01 - z00) + u (z11 - z01) (u north, v east fractions), computed here by hand.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> Z(80.0F, 120.0F);
  const std::size_t rows = 6;
  const std::size_t cols = 7;
  std::vector<float> z(rows * cols);
  for (auto& d : z) d = Z(rng);
  const double cell = 5.0;
  const HeightField field(rows, cols, 0.0, 0.0, cell, z);
  const TriangleMesh mesh = TriangleMesh::from_height_field(field);
  std::uniform_real_distribution<double> X(0.01, cell * (rows - 1) - 0.01);
  std::uniform_real_distribution<double> Y(0.01, cell * (cols - 1) - 0.01);
  for (int k = 0; k < 300; ++k) {
    const double x = X(rng);
    const double y = Y(rng);
    const auto i = static_cast<std::size_t>(x / cell);
    const auto j = static_cast<std::size_t>(y / cell);
    const double u = x / cell - static_cast<double>(i);
    const double v = y / cell - static_cast<double>(j);
    const double z00 = field.node(i, j);
    const double z10 = field.node(i + 1, j);
    const double z01 = field.node(i, j + 1);
    const double z11 = field.node(i + 1, j + 1);
    const double expected = u >= v ? z00 + u * (z10 - z00) + v * (z11 - z10)
                                   : z00 + v * (z01 - z00) + u * (z11 - z01);
    double best_t = std::numeric_limits<double>::infinity();
    for (std::uint32_t t = 0; t < mesh.triangle_count(); ++t) {
      TriangleHit h;
      if (moller_trumbore({x, y, 0.0}, {0.0, 0.0, 1.0}, mesh.vertex(t, 0), mesh.vertex(t, 1),
                          mesh.vertex(t, 2), 1000.0, h))
        best_t = std::min(best_t, h.t);
    }
    CHECK(best_t == Approx(expected).margin(1e-9));
  }
}

TEST_CASE("The horizontal exit distance of a ray's projection from the mesh bounds", "[core]") {
  const TriangleMesh mesh = TriangleMesh::from_height_field(flat_field(11, 21, 10.0, 50.0F));
  // Bounds: x in [0, 100], y in [0, 200] (+1 mm margin).
  CHECK(horizontal_exit_m(mesh, 50.0, 50.0, 1.0, 0.0) == Approx(50.001));
  CHECK(horizontal_exit_m(mesh, 50.0, 50.0, 0.0, -1.0) == Approx(50.001));
  CHECK(horizontal_exit_m(mesh, -100.0, 50.0, 1.0, 0.0) == Approx(200.001));
  CHECK(horizontal_exit_m(mesh, -100.0, 50.0, -1.0, 0.0) < 0.0);  // moving away
  const double s = std::sqrt(0.5);
  CHECK(horizontal_exit_m(mesh, 0.0, 0.0, s, s) == Approx(100.001 / s));
  CHECK(std::isinf(horizontal_exit_m(mesh, 50.0, 50.0, 0.0, 0.0)));  // vertical, above the mesh
  CHECK(horizontal_exit_m(mesh, 500.0, 50.0, 0.0, 0.0) < 0.0);        // vertical, beside it
}

TEST_CASE("A box wreck sits on the seabed with its top at the seabed depth minus its height",
          "[core]") {
  const HeightField field = flat_field(41, 41, 10.0, 100.0F);
  BoxWreckSpec spec;
  spec.x_m = 200.0;
  spec.y_m = 150.0;
  spec.length_m = 60.0;
  spec.width_m = 12.0;
  spec.height_m = 8.0;
  spec.heading_deg = 30.0;
  const TriangleMesh box = make_box_wreck(field, spec);
  CHECK(box.vertex_count() == 8);
  CHECK(box.triangle_count() == 12);
  CHECK(box.bounds_lo().z() == Approx(92.0));
  CHECK(box.bounds_hi().z() == Approx(100.5));
  // The top corners: centre +- 30 m along heading 30 deg +- 6 m across.
  const double h = 30.0 * std::acos(-1.0) / 180.0;
  const Vector3d along(std::cos(h), std::sin(h), 0.0);
  const Vector3d across(-std::sin(h), std::cos(h), 0.0);
  const Vector3d corner = Vector3d(200.0, 150.0, 92.0) + 30.0 * along + 6.0 * across;
  bool found = false;
  for (const auto& v : box.vertices()) found = found || (v - corner).norm() < 1e-9;
  CHECK(found);
  // Closed surface: every edge is shared by exactly two triangles.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& t : box.triangles())
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[static_cast<std::size_t>(k)];
      const std::uint32_t b = t[static_cast<std::size_t>((k + 1) % 3)];
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  for (const auto& [e, n] : edges) CHECK(n == 2);
  spec.width_m = 0.0;
  CHECK_THROWS_AS(make_box_wreck(field, spec), std::invalid_argument);
  spec.width_m = 12.0;
  spec.x_m = 5000.0;
  CHECK_THROWS_AS(make_box_wreck(field, spec), std::invalid_argument);
}

TEST_CASE("A pipeline follows the seabed with its top two radii above it", "[core]") {
  // Seabed sloping down to the north: depth = 100 + 0.05 x.
  std::vector<float> z(41 * 41);
  for (std::size_t i = 0; i < 41; ++i)
    for (std::size_t j = 0; j < 41; ++j) z[i * 41 + j] = 100.0F + 0.5F * static_cast<float>(i);
  const HeightField field(41, 41, 0.0, 0.0, 10.0, z);
  PipelineSpec spec;
  spec.x0_m = 50.0;
  spec.y0_m = 100.0;
  spec.x1_m = 350.0;
  spec.y1_m = 100.0;
  spec.radius_m = 0.6;
  spec.sides = 12;
  spec.station_m = 5.0;
  const TriangleMesh pipe = make_pipeline(field, spec);
  const std::size_t stations = 61;
  CHECK(pipe.vertex_count() == stations * 12 + 2);
  CHECK(pipe.triangle_count() == (stations - 1) * 12 * 2 + 2 * 12);
  // Top vertex of each ring: seabed depth - 2 r, straight above the axis.
  for (std::size_t s = 0; s < stations; ++s) {
    const Vector3d& top = pipe.vertices()[s * 12];
    CHECK(top.y() == Approx(100.0));
    CHECK(top.z() == Approx(100.0 + 0.05 * top.x() - 1.2).margin(1e-9));
  }
  // Vertical segments onto the pipe's crest hit at the crest depth.
  for (double x = 60.0; x < 340.0; x += 13.0) {
    double best = std::numeric_limits<double>::infinity();
    for (std::uint32_t t = 0; t < pipe.triangle_count(); ++t) {
      TriangleHit h;
      if (moller_trumbore({x, 100.0, 0.0}, {0.0, 0.0, 1.0}, pipe.vertex(t, 0), pipe.vertex(t, 1),
                          pipe.vertex(t, 2), 1000.0, h))
        best = std::min(best, h.t);
    }
    CHECK(best == Approx(100.0 + 0.05 * x - 1.2).margin(1e-9));
  }
}
