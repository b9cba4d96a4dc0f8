#include "protocols/kmall/skm_batcher.hpp"

#include <algorithm>
#include <utility>

#include "protocols/kmall/format.hpp"

namespace mbemu::protocols::kmall {

SkmBatcher::SkmBatcher(Out out) : out_(std::move(out)) {
  held_.reserve(2 * kMaxSkmSamples);
  pings_.reserve(kMaxPings);
}

void SkmBatcher::attitude(const model::AttitudeSample& a) {
  held_.push_back(a);
  // The first sample past a batch's second (or its datagram limit) starts the next batch, unless
  // a ping lies before it (try_close moves the boundary on).
  if (boundary_ == 0 && past_batch(held_.size() - 1)) boundary_ = held_.size() - 1;
  try_close();
}

void SkmBatcher::ping(model::UtcNs t) {
  if (pings_.size() == kMaxPings) pings_.erase(pings_.begin());  // bounded: the oldest goes
  pings_.push_back(t);
  try_close();
}

void SkmBatcher::finish() {
  while (!held_.empty())
    write(boundary_ != 0 && boundary_ < held_.size() ? boundary_
                                                     : std::min(held_.size(), kMaxSkmSamples));
  pings_.clear();
}

bool SkmBatcher::past_batch(std::size_t i) const noexcept {
  return i > 0 && (held_[i].t_utc_ns - held_.front().t_utc_ns >= model::kNsPerSecond ||
                   i >= kMaxSkmSamples);
}

bool SkmBatcher::ping_in_gap_before(std::size_t i) const noexcept {
  const model::UtcNs lo = held_[i - 1].t_utc_ns;
  const model::UtcNs hi = held_[i].t_utc_ns;
  return std::any_of(pings_.begin(), pings_.end(),
                     [&](model::UtcNs t) { return t > lo && t <= hi; });
}

void SkmBatcher::try_close() {
  while (boundary_ != 0 && boundary_ < held_.size()) {
    if (boundary_ < kMaxSkmSamples && ping_in_gap_before(boundary_)) {
      ++boundary_;  // a ping between these two samples: both stay in this batch
      continue;
    }
    // Safe once a ping at or past the next batch's first sample is known (pings come in time
    // order), or a second of samples later (no ping is computed that late), or at the limit.
    const model::UtcNs t_next = held_[boundary_].t_utc_ns;
    const bool later_ping = !pings_.empty() && pings_.back() >= t_next;
    const bool long_after = held_.back().t_utc_ns - t_next >= model::kNsPerSecond;
    if (!later_ping && !long_after && boundary_ < kMaxSkmSamples) return;  // wait
    write(boundary_);
  }
}

void SkmBatcher::write(std::size_t n) {
  out_(std::span<const model::AttitudeSample>(held_.data(), n));
  held_.erase(held_.begin(), held_.begin() + static_cast<std::ptrdiff_t>(n));
  boundary_ = 0;
  if (held_.empty()) return;
  const model::UtcNs first = held_.front().t_utc_ns;
  std::erase_if(pings_, [first](model::UtcNs t) { return t < first; });
  // What is left may already hold a batch's worth (after a wait): its boundary now.
  for (std::size_t i = 1; i < held_.size() && boundary_ == 0; ++i)
    if (past_batch(i)) boundary_ = i;
}

}  // namespace mbemu::protocols::kmall
