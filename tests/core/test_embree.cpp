// The Embree chord caster (src/core/embree_tracer.hpp) against the independent dense references,
// on the same scenes and with the same tolerances as DASRM (test_dasrm.cpp): it intersects the
// triangulated seabed and refines its hits on the exact arc, as DASRM does. Plus its chord
// policy (no chord above the terrain, 16-ray packets) and its memory report.

#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <vector>

#include "src/core/ray.hpp"
#include "src/core/synthetic_svp.hpp"
#include "src/core/synthetic_terrain.hpp"
#include "tests/core/reference_tracer.hpp"
#include "tests/core/test_dasrm_cases.hpp"
#include "tests/core/test_mesh_reference.hpp"
#include "tests/skip.hpp"

#if defined(MBEMU_HAVE_EMBREE)
#include "src/core/embree_tracer.hpp"
#endif

using namespace mbemu::core;
using namespace mbemu::test;
using Eigen::Vector3d;

#if defined(MBEMU_HAVE_EMBREE)

TEST_CASE("The Embree caster agrees with the dense references to 1 cm and 1e-6 of travel time "
          "on every terrain family", "[core]") {
  for (const TerrainCase& terrain : baseline_terrains()) {
    const EmbreeTracer embree(terrain.field);
    CHECK(embree.chord_m() == 20.0);
    auto scratch = embree.make_scratch();
    for (const SvpCase& svp : baseline_svps()) {
      const auto rays = baseline_fan(*terrain.field);
      // In bundles (16-ray packets), as the benchmarks trace them.
      std::vector<Hit> got(rays.size());
      embree.trace_many(rays, svp.svp, got, *scratch);
      int hits = 0;
      for (std::size_t k = 0; k < rays.size(); ++k) {
        INFO(terrain.name << ", " << svp.name << ", ray " << k);
        const Hit want = terrain.cell_planar ? reference_trace(*terrain.field, svp.svp, rays[k])
                                             : triangulated_reference(*terrain.field, svp.svp, rays[k]);
        REQUIRE(static_cast<int>(got[k].status) == static_cast<int>(want.status));
        if (!want.ok()) continue;
        ++hits;
        CHECK((got[k].p_ned - want.p_ned).norm() < 0.01);
        CHECK(std::abs(got[k].t_oneway_s - want.t_oneway_s) < 1e-6 * want.t_oneway_s);
        CHECK(std::abs(got[k].path_m - want.path_m) < 0.01);
        CHECK(std::abs(got[k].theta.rad() - want.theta.rad()) < 1e-5);
      }
      INFO(terrain.name << ", " << svp.name);
      CHECK(hits >= 20);
    }
  }
}

TEST_CASE("The Embree caster reports holes, rays leaving the grid and turning rays as the "
          "reference does", "[core]") {
  StatusCase sc = status_case();
  const EmbreeTracer embree(sc.field);
  auto scratch = embree.make_scratch();
  std::vector<Hit> got(sc.rays.size());
  embree.trace_many(sc.rays, sc.svp, got, *scratch);
  int seen[4] = {0, 0, 0, 0};
  for (std::size_t k = 0; k < sc.rays.size(); ++k) {
    INFO("ray " << k);
    const Hit want = reference_trace(*sc.field, sc.svp, sc.rays[k]);
    REQUIRE(static_cast<int>(got[k].status) == static_cast<int>(want.status));
    ++seen[static_cast<int>(want.status)];
  }
  for (int k = 0; k < 4; ++k) CHECK(seen[k] > 0);
}

TEST_CASE("The Embree caster reports a ray that starts below the seabed as a hit at its start",
          "[core]") {
  GridSpec grid;
  grid.rows_north = 41;
  grid.cols_east = 41;
  const auto field = std::make_shared<const HeightField>(rough_terrain(grid, 60.0, 5.0, 9));
  const SvpLayers svp = munk_svp(51, 5000.0);
  const EmbreeTracer embree(field);
  auto scratch = embree.make_scratch();
  int below = 0;
  for (int k = 0; k < 40; ++k) {
    RayLaunch ray;
    ray.p0_ned = Vector3d(37.0 + 8.3 * k, 300.0 - 5.1 * k, 52.0 + 0.4 * k);
    ray.dir_ned = Vector3d(0.3, -0.2, 1.0);
    const Hit want = triangulated_reference(*field, svp, ray);
    const Hit got = embree.trace(ray, svp, *scratch);
    INFO("ray " << k);
    REQUIRE(want.ok());
    REQUIRE(got.ok());
    if (want.path_m == 0.0) {
      ++below;
      CHECK(got.path_m == 0.0);
      CHECK(got.p_ned == ray.p0_ned);
    } else {
      CHECK((got.p_ned - want.p_ned).norm() < 0.01);
    }
  }
  CHECK(below > 5);
}

