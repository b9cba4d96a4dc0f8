#pragma once
// Clock discipline for the sonar clock (clock.source zda, optionally with 1PPS): offset samples in,
// decisions out. Pure: no clock, no timers, no I/O besides the log facade; the daemon feeds it each
// ZDA (its stated time and its arrival on the local clock) and each 1PPS edge, and applies what
// it returns to the SonarClock.
//
// The filter, in the spirit of chrony's source statistics:
// - Each used ZDA gives one offset sample: stated time minus local arrival, or, when it is paired
//   with a trusted 1PPS edge, the second it names minus the edge's local time.
// - The last `window` samples are kept. The newest is an outlier when it lies further from the
//   window's median than 3 x 1.4826 x MAD, bounded below by a floor per kind and above by
//   max_step_s; outliers are counted and never used.
// - The filtered estimate is the largest inlier: transit delay and the ZDA's truncation to 0.01 s
//   only make an offset smaller, so the largest consistent one is the least disturbed (a min-delay
//   filter); a single sample far from the rest never becomes the estimate.
// - A decision needs kMinConsistent (capped at window) inliers that are also a majority of the
//   window: the first ZDA never sets the clock alone, and a real jump of the source is followed
//   once it has persisted that long (the old samples then become the outliers).
// - Then: no clock yet, or |estimate - offset in force| > max_step_s: step to the estimate;
//   otherwise slew towards it at up to slew_rate_ppm of the local time since the last decision.
// The 1PPS bookkeeping: an edge is trusted when it lies a whole number of seconds (+-20 ms) after
// the newest trusted edge, or 1 s after the edge before it when no trusted edge is recent; a ZDA
// arriving within 1 s after an unused trusted edge is paired with it; while 1PPS is in use an
// unpaired ZDA is not used; 2 s without a trusted edge falls back to ZDA alone. Every change of
// mode restarts the window (its samples are of one kind only).
// Units: ns (offsets, local times), s, ppm. Not thread safe (the io thread owns it).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "src/daemon/config.hpp"
#include "src/model/time.hpp"

namespace mbemu::daemon {

enum class OffsetKind : std::uint8_t { zda, pps };
enum class ClockAction : std::uint8_t { none, slew, step };

/// What to do with the sonar clock: nothing, or set its offset (sonar minus local, ns) to offset_ns.
struct ClockDecision {
  ClockAction action = ClockAction::none;
  std::int64_t offset_ns = 0;
};

class ClockDiscipline {
 public:
  /// Inliers needed (and a majority of the window) before any decision; capped at the window.
  static constexpr std::size_t kMinConsistent = 3;
  /// The smallest outlier threshold per kind: ZDA offsets scatter by the 10 ms truncation and the
  /// line's delay, edge offsets by the edge's stamping latency.
  static constexpr std::int64_t kZdaFloorNs = 20'000'000;
  static constexpr std::int64_t kPpsFloorNs = 2'000'000;

  struct Counters {
    std::uint64_t zda_used = 0;      ///< ZDA that gave an offset sample
    std::uint64_t outliers = 0;      ///< samples rejected by the filter (not used)
    std::uint64_t steps = 0;         ///< step decisions (the first setting included)
    std::uint64_t slews = 0;         ///< slew decisions
    std::uint64_t pps_edges = 0;     ///< 1PPS edges seen
    std::uint64_t pps_off_grid = 0;  ///< edges off the 1 s grid (+-20 ms): not used
    std::uint64_t pps_used = 0;      ///< ZDA paired with an edge (offset from the edge)
    std::uint64_t zda_unpaired = 0;  ///< ZDA without its edge while 1PPS runs (not used)
  };

  /// `pps_input` names the ZDA input's 1PPS line ("" = no 1PPS): only for the log.
  ClockDiscipline(const ClockConfig& config, std::string pps_input);

  /// A 1PPS edge stamped on the local clock (ns).
  void edge(model::UtcNs t_local_ns) noexcept;
  /// A ZDA stating stated_utc_ns that arrived at arrival_local_ns (local clock); offset_now_ns is
  /// the sonar clock's offset in force. Only logs (1PPS in use / lost).
  [[nodiscard]] ClockDecision zda(model::UtcNs stated_utc_ns, model::UtcNs arrival_local_ns,
                                  std::int64_t offset_now_ns);
  /// The filter alone: one offset sample (ns) of `kind` taken at local time t_local_ns.
  [[nodiscard]] ClockDecision sample(std::int64_t offset_ns, model::UtcNs t_local_ns,
                                     OffsetKind kind, std::int64_t offset_now_ns) noexcept;
  /// Falls back to ZDA alone when 1PPS is in use and the newest trusted edge is older than 2 s.
  void check_pps_fresh(model::UtcNs now_local_ns);

  [[nodiscard]] bool pps_in_use() const noexcept { return pps_in_use_; }
  /// The clock has been set (a first step was decided).
  [[nodiscard]] bool clock_set() const noexcept { return clock_set_; }
  /// The filtered estimate (ns), meaningful when estimate_valid().
  [[nodiscard]] std::int64_t estimate_ns() const noexcept { return estimate_ns_; }
  [[nodiscard]] bool estimate_valid() const noexcept { return estimate_valid_; }
  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }

 private:
  void set_pps_in_use(bool in_use, const char* why);
  void restart_window() noexcept;

  ClockConfig config_;
  std::string pps_input_;
  std::vector<std::int64_t> window_ns_;  ///< ring of the last `window` samples (reserved)
  std::vector<std::int64_t> scratch_ns_; ///< for the median (reserved)
  std::size_t next_ = 0;
  std::int64_t estimate_ns_ = 0;
  bool estimate_valid_ = false;
  bool clock_set_ = false;
  model::UtcNs last_decision_local_ns_ = 0;
  // 1PPS (local times)
  model::UtcNs edge_local_ns_ = 0;     ///< newest edge, trusted or not
  bool have_edge_ = false;
  model::UtcNs trusted_local_ns_ = 0;  ///< newest trusted edge (on the 1 s grid)
  bool have_trusted_ = false;
  bool trusted_used_ = false;          ///< it was paired with a ZDA already
  bool pps_in_use_ = false;
  Counters counters_;
};

}  // namespace mbemu::daemon
