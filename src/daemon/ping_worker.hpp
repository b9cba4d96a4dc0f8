#pragma once
// Pings computed off the io thread. A fixed pool of preallocated jobs (each holds a model::Ping
// whose vectors keep their capacity) cycles: the io thread acquires a free job, fills its
// request and submits it; the worker thread computes it with the PingEngine; the finished job is
// posted back to the io thread, which encodes and sends it and then releases it. Nothing is
// allocated per ping once every job has held one ping (the queue and the free list are fixed
// arrays; Asio recycles the memory of posted handlers).
// Thread safety: acquire/submit/release/in_flight on the io thread only; the engine runs on the
// worker thread only.

#include <pthread.h>

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "src/daemon/asio.hpp"
#include "src/daemon/control.hpp"
#include "src/model/ping.hpp"
#include "src/model/svp.hpp"
#include "src/model/water_column.hpp"

namespace mbemu::daemon {

/// What the io thread asks for.
struct PingRequest {
  std::uint64_t sequence = 0;       ///< daemon ping number (0, 1, ...)
  model::UtcNs t_utc_ns = 0;        ///< scheduled transmit time (the deadline)
  model::UtcNs deadline_utc_ns = 0; ///< same as t_utc_ns; kept apart for latency figures
  ControlState controls;            ///< controls in force for this ping
  bool nav_stale = false;           ///< navigation older than the stale age at submission
  /// The profile the sonar should use, and its version (changes when a new one is loaded);
  /// shared, so passing it costs a reference count, not a copy.
  std::shared_ptr<const model::SoundVelocityProfile> svp;
  std::uint64_t svp_version = 0;
};

/// What comes back.
struct PingJob {
  PingRequest request;
  model::Ping ping;
  /// The ping's water column (one receive fan), when request.controls.water_column asked for it
  /// and the engine computed it (has_water_column).
  model::WaterColumn water_column;
  bool has_water_column = false;
  bool nav_valid = false;           ///< the engine had usable navigation at transmit
  double next_interval_s = 0.0;     ///< the engine's physical interval after this ping
  model::UtcNs computed_utc_ns = 0; ///< when the computation finished (daemon clock)
};

/// Computes pings; runs on the worker thread. Implementations never throw from compute.
class PingEngine {
 public:
  virtual ~PingEngine() = default;
  /// Fills job.ping, job.nav_valid and job.next_interval_s from job.request.
  virtual void compute(PingJob& job) noexcept = 0;
  /// The physical interval before the first ping (s).
  [[nodiscard]] virtual double initial_interval_s() const noexcept = 0;
};

class PingWorker {
 public:
  using Done = std::function<void(PingJob&)>;
  /// `slots` jobs (>= 1); `done` runs on io's thread for each finished job; `now` stamps
  /// computed_utc_ns (the daemon clock's now_utc_ns).
  PingWorker(boost::asio::io_context& io, PingEngine& engine, std::size_t slots, Done done,
             std::function<model::UtcNs()> now);
  ~PingWorker();
  PingWorker(const PingWorker&) = delete;
  PingWorker& operator=(const PingWorker&) = delete;

  /// A free job, or nullptr when every job is in flight (the caller counts an overrun).
  [[nodiscard]] PingJob* acquire() noexcept;
  void submit(PingJob* job) noexcept;
  /// Returns a finished job to the pool (after its done callback has used it).
  void release(PingJob* job) noexcept;
  /// Jobs submitted and not yet released.
  [[nodiscard]] std::size_t in_flight() const noexcept { return in_flight_; }
  /// Stops the thread after the job it is computing; queued jobs are not computed.
  void stop() noexcept;
  /// The worker thread (to set its scheduling).
  [[nodiscard]] pthread_t native_thread() { return thread_.native_handle(); }

 private:
  void run() noexcept;

  boost::asio::io_context& io_;
  PingEngine& engine_;
  Done done_;
  std::function<model::UtcNs()> now_;
  std::vector<std::unique_ptr<PingJob>> jobs_;
  std::vector<PingJob*> free_;     // io thread only; capacity = slots
  std::size_t in_flight_ = 0;      // io thread only
  // The submission queue (ring of capacity slots), guarded by mutex_.
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<PingJob*> queue_;
  std::size_t queue_head_ = 0;
  std::size_t queue_size_ = 0;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace mbemu::daemon
