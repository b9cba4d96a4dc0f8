#pragma once
// One sound ray through layered constant-gradient water (hasrm.md, "Sound velocity profile and
// one ray"). Snell's parameter p = sin(theta)/c is constant; the azimuth is constant. Per ray, the
// cumulative horizontal distance, travel time and path length at each layer boundary below the
// start are tabulated once (init); any depth is then a lookup plus one closed form.
// Frame: north-east-down, metres; theta from the vertical (rad); times one-way (s).
// A Ray is not thread safe (even its const queries extend the lazily built table); make one per
// thread (init reuses its storage: no allocation once its capacity covers the profile).

#include <algorithm>
#include <cstddef>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "src/core/layer_math.hpp"
#include "src/core/svp_layers.hpp"
#include "src/core/vertical_angle.hpp"

namespace mbemu::core {

/// A point of a ray, relative to its start.
struct RayPoint {
  double depth_m = 0.0;   ///< absolute depth (m, down)
  double h_m = 0.0;       ///< horizontal distance from the start along the azimuth (m)
  double t_s = 0.0;       ///< one-way travel time from the start (s)
  double path_m = 0.0;    ///< arc length from the start (m)
  VerticalAngle theta{0.0, 1.0};  ///< angle from the vertical at this point
};

class Ray {
 public:
  /// Prepares the ray from p0_ned with direction dir_ned (normalised here; dir z must be > 0).
  /// Returns false (and leaves the ray unusable) for a non-downward or non-finite direction.
  /// The ray keeps a pointer to svp: svp must outlive its use (temporaries are refused).
  bool init(const SvpLayers& svp, const Eigen::Vector3d& p0_ned,
            const Eigen::Vector3d& dir_ned) noexcept;
  bool init(const SvpLayers&& svp, const Eigen::Vector3d& p0_ned,
            const Eigen::Vector3d& dir_ned) = delete;
  /// The same from a launch angle theta0_rad from the vertical in [0, pi/2) and an azimuth
  /// (rad, clockwise from north). False outside that range or for a non-finite input.
  bool init_angle(const SvpLayers& svp, const Eigen::Vector3d& p0_ned, double theta0_rad,
                  double azimuth_rad) noexcept;
  bool init_angle(const SvpLayers&& svp, const Eigen::Vector3d& p0_ned, double theta0_rad,
                  double azimuth_rad) = delete;

  /// The point where the ray reaches depth_m (>= start depth). False where the ray turns above
  /// that depth (see turning_depth_m) — no NaN is ever returned as a point.
  [[nodiscard]] bool at_depth(double depth_m, RayPoint& out) const noexcept;
  /// The point at arc length path_m from the start (fixed-step and distance-aided marching).
  /// False where the ray would have turned before that path length.
  [[nodiscard]] bool at_path_length(double path_m, RayPoint& out) const noexcept;
  /// The point reached after one-way travel time t_s from the start (the sonar's problem).
  /// False where the ray would have turned before that time.
  [[nodiscard]] bool at_time(double t_s, RayPoint& out) const noexcept;
  /// North-east-down position of a point of this ray.
  [[nodiscard]] Eigen::Vector3d position(const RayPoint& pt) const noexcept;
  /// The depth at which the ray becomes horizontal (p * c(z) = 1); +infinity when it never does.
  [[nodiscard]] double turning_depth_m() const noexcept { return turning_depth_m_; }

  /// Fast path of the intersection kernels: horizontal distance (m) at depth_m; 0 above the
  /// start, +infinity below the turning depth. If tan_theta is not null it receives
  /// tan(theta) there (+infinity at the turning depth). One square root, no other
  /// transcendental function.
  [[nodiscard]] double h_at_depth(double depth_m, double* tan_theta = nullptr) const noexcept;

  [[nodiscard]] double snell_p_s_per_m() const noexcept { return p_; }
  [[nodiscard]] double cos_azimuth() const noexcept { return cos_az_; }
  [[nodiscard]] double sin_azimuth() const noexcept { return sin_az_; }
  [[nodiscard]] const Eigen::Vector3d& origin_ned() const noexcept { return p0_ned_; }
  [[nodiscard]] double start_depth_m() const noexcept { return p0_ned_.z(); }
  /// Nodes the table holds now (diagnostics and tests: it grows lazily, see RayBundle).
  [[nodiscard]] std::size_t table_nodes() const noexcept { return nodes_.size(); }
  /// True once init succeeded.
  [[nodiscard]] bool valid() const noexcept { return svp_ != nullptr; }

