#include "src/core/kd_tree.hpp"

#include <cmath>
#include <limits>

// GCC 12 reports a false -Wnull-dereference inside nanoflann's index build (std::vector resize
// inlined from buildIndex); the library code is correct, so the warning is off for this file.
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <nanoflann.hpp>

namespace mbemu::core {
namespace {

/// nanoflann's view of the point array.
struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return points.size(); }
  [[nodiscard]] double kdtree_get_pt(std::uint32_t i, std::size_t dim) const {
    return points[i][static_cast<Eigen::Index>(dim)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box& /*box*/) const {
    return false;  // let nanoflann compute it
  }
};

using Metric = nanoflann::L2_Simple_Adaptor<double, PointCloud, double, std::uint32_t>;
using Index = nanoflann::KDTreeSingleIndexAdaptor<Metric, PointCloud, 3, std::uint32_t>;

/// Collects every point closer than a squared radius into a caller-owned vector.
class WithinResultSet {
 public:
  WithinResultSet(double radius2, std::vector<std::uint32_t>& out) : radius2_(radius2), out_(out) {}
  [[nodiscard]] std::size_t size() const { return out_.size(); }
  [[nodiscard]] bool full() const { return true; }
  bool addPoint(double dist2, std::uint32_t index) {
    if (dist2 < radius2_) out_.push_back(index);
    return true;
  }
  [[nodiscard]] double worstDist() const { return radius2_; }

 private:
  double radius2_;
  std::vector<std::uint32_t>& out_;
};

}  // namespace

struct KdTree3::Impl {
  explicit Impl(std::span<const Eigen::Vector3d> p)
      : cloud{std::vector<Eigen::Vector3d>(p.begin(), p.end())},
        index(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(8)) {}
  PointCloud cloud;
  Index index;
};

KdTree3::KdTree3(std::span<const Eigen::Vector3d> points) : impl_(std::make_unique<Impl>(points)) {}
KdTree3::~KdTree3() = default;
KdTree3::KdTree3(KdTree3&&) noexcept = default;
KdTree3& KdTree3::operator=(KdTree3&&) noexcept = default;

std::size_t KdTree3::size() const noexcept { return impl_->cloud.points.size(); }

KdTree3::Nearest KdTree3::nearest(const Eigen::Vector3d& p, double eps) const noexcept {
  Nearest out;
  out.distance_m = std::numeric_limits<double>::infinity();
  if (impl_->cloud.points.empty()) return out;
  std::uint32_t index = 0;
  double dist2 = std::numeric_limits<double>::infinity();
  nanoflann::KNNResultSet<double, std::uint32_t, std::size_t> result(1);
  result.init(&index, &dist2);
  const double q[3] = {p.x(), p.y(), p.z()};
  // The index is built whenever the cloud is non-empty, so findNeighbors cannot throw here.
  impl_->index.findNeighbors(result, q, nanoflann::SearchParams(32, static_cast<float>(eps)));
  out.index = index;
  out.distance_m = std::sqrt(dist2);
  return out;
}

void KdTree3::within(const Eigen::Vector3d& p, double radius_m,
                     std::vector<std::uint32_t>& out) const {
  out.clear();
  if (impl_->cloud.points.empty() || !(radius_m >= 0.0)) return;
  // Inclusive of points exactly at radius_m.
  const double r2 = radius_m * radius_m * (1.0 + 1e-12) + 1e-300;
  WithinResultSet result(r2, out);
  const double q[3] = {p.x(), p.y(), p.z()};
  impl_->index.findNeighbors(result, q, nanoflann::SearchParams());
}

}  // namespace mbemu::core
