// The scene tracer (terrain by HASRM + objects by DASRM) and the tracer factory.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "src/core/dasrm.hpp"
#include "src/core/moller_trumbore.hpp"
#include "src/core/scene_tracer.hpp"
#include "src/core/synthetic_terrain.hpp"
#include "src/core/tracer_factory.hpp"
#include "src/core/triangle_mesh.hpp"
#include "tests/core/reference_tracer.hpp"

using namespace mbemu::core;
using namespace mbemu::test;
using Eigen::Vector3d;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

SvpLayers two_point(double c0, double z1, double c1) {
  const std::vector<double> depth = {0.0, z1};
  const std::vector<double> speed = {c0, c1};
  return SvpLayers(depth, speed);
}

std::shared_ptr<const HeightField> flat_100m() {
  GridSpec g;
  g.rows_north = 81;
  g.cols_east = 81;
  g.cell_m = 10.0;  // 800 m square
  return std::make_shared<const HeightField>(flat_terrain(g, 100.0));
}

BoxWreckSpec wreck_at(double x, double y) {
  BoxWreckSpec s;
  s.x_m = x;
  s.y_m = y;
  s.length_m = 60.0;
  s.width_m = 12.0;
  s.height_m = 8.0;
  s.heading_deg = 0.0;  // length along north
  return s;
}

}  // namespace

TEST_CASE("A ray over a box wreck hits its top at the analytic depth", "[core]") {
  const auto field = flat_100m();
  const SceneTracer scene(field, make_box_wreck(*field, wreck_at(400.0, 400.0)));
  auto scratch = scene.make_scratch();
  const auto& ss = static_cast<const SceneScratch&>(*scratch);
  const SvpLayers iso = SvpLayers::constant(1500.0);
  RayLaunch down;
  down.p0_ned = Vector3d(410.0, 403.0, 5.0);
  Hit h = scene.trace(down, iso, *scratch);
  REQUIRE(h.ok());
  CHECK(ss.last_hit_object);
  CHECK(h.p_ned.z() == Approx(92.0).margin(1e-6));
  CHECK(h.t_oneway_s == Approx(87.0 / 1500.0).epsilon(1e-9));
  // An oblique straight ray aimed at (420, 398) on the top: from (420 - 87 tan 20, 398, 5).
  RayLaunch oblique;
  oblique.p0_ned = Vector3d(420.0 - 87.0 * std::tan(20.0 * kDeg), 398.0, 5.0);
  oblique.dir_ned = Vector3d(std::sin(20.0 * kDeg), 0.0, std::cos(20.0 * kDeg));
  h = scene.trace(oblique, iso, *scratch);
  REQUIRE(h.ok());
  CHECK((h.p_ned - Vector3d(420.0, 398.0, 92.0)).norm() < 1e-6);
  CHECK(h.path_m == Approx(87.0 / std::cos(20.0 * kDeg)).epsilon(1e-9));
  // Beside the wreck: the seabed.
  down.p0_ned = Vector3d(410.0, 430.0, 5.0);
  h = scene.trace(down, iso, *scratch);
  REQUIRE(h.ok());
  CHECK_FALSE(ss.last_hit_object);
  CHECK(h.p_ned.z() == Approx(100.0).margin(1e-6));
  CHECK(std::string(scene.name()) == "scene");

  // A fan across the wreck in a batch: the same hits as one by one, wreck and seabed both met.
  const SvpLayers munk_like = two_point(1500.0, 500.0, 1490.0);
  std::vector<RayLaunch> fan;
  for (int k = 0; k < 70; ++k) {
    const double a = (-30.0 + 60.0 * k / 69.0) * kDeg;
    fan.push_back({Vector3d(410.0, 400.0, 5.0), Vector3d(0.0, std::sin(a), std::cos(a))});
  }
  std::vector<Hit> batch(fan.size());
  trace_batch(scene, munk_like, fan, batch, 2);
  int on_wreck = 0;
  for (std::size_t k = 0; k < fan.size(); ++k) {
    const Hit one = scene.trace(fan[k], munk_like, *scratch);
    REQUIRE(one.ok());
    REQUIRE(batch[k].status == one.status);
    CHECK(batch[k].p_ned == one.p_ned);
    CHECK(batch[k].path_m == one.path_m);
    on_wreck += ss.last_hit_object ? 1 : 0;
  }
  CHECK(on_wreck > 3);
  CHECK(on_wreck < 60);
}

TEST_CASE("A ray onto a pipeline's crest hits two radii above the seabed", "[core]") {
  const auto field = flat_100m();
  PipelineSpec p;
  p.x0_m = 100.0;
  p.y0_m = 300.0;
  p.x1_m = 700.0;
  p.y1_m = 300.0;
  p.radius_m = 0.4;
  const SceneTracer scene(field, make_pipeline(*field, p));
  auto scratch = scene.make_scratch();
  const SvpLayers munk_like = two_point(1520.0, 200.0, 1500.0);
  for (double x = 150.0; x < 650.0; x += 37.0) {
    RayLaunch down;
    down.p0_ned = Vector3d(x, 300.0, 3.0);
    const Hit h = scene.trace(down, munk_like, *scratch);
    REQUIRE(h.ok());
    CHECK(h.p_ned.z() == Approx(99.2).margin(1e-6));
  }
}

