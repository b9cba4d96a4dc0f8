#pragma once
// A bounding volume hierarchy over a triangle mesh's triangles: axis-aligned boxes, median split
// on the longest axis of the centroid bounds, a flat depth-first node array (left child follows
// its parent; the right child's index is stored), leaves of at most kBvhLeafSize triangles.
// Queries walk the tree with a fixed-size stack on the C stack and test leaves with
// Moller-Trumbore. Frame: the mesh's (north-east-down, metres).
// Built once; queries are const, noexcept, allocation-free and thread safe. The Bvh keeps a
// reference to the mesh: the mesh must outlive it.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "src/core/triangle_mesh.hpp"

namespace mbemu::core {

inline constexpr std::uint32_t kBvhLeafSize = 4;

struct Aabb {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1.0);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-1.0);
  /// Euclidean distance (m) from p to the box; 0 inside.
  [[nodiscard]] double distance_m(const Eigen::Vector3d& p) const noexcept {
    return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).norm();
  }
};

struct BvhHit {
  double t = 0.0;               ///< segment parameter of the nearest hit (units of |dir|)
  std::uint32_t triangle = 0;   ///< index into the mesh's triangles
};

class Bvh {
 public:
  explicit Bvh(const TriangleMesh& mesh);

  /// Nearest triangle hit by origin + t * dir, t in [0, t_max]. False when none.
  [[nodiscard]] bool intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                               double t_max, BvhHit& out) const noexcept;
  /// The root box (all triangles); empty (lo > hi) for an empty mesh.
  [[nodiscard]] const Aabb& bounds() const noexcept { return root_; }
  [[nodiscard]] std::size_t node_count() const noexcept { return nodes_.size(); }
  [[nodiscard]] int depth() const noexcept { return depth_; }
  /// Deepest tree the fixed-size traversal stack supports.
  static constexpr int kMaxDepth = 64;

 private:
  struct Node {
    double lo[3];
    double hi[3];
    std::uint32_t offset;  ///< leaf: first entry in order_; inner: index of the right child
    std::uint16_t count;   ///< leaf: triangle count (> 0); inner: 0
    std::uint8_t axis;     ///< inner: split axis (the near child is visited first)
    std::uint8_t pad;
  };
  std::uint32_t build(std::uint32_t begin, std::uint32_t end, int level,
                      const std::vector<Eigen::Vector3d>& centroid);

  const TriangleMesh* mesh_;
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> order_;  // triangle indices, leaf by leaf
  Aabb root_;
  int depth_ = 0;
};

}  // namespace mbemu::core
