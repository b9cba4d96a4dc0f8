#pragma once
// An indexed triangle mesh in the local north-east-down frame (x north, y east, z depth below the
// water surface; metres), with the vertex -> incident-triangle adjacency DASRM needs, and the
// builders for seabed scenes: a height field's triangulation and simple objects lying on it
// (a box wreck, a cylindrical pipeline).
// Immutable after construction: thread safe to share.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "src/core/height_field.hpp"
#include "src/core/hit.hpp"

namespace mbemu::core {

using TriangleIndices = std::array<std::uint32_t, 3>;

class TriangleMesh {
 public:
  TriangleMesh() = default;
  /// Any mesh (open or closed, any orientation). Throws std::invalid_argument for a vertex index
  /// out of range, a non-finite vertex or more than 2^32 - 1 vertices.
  TriangleMesh(std::vector<Eigen::Vector3d> vertices_ned, std::vector<TriangleIndices> triangles);

  /// The height field's surface as triangles: two per cell, split along the diagonal from node
  /// (i, j) to node (i + 1, j + 1), i.e. triangles {(i,j), (i+1,j), (i+1,j+1)} (the half where
  /// the north fraction u >= the east fraction v) and {(i,j), (i+1,j+1), (i,j+1)}. Cells with a
  /// no-data corner are skipped (holes); nodes used by no triangle are left out. Every interior
  /// vertex has 6 incident triangles. On planar terrain this equals the bilinear surface; on
  /// curved terrain the two differ inside a cell by at most |z00 + z11 - z01 - z10| / 4.
  [[nodiscard]] static TriangleMesh from_height_field(const HeightField& field);

  /// Adds another mesh's vertices and triangles (e.g. objects on the seabed).
  void append(const TriangleMesh& other);

  [[nodiscard]] std::span<const Eigen::Vector3d> vertices() const noexcept { return vertices_; }
  [[nodiscard]] std::span<const TriangleIndices> triangles() const noexcept { return triangles_; }
  [[nodiscard]] std::size_t vertex_count() const noexcept { return vertices_.size(); }
  [[nodiscard]] std::size_t triangle_count() const noexcept { return triangles_.size(); }
  [[nodiscard]] const Eigen::Vector3d& vertex(std::uint32_t t, int k) const noexcept {
    return vertices_[triangles_[t][static_cast<std::size_t>(k)]];
  }
  /// Indices of the triangles that use vertex v.
  [[nodiscard]] std::span<const std::uint32_t> triangles_of_vertex(std::uint32_t v) const noexcept {
    return {vertex_triangles_.data() + vertex_offset_[v],
            vertex_offset_[v + 1] - vertex_offset_[v]};
  }
  /// Longest triangle edge (m): the paper's l_tri, DASRM's D_limit.
  [[nodiscard]] double longest_edge_m() const noexcept { return longest_edge_m_; }
  /// An upper bound (m) on the distance from any point of the surface to the nearest vertex of
  /// its own triangle (the circumradius of a non-obtuse triangle, half the longest edge of an
  /// obtuse one; maximum over triangles). Always <= longest_edge_m() / sqrt(3).
  [[nodiscard]] double cover_radius_m() const noexcept { return cover_radius_m_; }
  /// Axis-aligned bounds of all vertices (NED, m); lo > hi for an empty mesh.
  [[nodiscard]] const Eigen::Vector3d& bounds_lo() const noexcept { return lo_; }
  [[nodiscard]] const Eigen::Vector3d& bounds_hi() const noexcept { return hi_; }
  [[nodiscard]] bool empty() const noexcept { return triangles_.empty(); }

 private:
  void finish();

