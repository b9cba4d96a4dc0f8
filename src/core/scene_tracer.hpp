#pragma once
// A seabed scene: the terrain traced by a height-field method (HASRM by default) and objects
// lying on it (wrecks, pipelines: any closed triangle meshes) traced by DASRM, which handles
// arbitrary geometry (paper section 4). For each ray both are traced and the nearer hit along
// the ray (smaller path length) wins; an object hit also stands when the terrain tracer reports
// no hit (turned, out_of_grid, hole): the object tracer applies the turning and extent rules on
// its own. Objects are expected to sit on or above the terrain (make_box_wreck, make_pipeline).
// Frame: north-east-down metres, the height field's grid frame.
// Thread safety: immutable after construction; trace() is const and thread safe with one
// scratch per thread.

#include <memory>
#include <span>
#include <vector>

#include "src/core/dasrm.hpp"
#include "src/core/height_field.hpp"
#include "src/core/tracer.hpp"
#include "src/core/triangle_mesh.hpp"

namespace mbemu::core {

class SceneScratch final : public TraceScratch {
 public:
  std::unique_ptr<TraceScratch> terrain;
  std::unique_ptr<TraceScratch> objects;
  bool last_hit_object = false;  ///< whether the last trace's hit came from an object
  std::vector<Hit> object_hits;  ///< trace_many's object hits (capacity reused)
};

class SceneTracer final : public Tracer {
 public:
  /// Any terrain tracer plus the objects (may be empty). Throws std::invalid_argument for a null
  /// terrain tracer.
  SceneTracer(std::shared_ptr<const Tracer> terrain, TriangleMesh objects);
  /// HASRM over the field plus the objects.
  SceneTracer(std::shared_ptr<const HeightField> field, TriangleMesh objects);

  [[nodiscard]] std::unique_ptr<TraceScratch> make_scratch() const override;
  /// scratch must come from this tracer's make_scratch().
  Hit trace(const RayLaunch& ray, const SvpLayers& svp, TraceScratch& scratch) const noexcept override;
  /// The same hits as trace(), each tracer given the whole span (so HASRM's bundles work).
  /// Allocates only while the scratch's object-hit buffer grows.
  void trace_many(std::span<const RayLaunch> rays, const SvpLayers& svp, std::span<Hit> hits,
                  TraceScratch& scratch) const noexcept override;
  [[nodiscard]] const char* name() const noexcept override { return "scene"; }

  [[nodiscard]] const Tracer& terrain() const noexcept { return *terrain_; }
  [[nodiscard]] const DasrmTracer& objects() const noexcept { return objects_; }

 private:
  /// The nearer of a terrain and an object hit along the ray.
  static Hit nearer(const Hit& ground, const Hit& object, bool& from_object) noexcept;

  std::shared_ptr<const Tracer> terrain_;
  DasrmTracer objects_;
};

}  // namespace mbemu::core
