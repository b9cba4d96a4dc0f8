#pragma once
// Objects on the seabed (wrecks, pipelines, contacts): the `scene.objects` configuration of
// mbemud and `mbemu simulate` (config/schema.md, docs/objects.md), their placement in the
// terrain's grid frame, their backscatter classes, and the scene tracer built over them.
//
// Placement. A mesh (file, or a built-in box or sphere) is given in its own frame (x forward,
// y starboard, z down; mesh_shapes.hpp, mesh_file.hpp), scaled, turned by roll, pitch and the
// TRUE heading (Z-Y-X, as the vessel's attitude; the terrain's grid convergence is applied),
// and moved to its position (latitude/longitude, or grid x north / y east in the terrain's
// CRS). Vertically either its origin is put at depth_m, or (on_seabed) its lowest vertex is
// put at the deepest seabed under its horizontal bounding box (its lowest support: nothing
// floats) plus burial_m. A box's origin is the centre of its bottom face, a sphere's its centre.
// A cylinder is a pipeline along a polyline on the seabed: its bottom follows the seabed but
// bridges drops shorter than max_span_m (free spans: the lower convex envelope in depth of the
// seabed profile over any window of that length), sunk by burial_m.
//
// Errors: model::ConfigError naming the file, the line and the key: unknown keys, bad values,
// a mesh file that cannot be read or is not closed, an object that lies off the terrain.
// Plain value types; functions reentrant.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "src/core/scene_tracer.hpp"
#include "src/core/triangle_mesh.hpp"
#include "src/geo/mesh_file.hpp"
#include "src/geo/terrain.hpp"
#include "src/sim/preset.hpp"

namespace mbemu::sim {

/// A surface's backscatter: the law of acoustics.hpp's backscatter_db (a specular lobe of
/// bs_normal_db and width specular_width_deg over a Lambert part of bs_oblique_db).
struct BackscatterClass {
  std::string_view name;
  double bs_normal_db;
  double bs_oblique_db;
  double specular_width_deg;
};

/// The built-in classes. Hit::surface_class k >= 1 is backscatter_classes()[k - 1]; 0 is the
/// seabed (the preset's own parameters).
[[nodiscard]] std::span<const BackscatterClass> backscatter_classes() noexcept;
/// The backscatter law of a Hit::surface_class: 0 (the seabed) and unknown classes the preset's,
/// k >= 1 the built-in class k.
[[nodiscard]] BackscatterClass surface_backscatter(std::uint16_t surface_class,
                                                   const SonarPreset& preset) noexcept;
/// The Hit::surface_class of a class name (>= 1), 0 for an unknown name.
[[nodiscard]] std::uint16_t surface_class_of(std::string_view name) noexcept;

enum class ObjectShape : std::uint8_t { mesh, box, sphere, cylinder };

/// One entry of scene.objects, as configured (nothing placed yet).
struct ObjectSpec {
  std::string name;          ///< unique in the scene
  std::string file;          ///< the configuration file (messages)
  int line = 0;              ///< line of the entry
  std::string key;           ///< its key path, "scene.objects[2]"
  ObjectShape shape = ObjectShape::box;
  std::string mesh_file;     ///< mesh: resolved path
  geo::MeshUpAxis mesh_up_axis = geo::MeshUpAxis::z;
  double scale = 1.0;        ///< mesh: file units to metres, > 0
  std::array<double, 3> box_m{0.0, 0.0, 0.0};  ///< box: length (along heading), width, height (m)
  double radius_m = 0.0;     ///< sphere, cylinder (m), > 0
  bool geographic = true;    ///< position (and path) in lat/lon degrees, else grid x/y metres
  double lat_deg = 0.0, lon_deg = 0.0;       ///< WGS 84
  double x_north_m = 0.0, y_east_m = 0.0;    ///< terrain grid frame
  std::vector<std::array<double, 2>> path;   ///< cylinder: (lat, lon) or (x north, y east)
  double max_span_m = 30.0;  ///< cylinder: longest free span (m), >= 0
  double heading_deg = 0.0;  ///< true heading of the object's x axis (deg)
  double pitch_deg = 0.0;    ///< bow up positive (deg)
  double roll_deg = 0.0;     ///< starboard down positive (deg)
  bool on_seabed = true;     ///< rest on the seabed (else at depth_m)
  double burial_m = 0.0;     ///< on_seabed: sunk this far into the seabed (m), >= 0
  double depth_m = std::numeric_limits<double>::quiet_NaN();  ///< origin depth (m), !on_seabed
  std::uint16_t surface_class = 1;  ///< backscatter class (surface_class_of), default steel
  bool visible = true;       ///< shown at start
  bool operator==(const ObjectSpec&) const = default;
};

/// Most objects a scene holds (each can be shown, hidden and moved at run time).
inline constexpr std::size_t kMaxSceneObjects = 64;

struct SceneConfig {
  std::vector<ObjectSpec> objects;
  bool operator==(const SceneConfig&) const = default;
};

/// Reads the document's `scene:` section (absent: no objects); `file` names the text in
/// messages and `base_dir` resolves relative mesh paths. Throws model::ConfigError.
[[nodiscard]] SceneConfig parse_scene_config(const std::string& document_text,
                                             const std::string& file, const std::string& base_dir);

/// parse_scene_config of a file (relative mesh paths against its directory). Throws
/// model::ConfigError (also for an unreadable file).
[[nodiscard]] SceneConfig load_scene_config(const std::string& path);

/// The object's triangles in the terrain's grid frame (NED metres). Throws model::ConfigError
/// naming spec.file, spec.line and the key (mesh not readable or not closed, off the terrain).
[[nodiscard]] core::TriangleMesh place_object(const ObjectSpec& spec, const geo::Terrain& terrain);

/// An object placed, with its tracer (built once: a BVH over its triangles).
struct PlacedObject {
  ObjectSpec spec;
  std::shared_ptr<const core::ObjectTracer> tracer;
};

/// place_object and the tracer. Throws model::ConfigError.
[[nodiscard]] PlacedObject place(ObjectSpec spec, const geo::Terrain& terrain);
[[nodiscard]] std::vector<PlacedObject> place_all(const SceneConfig& scene, const geo::Terrain& terrain);

/// The scene of the terrain tracer and the visible objects (Hit::object = index in `objects`).
/// Cheap: the objects' tracers are shared. Throws std::invalid_argument for a null terrain.
[[nodiscard]] std::shared_ptr<const core::SceneTracer> make_scene(
    std::shared_ptr<const core::Tracer> terrain, std::span<const PlacedObject> objects);

}  // namespace mbemu::sim
