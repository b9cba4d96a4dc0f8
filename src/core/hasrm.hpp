#pragma once
// HASRM, height-aided sound ray marching (paper section 2.3; docs/engine.md "HASRM").
// Phase 1: walk the ray's horizontal projection through the min-depth pyramid, coarse to fine;
// at each cell move the ray by target depth (the cell's shallowest value), never by distance,
// skipping every cell the ray passes above. Phase 2: in the bilinear cell where the ray may meet
// the seabed, bisect on depth, discarding halves whose depth range lies above the exact
// surface's minimum along the ray, until the first crossing is bracketed alone. Phase 3: a
// first-order parametric fit of P = ray depth - terrain depth through the bracket, then Newton
// steps on the exact ray and the exact bilinear surface, so the reported hit lies on the terrain
// (|P| < 1e-10 m). Conventions (holes, grid edge, turning, a start below the seabed): see
// docs/engine.md. The scratch passed to trace() must come from this class's make_scratch().
// Frame: north-east-down metres in the height field's grid frame.
// Thread safety: trace() is const and thread safe; each thread uses its own scratch.

#include <memory>

#include "src/core/height_field.hpp"
#include "src/core/pyramid.hpp"
#include "src/core/ray.hpp"
#include "src/core/ray_bundle.hpp"
#include "src/core/tracer.hpp"

namespace mbemu::core {

/// Work counters of one trace (for tests and profiling).
struct HasrmStats {
  unsigned cells = 0;        ///< pyramid cells visited (phase 1)
  unsigned depth_evals = 0;  ///< ray depth -> horizontal distance evaluations (all phases)
};

class HasrmScratch final : public BundledScratch {
 public:
  HasrmStats stats;  ///< of the last ray traced
};

/// trace() and trace_many() (BundledTracer): the rays' layer tables built together down to
/// the terrain's deepest node.
class HasrmTracer final : public BundledTracer {
 public:
  explicit HasrmTracer(std::shared_ptr<const HeightField> field);
  /// Takes ownership of a field.
  explicit HasrmTracer(HeightField field);

  [[nodiscard]] std::unique_ptr<TraceScratch> make_scratch() const override;
  [[nodiscard]] const char* name() const noexcept override { return "hasrm"; }
  /// The pyramid's levels above 0 (bytes).
  [[nodiscard]] std::size_t memory_bytes() const noexcept override {
    return pyramid_.memory_bytes();
  }

  [[nodiscard]] const HeightField& field() const noexcept { return *field_; }
  [[nodiscard]] const MinPyramid& pyramid() const noexcept { return pyramid_; }

 private:
  [[nodiscard]] double cover_depth_m() const noexcept override { return deepest_m_; }
  /// The terrain's shallowest point (the pyramid's top bound, hole tops included): above it
  /// the walk only ever asks for the start.
  [[nodiscard]] double query_floor_m() const noexcept override {
    return pyramid_.bound(pyramid_.levels() - 1, 0, 0);
  }
  Hit march(const Ray& ray, BundledScratch& scratch) const noexcept override;

  std::shared_ptr<const HeightField> field_;
  MinPyramid pyramid_;
  double deepest_m_ = 0.0;  ///< the deepest valid node: no query of a walk goes below it
};

}  // namespace mbemu::core
