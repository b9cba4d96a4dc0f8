#pragma once
// Rays of one ping traced together: their per-layer tables (ray.hpp) are built in one pass,
// vectorised across the rays (structure of arrays), instead of layer by layer for each ray.
// Rays from one start depth cross the same layer boundaries, so every boundary is one vector
// operation over the bundle; the per-layer closed forms are those of layer_math.hpp (series
// forms, with the exact functions where a series is out of range), so each ray's table equals
// the one it would build alone, to rounding.
// Frame and units as ray.hpp. Not thread safe: one bundle per thread (it owns its rays).

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include <span>

#include "src/core/ray.hpp"
#include "src/core/tracer.hpp"

namespace mbemu::core {

class RayBundle {
 public:
  static constexpr std::size_t kMaxRays = 16;

  /// Ray k (k < kMaxRays), to be set up with Ray::init / init_angle before cover_depth.
  [[nodiscard]] Ray& operator[](std::size_t k) noexcept { return rays_[k]; }
  [[nodiscard]] const Ray& operator[](std::size_t k) const noexcept { return rays_[k]; }

  /// Builds the tables of rays [0, count) down to depth_m (every boundary above it and the
  /// first at or below it, as far as each ray goes before it turns), as the rays' own lazy
  /// extension would. Rays that are not valid are skipped; rays that already have a table
  /// below their start are covered one by one; the others in groups of one start depth and
  /// profile, so that each ray's table is the same whatever rays share the bundle. Queries
  /// deeper than depth_m still extend lazily.
  void cover_depth(std::size_t count, double depth_m) noexcept;

 private:
  /// The kernel for the rays of one start depth and profile (in_group, among [0, count)).
  void cover_group(const std::array<bool, kMaxRays>& in_group, std::size_t count,
                   double depth_m) noexcept;

  std::array<Ray, kMaxRays> rays_;
  // Per boundary x lane (boundary-major): cosine, cumulative h, t, s, and the series' range.
  std::vector<double> cos_, h_, t_, s_, range_;
  std::vector<double> shared_;  ///< per boundary: segment top depth, speed, gradient; boundary depth, speed
};

/// The loop of a Tracer::trace_many built on bundles: rays go in groups of kMaxRays, each ray
/// is initialised from its launch, the group's tables are built together down to
/// cover_depth_m, then march(ray) gives each hit (a launch that init refuses gives Hit{}).
template <class March>
void trace_bundled(RayBundle& bundle, std::span<const RayLaunch> rays, const SvpLayers& svp,
                   std::span<Hit> hits, double cover_depth_m, March&& march) noexcept {
  const std::size_t n = std::min(rays.size(), hits.size());
  for (std::size_t first = 0; first < n; first += RayBundle::kMaxRays) {
    const std::size_t count = std::min(RayBundle::kMaxRays, n - first);
    for (std::size_t k = 0; k < count; ++k)
      (void)bundle[k].init(svp, rays[first + k].p0_ned, rays[first + k].dir_ned);
    bundle.cover_depth(count, cover_depth_m);
    for (std::size_t k = 0; k < count; ++k)
      hits[first + k] = bundle[k].valid() ? march(bundle[k]) : Hit{};
  }
}

}  // namespace mbemu::core
