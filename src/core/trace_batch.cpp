// The batch API: a persistent worker pool over chunks of rays (tracer.hpp).

#include <algorithm>
#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "src/core/tracer.hpp"

namespace mbemu::core {

std::uint64_t Tracer::next_instance_id() noexcept {
  static std::atomic<std::uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

void Tracer::trace_many(std::span<const RayLaunch> rays, const SvpLayers& svp,
                        std::span<Hit> hits, TraceScratch& scratch) const noexcept {
  const std::size_t n = std::min(rays.size(), hits.size());
  for (std::size_t k = 0; k < n; ++k) hits[k] = trace(rays[k], svp, scratch);
}

namespace {

constexpr std::size_t kChunkRays = 64;

/// One batch: what every participating thread works on.
struct Batch {
  const Tracer* tracer;
  const SvpLayers* svp;
  std::span<const RayLaunch> rays;
  std::span<Hit> hits;
  std::atomic<std::size_t> next_chunk{0};
};

/// This thread's scratch for a tracer: a few slots, least recently filled replaced.
TraceScratch& scratch_for(const Tracer& tracer) {
  struct Slot {
    std::uint64_t id = 0;
    std::unique_ptr<TraceScratch> scratch;
  };
  thread_local std::array<Slot, 4> slots;
  thread_local std::size_t next_slot = 0;
  for (Slot& s : slots) {
    if (s.id == tracer.instance_id() && s.scratch) return *s.scratch;
  }
  Slot& s = slots[next_slot];
  next_slot = (next_slot + 1) % slots.size();
  s.scratch = tracer.make_scratch();
  s.id = tracer.instance_id();
  return *s.scratch;
}

void work(Batch& batch) {
  TraceScratch& scratch = scratch_for(*batch.tracer);
  const std::size_t n = batch.rays.size();
  for (;;) {
    const std::size_t first = batch.next_chunk.fetch_add(1, std::memory_order_relaxed) * kChunkRays;
    if (first >= n) return;
    const std::size_t count = std::min(n, first + kChunkRays) - first;
    batch.tracer->trace_many(batch.rays.subspan(first, count), *batch.svp,
                             batch.hits.subspan(first, count), scratch);
  }
}

/// Process-wide workers, woken per batch by a generation counter.
class Pool {
 public:
  static Pool& instance() {
    static Pool pool;
    return pool;
  }

  /// Traces the batch on `helpers` pool threads and the caller. False if another batch runs.
  bool run(Batch& batch, unsigned helpers) {
    std::unique_lock<std::mutex> busy(busy_, std::try_to_lock);
    if (!busy.owns_lock()) return false;
    {
      std::lock_guard<std::mutex> lock(m_);
      while (threads_.size() < helpers) {
        const auto index = static_cast<unsigned>(threads_.size());
        threads_.emplace_back([this, index] { loop(index); });
      }
      batch_ = &batch;
      helpers_ = helpers;
      pending_ = helpers;
      ++generation_;
    }
    wake_.notify_all();
    work(batch);
    std::unique_lock<std::mutex> lock(m_);
    done_.wait(lock, [this] { return pending_ == 0; });
    batch_ = nullptr;
    return true;
  }

  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;

 private:
  Pool() = default;

  void loop(unsigned index) {
    std::uint64_t seen = 0;
    for (;;) {
      Batch* batch = nullptr;
      {
        std::unique_lock<std::mutex> lock(m_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
        if (index >= helpers_) continue;  // not needed in this batch
        batch = batch_;
      }
      work(*batch);
      {
        std::lock_guard<std::mutex> lock(m_);
        --pending_;
      }
      done_.notify_one();
    }
  }

  std::mutex busy_;  // one batch at a time
  std::mutex m_;
  std::condition_variable wake_;
  std::condition_variable done_;
  std::vector<std::thread> threads_;
  Batch* batch_ = nullptr;
  unsigned helpers_ = 0;
  unsigned pending_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
};

}  // namespace

void trace_batch(const Tracer& tracer, const SvpLayers& svp, std::span<const RayLaunch> rays,
                 std::span<Hit> hits, unsigned threads) {
  const std::size_t n = std::min(rays.size(), hits.size());
  Batch batch{&tracer, &svp, rays.first(n), hits.first(n)};
  if (threads == 0) threads = std::max(1U, std::thread::hardware_concurrency());
  const std::size_t chunks = (n + kChunkRays - 1) / kChunkRays;
  const auto helpers = static_cast<unsigned>(std::min<std::size_t>(threads, chunks)) - 1U;
  if (chunks <= 1 || helpers == 0 || !Pool::instance().run(batch, helpers)) work(batch);
}

}  // namespace mbemu::core
