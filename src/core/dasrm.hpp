#pragma once
// DASRM, distance-aided sound ray marching (paper section 2.2): sphere tracing along the curved
// ray with a KD-tree over the mesh vertices in place of a signed distance field, and
// Moller-Trumbore on short chords near the surface. Works on any triangle mesh: the seabed's
// triangulation, or objects on it (wrecks, pipelines; see scene_tracer.hpp).
//
// One ray, from arc length s = 0:
//  1. Far phase. The KD-tree gives the nearest vertex G_near at distance D_near. While
//     D_near > D_limit (the longest triangle edge, l_tri, as the paper sets it) the ray advances
//     D_near - r_cover along its arc (Ray::at_path_length, which crosses layers), where r_cover
//     bounds the distance from any surface point to the nearest corner of its triangle
//     (TriangleMesh::cover_radius_m). The surface is then at least D_near - r_cover away, so
//     the arc (never shorter than its chord) cannot cross it: no intersection is skipped. The
//     paper advances the full D_near and accepts the KD-tree's error e_r; subtracting r_cover
//     is what makes the step provably safe. Far from the seabed the nearest-vertex query uses
//     nanoflann's approximate search (DasrmOptions::kd_eps) and the step its proven lower bound
//     D / sqrt(1 + eps): the same safety, about half the KD-tree work.
//  2. Near phase (D_near <= D_limit). The ray advances by a chord of at most
//     min(D_limit / 2, 10 m) and tests it with Moller-Trumbore against the triangles around the
//     vertices within |chord| / 2 + r_cover of the chord's midpoint: the 1-rings (n = 6 on a
//     grid, the paper's choice) of G_near and its neighbours. Every triangle that meets the chord
//     has a corner in that ball, so no triangle is missed (the paper tests only G_near's ring,
//     which a chord can leave).
//  3. The chord's nearest hit is then refined on the exact arc (regula falsi on the signed
//     distance to that triangle's plane), so the reported point lies on the triangulated surface
//     and on the curved ray; travel time and path length come from the ray's closed forms.
// Limits: the arc is replaced by its chord only to choose the triangle; a chord of 10 m in a
// gradient of 0.5 /s sags less than 4 mm from the arc, so only a grazing hit thinner than that
// could be missed.
// Thread safety: the tracer is immutable after construction; trace() is const and thread safe
// with one DasrmScratch per thread.

#include <cstdint>
#include <memory>
#include <vector>

#include "src/core/height_field.hpp"
#include "src/core/hole_map.hpp"
#include "src/core/kd_tree.hpp"
#include "src/core/ray.hpp"
#include "src/core/ray_bundle.hpp"
#include "src/core/tracer.hpp"
#include "src/core/triangle_mesh.hpp"

namespace mbemu::core {

struct DasrmOptions {
  /// Near-phase chord length (m); 0 picks min(D_limit / 2, 10 m).
  double near_chord_m = 0.0;
  /// Start marching where the ray reaches the depth of the mesh's shallowest vertex instead of
  /// at its origin (for small objects deep below the sonar; off for the paper's baseline).
  bool start_at_top = false;
  /// Approximation of the far-phase nearest-vertex search (nanoflann eps, >= 0). The step uses
  /// the proven lower bound D / sqrt(1 + eps), so results stay exact; only the work changes.
  double kd_eps = 1.0;
  /// Safety bound on marching iterations per ray; a ray that needs more reports out_of_grid.
  int max_iterations = 100000;
};

/// Per-thread memory of DasrmTracer (and statistics of the last ray traced with it).
class DasrmScratch final : public BundledScratch {
 public:
  std::vector<std::uint32_t> vertices;   ///< KD-tree radius query result (capacity reused)
  std::vector<std::uint32_t> triangles;  ///< candidate triangles of one chord
  int iterations = 0;                    ///< marching steps of the last trace
  int triangle_tests = 0;                ///< Moller-Trumbore calls of the last trace
};

class DasrmTracer final : public BundledTracer {
 public:
  /// Any mesh; rays that pass it report out_of_grid.
  explicit DasrmTracer(TriangleMesh mesh, DasrmOptions options = {});
  /// The seabed: the field's triangulation (TriangleMesh::from_height_field), with the engine's
  /// conventions: a ray in a no-data cell at or below the hole top before a hit reports hole, one
  /// that leaves the grid before a hit reports out_of_grid.
  explicit DasrmTracer(std::shared_ptr<const HeightField> field, DasrmOptions options = {});

  [[nodiscard]] std::unique_ptr<TraceScratch> make_scratch() const override;
  /// scratch must come from this tracer's make_scratch().
  [[nodiscard]] const char* name() const noexcept override { return "dasrm"; }

  [[nodiscard]] const TriangleMesh& mesh() const noexcept { return mesh_; }
  /// The paper's D_limit = l_tri (m).
  [[nodiscard]] double d_limit_m() const noexcept { return d_limit_m_; }
  [[nodiscard]] double near_chord_m() const noexcept { return chord_m_; }

 private:
  /// trace() and trace_many() (BundledTracer): the rays' layer tables built together down to
  /// the mesh's deepest vertex, as HASRM does, so that the comparison is of the methods alone.
  [[nodiscard]] double cover_depth_m() const noexcept override { return mesh_.bounds_hi().z(); }
  Hit march(const Ray& ray, BundledScratch& scratch) const noexcept override;
  void init();

  std::shared_ptr<const HeightField> field_;  // null for a plain mesh
  HoleMap holes_;                             // used only with a field
  TriangleMesh mesh_;
  KdTree3 kd_;
  DasrmOptions options_;
  double d_limit_m_ = 0.0;
  double cover_m_ = 0.0;
  double chord_m_ = 0.0;
  double kd_shrink_ = 1.0;
};

}  // namespace mbemu::core
