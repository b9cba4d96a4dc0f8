// scene.objects: the configuration, its errors and where objects are placed (analytic answers).

#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>

#include "src/core/mesh_shapes.hpp"
#include "src/geo/mesh_file.hpp"
#include "src/model/config_error.hpp"
#include "tests/objects/objects_fixtures.hpp"

using namespace mbemu;
using Catch::Contains;

namespace {

std::shared_ptr<const core::HeightField> flat50() {
  return test::field_of([](double, double) { return 50.0; });
}

/// The ConfigError a scene text raises (placed on a flat 50 m seabed when it parses).
model::ConfigError error_of(const std::string& entries, const std::string& dir = "") {
  try {
    const test::ObjectScene s(flat50(), test::scene_of(entries, dir));
  } catch (const model::ConfigError& e) {
    return e;
  }
  FAIL("no ConfigError for: " << entries);
  return model::ConfigError("", 0, "", "");
}

}  // namespace

TEST_CASE("A box in the issue's form is read with its keys", "[sim]") {
  const sim::SceneConfig c = test::scene_of(
      "    - {name: c1, box_m: [12, 2.5, 2.6], lat_deg: 45.001, lon_deg: -60.002, heading_deg: 30,"
      " on_seabed: true}\n"
      "    - {name: mine, sphere_radius_m: 0.6, x_north_m: 10, y_east_m: -5, depth_m: 30,"
      " backscatter: steel, visible: false}\n"
      "    - {name: pipe, cylinder_radius_m: 0.4, path_m: [[0, 0], [50, 10]], max_span_m: 20,"
      " burial_m: 0.1, backscatter: concrete}\n");
  REQUIRE(c.objects.size() == 3);
  const sim::ObjectSpec& b = c.objects[0];
  CHECK(b.name == "c1");
  CHECK(b.shape == sim::ObjectShape::box);
  CHECK(b.box_m == std::array<double, 3>{12.0, 2.5, 2.6});
  CHECK(b.geographic);
  CHECK(b.lat_deg == 45.001);
  CHECK(b.heading_deg == 30.0);
  CHECK(b.on_seabed);
  CHECK(b.line == 3);
  CHECK(b.surface_class == sim::surface_class_of("steel"));
  const sim::ObjectSpec& m = c.objects[1];
  CHECK(m.shape == sim::ObjectShape::sphere);
  CHECK_FALSE(m.on_seabed);
  CHECK(m.depth_m == 30.0);
  CHECK_FALSE(m.visible);
  const sim::ObjectSpec& p = c.objects[2];
  CHECK(p.shape == sim::ObjectShape::cylinder);
  CHECK(p.path.size() == 2);
  CHECK(p.surface_class == sim::surface_class_of("concrete"));
}

TEST_CASE("Bad object configuration names file, line and key", "[sim]") {
  struct Case {
    const char* entries;
    const char* key;
    int line;
    const char* text;
  };
  const Case cases[] = {
      {"    - {name: a, box_m: [1, 2, 3], x_north_m: 0, y_east_m: 0, colour: red}\n",
       "scene.objects[0].colour", 3, "unknown key"},
      {"    - {name: a, box_m: [1, 2], x_north_m: 0, y_east_m: 0}\n", "scene.objects[0].box_m", 3,
       "3 numbers"},
      {"    - {name: a, box_m: [1, 2, 3], sphere_radius_m: 1, x_north_m: 0, y_east_m: 0}\n",
       "scene.objects[0]", 3, "exactly one"},
      {"    - {name: a, box_m: [1, 2, 3], x_north_m: 0}\n", "scene.objects[0]", 3, "both"},
      {"    - {name: a, box_m: [1, 2, 3], x_north_m: 0, y_east_m: 0, backscatter: gold}\n",
       "scene.objects[0].backscatter", 3, "steel"},
      {"    - {name: a, box_m: [1, 2, 3], x_north_m: 0, y_east_m: 0}\n"
       "    - {name: a, box_m: [1, 2, 3], x_north_m: 5, y_east_m: 0}\n",
       "scene.objects[1].name", 4, "duplicate"},
      {"    - {name: a, box_m: [1, 2, 3], x_north_m: 0, y_east_m: 0, depth_m: 20, on_seabed: true}\n",
       "scene.objects[0].on_seabed", 3, "not both"},
      {"    - {name: a, box_m: [1, 2, 3], x_north_m: 900, y_east_m: 0}\n",
       "scene.objects[0].x_north_m", 3, "off the terrain"},
      {"    - {name: p, cylinder_radius_m: 0.5, path_m: [[0, 0], [500, 0]]}\n",
       "scene.objects[0].path_m", 3, "leaves the terrain"},
      {"    - {name: m, mesh_file: nowhere.ply, x_north_m: 0, y_east_m: 0}\n",
       "scene.objects[0].mesh_file", 3, "nowhere.ply"},
  };
  for (const Case& c : cases) {
    INFO(c.entries);
    const model::ConfigError e = error_of(c.entries);
    CHECK(e.file() == "objects.yaml");
    CHECK(e.key() == c.key);
    CHECK(e.line() == c.line);
    CHECK_THAT(e.what(), Contains(c.text));
  }
}

