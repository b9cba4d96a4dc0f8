#include "drivers/time_gate.hpp"

#include <algorithm>
#include <cstdlib>

namespace mbemu::drivers {

TimeVerdict TimeGate::check(model::UtcNs t_stated, model::UtcNs t_arrival) noexcept {
  if (options_.max_offset_s <= 0.0 || t_arrival == 0) return TimeVerdict::plausible;
  const std::int64_t window_ns = model::seconds_to_ns(options_.max_offset_s);
  const std::int64_t offset_ns = t_stated - t_arrival;
  const auto near = [window_ns](std::int64_t a, std::int64_t b) {
    return std::llabs(a - b) <= window_ns;
  };
  const auto accept = [&](TimeVerdict v) {
    candidate_count_ = 0;
    last_accepted_utc_ns_ = t_stated;
    return v;
  };
  if (near(offset_ns, accepted_offset_ns_)) return accept(TimeVerdict::plausible);
  if (near(offset_ns, 0)) {
    // Back on the sonar clock (the source recovered, or the sonar clock followed its ZDA):
    // samples held from the jumped time are older only when the source went back.
    const bool back_in_time = t_stated < last_accepted_utc_ns_;
    accepted_offset_ns_ = 0;
    return accept(back_in_time ? TimeVerdict::jumped : TimeVerdict::plausible);
  }
  // Far from both: a glitch, or the first samples of a jump.
  if (candidate_count_ > 0 && near(offset_ns, candidate_offset_ns_)) {
    ++candidate_count_;
  } else {
    candidate_offset_ns_ = offset_ns;
    candidate_count_ = 1;
  }
  if (candidate_count_ < std::max(1, options_.confirm_samples)) return TimeVerdict::implausible;
  accepted_offset_ns_ = offset_ns;
  return accept(TimeVerdict::jumped);
}

}  // namespace mbemu::drivers