 private:
  friend class RayBundle;  // builds the tables of many rays at once (ray_bundle.hpp)
  /// The ray at one depth where a layer begins (or at the start, or at the turning point).
  struct Node {
    double z_m;      ///< depth
    double c_m_s;    ///< sound speed
    double cos;      ///< cos(theta)
    double h_m;      ///< cumulative horizontal distance
    double t_s;      ///< cumulative one-way time
    double s_m;      ///< cumulative arc length
    double g_per_s;  ///< gradient of the segment below this node (0 below the profile)
  };
  /// Common part of init and init_angle.
  bool start(const SvpLayers& svp, const Eigen::Vector3d& p0_ned, double sin0, double cos0) noexcept;
  /// Appends the next node; false when the table is complete.
  bool extend() const noexcept;
  /// Appends up to `count` (>= 1) nodes at once, vectorised (the turning node alone).
  void extend_run(std::size_t count) const noexcept;
  /// Builds the table down to depth_m (or to its end).
  void cover_depth(double depth_m) const noexcept;
  /// Index of the node starting the segment that holds depth_m (table covers depth_m; depth_m
  /// below the start). Rebuilds a table that omits boundaries above depth_m first (unskip).
  [[nodiscard]] std::size_t segment_of_depth(double depth_m) const noexcept {
    // Queries come in runs at nearby depths: try the last answer first (never 0 while
    // boundaries are omitted: hint_ >= 1 then).
    const std::size_t h = hint_;
    if (nodes_[h].z_m <= depth_m && (h + 1 == nodes_.size() || depth_m < nodes_[h + 1].z_m)) {
      return h;
    }
    // Node k >= 1 lies on profile point first_point_ + skipped_ + k - 1 (a constant-time
    // lookup), except the turning node, last, which starts its own segment at the turning depth.
    const std::size_t base = first_point_ + skipped_;
    const std::size_t above = svp_->points_above(depth_m);
    std::size_t k = above <= base ? 0 : std::min(above - base, nodes_.size() - 1);
    if (k == 0 && skipped_ > 0) {
      unskip(depth_m);
      return segment_of_depth(depth_m);
    }
    if (k + 1 < nodes_.size() && nodes_[k + 1].z_m <= depth_m) ++k;
    hint_ = k;
    return k;
  }
  /// Rebuilds the table in full from the start down to depth_m: a query fell between the start
  /// and node 1 of a table that omits the boundaries there (RayBundle::cover_depth).
  void unskip(double depth_m) const noexcept;
  /// Fills out from a node and a depth step inside its segment.
  void point_in_segment(const Node& n, double depth_m, double cos2, RayPoint& out) const noexcept;

  const SvpLayers* svp_ = nullptr;
  Eigen::Vector3d p0_ned_ = Eigen::Vector3d::Zero();
  double p_ = 0.0;
  double cos_az_ = 1.0;
  double sin_az_ = 0.0;
  double turning_depth_m_ = 0.0;
  // Cumulative values at each boundary below the start (index 0 = the start point), built
  // lazily: only as deep as a query needed (mutable: a cache, not observable state).
  /// std::allocator whose value-initialisation leaves a trivial type uninitialised, so that
  /// resize() before every field is written costs no zero fill (RayBundle's tables).
  template <class T>
  struct UninitAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
      using other = UninitAllocator<U>;
    };
    UninitAllocator() = default;
    template <class U>
    UninitAllocator(const UninitAllocator<U>&) noexcept {}  // NOLINT(google-explicit-constructor)
    template <class U>
    void construct(U* p) noexcept {
      ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
      ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
  };
  mutable std::vector<Node, UninitAllocator<Node>> nodes_;
  mutable std::size_t next_point_ = 0;  ///< index of the next profile point below the table
  mutable bool complete_ = true;        ///< no node left to add
  std::size_t first_point_ = 0;         ///< the first profile point below the start
  mutable std::size_t hint_ = 0;        ///< segment of the last depth query
  /// Profile boundaries omitted between the start (node 0) and node 1: the tracer never
  /// queries there (RayBundle::cover_depth's from_depth_m); 0 for a full table.
  mutable std::size_t skipped_ = 0;
};

inline double Ray::h_at_depth(double depth_m, double* tan_theta) const noexcept {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Node& s0 = nodes_.front();
  if (!(depth_m > s0.z_m)) {
    if (tan_theta) *tan_theta = p_ * s0.c_m_s / s0.cos;
    return 0.0;
  }
  if (depth_m > turning_depth_m_) {
    if (tan_theta) *tan_theta = kInf;
    return kInf;
  }
  if (!complete_ && nodes_.back().z_m < depth_m) cover_depth(depth_m);
  const Node& n = nodes_[segment_of_depth(depth_m)];  // (s0 stays valid: no reallocation)
  const double dz = depth_m - n.z_m;
  const double c = n.c_m_s + n.g_per_s * dz;
  const double cos = layer::cos_theta_from(p_, n.g_per_s, dz, n.c_m_s, c, n.cos);
  if (tan_theta) *tan_theta = cos > 0.0 ? p_ * c / cos : kInf;
  return n.h_m + layer::dh_m(p_, dz, n.c_m_s, c, n.cos, cos);
}

/// What a sonar computes: the point reached after a one-way travel time t_oneway_s along a ray
/// launched at theta0_rad from the vertical at depth z0_m. h_m is the horizontal distance.
/// False where the ray turns before that time.
[[nodiscard]] bool point_at_time(const SvpLayers& svp, double z0_m, double theta0_rad,
                                 double t_oneway_s, RayPoint& out) noexcept;

}  // namespace mbemu::core