TEST_CASE("A mesh file that is not closed is a configuration error", "[sim]") {
  const auto dir = test::temp_dir("mbemu-open");
  const core::TriangleMesh box = core::box_mesh(4.0, 2.0, 2.0);
  std::vector<Eigen::Vector3d> v(box.vertices().begin(), box.vertices().end());
  std::vector<core::TriangleIndices> t(box.triangles().begin() + 1, box.triangles().end());
  geo::write_ply((dir / "open.ply").string(), core::TriangleMesh(v, t));
  const model::ConfigError e =
      error_of("    - {name: m, mesh_file: open.ply, x_north_m: 0, y_east_m: 0}\n", dir.string());
  CHECK(e.key() == "scene.objects[0].mesh_file");
  CHECK_THAT(e.what(), Contains("not a closed mesh"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("A box on a flat seabed stands its height above it, over its footprint only", "[sim]") {
  const test::ObjectScene s(flat50(), test::scene_of(
      "    - {name: c1, box_m: [20, 10, 3], x_north_m: 30, y_east_m: -20, heading_deg: 0}\n"));
  // Inside the footprint (north 20..40, east -25..-15): the top at 47 m.
  for (const auto& [x, y] : {std::pair{30.0, -20.0}, {20.2, -24.8}, {39.8, -15.2}}) {
    const core::Hit h = s.down(x, y);
    REQUIRE(h.ok());
    CHECK(h.p_ned.z() == Approx(47.0).margin(1e-6));
    CHECK(h.object == 0u);
  }
  for (const auto& [x, y] : {std::pair{19.8, -20.0}, {40.2, -20.0}, {30.0, -25.2}, {30.0, -14.8}}) {
    const core::Hit h = s.down(x, y);
    REQUIRE(h.ok());
    CHECK(h.p_ned.z() == Approx(50.0).margin(1e-6));
    CHECK(h.object == core::Hit::kTerrain);
  }
}

TEST_CASE("A rotated mesh file lies where its heading, pitch and roll turn it", "[sim]") {
  const auto dir = test::temp_dir("mbemu-rot");
  geo::write_ply((dir / "slab.ply").string(), core::box_mesh(20.0, 6.0, 2.0));
  const double heading_deg = GENERATE(30.0, -120.0);
  const test::ObjectScene s(flat50(), test::scene_of(
      "    - {name: m, mesh_file: slab.ply, x_north_m: 10, y_east_m: 5, heading_deg: " +
          std::to_string(heading_deg) + ", pitch_deg: 5}\n",
      dir.string()));
  // The grid frame of place_terrain: convergence 0 at its origin, tiny 10 m away.
  const double h = heading_deg * M_PI / 180.0;
  const double pitch = 5.0 * M_PI / 180.0;
  const Eigen::Vector2d along(std::cos(h), std::sin(h));
  const Eigen::Vector2d across(-along.y(), along.x());
  const Eigen::Vector2d centre(10.0, 5.0);
  // Pitched bow-up: the top rises toward the bow by tan(pitch) per metre along.
  const core::Hit mid = s.down(centre.x(), centre.y());
  REQUIRE(mid.ok());
  const double top_mid = mid.p_ned.z();
  for (double a : {-8.0, -3.0, 4.0, 8.0}) {
    const Eigen::Vector2d p = centre + a * std::cos(pitch) * along + 2.0 * across;
    const core::Hit hit = s.down(p.x(), p.y());
    REQUIRE(hit.ok());
    CHECK(hit.object == 0u);
    CHECK(hit.p_ned.z() == Approx(top_mid - a * std::sin(pitch)).margin(1e-3));
  }
  // Just outside the long sides: the seabed.
  for (double b : {-3.2, 3.2}) {
    const Eigen::Vector2d p = centre + b * across;
    CHECK(s.down(p.x(), p.y()).object == core::Hit::kTerrain);
  }
  // Rests on its lowest support: the stern's bottom edge at the seabed (50 m).
  CHECK(s.objects[0].tracer->mesh().bounds_hi().z() == Approx(50.0).margin(1e-9));
  std::filesystem::remove_all(dir);
}

TEST_CASE("An object partly off the grid is seen where it lies, on and off the grid", "[sim]") {
  // The grid ends at north 200 m; the box spans north 190..210.
  const test::ObjectScene s(flat50(), test::scene_of(
      "    - {name: edge, box_m: [20, 10, 4], x_north_m: 200, y_east_m: 0}\n"));
  const core::Hit on = s.down(195.0, 0.0);
  REQUIRE(on.ok());
  CHECK(on.p_ned.z() == Approx(46.0).margin(1e-6));
  const core::Hit off = s.down(205.0, 0.0);  // beyond the grid: still the object's top
  REQUIRE(off.ok());
  CHECK(off.p_ned.z() == Approx(46.0).margin(1e-6));
  CHECK(off.object == 0u);
  CHECK(s.down(205.0, 20.0).status == core::HitStatus::out_of_grid);
}

TEST_CASE("A buried object is hidden as deep as it is buried", "[sim]") {
  const double burial_m = GENERATE(0.0, 1.0, 2.5, 4.0);
  const test::ObjectScene s(flat50(), test::scene_of(
      "    - {name: b, box_m: [10, 10, 3], x_north_m: 0, y_east_m: 0, burial_m: " +
      std::to_string(burial_m) + "}\n"));
  const core::Hit h = s.down(0.0, 0.0);
  REQUIRE(h.ok());
  const double expected_m = std::min(50.0, 47.0 + burial_m);
  CHECK(h.p_ned.z() == Approx(expected_m).margin(1e-6));
  if (burial_m > 3.0) CHECK(h.object == core::Hit::kTerrain);
  if (burial_m < 3.0) CHECK(h.object == 0u);
}

TEST_CASE("A pipeline on a slope lies on the seabed and bridges a narrow trench", "[sim]") {
  // Slope across the pipe (east) and along it (north); a 6 m wide, 3 m deep trench at north 0.
  const auto depth = [](double x, double y) {
    return 40.0 + 0.2 * y + 0.05 * x + (std::abs(x) < 3.0 ? 3.0 : 0.0);
  };
  const double span_m = GENERATE(0.0, 20.0);
  const test::ObjectScene s(test::field_of(depth), test::scene_of(
      "    - {name: p, cylinder_radius_m: 0.5, path_m: [[-60, 10], [60, 10]], max_span_m: " +
      std::to_string(span_m) + "}\n"));
  // Probes 2 cm off the axis (not on the polygon's top edge): 1 cm lower than the top line.
  for (double x : {-50.0, -21.0, 17.0, 44.0}) {
    const core::Hit h = s.down(x, 10.02);
    REQUIRE(h.ok());
    CHECK(h.object == 0u);
    CHECK(h.p_ned.z() == Approx(depth(x, 10.0) - 1.0).margin(0.01));  // top = seabed - diameter
  }
  const core::Hit mid = s.down(0.0, 10.02);
  REQUIRE(mid.ok());
  if (span_m > 0.0) {
    // Free span: the pipe rests on the trench's edges, 3 m above its floor.
    CHECK(mid.p_ned.z() == Approx(depth(0.0, 10.0) - 3.0 - 1.0).margin(0.05));
  } else {
    CHECK(mid.p_ned.z() == Approx(depth(0.0, 10.0) - 1.0).margin(0.01));
  }
}