TEST_CASE("The scene tracer returns the nearer of the terrain's and the objects' hits", "[core]") {
  // Independent expectation in isovelocity water (straight rays): the terrain hit from the
  // engine's dense reference, the object hit from a loop over all object triangles along the
  // straight line; the nearer along the ray must be what the scene reports.
  GridSpec g;
  g.rows_north = 81;
  g.cols_east = 81;
  const auto field = std::make_shared<const HeightField>(rough_terrain(g, 120.0, 6.0, 7));
  TriangleMesh objects = make_box_wreck(*field, wreck_at(400.0, 380.0));
  PipelineSpec p;
  p.x0_m = 300.0;
  p.y0_m = 430.0;
  p.x1_m = 520.0;
  p.y1_m = 470.0;
  p.radius_m = 1.0;
  objects.append(make_pipeline(*field, p));
  const SceneTracer scene(field, objects);
  auto scratch = scene.make_scratch();
  const SvpLayers iso = SvpLayers::constant(1500.0);
  int object_hits = 0;
  int terrain_hits = 0;
  for (int a = -60; a <= 60; a += 1) {
    for (const double az_deg : {60.0, 75.0, 90.0, 110.0}) {
      RayLaunch ray;
      ray.p0_ned = Vector3d(400.0, 400.0, 5.0);
      const double th = std::abs(a) * kDeg;
      const double az = (a < 0 ? az_deg + 180.0 : az_deg) * kDeg;
      ray.dir_ned = Vector3d(std::sin(th) * std::cos(az), std::sin(th) * std::sin(az), std::cos(th));
      const Hit terrain = reference_trace(*field, iso, ray);
      double object_t = std::numeric_limits<double>::infinity();
      for (std::uint32_t t = 0; t < objects.triangle_count(); ++t) {
        TriangleHit th_hit;
        if (moller_trumbore(ray.p0_ned, ray.dir_ned, objects.vertex(t, 0), objects.vertex(t, 1),
                            objects.vertex(t, 2), 1e4, th_hit))
          object_t = std::min(object_t, th_hit.t);
      }
      const Hit got = scene.trace(ray, iso, *scratch);
      INFO("angle " << a << ", azimuth " << az_deg);
      REQUIRE(got.ok());
      if (object_t < terrain.path_m) {
        ++object_hits;
        CHECK((got.p_ned - (ray.p0_ned + object_t * ray.dir_ned)).norm() < 1e-6);
        CHECK(got.path_m == Approx(object_t).margin(1e-6));
      } else {
        ++terrain_hits;
        REQUIRE(terrain.ok());
        CHECK((got.p_ned - terrain.p_ned).norm() < 0.01);
      }
    }
  }
  CHECK(object_hits >= 10);
  CHECK(terrain_hits >= 10);
}

TEST_CASE("make_tracer builds each method by name and rejects unknown ones", "[core]") {
  GridSpec g;
  g.rows_north = 61;
  g.cols_east = 61;
  const auto field = std::make_shared<const HeightField>(slope_terrain(g, 200.0, 0.05, 0.02));
  const SvpLayers svp = two_point(1510.0, 300.0, 1490.0);
  RayLaunch ray;
  ray.p0_ned = Vector3d(300.0, 300.0, 4.0);
  ray.dir_ned = Vector3d(0.2, 0.5, 1.0);
  const Hit want = reference_trace(*field, svp, ray);
  REQUIRE(want.ok());
  for (const std::string_view method : kTracerMethods) {
    const auto tracer = make_tracer(method, field);
    REQUIRE(tracer);
    CHECK(std::string(tracer->name()) == std::string(method));
    auto scratch = tracer->make_scratch();
    const Hit h = tracer->trace(ray, svp, *scratch);
    INFO(method);
    REQUIRE(h.ok());
    CHECK((h.p_ned - want.p_ned).norm() < (method == "bvh" ? 0.05 : 0.01));
  }
  CHECK_THROWS_AS(make_tracer("sdf", field), std::invalid_argument);
  CHECK_THROWS_WITH(make_tracer("sdf", field), Catch::Contains("hasrm, dasrm, bvh"));
  CHECK_THROWS_AS(make_tracer("hasrm", nullptr), std::invalid_argument);
}

TEST_CASE("The baselines and the scene tracer give the same hits through trace_batch on several "
          "threads as one by one", "[core]") {
  GridSpec g;
  g.rows_north = 101;
  g.cols_east = 101;
  const auto field = std::make_shared<const HeightField>(rough_terrain(g, 150.0, 10.0, 3));
  const SvpLayers svp = two_point(1520.0, 400.0, 1495.0);
  std::vector<RayLaunch> rays;
  for (int k = 0; k < 700; ++k) {
    const double th = (-60.0 + 120.0 * k / 699.0) * kDeg;
    RayLaunch r;
    r.p0_ned = Vector3d(500.0 + 0.1 * k, 500.0, 5.0);
    r.dir_ned = Vector3d(0.05 * std::sin(k * 1.0), std::sin(th), std::cos(th));
    rays.push_back(r);
  }
  TriangleMesh objects = make_box_wreck(*field, wreck_at(500.0, 560.0));
  const auto dasrm = make_tracer("dasrm", field);
  const auto bvh = make_tracer("bvh", field);
  const SceneTracer scene(field, objects);
  const std::vector<const Tracer*> tracers = {dasrm.get(), bvh.get(), &scene};
  for (const Tracer* tracer : tracers) {
    std::vector<Hit> batch(rays.size());
    trace_batch(*tracer, svp, rays, batch, 4);
    auto scratch = tracer->make_scratch();
    int hits = 0;
    for (std::size_t k = 0; k < rays.size(); ++k) {
      const Hit one = tracer->trace(rays[k], svp, *scratch);
      INFO(tracer->name() << " ray " << k);
      REQUIRE(static_cast<int>(one.status) == static_cast<int>(batch[k].status));
      if (one.ok()) {
        ++hits;
        CHECK(one.p_ned == batch[k].p_ned);
        CHECK(one.t_oneway_s == batch[k].t_oneway_s);
      }
    }
    CHECK(hits > 600);
  }
}
