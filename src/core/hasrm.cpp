#include "src/core/hasrm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace mbemu::core {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Depth brackets narrower than this (m) end the bisection: the crossing is located to it.
constexpr double kDepthResolutionM = 1e-9;
/// Phase 3 stops when the ray is this close (m) to the bilinear surface.
constexpr double kOnSurfaceM = 1e-10;

/// Powers of two for the pyramid's cell sizes (std::ldexp is a library call).
constexpr std::array<double, 64> kPow2 = [] {
  std::array<double, 64> a{};
  double v = 1.0;
  for (double& x : a) {
    x = v;
    v *= 2.0;
  }
  return a;
}();
constexpr std::array<double, 64> kInvPow2 = [] {
  std::array<double, 64> a{};
  double v = 1.0;
  for (double& x : a) {
    x = v;
    v *= 0.5;
  }
  return a;
}();

/// The bilinear surface along the ray's horizontal line inside one cell: a quadratic in
/// tau = h - h_entry (m), exact (no approximation).
struct CellLine {
  double g0;  ///< depth at the cell entry (m)
  double g1;  ///< slope (m per m of h)
  double g2;  ///< curvature term (m per m^2)
  [[nodiscard]] double depth(double tau) const noexcept { return g0 + tau * (g1 + tau * g2); }
  [[nodiscard]] double slope(double tau) const noexcept { return g1 + 2.0 * g2 * tau; }
  /// Exact minimum over [t0, t1].
  [[nodiscard]] double min_over(double t0, double t1) const noexcept {
    double m = std::min(depth(t0), depth(t1));
    if (g2 > 0.0) {
      const double ts = -g1 / (2.0 * g2);
      if (ts > t0 && ts < t1) m = std::min(m, depth(ts));
    }
    return m;
  }
};

/// A depth interval of the ray with its horizontal distances, tan(theta) and
/// P = ray depth - terrain depth at both ends.
struct Interval {
  double za, ha, ta, pa;
  double zb, hb, tb, pb;
};

/// One trace: the ray, its line through the grid, the work counters.
class Walk {
 public:
  Walk(const Ray& ray, const MinPyramid& pyramid, double deepest_m, HasrmStats& stats) noexcept
      : ray_(ray), pyr_(pyramid), field_(pyramid.field()), deepest_m_(deepest_m), stats_(stats) {}

  Hit run() noexcept;

 private:
  enum class CellOutcome { hit, clear };

  double h_of(double z, double* tan_theta = nullptr) noexcept {
    ++stats_.depth_evals;
    return ray_.h_at_depth(z, tan_theta);
  }
  /// Depth where the ray's horizontal distance is h_t, inside the bracket [zl, zu] with
  /// H(zl) = hl <= h_t <= hu = H(zu): safeguarded Newton (dH/dz = tan theta).
  double depth_at_h(double h_t, double zl, double hl, double zu, double hu,
                    double& tan_theta) noexcept;
  /// Phases 2 and 3 in level-0 cell (i, j) over h in [h_a, h_b].
  CellOutcome solve_cell(std::size_t i, std::size_t j, double h_a, double h_b) noexcept;
  Hit make_hit(double z) noexcept;

  const Ray& ray_;
  const MinPyramid& pyr_;
  const HeightField& field_;
  double deepest_m_;  ///< the field's deepest node
  HasrmStats& stats_;
  // The line: level-0 cell coordinates u (north), v (east) at h = 0 and per metre of h.
  double u0_ = 0.0, v0_ = 0.0, du_ = 0.0, dv_ = 0.0;
  double inv_du_ = 0.0, inv_dv_ = 0.0;  ///< 1 / du_, 1 / dv_ (0 where the line is parallel)
  double z_turn_ = kInf, h_turn_ = kInf;
  // Known point of the ray above the terrain: all of the ray up to h_lo_ is clear, and the
  // ray is at depth z_lo_ there.
  double z_lo_ = 0.0, h_lo_ = 0.0, tan_lo_ = 0.0;
  double z_hit_ = 0.0;
};

double Walk::depth_at_h(double h_t, double zl, double hl, double zu, double hu,
                        double& tan_theta) noexcept {
  double z = hu > hl ? zl + (h_t - hl) * (zu - zl) / (hu - hl) : 0.5 * (zl + zu);
  for (int it = 0; it < 100; ++it) {
    if (!(z > zl && z < zu)) z = 0.5 * (zl + zu);
    const double h = h_of(z, &tan_theta);
    if (h < h_t) {
      zl = z;
      hl = h;
    } else {
      zu = z;
      hu = h;
    }
    if (std::fabs(h - h_t) <= 1e-12 * (1.0 + h_t) || zu - zl <= 1e-12 * (1.0 + std::fabs(zu))) {
      return z;
    }
    // Newton where it stays inside the bracket, bisection otherwise (and after many steps).
    const double zn = tan_theta > 0.0 && it < 40 ? z + (h_t - h) / tan_theta : 0.5 * (zl + zu);
    z = zn;
  }
  z = 0.5 * (zl + zu);
  (void)h_of(z, &tan_theta);
  return z;
}