TEST_CASE("The Embree caster generates no chord above the terrain and traces 16 rays per packet",
          "[core]") {
  // Flat seabed at 1005 m, isovelocity water, 16 rays within 2 deg of the vertical: each
  // reaches 985 m (20 m above the shallowest vertex) between 985 and 986 m of arc, so its first
  // chord is the one of the 20 m grid holding that point, 980 to 1000 m of arc, and it hits on
  // its second (1000 to 1020 m): 2 chords per ray, both rounds in one packet of 16, where the
  // fixed-step caster generates 51 chords per ray.
  GridSpec grid;
  grid.rows_north = 41;
  grid.cols_east = 41;
  const auto field = std::make_shared<const HeightField>(flat_terrain(grid, 1005.0));
  const EmbreeTracer embree(field);
  auto scratch = embree.make_scratch();
  const SvpLayers svp = SvpLayers::constant(1500.0);
  std::vector<RayLaunch> rays(16);
  for (std::size_t k = 0; k < rays.size(); ++k) {
    const double th = 0.002 * static_cast<double>(k);
    rays[k].p0_ned = Vector3d(200.0, 200.0, 0.0);
    rays[k].dir_ned = Vector3d(0.0, std::sin(th), std::cos(th));
  }
  std::vector<Hit> hits(rays.size());
  embree.trace_many(rays, svp, hits, *scratch);
  const EmbreeStats st = EmbreeTracer::stats(*scratch);
  CHECK(st.packets == 2);
  CHECK(st.chords == 32);
  for (std::size_t k = 0; k < rays.size(); ++k) {
    INFO("ray " << k);
    REQUIRE(hits[k].ok());
    const double range_m = 1005.0 / rays[k].dir_ned.normalized().z();
    CHECK(hits[k].p_ned.z() == Approx(1005.0).margin(1e-6));
    CHECK(hits[k].path_m == Approx(range_m).epsilon(1e-9));
    CHECK(hits[k].t_oneway_s == Approx(range_m / 1500.0).epsilon(1e-9));
  }
}

TEST_CASE("The Embree caster's hits lie on the curved ray and on the triangles", "[core]") {
  // A chord's own crossing lies on the triangle but off the arc by up to the chord's sag (mm in
  // the strong thermocline); the refined hit lies on both, to the refinement's 1e-7 m.
  const SvpLayers svp = thermocline_svp(3000.0);
  int hits = 0;
  for (const TerrainCase& terrain : baseline_terrains()) {
    const HeightField& f = *terrain.field;
    const EmbreeTracer embree(terrain.field);
    auto scratch = embree.make_scratch();
    for (const RayLaunch& launch : baseline_fan(f)) {
      const Hit h = embree.trace(launch, svp, *scratch);
      if (!h.ok()) continue;
      ++hits;
      Ray ray;
      REQUIRE(ray.init(svp, launch.p0_ned, launch.dir_ned));
      RayPoint at;
      REQUIRE(ray.at_path_length(h.path_m, at));
      INFO(terrain.name);
      CHECK((ray.position(at) - h.p_ned).norm() < 1e-6);
      CHECK(std::abs(at.t_s - h.t_oneway_s) < 1e-12);
      HitStatus st = HitStatus::hit;
      CHECK(h.p_ned.z() == Approx(triangulated_depth(f, h.p_ned.x(), h.p_ned.y(), st)).margin(1e-6));
    }
  }
  CHECK(hits > 100);
}

TEST_CASE("The Embree caster reports its BVH and buffer memory", "[core]") {
  GridSpec grid;
  grid.rows_north = 101;
  grid.cols_east = 101;
  const auto field = std::make_shared<const HeightField>(rough_terrain(grid, 100.0, 10.0, 3));
  const EmbreeTracer embree(field);
  // The buffers hold at least the float vertices and the index triples.
  CHECK(embree.buffer_bytes() >= 101 * 101 * 3 * sizeof(float) + 100 * 100 * 2 * 3 * 4);
  CHECK(embree.bvh_bytes() > 0);
  CHECK(embree.memory_bytes() == embree.bvh_bytes() + embree.buffer_bytes());
  CHECK_THROWS_AS(EmbreeTracer(field, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(EmbreeTracer(nullptr), std::invalid_argument);
}

#else

TEST_CASE("The Embree caster agrees with the dense references to 1 cm and 1e-6 of travel time "
          "on every terrain family", "[core]") {
  MBEMU_SKIP("built without Embree (libembree-dev; tools/setup.sh installs it)");
}

#endif
