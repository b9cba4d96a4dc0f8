#pragma once
// The interface every intersection method implements (HASRM, DASRM, BVH fixed step), and the
// batch API: many rays at once, no allocation per ray, parallel over rays.
// A Tracer is built once per terrain (its acceleration structure); trace() is const and thread
// safe; each calling thread passes its own scratch (TraceScratch) or uses trace_batch.

#include <cstddef>
#include <memory>
#include <span>

#include <Eigen/Core>

#include "src/core/hit.hpp"
#include "src/core/svp_layers.hpp"

namespace mbemu::core {

struct RayLaunch {
  Eigen::Vector3d p0_ned = Eigen::Vector3d::Zero();
  Eigen::Vector3d dir_ned = Eigen::Vector3d::UnitZ();  ///< need not be normalised; z > 0
};

/// Per-thread reusable memory of a tracer (ray tables, stacks). Opaque to callers.
class TraceScratch {
 public:
  virtual ~TraceScratch() = default;
};

class Tracer {
 public:
  virtual ~Tracer() = default;
  [[nodiscard]] virtual std::unique_ptr<TraceScratch> make_scratch() const = 0;
  /// Traces one ray; never throws; a ray with no bottom returns a status and NaN fields.
  virtual Hit trace(const RayLaunch& ray, const SvpLayers& svp, TraceScratch& scratch) const noexcept = 0;
  [[nodiscard]] virtual const char* name() const noexcept = 0;
};

/// Traces rays[i] into hits[i] for all i with `threads` worker threads (0 = hardware threads).
/// hits.size() must equal rays.size().
void trace_batch(const Tracer& tracer, const SvpLayers& svp, std::span<const RayLaunch> rays,
                 std::span<Hit> hits, unsigned threads = 0);

}  // namespace mbemu::core
