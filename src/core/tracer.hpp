#pragma once
// The interface every intersection method implements (HASRM, DASRM, BVH fixed step), and the
// batch API: many rays at once, no allocation per ray, parallel over rays.
// A Tracer is built once per terrain (its acceleration structure); trace() is const and thread
// safe; each calling thread passes its own scratch (TraceScratch) or uses trace_batch.

#include <cstddef>
#include <cstdint>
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
  Tracer() noexcept : instance_id_(next_instance_id()) {}
  Tracer(const Tracer&) noexcept : instance_id_(next_instance_id()) {}
  Tracer& operator=(const Tracer&) noexcept { return *this; }
  virtual ~Tracer() = default;
  [[nodiscard]] virtual std::unique_ptr<TraceScratch> make_scratch() const = 0;
  /// Traces one ray; never throws; a ray with no bottom returns a status and NaN fields.
  virtual Hit trace(const RayLaunch& ray, const SvpLayers& svp, TraceScratch& scratch) const noexcept = 0;
  /// Traces rays[i] into hits[i] (the common prefix of both spans) with one scratch: what
  /// trace() does for each, which is the default; a method may share work between the rays
  /// (HASRM builds their layer tables together) as long as each hit equals trace()'s.
  virtual void trace_many(std::span<const RayLaunch> rays, const SvpLayers& svp,
                          std::span<Hit> hits, TraceScratch& scratch) const noexcept;
  [[nodiscard]] virtual const char* name() const noexcept = 0;
  /// Bytes of the method's own acceleration structure and buffers, beyond the height field it
  /// shares (HASRM: the pyramid; Embree: its BVH and buffers); 0 where a method does not report
  /// it.
  [[nodiscard]] virtual std::size_t memory_bytes() const noexcept { return 0; }
  /// Unique per tracer object for the life of the process: trace_batch keeps each worker
  /// thread's scratch keyed on it, so that batches allocate nothing in steady state.
  [[nodiscard]] std::uint64_t instance_id() const noexcept { return instance_id_; }

 private:
  static std::uint64_t next_instance_id() noexcept;
  std::uint64_t instance_id_;
};

/// Traces rays[i] into hits[i] for all i with `threads` worker threads (0 = hardware threads).
/// hits.size() must equal rays.size() (otherwise only the common prefix is traced).
/// The workers are a persistent process-wide pool (created on first use, never per call); the
/// caller takes part. Rays go out in chunks; each worker thread reuses its own scratch per
/// tracer, so steady-state batches allocate nothing. Thread safe: a batch started while another
/// runs is traced on the calling thread alone.
void trace_batch(const Tracer& tracer, const SvpLayers& svp, std::span<const RayLaunch> rays,
                 std::span<Hit> hits, unsigned threads = 0);

}  // namespace mbemu::core
