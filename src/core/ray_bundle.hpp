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
#include <limits>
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
  /// from_depth_m: the caller will not query these rays between their start and this depth
  /// (HASRM: the terrain's shallowest point). Their tables then keep, of the boundaries above
  /// it, only the last one at or above it (the cumulative values there include all layers
  /// above): less to store and to search. A query there after all is still answered exactly,
  /// by rebuilding that ray's table in full.
  void cover_depth(std::size_t count, double depth_m,
                   double from_depth_m = -std::numeric_limits<double>::infinity()) noexcept;

 private:
  /// The kernel for the rays of one start depth and profile (in_group, among [0, count)).
  void cover_group(const std::array<bool, kMaxRays>& in_group, std::size_t count,
                   double depth_m, double from_depth_m) noexcept;

  std::array<Ray, kMaxRays> rays_;
  // Per boundary x lane (boundary-major): cosine, cumulative h, t, s, and the series' range.
  std::vector<double> cos_, h_, t_, s_, range_;
  std::vector<double> shared_;  ///< depth, speed and gradient below of the start and each boundary
};

/// The per-thread scratch of a BundledTracer: the rays of one trace_many step.
class BundledScratch : public TraceScratch {
 public:
  RayBundle rays;  ///< trace() uses the first
};

/// A tracer built on bundles (HASRM, DASRM, the fixed-step BVH, Embree): trace_many takes the
/// rays in groups of RayBundle::kMaxRays, initialises each from its launch, builds the group's
/// tables together down to cover_depth_m(), then marches them (march_bundle; a launch that
/// init refuses gives Hit{}); trace() is a bundle of one, so both give the same hits bit for
/// bit. make_scratch() must return a BundledScratch (or a class derived from it).
class BundledTracer : public Tracer {
 public:
  Hit trace(const RayLaunch& ray, const SvpLayers& svp,
            TraceScratch& scratch) const noexcept final;
  void trace_many(std::span<const RayLaunch> rays, const SvpLayers& svp, std::span<Hit> hits,
                  TraceScratch& scratch) const noexcept final;

 protected:
  /// No march of this tracer queries a ray below this depth (m); deeper queries still work,
  /// extending the ray's table lazily.
  [[nodiscard]] virtual double cover_depth_m() const noexcept = 0;
  /// No march of this tracer queries a ray between its start and this depth (m) (see
  /// RayBundle::cover_depth; queries there still work, slowly). -infinity: no such promise.
  [[nodiscard]] virtual double query_floor_m() const noexcept {
    return -std::numeric_limits<double>::infinity();
  }
  /// One ray's trace; `ray` is initialised and its table built to cover_depth_m().
  virtual Hit march(const Ray& ray, BundledScratch& scratch) const noexcept = 0;
  /// The traces of rays [0, count) of scratch.rays into hits[0, count): march() for each valid
  /// ray, Hit{} for the others (the default). A method that traces the bundle's rays together
  /// (Embree's ray packets) overrides it; each hit must not depend on the bundle's other rays.
  virtual void march_bundle(std::size_t count, Hit* hits, BundledScratch& scratch) const noexcept;
};

}  // namespace mbemu::core
