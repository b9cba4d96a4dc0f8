#pragma once
// The peer a user would pick: a chord caster over Intel Embree 3's BVH (the best-known CPU ray
// tracer), tuned as far as this method goes (issue 14; docs/performance.md). The curved ray is
// cut into 20 m chords of arc by the same closed forms as the fixed-step baseline
// (fixed_step.hpp); no chord is generated above the terrain: the first is the one holding the
// point 20 m above the shallowest vertex (found in closed form, Ray::at_depth), on the same 20 m
// grid of arc length as the baseline's. The layer tables of 16 rays are built together
// (RayBundle), and the 16 rays' chords go to Embree as one coherent packet (rtcIntersect16)
// until every ray is decided. A chord hit is refined on the exact arc against the triangle's
// plane, as DASRM does (refine_on_arc), so the reported point lies on the triangulated seabed.
// The scene: the height field's triangulation (TriangleMesh::from_height_field), vertices in
// float relative to the mesh's centre, BVH quality high, robust (watertight) traversal.
// Conventions (holes, grid edge, turning, a start below the seabed): those of the other methods
// (docs/engine.md), through the same helpers (arc_march.hpp).
// Frame: north-east-down metres in the height field's grid frame.
// Thread safety: immutable after construction; trace() is const and thread safe with one
// scratch per thread (Embree's scene queries are thread safe).

#include <cstddef>
#include <memory>

#include "src/core/height_field.hpp"
#include "src/core/hole_map.hpp"
#include "src/core/ray_bundle.hpp"
#include "src/core/tracer.hpp"
#include "src/core/triangle_mesh.hpp"

namespace mbemu::core {

/// Counters of the last bundle traced (tests and profiling).
struct EmbreeStats {
  unsigned packets = 0;  ///< rtcIntersect16 calls
  unsigned chords = 0;   ///< chords traced (active lanes over all packets)
};

class EmbreeTracer final : public BundledTracer {
 public:
  static constexpr double kChordDefault_m = 20.0;

  /// The field's triangulation. Throws std::invalid_argument for a null field or chord_m <= 0,
  /// std::runtime_error when Embree cannot create its device or scene.
  explicit EmbreeTracer(std::shared_ptr<const HeightField> field,
                        double chord_m = kChordDefault_m);
  ~EmbreeTracer() override;
  EmbreeTracer(const EmbreeTracer&) = delete;
  EmbreeTracer& operator=(const EmbreeTracer&) = delete;

  [[nodiscard]] std::unique_ptr<TraceScratch> make_scratch() const override;
  [[nodiscard]] const char* name() const noexcept override { return "embree"; }
  /// Embree's BVH as its memory monitor counted it during the build, plus the vertex and
  /// index buffers (bytes).
  [[nodiscard]] std::size_t memory_bytes() const noexcept override {
    return bvh_bytes_ + buffer_bytes_;
  }
  [[nodiscard]] std::size_t bvh_bytes() const noexcept { return bvh_bytes_; }
  [[nodiscard]] std::size_t buffer_bytes() const noexcept { return buffer_bytes_; }
  [[nodiscard]] double chord_m() const noexcept { return chord_m_; }
  [[nodiscard]] const TriangleMesh& mesh() const noexcept { return mesh_; }
  /// The counters of the last bundle traced with `scratch` (from this class's make_scratch()).
  [[nodiscard]] static EmbreeStats stats(const TraceScratch& scratch) noexcept;

 private:
  [[nodiscard]] double cover_depth_m() const noexcept override { return mesh_.bounds_hi().z(); }
  Hit march(const Ray& ray, BundledScratch& scratch) const noexcept override;
  void march_bundle(std::size_t count, Hit* hits, BundledScratch& scratch) const noexcept override;

  std::shared_ptr<const HeightField> field_;
  HoleMap holes_;
  TriangleMesh mesh_;
  double chord_m_;
  Eigen::Vector3d origin_ned_;  ///< Embree's coordinates are float, relative to this point
  struct Embree;                ///< the device and scene (embree headers stay in the .cpp)
  std::unique_ptr<Embree> embree_;
  std::size_t bvh_bytes_ = 0;
  std::size_t buffer_bytes_ = 0;
};

}  // namespace mbemu::core
