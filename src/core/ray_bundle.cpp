#include "src/core/ray_bundle.hpp"

#include <algorithm>
#include <cmath>

#include "src/core/layer_math.hpp"
#include "src/core/simd.hpp"

namespace mbemu::core {

namespace {

constexpr std::size_t kLanes = RayBundle::kMaxRays;
/// Series of log1p(u)/u and atan(r)/r hold to 1e-19 below this (layer_math.hpp, steps()).
constexpr double kSeriesRange = 1e-2;

/// The shared inputs, nb + 1 points as in layer::steps: point 0 is the common start, point
/// b + 1 boundary b; segment b runs from point b to point b + 1 with gradient g[b].
struct Segments {
  const double* z;
  const double* c;
  const double* g;
};

/// The table kernel: for nb boundaries and kLanes rays (Snell parameter p, cosine cos0 at the
/// common start of speed c0), the ray's cosine at each boundary (from the start: exact
/// differences c - c0) and the cumulative h, t, s there, each segment by the branch-free series
/// forms, with the series' range for the exact recomputation afterwards. Output arrays are
/// boundary-major (b * kLanes + lane). Returns the largest range of all (NaN counts as large).
MBEMU_SIMD_CLONES
double table_kernel(std::size_t nb, const Segments& seg, double c0, const double* p,
                    const double* cos0, double* cos_out, double* h_out, double* t_out,
                    double* s_out, double* range_out) noexcept {
  alignas(64) double prev[kLanes];
  alignas(64) double p2[kLanes];
  alignas(64) double cos0_sq[kLanes];
  alignas(64) double h[kLanes] = {};
  alignas(64) double t[kLanes] = {};
  alignas(64) double s[kLanes] = {};
  alignas(64) double worst[kLanes] = {};
  for (std::size_t r = 0; r < kLanes; ++r) {
    prev[r] = cos0[r];
    p2[r] = p[r] * p[r];
    cos0_sq[r] = cos0[r] * cos0[r];
  }
  for (std::size_t b = 0; b < nb; ++b) {
    const double dz = seg.z[b + 1] - seg.z[b];
    const double c1 = seg.c[b];
    const double c2 = seg.c[b + 1];
    const double g = seg.g[b];
    const double dc0 = (c2 - c0) * (c2 + c0);
    double* cos_b = cos_out + b * kLanes;
    double* h_b = h_out + b * kLanes;
    double* t_b = t_out + b * kLanes;
    double* s_b = s_out + b * kLanes;
    double* range_b = range_out + b * kLanes;
#pragma GCC ivdep
#pragma GCC unroll 1
    for (std::size_t r = 0; r < kLanes; ++r) {
      const double cos1 = prev[r];
      const double cos2 = std::sqrt(std::max(0.0, cos0_sq[r] - p2[r] * dc0));
      const layer::SeriesStep st = layer::series_step(p[r], p2[r], g, dz, c1, c2, cos1, cos2);
      h[r] += st.dh_m;
      t[r] += st.dt_s;
      s[r] += st.ds_m;
      h_b[r] = h[r];
      t_b[r] = t[r];
      s_b[r] = s[r];
      range_b[r] = st.range;
      worst[r] = st.range < worst[r] ? worst[r] : st.range;  // NaN propagates
      cos_b[r] = cos2;
      prev[r] = cos2;
    }
  }
  double all = 0.0;
  for (const double w : worst) all = w < all ? all : w;
  return all;
}

}  // namespace

void RayBundle::cover_depth(std::size_t count, double depth_m, double from_depth_m) noexcept {
  count = std::min(count, kMaxRays);
  // Rays with more than their start node (or none) extend alone; the fresh ones go through the
  // kernel in groups of one start depth and profile, so that a ray's table never depends on
  // which rays share its bundle.
  std::array<bool, kMaxRays> pending{};
  for (std::size_t k = 0; k < count; ++k) {
    Ray& ray = rays_[k];
    if (!ray.valid()) continue;
    if (ray.nodes_.size() == 1 && !ray.complete_)
      pending[k] = true;
    else
      ray.cover_depth(depth_m);
  }
  for (std::size_t first = 0; first < count; ++first) {
    if (!pending[first]) continue;
    const Ray& lead = rays_[first];
    std::array<bool, kMaxRays> group{};
    for (std::size_t k = first; k < count; ++k) {
      if (pending[k] && rays_[k].svp_ == lead.svp_ && rays_[k].p0_ned_.z() == lead.p0_ned_.z()) {
        group[k] = true;
        pending[k] = false;
      }
    }
    cover_group(group, count, depth_m, from_depth_m);
  }
}

void RayBundle::cover_group(const std::array<bool, kMaxRays>& in_group, std::size_t count,
                            double depth_m, double from_depth_m) noexcept {
  const Ray* lead = nullptr;
  for (std::size_t k = 0; k < count && lead == nullptr; ++k)
    if (in_group[k]) lead = &rays_[k];
  if (lead == nullptr || !(depth_m > lead->p0_ned_.z())) return;

  const SvpLayers& svp = *lead->svp_;
  const auto depth = svp.depth_m();
  const auto speed = svp.speed_m_s();
  const auto grad = svp.gradient_per_s();
  const std::size_t n = depth.size();
  const std::size_t j0 = lead->next_point_;
  // Boundaries j0 .. last: all above depth_m and the first at or below it.
  const auto below = static_cast<std::size_t>(
      std::lower_bound(depth.begin() + static_cast<std::ptrdiff_t>(j0), depth.end(), depth_m) -
      depth.begin());
  const std::size_t nb = std::min(n, below + 1) - j0;
  if (nb == 0) return;

  // Shared inputs (point 0 the start, point b + 1 boundary b, g the gradient below each
  // point), then the lanes' own.
  shared_.resize(3 * (nb + 1));
  double* z = shared_.data();
  double* c = z + nb + 1;
  double* g = c + nb + 1;
  const Ray::Node& start = lead->nodes_.front();
  z[0] = start.z_m;
  c[0] = start.c_m_s;
  g[0] = start.g_per_s;
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t q = j0 + b;
    z[b + 1] = depth[q];
    c[b + 1] = speed[q];
    g[b + 1] = q + 1 < n ? grad[q] : 0.0;
  }
  alignas(64) std::array<double, kMaxRays> p{};
  alignas(64) std::array<double, kMaxRays> cos0{};
  for (std::size_t k = 0; k < kMaxRays; ++k) {
    const bool use = k < count && in_group[k];
    p[k] = use ? rays_[k].p_ : 0.0;  // idle lanes: a vertical ray, finite throughout
    cos0[k] = use ? rays_[k].nodes_.front().cos : 1.0;
  }
  const std::size_t cells = nb * kMaxRays;
  cos_.resize(cells);
  h_.resize(cells);
  t_.resize(cells);
  s_.resize(cells);
  range_.resize(cells);
  const double worst_range = table_kernel(nb, Segments{z, c, g}, start.c_m_s, p.data(),
                                          cos0.data(), cos_.data(), h_.data(), t_.data(),
                                          s_.data(), range_.data());
  // Boundaries above each lane's turning depth (the turning node is left to the lazy
  // extension); 0 for lanes outside the group.
  std::array<std::size_t, kMaxRays> m_lane{};
  for (std::size_t k = 0; k < count; ++k) {
    if (in_group[k])
      m_lane[k] = static_cast<std::size_t>(
          std::lower_bound(z + 1, z + 1 + nb, rays_[k].turning_depth_m_) - (z + 1));
  }
  // Where a series was out of range (strong gradients, long layers): the exact step, and the
  // correction carried into every cumulative value below, in place. Swept boundary by boundary
  // (contiguous); skipped when the kernel saw no such layer, the usual case.
  if (!(worst_range < kSeriesRange)) {
    std::array<double, kMaxRays> fix_h{};
    std::array<double, kMaxRays> fix_t{};
    std::array<double, kMaxRays> fix_s{};
    for (std::size_t b = 0; b < nb; ++b) {
      for (std::size_t k = 0; k < count; ++k) {
        if (b >= m_lane[k]) continue;
        const std::size_t at = b * kMaxRays + k;
        if (!(range_[at] < kSeriesRange)) {
          // Series values of this layer, before this boundary's correction is added.
          const double series_h = h_[at] - (b > 0 ? h_[at - kMaxRays] - fix_h[k] : 0.0);
          const double series_t = t_[at] - (b > 0 ? t_[at - kMaxRays] - fix_t[k] : 0.0);
          const double series_s = s_[at] - (b > 0 ? s_[at - kMaxRays] - fix_s[k] : 0.0);
          const double cos_top = b > 0 ? cos_[at - kMaxRays] : cos0[k];
          const layer::Step st =
              layer::step(p[k], g[b], z[b + 1] - z[b], c[b], c[b + 1], cos_top, cos_[at]);
          fix_h[k] += st.dh_m - series_h;
          fix_t[k] += st.dt_s - series_t;
          fix_s[k] += st.ds_m - series_s;
        }
        h_[at] += fix_h[k];
        t_[at] += fix_t[k];
        s_[at] += fix_s[k];
      }
    }
  }
  // Boundaries 0 .. keep_from - 1 lie above the last one at or above from_depth_m: not stored.
  const auto keep_from = static_cast<std::size_t>(
      std::max<std::ptrdiff_t>(0, std::upper_bound(z + 1, z + 1 + nb, from_depth_m) - (z + 1) - 1));

