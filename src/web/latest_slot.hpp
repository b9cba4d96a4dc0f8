#pragma once
// A latest-value slot between one writer thread and one reader thread: the writer (the daemon's
// io thread, on the ping path) never waits — when the reader holds the slot the value is not
// published and the caller counts it; the reader (the web thread) copies the newest value out
// when it is newer than what it saw. Values are swapped in, so the writer gets the previous
// buffer back and reuses its capacity (no allocation in steady state).
// Thread safety: publish from one thread, read_if_newer from another.

#include <cstdint>
#include <mutex>
#include <utility>

namespace mbemu::web {

template <class T>
class LatestSlot {
 public:
  /// Swaps `value` into the slot (value receives the previous content). Never blocks: false
  /// when the reader holds the slot (nothing published).
  bool publish(T& value) noexcept {
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return false;
    std::swap(value_, value);
    ++version_;
    return true;
  }
  /// Copies the value into `out` when its version differs from `seen` (then updates seen).
  bool read_if_newer(std::uint64_t& seen, T& out) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (version_ == seen) return false;
    out = value_;
    seen = version_;
    return true;
  }

 private:
  std::mutex mutex_;
  T value_{};
  std::uint64_t version_ = 0;
};

}  // namespace mbemu::web
