// Built-in shapes, mesh files and the scene tracer's objects and cull.

#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <random>

#include "src/core/mesh_shapes.hpp"
#include "src/core/scene_tracer.hpp"
#include "src/geo/mesh_file.hpp"
#include "tests/objects/objects_fixtures.hpp"

using namespace mbemu;
using Eigen::Vector3d;

TEST_CASE("Built-in shapes are closed and have the sizes asked for", "[core]") {
  const core::TriangleMesh box = core::box_mesh(20.0, 8.0, 3.0);
  CHECK(core::open_edge_count(box) == 0);
  CHECK(box.bounds_lo().isApprox(Vector3d(-10.0, -4.0, -3.0)));
  CHECK(box.bounds_hi().isApprox(Vector3d(10.0, 4.0, 0.0)));
  const int n = GENERATE(0, 2, 3);
  const core::TriangleMesh ball = core::sphere_mesh(0.75, n);
  CHECK(core::open_edge_count(ball) == 0);
  CHECK(ball.triangle_count() == 20u * static_cast<std::size_t>(std::pow(4, n)));
  for (const Vector3d& v : ball.vertices()) CHECK(v.norm() == Approx(0.75).epsilon(1e-12));
  const std::vector<Vector3d> axis = {{0, 0, 50}, {10, 0, 51}, {20, 5, 52}};
  const core::TriangleMesh tube = core::tube_mesh(axis, 0.5, 12);
  CHECK(core::open_edge_count(tube) == 0);
  CHECK(tube.bounds_lo().z() == Approx(49.5));  // vertex 0 of the first ring on top
}

TEST_CASE("A mesh with a missing triangle has open edges", "[core]") {
  const core::TriangleMesh box = core::box_mesh(2.0, 2.0, 2.0);
  std::vector<Vector3d> v(box.vertices().begin(), box.vertices().end());
  std::vector<core::TriangleIndices> t(box.triangles().begin(), box.triangles().end() - 1);
  CHECK(core::open_edge_count(core::TriangleMesh(v, t)) == 3);
}

