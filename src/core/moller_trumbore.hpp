#pragma once
// Moller-Trumbore ray/segment-triangle intersection (Moller and Trumbore, 1997), double sided.
// The segment is origin + t * dir for t in [0, t_max]; dir need not be normalised (t is then in
// units of |dir|). Frame: whatever frame the vertices are in (mbemu uses north-east-down, m).
// The barycentric test is inclusive with a tiny tolerance so that a segment through a shared edge
// or vertex of two triangles hits at least one of them (no cracks between neighbours).
// Pure function: thread safe, noexcept, no allocation.

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mbemu::core {

struct TriangleHit {
  double t = 0.0;  ///< segment parameter of the hit, in [0, t_max]
  double u = 0.0;  ///< barycentric weight of v1
  double v = 0.0;  ///< barycentric weight of v2 (v0 has 1 - u - v)
};

/// Tolerance of the barycentric bounds (dimensionless): accepts points up to this far outside an
/// edge, relative to the triangle's size.
inline constexpr double kTriangleEdgeTolerance = 1e-10;

/// Intersects the segment with triangle (v0, v1, v2). False when the segment misses, is parallel
/// to the triangle's plane (or the triangle is degenerate), or meets the plane outside [0, t_max].
[[nodiscard]] inline bool moller_trumbore(const Eigen::Vector3d& origin,
                                          const Eigen::Vector3d& dir, const Eigen::Vector3d& v0,
                                          const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                                          double t_max, TriangleHit& out) noexcept {
  const Eigen::Vector3d e1 = v1 - v0;
  const Eigen::Vector3d e2 = v2 - v0;
  const Eigen::Vector3d pvec = dir.cross(e2);
  const double det = e1.dot(pvec);
  // Parallel (or degenerate): |det| = |dir . (e1 x e2)| is tiny relative to the magnitudes.
  const double scale = dir.norm() * e1.norm() * e2.norm();
  if (!(std::abs(det) > 1e-14 * scale)) return false;
  const double inv_det = 1.0 / det;
  const Eigen::Vector3d tvec = origin - v0;
  const double u = tvec.dot(pvec) * inv_det;
  if (u < -kTriangleEdgeTolerance || u > 1.0 + kTriangleEdgeTolerance) return false;
  const Eigen::Vector3d qvec = tvec.cross(e1);
  const double v = dir.dot(qvec) * inv_det;
  if (v < -kTriangleEdgeTolerance || u + v > 1.0 + kTriangleEdgeTolerance) return false;
  const double t = e2.dot(qvec) * inv_det;
  if (t < 0.0 || t > t_max) return false;
  out.t = t;
  out.u = u;
  out.v = v;
  return true;
}

}  // namespace mbemu::core
