#pragma once
// Fixtures of the object tests: a terrain placed on the Earth from any height field, a scene
// config parsed from YAML text, and a vertical probe ray.

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "src/core/hasrm.hpp"
#include "src/core/height_field.hpp"
#include "src/core/tracer.hpp"
#include "src/geo/terrain.hpp"
#include "src/sim/scene_objects.hpp"

namespace mbemu::test {

/// n x n nodes of cell_m around the origin, depth depth_fn(x north, y east).
template <typename F>
std::shared_ptr<const core::HeightField> field_of(F depth_fn, double half_m = 200.0,
                                                  double cell_m = 1.0) {
  const auto n = static_cast<std::size_t>(2.0 * half_m / cell_m) + 1;
  std::vector<float> z(n * n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      z[i * n + j] = static_cast<float>(depth_fn(-half_m + static_cast<double>(i) * cell_m,
                                                 -half_m + static_cast<double>(j) * cell_m));
  return std::make_shared<core::HeightField>(n, n, -half_m, -half_m, cell_m, std::move(z));
}

inline std::shared_ptr<const geo::Terrain> terrain_of(std::shared_ptr<const core::HeightField> f) {
  return std::make_shared<geo::Terrain>(geo::place_terrain(std::move(f), 45.0, -60.0, "test"));
}

/// A scene section ("scene:\n  objects:\n" + entries) parsed as file "objects.yaml" in dir.
inline sim::SceneConfig scene_of(const std::string& entries, const std::string& dir = "") {
  return sim::parse_scene_config("scene:\n  objects:\n" + entries, "objects.yaml", dir);
}

/// A ray straight down from 1 m below the surface at (x, y).
inline core::RayLaunch down_at(double x_m, double y_m) {
  core::RayLaunch r;
  r.p0_ned = Eigen::Vector3d(x_m, y_m, 1.0);
  r.dir_ned = Eigen::Vector3d::UnitZ();
  return r;
}

/// The scene of the terrain (HASRM) and the configured objects, placed.
struct ObjectScene {
  std::shared_ptr<const core::HeightField> field;
  std::shared_ptr<const geo::Terrain> terrain;
  std::vector<sim::PlacedObject> objects;
  std::shared_ptr<const core::SceneTracer> scene;
  ObjectScene(std::shared_ptr<const core::HeightField> f, const sim::SceneConfig& config)
      : field(std::move(f)), terrain(terrain_of(field)),
        objects(sim::place_all(config, *terrain)),
        scene(sim::make_scene(std::make_shared<core::HasrmTracer>(field), objects)) {}
  core::Hit down(double x_m, double y_m) const {
    auto s = scene->make_scratch();
    return scene->trace(down_at(x_m, y_m), core::SvpLayers::constant(1500.0), *s);
  }
};

inline std::filesystem::path temp_dir(const std::string& stem) {
  auto p = std::filesystem::temp_directory_path() /
           (stem + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace mbemu::test
