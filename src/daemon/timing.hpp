#pragma once
// Timing figures of the ping loop: wake-up jitter (wake-up time minus the deadline) and send
// latency (datagrams out minus the deadline, and minus the end of the computation). Samples go
// into preallocated rings (no allocation while running); percentiles are computed on demand.
// Units: nanoseconds in, milliseconds out. Not thread safe (io thread).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace mbemu::daemon {

class LatencyRing {
 public:
  explicit LatencyRing(std::size_t capacity = 1 << 16) : samples_(capacity) {}
  void add(std::int64_t ns) noexcept {
    samples_[next_] = ns;
    next_ = (next_ + 1) % samples_.size();
    if (count_ < samples_.size()) ++count_;
    ++total_;
    if (ns > max_) max_ = ns;
  }
  /// The q-quantile (0..1) of the samples held, in ms (0 when empty). Allocates a copy.
  [[nodiscard]] double quantile_ms(double q) const;
  [[nodiscard]] double max_ms() const noexcept { return static_cast<double>(max_) * 1e-6; }
  [[nodiscard]] std::size_t count() const noexcept { return count_; }
  [[nodiscard]] std::uint64_t total() const noexcept { return total_; }
  void clear() noexcept {
    next_ = count_ = 0;
    total_ = 0;
    max_ = 0;
  }

 private:
  std::vector<std::int64_t> samples_;
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  std::uint64_t total_ = 0;
  std::int64_t max_ = 0;
};

struct TimingStats {
  LatencyRing wake_jitter;        ///< timer wake-up minus deadline
  LatencyRing compute;            ///< computation finished minus deadline
  LatencyRing send_after_compute; ///< datagrams out minus computation finished
  LatencyRing send_after_deadline;///< datagrams out minus deadline
};

}  // namespace mbemu::daemon
