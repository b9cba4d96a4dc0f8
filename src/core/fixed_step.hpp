#pragma once
// The "traditional" baseline of the paper's section 3: a ray caster that follows the curved ray
// in fixed steps of 20 m of arc and tests each step's straight chord against a BVH of the
// seabed's triangles (axis-aligned boxes, Moller-Trumbore at the leaves). The paper's D_limit
// rule: when the step's start point is farther than D_limit from the scene's bounding box, the
// step is taken without any box or triangle test; D_limit is the step length, since a chord is
// never longer than its arc. A hit is the nearest chord intersection of the first step that has
// one; its position is that point on the chord (not refined on the arc), its travel time, path
// length and angle are interpolated along the step. This is the method's own error: the chord
// sags from the arc by (step^2 / 8R), millimetres in typical water (measured in
// docs/performance.md).
// Thread safety: immutable after construction; trace() is const and thread safe with one
// scratch per thread.

#include <memory>

#include "src/core/bvh.hpp"
#include "src/core/height_field.hpp"
#include "src/core/hole_map.hpp"
#include "src/core/ray.hpp"
#include "src/core/ray_bundle.hpp"
#include "src/core/tracer.hpp"
#include "src/core/triangle_mesh.hpp"

namespace mbemu::core {

inline constexpr double kFixedStepDefault_m = 20.0;

class FixedStepScratch final : public BundledScratch {
 public:
  int steps = 0;       ///< steps of the last trace
  int bvh_queries = 0; ///< steps of the last trace that walked the BVH
};

class FixedStepBvhTracer final : public BundledTracer {
 public:
  /// Any mesh; rays that pass it report out_of_grid. step_m > 0 (throws std::invalid_argument).
  explicit FixedStepBvhTracer(TriangleMesh mesh, double step_m = kFixedStepDefault_m);
  /// The seabed's triangulation, with the engine's hole and out_of_grid conventions (see
  /// DasrmTracer).
  explicit FixedStepBvhTracer(std::shared_ptr<const HeightField> field,
                              double step_m = kFixedStepDefault_m);
  FixedStepBvhTracer(const FixedStepBvhTracer&) = delete;
  FixedStepBvhTracer& operator=(const FixedStepBvhTracer&) = delete;

  [[nodiscard]] std::unique_ptr<TraceScratch> make_scratch() const override;
  /// scratch must come from this tracer's make_scratch().
  [[nodiscard]] const char* name() const noexcept override { return "bvh"; }

  [[nodiscard]] const TriangleMesh& mesh() const noexcept { return mesh_; }
  [[nodiscard]] const Bvh& bvh() const noexcept { return bvh_; }
  [[nodiscard]] double step_m() const noexcept { return step_m_; }

 private:
  /// trace() and trace_many() (BundledTracer): the rays' layer tables built together down to
  /// the mesh's deepest vertex, as HASRM does, so that the comparison is of the methods alone.
  [[nodiscard]] double cover_depth_m() const noexcept override { return mesh_.bounds_hi().z(); }
  Hit march(const Ray& ray, BundledScratch& scratch) const noexcept override;
  std::shared_ptr<const HeightField> field_;
  HoleMap holes_;  // used only with a field
  TriangleMesh mesh_;
  Bvh bvh_;  // refers to mesh_: declared after it; the tracer is neither copied nor moved
  double step_m_;
};

}  // namespace mbemu::core
