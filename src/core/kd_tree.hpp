#pragma once
// A static KD-tree over 3-D points (mesh vertices, NED metres), built once, queried for the
// nearest point (DASRM's G_near, D_near) and for all points within a radius. Built on nanoflann.
// Queries are const and thread safe; they allocate nothing except that within() may grow the
// caller's output vector (reuse it: its capacity is kept).

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace mbemu::core {

class KdTree3 {
 public:
  /// Copies the points and builds the tree. An empty span gives a tree whose queries find nothing.
  explicit KdTree3(std::span<const Eigen::Vector3d> points);
  ~KdTree3();
  KdTree3(const KdTree3&) = delete;
  KdTree3& operator=(const KdTree3&) = delete;
  KdTree3(KdTree3&&) noexcept;
  KdTree3& operator=(KdTree3&&) noexcept;

  struct Nearest {
    std::uint32_t index = 0;    ///< index into the points given at construction
    double distance_m = 0.0;    ///< Euclidean distance (m); +infinity for an empty tree
  };
  /// The nearest point to p (exact for eps = 0, ties broken arbitrarily). With eps > 0 the
  /// search may stop early (nanoflann's approximate search, on squared distances): the true
  /// nearest distance is then >= distance_m / sqrt(1 + eps).
  [[nodiscard]] Nearest nearest(const Eigen::Vector3d& p, double eps = 0.0) const noexcept;
  /// Clears out and appends the indices of all points within radius_m of p (distance <= radius_m),
  /// in no particular order.
  void within(const Eigen::Vector3d& p, double radius_m, std::vector<std::uint32_t>& out) const;
  [[nodiscard]] std::size_t size() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mbemu::core