Walk::CellOutcome Walk::solve_cell(std::size_t i, std::size_t j, double h_a,
                                   double h_b) noexcept {
  const double z00 = field_.node(i, j);
  const double z10 = field_.node(i + 1, j);
  const double z01 = field_.node(i, j + 1);
  const double z11 = field_.node(i + 1, j + 1);
  const double deepest = std::max(std::max(z00, z10), std::max(z01, z11));
  // The surface along the line, relative to the cell entry.
  const double ua = u0_ + du_ * h_a - static_cast<double>(i);
  const double va = v0_ + dv_ * h_a - static_cast<double>(j);
  const double a = z10 - z00;
  const double b = z01 - z00;
  const double c = z00 - z10 - z01 + z11;
  const CellLine line{z00 + a * ua + b * va + c * ua * va, a * du_ + b * dv_ + c * (ua * dv_ + va * du_),
                      c * du_ * dv_};
  const double tau_b = h_b - h_a;
  const auto p_at = [&](double z, double h) { return z - line.depth(std::clamp(h - h_a, 0.0, tau_b)); };

  // Ray depth at the cell entry.
  Interval iv{};
  if (h_lo_ >= h_a) {
    iv.za = z_lo_;
    iv.ha = h_a;
    iv.ta = tan_lo_;
  } else {
    double zu = deepest;
    double hu = h_of(zu);
    while (hu < h_a && std::isfinite(hu)) {  // only by rounding: the entry is above `deepest`
      zu += std::max(1.0, zu - z_lo_);
      hu = h_of(zu);
    }
    if (!std::isfinite(hu)) {
      zu = z_turn_;
      hu = h_turn_;
    }
    iv.za = depth_at_h(h_a, z_lo_, h_lo_, zu, hu, iv.ta);
    iv.ha = h_a;
  }
  iv.pa = p_at(iv.za, iv.ha);
  if (iv.pa >= 0.0) {
    z_hit_ = iv.za;  // on the entry edge (the neighbour cleared the ray just above it)
    return CellOutcome::hit;
  }
  // Ray depth at the cell exit, or at the deepest corner if the ray gets there first (then a
  // crossing is certain: no point of the cell is deeper).
  const double h_deep = h_of(deepest, &iv.tb);
  bool certain = false;
  if (h_deep <= h_b) {
    iv.zb = deepest;
    iv.hb = h_deep;
    certain = true;
  } else if (h_b >= h_turn_) {
    iv.zb = z_turn_;
    iv.hb = h_turn_;
  } else {
    iv.zb = depth_at_h(h_b, iv.za, iv.ha, deepest, h_deep, iv.tb);
    iv.hb = h_b;
  }
  if (!certain && iv.zb == z_turn_) iv.tb = kInf;
  iv.pb = certain ? std::max(0.0, p_at(iv.zb, iv.hb)) : p_at(iv.zb, iv.hb);
  const double z_exit = iv.zb;
  const double h_exit = iv.hb;
  const double tan_exit = iv.tb;

  // Phase 2: bisection on depth, first (shallowest) half first. A half is discarded when its
  // deepest ray point lies above the surface's exact minimum over its horizontal range.
  std::array<Interval, 128> stack;
  std::size_t top = 0;
  stack[top++] = iv;
  while (top > 0) {
    const Interval s = stack[--top];
    const double t0 = std::clamp(s.ha - h_a, 0.0, tau_b);
    const double t1 = std::clamp(s.hb - h_a, 0.0, tau_b);
    if (s.zb < line.min_over(t0, t1)) continue;
    const bool brackets = s.pa < 0.0 && s.pb >= 0.0;
    if (brackets) {
      // Single crossing where P' = 1 - G'(h) tan(theta) stays positive over the interval.
      const double g_max = std::max(line.slope(t0), line.slope(t1));
      const double tan_max = std::max(s.ta, s.tb);
      const bool single = g_max <= 0.0 || g_max * tan_max < 0.99;
      if (single || s.zb - s.za < kDepthResolutionM) {
        // Phase 3: the linear (first-order) parametric model of P through the bracket, then
        // safeguarded Newton on the exact ray and surface.
        double lo = s.za, plo = s.pa, hi = s.zb, phi = s.pb;
        double z = lo - plo * (hi - lo) / (phi - plo);
        for (int it = 0; it < 60; ++it) {
          if (!(z > lo && z < hi)) z = 0.5 * (lo + hi);
          double tan_theta = 0.0;
          const double h = h_of(z, &tan_theta);
          const double pz = p_at(z, h);
          if (pz < 0.0) {
            lo = z;
            plo = pz;
          } else {
            hi = z;
            phi = pz;
          }
          if (std::fabs(pz) < kOnSurfaceM || hi - lo < 1e-13 * (1.0 + hi)) break;
          const double slope = 1.0 - line.slope(std::clamp(h - h_a, 0.0, tau_b)) * tan_theta;
          z = slope > 0.0 && std::isfinite(slope) ? z - pz / slope : 0.5 * (lo + hi);
        }
        z_hit_ = z;
        return CellOutcome::hit;
      }
    }
    if (s.zb - s.za < kDepthResolutionM || top + 2 > stack.size()) continue;  // a graze
    Interval left = s;
    Interval right = s;
    const double zm = 0.5 * (s.za + s.zb);
    double tm = 0.0;
    const double hm = h_of(zm, &tm);
    const double pm = p_at(zm, hm);
    left.zb = right.za = zm;
    left.hb = right.ha = hm;
    left.tb = right.ta = tm;
    left.pb = right.pa = pm;
    stack[top++] = right;
    stack[top++] = left;
  }
  // No crossing in this cell: the ray leaves it above the surface.
  z_lo_ = z_exit;
  h_lo_ = h_exit;
  tan_lo_ = tan_exit;
  return CellOutcome::clear;
}

