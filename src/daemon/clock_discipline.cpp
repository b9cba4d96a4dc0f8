#include "src/daemon/clock_discipline.hpp"

#include <algorithm>
#include <cmath>

#include "src/daemon/log.hpp"

namespace mbemu::daemon {
namespace {

// 1PPS: a ZDA arriving within this long after a trusted edge names that edge's second; edges
// keep the 1 s grid within the tolerance; no trusted edge for kPpsStaleNs falls back to ZDA.
constexpr model::UtcNs kPpsPairWindowNs = model::kNsPerSecond;
constexpr model::UtcNs kPpsGridToleranceNs = 20'000'000;
constexpr model::UtcNs kPpsStaleNs = 2 * model::kNsPerSecond;

/// The upper median of v (reordered), v not empty.
std::int64_t median_of(std::vector<std::int64_t>& v) noexcept {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

ClockDiscipline::ClockDiscipline(const ClockConfig& config, std::string pps_input)
    : config_(config), pps_input_(std::move(pps_input)) {
  const auto window = static_cast<std::size_t>(std::max(1, config_.window));
  window_ns_.reserve(window);
  scratch_ns_.reserve(window);
}

void ClockDiscipline::restart_window() noexcept {
  window_ns_.clear();
  next_ = 0;
  estimate_valid_ = false;
}

ClockDecision ClockDiscipline::sample(std::int64_t offset_ns, model::UtcNs t_local_ns,
                                      OffsetKind kind, std::int64_t offset_now_ns) noexcept {
  const auto window = static_cast<std::size_t>(std::max(1, config_.window));
  if (window_ns_.size() < window) {
    window_ns_.push_back(offset_ns);
  } else {
    window_ns_[next_] = offset_ns;
    next_ = (next_ + 1) % window;
  }
  // Median and median absolute deviation of the window.
  scratch_ns_.assign(window_ns_.begin(), window_ns_.end());
  const std::int64_t median_ns = median_of(scratch_ns_);
  for (std::int64_t& x : scratch_ns_) x = std::abs(x - median_ns);
  const std::int64_t mad_ns = median_of(scratch_ns_);
  const std::int64_t floor_ns = kind == OffsetKind::pps ? kPpsFloorNs : kZdaFloorNs;
  // Capped at max_step_s: two groups a step apart (a jump half through the window) never pass
  // for one, so a jump counts only once it is the majority.
  const std::int64_t cap_ns = std::max(floor_ns, model::seconds_to_ns(config_.max_step_s));
  const std::int64_t limit_ns = std::clamp<std::int64_t>(
      static_cast<std::int64_t>(3.0 * 1.4826 * static_cast<double>(mad_ns)), floor_ns, cap_ns);
  // The estimate: the largest inlier.
  std::size_t inliers = 0;
  std::int64_t best_ns = 0;
  for (const std::int64_t x : window_ns_) {
    if (std::abs(x - median_ns) > limit_ns) continue;
    best_ns = inliers == 0 ? x : std::max(best_ns, x);
    ++inliers;
  }
  if (std::abs(offset_ns - median_ns) > limit_ns) ++counters_.outliers;
  const std::size_t needed = std::min(kMinConsistent, window);
  if (inliers < needed || 2 * inliers <= window_ns_.size()) return {};
  estimate_ns_ = best_ns;
  estimate_valid_ = true;

  const std::int64_t diff_ns = best_ns - offset_now_ns;
  if (!clock_set_ || std::abs(model::seconds_between(0, diff_ns)) > config_.max_step_s) {
    clock_set_ = true;
    last_decision_local_ns_ = t_local_ns;
    ++counters_.steps;
    return {ClockAction::step, best_ns};
  }
  const double elapsed_s =
      std::max(0.0, model::seconds_between(last_decision_local_ns_, t_local_ns));
  last_decision_local_ns_ = t_local_ns;
  const std::int64_t max_change_ns = model::seconds_to_ns(elapsed_s * config_.slew_rate_ppm * 1e-6);
  ++counters_.slews;
  return {ClockAction::slew, offset_now_ns + std::clamp(diff_ns, -max_change_ns, max_change_ns)};
}

ClockDecision ClockDiscipline::zda(model::UtcNs stated_utc_ns, model::UtcNs arrival_local_ns,
                                   std::int64_t offset_now_ns) {
  std::int64_t offset_ns = stated_utc_ns - arrival_local_ns;
  OffsetKind kind = OffsetKind::zda;
  if (!pps_input_.empty()) {
    check_pps_fresh(arrival_local_ns);
    const model::UtcNs after_edge_ns = arrival_local_ns - trusted_local_ns_;
    if (have_trusted_ && !trusted_used_ && after_edge_ns >= 0 && after_edge_ns < kPpsPairWindowNs) {
      // The edge marked the start of the second this ZDA names: exact but for the edge's
      // stamping latency.
      trusted_used_ = true;
      ++counters_.pps_used;
      offset_ns = stated_utc_ns - stated_utc_ns % model::kNsPerSecond - trusted_local_ns_;
      kind = OffsetKind::pps;
      if (!pps_in_use_) set_pps_in_use(true, "edges paired with ZDA");
    } else if (pps_in_use_) {
      // 1PPS runs but this ZDA has no trusted edge of its own: its arrival would pull the clock
      // back by its delay, so it is not used.
      ++counters_.zda_unpaired;
      return {};
    }
  }
  ++counters_.zda_used;
  return sample(offset_ns, arrival_local_ns, kind, offset_now_ns);
}

void ClockDiscipline::edge(model::UtcNs t_local_ns) noexcept {
  ++counters_.pps_edges;
  // Trusted when it keeps the 1 s grid: a glitch is never paired with a ZDA, and a missed pulse
  // costs nothing (the next one is 2 s after the trusted one).
  const bool recent =
      have_trusted_ && t_local_ns - trusted_local_ns_ <= kPpsStaleNs + kPpsGridToleranceNs;
  bool trusted = false;
  if (recent || have_edge_) {
    const model::UtcNs since_ns = t_local_ns - (recent ? trusted_local_ns_ : edge_local_ns_);
    const model::UtcNs seconds = (since_ns + model::kNsPerSecond / 2) / model::kNsPerSecond;
    trusted = seconds >= 1 && (recent || seconds == 1) &&
              std::abs(since_ns - seconds * model::kNsPerSecond) <= kPpsGridToleranceNs;
  }
  have_edge_ = true;
  edge_local_ns_ = t_local_ns;
  if (!trusted) {
    ++counters_.pps_off_grid;
    return;
  }
  have_trusted_ = true;
  trusted_local_ns_ = t_local_ns;
  trusted_used_ = false;
}

void ClockDiscipline::check_pps_fresh(model::UtcNs now_local_ns) {
  if (pps_in_use_ && now_local_ns - trusted_local_ns_ > kPpsStaleNs)
    set_pps_in_use(false, "no edge for 2 s");
}

void ClockDiscipline::set_pps_in_use(bool in_use, const char* why) {
  pps_in_use_ = in_use;
  restart_window();  // the window holds offsets of one kind only
  if (in_use)
    MBEMU_LOG(LogLevel::info, "clock: 1PPS on " << pps_input_ << " in use (" << why
                                                << "): the offset comes from the edges");
  else
    MBEMU_LOG(LogLevel::warning, "clock: 1PPS on " << pps_input_ << " lost (" << why
                                                   << "): ZDA alone sets the clock");
}

}  // namespace mbemu::daemon
