#pragma once
// A seabed scene: the terrain traced by a height-field method (HASRM by default) and objects
// lying on it (wrecks, pipelines, contacts: closed triangle meshes), each traced by a BVH over
// its triangles tested chord by chord along the curved ray (FixedStepBvhTracer with
// kObjectStep_m chords: the chord sags from the arc by step^2 / 8R, under 0.1 mm in water with
// a gradient of 0.1 /s). DASRM (paper section 4) handles the same geometry, but its near phase
// gathers every triangle within the mesh's largest cover radius of a chord, which on real
// meshes (long thin triangles next to dense detail) is thousands per chord. For each ray the terrain is traced first; each
// object is then traced only if the ray could reach it before that hit (the cull below), and
// the nearest hit along the ray (smallest path length) wins. An object hit also stands when the
// terrain tracer reports no hit (turned, out_of_grid, hole): the object tracer applies the
// turning and extent rules on its own. The winning hit names its object (Hit::object,
// Hit::surface_class, Hit::normal_ned); a terrain hit keeps Hit::kTerrain.
//
// Cull (exact, no ray work): in a horizontally stratified ocean a ray stays in one vertical
// plane and its horizontal distance grows with its path length, so an object whose north-east
// bounds the ray's horizontal projection does not enter before the current best hit, or whose
// shallowest vertex is deeper than that hit, cannot be nearer. Far-away objects cost one
// bounds test per ray.
// Frame: north-east-down metres, the height field's grid frame.
// Thread safety: immutable after construction; trace() is const and thread safe with one
// scratch per thread. Scenes share object tracers (shared_ptr), so a new scene with an object
// hidden or moved is cheap to build: only a moved object's tracer is rebuilt.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "src/core/fixed_step.hpp"
#include "src/core/height_field.hpp"
#include "src/core/tracer.hpp"
#include "src/core/triangle_mesh.hpp"

namespace mbemu::core {

/// The tracer of one object and its chord (m).
using ObjectTracer = FixedStepBvhTracer;
inline constexpr double kObjectStep_m = 5.0;

/// One object of a scene.
struct SceneObject {
  std::shared_ptr<const ObjectTracer> tracer;  ///< its mesh in the grid frame (make_object_tracer)
  std::uint32_t id = 0;                       ///< reported in Hit::object (not Hit::kTerrain)
  std::uint16_t surface_class = 0;            ///< reported in Hit::surface_class
};

/// The tracer of an object's mesh (BVH, kObjectStep_m chords). Throws std::invalid_argument for
/// an empty mesh.
[[nodiscard]] std::shared_ptr<const ObjectTracer> make_object_tracer(TriangleMesh mesh);

class SceneScratch final : public TraceScratch {
 public:
  std::unique_ptr<TraceScratch> terrain;
  std::vector<std::unique_ptr<TraceScratch>> objects;  ///< one per scene object
  bool last_hit_object = false;      ///< whether the last trace's (trace_many: any) hit was an object
  std::size_t object_rays = 0;       ///< object traces of the last call (rays x objects not culled)
  std::vector<RayLaunch> rays;       ///< trace_many's rays not culled for one object (reused)
  std::vector<std::uint32_t> index;  ///< their indices
  std::vector<Hit> object_hits;      ///< and their hits
};

class SceneTracer final : public Tracer {
 public:
  /// Any terrain tracer plus the objects (any number; each must have a tracer). Throws
  /// std::invalid_argument for a null terrain or object tracer.
  SceneTracer(std::shared_ptr<const Tracer> terrain, std::vector<SceneObject> objects);
  /// Any terrain tracer plus one object (id 0, class 0) made of all the triangles (may be empty).
  SceneTracer(std::shared_ptr<const Tracer> terrain, TriangleMesh objects);
  /// HASRM over the field plus one object as above.
  SceneTracer(std::shared_ptr<const HeightField> field, TriangleMesh objects);

  [[nodiscard]] std::unique_ptr<TraceScratch> make_scratch() const override;
  /// scratch must come from this tracer's make_scratch().
  Hit trace(const RayLaunch& ray, const SvpLayers& svp, TraceScratch& scratch) const noexcept override;
  /// The same hits as trace(), each tracer given the whole span of its rays (so HASRM's bundles
  /// work). Allocates only while the scratch's buffers grow.
  void trace_many(std::span<const RayLaunch> rays, const SvpLayers& svp, std::span<Hit> hits,
                  TraceScratch& scratch) const noexcept override;
  [[nodiscard]] const char* name() const noexcept override { return "scene"; }

  [[nodiscard]] const Tracer& terrain() const noexcept { return *terrain_; }
  [[nodiscard]] std::shared_ptr<const Tracer> shared_terrain() const noexcept { return terrain_; }
  [[nodiscard]] std::span<const SceneObject> objects() const noexcept { return objects_; }

  /// Whether a ray whose best hit so far is `best` could meet the mesh before it (the cull).
  [[nodiscard]] static bool may_hit(const RayLaunch& ray, const Hit& best,
                                    const TriangleMesh& mesh) noexcept;

 private:
  std::shared_ptr<const Tracer> terrain_;
  std::vector<SceneObject> objects_;
};

}  // namespace mbemu::core
