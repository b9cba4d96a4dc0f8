#include "src/core/bvh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "src/core/moller_trumbore.hpp"

namespace mbemu::core {

Bvh::Bvh(const TriangleMesh& mesh) : mesh_(&mesh) {
  const std::size_t n = mesh.triangle_count();
  if (n >= std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("Bvh: too many triangles");
  order_.assign(n, 0U);
  std::vector<Eigen::Vector3d> centroid(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    order_[t] = t;
    centroid[t] = (mesh.vertex(t, 0) + mesh.vertex(t, 1) + mesh.vertex(t, 2)) / 3.0;
  }
  if (n == 0) return;
  nodes_.reserve(2 * (n / kBvhLeafSize + 1));
  build(0, static_cast<std::uint32_t>(n), 1, centroid);
  root_.lo = Eigen::Vector3d(nodes_[0].lo[0], nodes_[0].lo[1], nodes_[0].lo[2]);
  root_.hi = Eigen::Vector3d(nodes_[0].hi[0], nodes_[0].hi[1], nodes_[0].hi[2]);
}

std::uint32_t Bvh::build(std::uint32_t begin, std::uint32_t end, int level,
                         const std::vector<Eigen::Vector3d>& centroid) {
  depth_ = std::max(depth_, level);
  const auto index = static_cast<std::uint32_t>(nodes_.size());
  nodes_.push_back(Node{});
  // Bounds of the triangles and of their centroids.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  Eigen::Vector3d clo = lo;
  Eigen::Vector3d chi = hi;
  for (std::uint32_t k = begin; k < end; ++k) {
    const std::uint32_t t = order_[k];
    for (int corner = 0; corner < 3; ++corner) {
      lo = lo.cwiseMin(mesh_->vertex(t, corner));
      hi = hi.cwiseMax(mesh_->vertex(t, corner));
    }
    clo = clo.cwiseMin(centroid[t]);
    chi = chi.cwiseMax(centroid[t]);
  }
  for (int a = 0; a < 3; ++a) {
    nodes_[index].lo[a] = lo[a];
    nodes_[index].hi[a] = hi[a];
  }
  const std::uint32_t count = end - begin;
  // Leaf: few triangles, or a tree as deep as the traversal stack allows.
  if (count <= kBvhLeafSize || level >= kMaxDepth - 1) {
    nodes_[index].offset = begin;
    nodes_[index].count = static_cast<std::uint16_t>(count);
    return index;
  }
  // Median split on the longest axis of the centroid bounds.
  Eigen::Index axis = 0;
  (chi - clo).maxCoeff(&axis);
  const std::uint32_t mid = begin + count / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](std::uint32_t a, std::uint32_t b) {
                     return centroid[a][axis] < centroid[b][axis];
                   });
  build(begin, mid, level + 1, centroid);
  const std::uint32_t right = build(mid, end, level + 1, centroid);
  nodes_[index].offset = right;
  nodes_[index].count = 0;
  nodes_[index].axis = static_cast<std::uint8_t>(axis);
  return index;
}

bool Bvh::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max,
                    BvhHit& out) const noexcept {
  if (nodes_.empty()) return false;
  // Per-ray invariants of the slab test. A zero component gets a huge finite inverse so that
  // 0 * inv stays 0 (no NaN from 0 * inf).
  double inv[3];
  bool negative[3];
  for (int a = 0; a < 3; ++a) {
    inv[a] = dir[a] != 0.0 ? 1.0 / dir[a] : std::copysign(1e300, dir[a]);
    negative[a] = inv[a] < 0.0;
  }
  const double o[3] = {origin.x(), origin.y(), origin.z()};
  double best_t = t_max;
  bool found = false;
  std::uint32_t stack[kMaxDepth];
  int top = 0;
  std::uint32_t current = 0;
  while (true) {
    const Node& node = nodes_[current];
    // Check the segment [0, best_t] against the node's box.
    double t0 = 0.0;
    double t1 = best_t;
    for (int a = 0; a < 3; ++a) {
      double near_t = (node.lo[a] - o[a]) * inv[a];
      double far_t = (node.hi[a] - o[a]) * inv[a];
      if (negative[a]) std::swap(near_t, far_t);
      t0 = std::max(t0, near_t);
      t1 = std::min(t1, far_t);
    }
    if (t0 <= t1) {
      if (node.count > 0) {
        // Leaf: test its triangles.
        for (std::uint32_t k = node.offset; k < node.offset + node.count; ++k) {
          const std::uint32_t t = order_[k];
          TriangleHit hit;
          if (moller_trumbore(origin, dir, mesh_->vertex(t, 0), mesh_->vertex(t, 1),
                              mesh_->vertex(t, 2), best_t, hit)) {
            best_t = hit.t;
            out.t = hit.t;
            out.triangle = t;
            found = true;
          }
        }
      } else {
        // Inner node: visit the child on the near side of the split first.
        if (negative[node.axis]) {
          stack[top++] = current + 1;
          current = node.offset;
        } else {
          stack[top++] = node.offset;
          current = current + 1;
        }
        continue;
      }
    }
    if (top == 0) break;
    current = stack[--top];
  }
  return found;
}

}  // namespace mbemu::core