  std::vector<Eigen::Vector3d> vertices_;
  std::vector<TriangleIndices> triangles_;
  std::vector<std::size_t> vertex_offset_;       // size vertex_count + 1
  std::vector<std::uint32_t> vertex_triangles_;  // CSR list of incident triangles
  double longest_edge_m_ = 0.0;
  double cover_radius_m_ = 0.0;
  Eigen::Vector3d lo_ = Eigen::Vector3d::Constant(1.0);
  Eigen::Vector3d hi_ = Eigen::Vector3d::Constant(-1.0);
};

/// Depth (m) of the field's triangulated surface (TriangleMesh::from_height_field) at (x_m, y_m);
/// NaN outside the grid or in a hole cell.
[[nodiscard]] double triangulated_depth_m(const HeightField& field, double x_m, double y_m) noexcept;

/// Where a ray's horizontal projection from (x_m, y_m) along the azimuth (cos_az, sin_az) is
/// inside the mesh's north-east bounds (widened by 1 mm): horizontal distances (m) from
/// enter_m (>= 0) to exit_m; exit_m < enter_m when it never is (exit_m = -infinity);
/// exit_m = +infinity for a vertical ray above the bounds.
struct HorizontalSpan {
  double enter_m;
  double exit_m;
};
[[nodiscard]] HorizontalSpan horizontal_span_m(const TriangleMesh& mesh, double x_m, double y_m,
                                               double cos_az, double sin_az) noexcept;

/// Horizontal distance (m) along the azimuth (cos_az, sin_az) from (x_m, y_m) at which a ray's
/// horizontal projection leaves the mesh's north-east bounds (widened by 1 mm); -infinity when
/// the projection never meets them ahead; +infinity for a vertical ray above the bounds.
[[nodiscard]] double horizontal_exit_m(const TriangleMesh& mesh, double x_m, double y_m,
                                       double cos_az, double sin_az) noexcept;

/// The status of a ray that got beneath a terrain mesh without hitting it (deeper than every
/// vertex, or hitting a triangle's underside), at (x_m, y_m): `hole` inside the field's extent
/// (only a no-data cell lets a ray through), `out_of_grid` outside it or without a field.
[[nodiscard]] inline HitStatus status_beneath_terrain(const HeightField* field, double x_m,
                                                      double y_m) noexcept {
  return field != nullptr && field->contains(x_m, y_m) ? HitStatus::hole : HitStatus::out_of_grid;
}

/// A wreck modelled as a closed rectangular box lying on the seabed.
struct BoxWreckSpec {
  double x_m = 0.0;          ///< centre, north (m)
  double y_m = 0.0;          ///< centre, east (m)
  double length_m = 50.0;    ///< along heading (m), > 0
  double width_m = 10.0;     ///< across heading (m), > 0
  double height_m = 8.0;     ///< top above the seabed at the centre (m), > 0
  double heading_deg = 0.0;  ///< direction of the length axis, clockwise from north (deg)
};

/// The box's top face lies height_m above the seabed depth at its centre; its bottom face lies
/// 0.5 m below the deepest seabed sampled over its footprint, so it never floats. Throws
/// std::invalid_argument for non-positive sizes or a centre outside the field or in a hole.
[[nodiscard]] TriangleMesh make_box_wreck(const HeightField& seabed, const BoxWreckSpec& spec);

/// A pipeline: a closed polygonal cylinder lying on the seabed from (x0, y0) to (x1, y1).
struct PipelineSpec {
  double x0_m = 0.0;         ///< start, north (m)
  double y0_m = 0.0;         ///< start, east (m)
  double x1_m = 100.0;       ///< end, north (m)
  double y1_m = 0.0;         ///< end, east (m)
  double radius_m = 0.5;     ///< outer radius (m), > 0
  int sides = 16;            ///< polygon sides of the cross-section, >= 3 (vertex 0 on top)
  double station_m = 5.0;    ///< spacing of the cross-sections along the pipe (m), > 0
};

/// The pipe follows the seabed: at each station its axis lies radius_m above the bilinear
/// seabed depth there, so the pipe's top (a polygon vertex) is 2 * radius_m above the seabed.
/// Throws std::invalid_argument for bad sizes or a station outside the field or in a hole.
[[nodiscard]] TriangleMesh make_pipeline(const HeightField& seabed, const PipelineSpec& spec);

}  // namespace mbemu::core
