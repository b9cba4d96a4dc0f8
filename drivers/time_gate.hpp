#pragma once
// drivers::TimeGate: is the time a sample states plausible for when it arrived? One per input
// stream. A stated time within `max_offset_s` of its arrival (the sonar clock) passes; one
// farther off is implausible (a checksummed RMC dated 2099 must not become the stream's time).
// A source whose time really jumps (a log that goes back in time, a receiver that corrects its
// clock) states times that agree with each other but not with the sonar clock: after
// `confirm_samples` implausible samples in a row whose offsets agree within max_offset_s, the
// jump is confirmed and the source's new offset is accepted (check() says jumped, once) until
// it states plausible times again.
// Times: model::UtcNs. Not thread safe: one per input, used from its thread.

#include <cstdint>

#include "src/model/time.hpp"

namespace mbemu::drivers {

struct TimeGateOptions {
  /// Largest |stated - arrival| (s) accepted; 0 = no check.
  double max_offset_s = 0.0;
  /// Implausible samples in a row, agreeing with each other, that confirm a jump (>= 1).
  int confirm_samples = 5;
};

enum class TimeVerdict : std::uint8_t {
  plausible = 0,  ///< within the window of the sonar clock (or of a confirmed jump)
  implausible,    ///< drop it
  jumped,         ///< this sample confirms a jump: accept it, and forget the older samples
};

class TimeGate {
 public:
  explicit TimeGate(TimeGateOptions options = {}) noexcept : options_(options) {}

  /// The verdict on a sample stating t_stated_utc_ns that arrived at t_arrival_utc_ns (0 = no
  /// arrival time known: plausible).
  [[nodiscard]] TimeVerdict check(model::UtcNs t_stated_utc_ns, model::UtcNs t_arrival_utc_ns) noexcept;
  /// The accepted offset of the source's time from the sonar clock (ns; 0 unless a jump was
  /// confirmed and the source has not come back).
  [[nodiscard]] std::int64_t accepted_offset_ns() const noexcept { return accepted_offset_ns_; }
  [[nodiscard]] const TimeGateOptions& options() const noexcept { return options_; }

 private:
  TimeGateOptions options_;
  std::int64_t accepted_offset_ns_ = 0;
  std::int64_t candidate_offset_ns_ = 0;
  int candidate_count_ = 0;
  model::UtcNs last_accepted_utc_ns_ = 0;
};

}  // namespace mbemu::drivers
