#pragma once
// drivers::RateLimit: a token bucket over an input's frames, so a flood cannot take the daemon's
// thread from its timers. It allows `max_per_s` frames per second on average with bursts of up
// to one second's worth; time is the arrival's steady clock (ns). Not thread safe: one per input.

#include <algorithm>
#include <cstdint>

namespace mbemu::drivers {

class RateLimit {
 public:
  /// max_per_s <= 0: no limit.
  explicit RateLimit(double max_per_s = 0.0) noexcept : max_per_s_(max_per_s), tokens_(max_per_s) {}

  /// True when a frame arriving at steady_ns may pass (it takes a token).
  [[nodiscard]] bool allow(std::int64_t steady_ns) noexcept {
    if (max_per_s_ <= 0.0) return true;
    if (have_last_ && steady_ns > last_ns_)
      tokens_ = std::min(max_per_s_, tokens_ + static_cast<double>(steady_ns - last_ns_) * 1e-9 * max_per_s_);
    if (!have_last_ || steady_ns > last_ns_) last_ns_ = steady_ns;
    have_last_ = true;
    if (tokens_ < 1.0) return false;
    tokens_ -= 1.0;
    return true;
  }

 private:
  double max_per_s_;
  double tokens_;
  std::int64_t last_ns_ = 0;
  bool have_last_ = false;
};

}  // namespace mbemu::drivers