Hit Walk::make_hit(double z) noexcept {
  Hit hit;
  RayPoint pt;
  if (!ray_.at_depth(std::min(z, z_turn_), pt)) return hit;
  hit.status = HitStatus::hit;
  hit.p_ned = ray_.position(pt);
  hit.t_oneway_s = pt.t_s;
  hit.path_m = pt.path_m;
  hit.theta = pt.theta;
  return hit;
}

Hit Walk::run() noexcept {
  Hit hit;  // out_of_grid, NaN fields
  const Eigen::Vector3d& p0 = ray_.origin_ned();
  const double cell = field_.cell_m();
  u0_ = (p0.x() - field_.x0_m()) / cell;
  v0_ = (p0.y() - field_.y0_m()) / cell;
  const auto u_max = static_cast<double>(pyr_.rows(0));
  const auto v_max = static_cast<double>(pyr_.cols(0));
  if (!(u0_ >= 0.0 && u0_ <= u_max && v0_ >= 0.0 && v0_ <= v_max)) return hit;
  du_ = ray_.cos_azimuth() / cell;
  dv_ = ray_.sin_azimuth() / cell;
  // Cell exits by multiplication (a division per cell and axis is the walk's slowest step).
  // A component so small that its inverse overflows is taken as parallel to that axis.
  inv_du_ = 1.0 / du_;
  inv_dv_ = 1.0 / dv_;
  if (!std::isfinite(inv_du_)) du_ = inv_du_ = 0.0;
  if (!std::isfinite(inv_dv_)) dv_ = inv_dv_ = 0.0;
  z_turn_ = ray_.turning_depth_m();
  // A ray that turns below the deepest node meets the seabed or leaves the grid first: its
  // turning point never matters (and its table need not reach it).
  h_turn_ = z_turn_ <= deepest_m_ ? h_of(z_turn_) : kInf;
  z_lo_ = p0.z();
  h_lo_ = 0.0;
  (void)ray_.h_at_depth(z_lo_, &tan_lo_);

  // Cell of a level holding coordinate `x` (level-0 units), ties broken along the direction.
  const auto index_of = [](double x, double dx, std::size_t level, std::size_t n,
                           std::size_t first, std::size_t last) {
    // x >= 0 inside the grid, so truncation is floor (std::floor is a library call here).
    const double s = std::max(0.0, x * kInvPow2[level]);
    auto k = static_cast<std::size_t>(s);
    if (dx < 0.0 && k > 0 && s == static_cast<double>(k)) --k;
    k = std::min(k, n - 1);
    return std::clamp(k, first, last);
  };

  const std::size_t top = pyr_.levels() - 1;
  std::size_t level = top;
  std::size_t i = index_of(u0_, du_, level, pyr_.rows(level), 0, pyr_.rows(level) - 1);
  std::size_t j = index_of(v0_, dv_, level, pyr_.cols(level), 0, pyr_.cols(level) - 1);
  double h_cur = 0.0;
  const std::size_t max_cells = 64 * (pyr_.rows(0) + pyr_.cols(0)) * pyr_.levels() + 1024;
  for (std::size_t visit = 0; visit < max_cells; ++visit) {
    ++stats_.cells;
    // Where the line leaves this cell.
    const double size = kPow2[level];
    const double u_lo = static_cast<double>(i) * size;
    const double u_hi = std::min(u_lo + size, u_max);
    const double v_lo = static_cast<double>(j) * size;
    const double v_hi = std::min(v_lo + size, v_max);
    const double exit_u =
        du_ > 0.0 ? (u_hi - u0_) * inv_du_ : du_ < 0.0 ? (u_lo - u0_) * inv_du_ : kInf;
    const double exit_v =
        dv_ > 0.0 ? (v_hi - v0_) * inv_dv_ : dv_ < 0.0 ? (v_lo - v0_) * inv_dv_ : kInf;
    const double h_exit = std::max(h_cur, std::min(exit_u, exit_v));

    // Check the ray against the cell's bound: above it up to the exit -> skip the cell; else move
    // the ray down to the bound (target depth) and look closer.
    // A hole cell's bound is the hole top: a ray that stays above it to the exit passes over
    // the unknown seabed; one that reaches it inside the cell ends as a hole.
    const double bound = pyr_.bound(level, i, j);
    bool clear = false;
    if (bound > z_lo_) {
      double tan_bound = 0.0;
      const double h_bound = h_of(bound, &tan_bound);
      if (h_bound >= h_exit) {
        clear = true;
      } else if (h_bound > h_cur) {
        z_lo_ = bound;
        h_lo_ = h_bound;
        tan_lo_ = tan_bound;
        h_cur = h_bound;
      }
    }
    if (!clear && level == 0) {
      if (pyr_.is_hole(i, j)) {
        hit.status = HitStatus::hole;
        return hit;
      }
      if (solve_cell(i, j, h_cur, std::min(h_exit, h_turn_)) == CellOutcome::hit) {
        return make_hit(z_hit_);
      }
      clear = true;
    }
    if (!clear) {
      // Descend straight to the level-0 cell holding the ray's current point (any level's
      // bound is valid): the ray has just been moved down to this cell's bound, so its finest
      // cells are the ones to test; leaving a block climbs back up one level at a time.
      // Measured against two levels at a time: 12-15 % less time per ping at 50 m and 1000 m.
      const std::size_t drop = level;
      level -= drop;
      const std::size_t ci =
          index_of(u0_ + du_ * h_cur, du_, level, pyr_.rows(level), i << drop,
                   std::min(((i + 1) << drop) - 1, pyr_.rows(level) - 1));
      const std::size_t cj =
          index_of(v0_ + dv_ * h_cur, dv_, level, pyr_.cols(level), j << drop,
                   std::min(((j + 1) << drop) - 1, pyr_.cols(level) - 1));
      i = ci;
      j = cj;
      continue;
    }
    // The ray passed above the whole cell: it turned inside it, or it enters the next one.
    if (h_turn_ <= h_exit) {
      hit.status = HitStatus::turned;
      return hit;
    }
    h_cur = h_exit;
    const std::size_t parent_i = i >> 1;
    const std::size_t parent_j = j >> 1;
    if (exit_u <= exit_v) {
      if (du_ > 0.0) {
        if (++i >= pyr_.rows(level)) return hit;
      } else {
        if (i == 0) return hit;
        --i;
      }
    }
    if (exit_v <= exit_u) {
      if (dv_ > 0.0) {
        if (++j >= pyr_.cols(level)) return hit;
      } else {
        if (j == 0) return hit;
        --j;
      }
    }
    // Leaving the parent block: test the next block at the coarser level. Within the block the
    // walk stays at this level, so cells are visited in order along the line and a rounding of
    // the point onto a shared edge can never send it back into a cell it has left.
    if (level < top && ((i >> 1) != parent_i || (j >> 1) != parent_j)) {
      ++level;
      i >>= 1;
      j >>= 1;
    }
  }
  return hit;
}

}  // namespace

HasrmTracer::HasrmTracer(std::shared_ptr<const HeightField> field)
    : field_(std::move(field)), pyramid_(*field_) {
  for (const float z : field_->nodes())
    if (std::isfinite(z)) deepest_m_ = std::max(deepest_m_, static_cast<double>(z));
}

HasrmTracer::HasrmTracer(HeightField field)
    : HasrmTracer(std::make_shared<const HeightField>(std::move(field))) {}

std::unique_ptr<TraceScratch> HasrmTracer::make_scratch() const {
  return std::make_unique<HasrmScratch>();
}

Hit HasrmTracer::march(const Ray& ray, BundledScratch& scratch) const noexcept {
  auto& s = static_cast<HasrmScratch&>(scratch);
  s.stats = HasrmStats{};
  Walk walk(ray, pyramid_, deepest_m_, s.stats);
  return walk.run();
}

}  // namespace mbemu::core