  for (std::size_t k = 0; k < count; ++k) {
    if (!in_group[k]) continue;
    Ray& ray = rays_[k];
    const std::size_t m = m_lane[k];
    const std::size_t skip = keep_from < m ? keep_from : 0;
    ray.nodes_.resize(1 + m - skip);
    Ray::Node* out = ray.nodes_.data() + 1;
    for (std::size_t b = skip; b < m; ++b, ++out) {
      const std::size_t at = b * kMaxRays + k;
      out->z_m = z[b + 1];
      out->c_m_s = c[b + 1];
      out->cos = cos_[at];
      out->g_per_s = g[b + 1];
      out->h_m = h_[at];
      out->t_s = t_[at];
      out->s_m = s_[at];
    }
    ray.next_point_ = j0 + m;
    ray.complete_ = ray.next_point_ == n;
    ray.skipped_ = skip;
    ray.hint_ = skip > 0 ? 1 : 0;
  }
}

Hit BundledTracer::trace(const RayLaunch& ray, const SvpLayers& svp,
                         TraceScratch& scratch) const noexcept {
  Hit hit;
  trace_many(std::span(&ray, 1), svp, std::span(&hit, 1), scratch);
  return hit;
}

void BundledTracer::trace_many(std::span<const RayLaunch> rays, const SvpLayers& svp,
                               std::span<Hit> hits, TraceScratch& scratch) const noexcept {
  // The scratch comes from make_scratch() of the derived class (the Tracer contract).
  auto& sc = static_cast<BundledScratch&>(scratch);
  RayBundle& bundle = sc.rays;
  const double cover_m = cover_depth_m();
  const double floor_m = query_floor_m();
  const std::size_t n = std::min(rays.size(), hits.size());
  for (std::size_t first = 0; first < n; first += RayBundle::kMaxRays) {
    const std::size_t count = std::min(RayBundle::kMaxRays, n - first);
    for (std::size_t k = 0; k < count; ++k)
      (void)bundle[k].init(svp, rays[first + k].p0_ned, rays[first + k].dir_ned);
    bundle.cover_depth(count, cover_m, floor_m);
    march_bundle(count, hits.data() + first, sc);
  }
}

void BundledTracer::march_bundle(std::size_t count, Hit* hits,
                                 BundledScratch& scratch) const noexcept {
  for (std::size_t k = 0; k < count; ++k)
    hits[k] = scratch.rays[k].valid() ? march(scratch.rays[k], scratch) : Hit{};
}

}  // namespace mbemu::core