TEST_CASE("Mesh files round-trip through PLY and read OBJ with either up axis", "[geo]") {
  const auto dir = test::temp_dir("mbemu-mesh");
  const core::TriangleMesh box = core::box_mesh(6.0, 4.0, 2.0);
  const geo::MeshUpAxis up = GENERATE(geo::MeshUpAxis::z, geo::MeshUpAxis::y);
  const std::string ply = (dir / "box.ply").string();
  geo::write_ply(ply, box, up);
  const core::TriangleMesh back = geo::load_mesh_file(ply, up);
  CHECK(back.triangle_count() == 12);
  CHECK(core::open_edge_count(back) == 0);
  CHECK(back.bounds_lo().isApprox(box.bounds_lo(), 1e-6));
  CHECK(back.bounds_hi().isApprox(box.bounds_hi(), 1e-6));
  // An OBJ written by hand: one triangle, z up in the file (x forward, y port).
  const std::string obj = (dir / "tri.obj").string();
  std::ofstream(obj) << "v 1 2 3\nv 4 2 3\nv 1 5 3\nf 1 2 3\n";
  const core::TriangleMesh tri = geo::load_mesh_file(obj, geo::MeshUpAxis::z);
  REQUIRE(tri.vertex_count() == 3);
  CHECK(tri.bounds_lo().isApprox(Vector3d(1.0, -5.0, -3.0)));  // port -> -starboard, up -> -down
  CHECK_THROWS_WITH(geo::load_mesh_file((dir / "missing.ply").string()),
                    Catch::Contains("missing.ply"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("A hit on an object names the object and its surface class", "[core]") {
  const auto field = test::field_of([](double, double) { return 50.0; });
  auto terrain = std::make_shared<core::HasrmTracer>(field);
  const core::TriangleMesh box =
      core::transformed(core::box_mesh(10.0, 10.0, 4.0), Eigen::Matrix3d::Identity(), Vector3d(0, 0, 50));
  const core::SceneTracer scene(terrain, {{core::make_object_tracer(box), 7, 3}});
  auto s = scene.make_scratch();
  const core::SvpLayers iso = core::SvpLayers::constant(1500.0);
  const core::Hit on = scene.trace(test::down_at(1.0, 2.0), iso, *s);
  REQUIRE(on.ok());
  CHECK(on.p_ned.z() == Approx(46.0).margin(1e-6));
  CHECK(on.object == 7u);
  CHECK(on.surface_class == 3);
  CHECK(std::abs(on.normal_ned.z()) == Approx(1.0));
  const core::Hit off = scene.trace(test::down_at(20.0, 2.0), iso, *s);
  REQUIRE(off.ok());
  CHECK(off.p_ned.z() == Approx(50.0).margin(1e-6));
  CHECK(off.object == core::Hit::kTerrain);
  CHECK(off.surface_class == 0);
}

TEST_CASE("The cull skips objects the rays cannot reach and changes no hit", "[core]") {
  const auto field = test::field_of([](double x, double y) { return 60.0 + 0.05 * x - 0.03 * y; });
  auto terrain = std::make_shared<core::HasrmTracer>(field);
  std::vector<core::SceneObject> objects;
  // One object under the fan, one far away (150 m east), one buried below the seabed.
  const auto at = [&](double x, double y, double z) {
    return core::transformed(core::box_mesh(12.0, 6.0, 3.0), Eigen::Matrix3d::Identity(), Vector3d(x, y, z));
  };
  objects.push_back({core::make_object_tracer(at(0.0, 10.0, 60.0)), 0, 1});
  objects.push_back({core::make_object_tracer(at(0.0, 150.0, 60.0)), 1, 1});
  objects.push_back({core::make_object_tracer(at(-20.0, -10.0, 75.0)), 2, 1});
  const core::SceneTracer scene(terrain, objects);
  // A fan of 201 rays across track from the origin, +-60 degrees.
  std::vector<core::RayLaunch> rays(201);
  for (std::size_t k = 0; k < rays.size(); ++k) {
    const double a = (-60.0 + 0.6 * static_cast<double>(k)) * M_PI / 180.0;
    rays[k].p0_ned = Vector3d(0.0, 0.0, 1.0);
    rays[k].dir_ned = Vector3d(0.0, std::sin(a), std::cos(a));
  }
  const core::SvpLayers svp(std::vector<double>{0.0, 200.0}, std::vector<double>{1510.0, 1490.0});
  std::vector<core::Hit> hits(rays.size());
  auto s = scene.make_scratch();
  scene.trace_many(rays, svp, hits, *s);
  const auto& sc = static_cast<const core::SceneScratch&>(*s);
  CHECK(sc.object_rays > 0);
  CHECK(sc.object_rays < rays.size());  // the far and the buried object traced no ray
  // The same hits without the cull: every object traced for every ray.
  auto ts = terrain->make_scratch();
  std::vector<std::unique_ptr<core::TraceScratch>> os;
  for (const auto& o : objects) os.push_back(o.tracer->make_scratch());
  int on_object = 0;
  for (std::size_t k = 0; k < rays.size(); ++k) {
    core::Hit best = terrain->trace(rays[k], svp, *ts);
    std::uint32_t id = core::Hit::kTerrain;
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const core::Hit h = objects[i].tracer->trace(rays[k], svp, *os[i]);
      if (h.ok() && (!best.ok() || h.path_m < best.path_m)) {
        best = h;
        id = objects[i].id;
      }
    }
    REQUIRE(hits[k].ok() == best.ok());
    CHECK(hits[k].path_m == Approx(best.path_m).margin(1e-9));
    CHECK(hits[k].object == id);
    on_object += id == 0 ? 1 : 0;
    CHECK(id != 1u);
    CHECK(id != 2u);
  }
  CHECK(on_object > 3);
  // trace() culls the same way.
  auto s1 = scene.make_scratch();
  const auto& sc1 = static_cast<const core::SceneScratch&>(*s1);
  (void)scene.trace(rays[0], svp, *s1);
  CHECK(sc1.object_rays == 0);  // 60 degrees to port: nowhere near any object
}
