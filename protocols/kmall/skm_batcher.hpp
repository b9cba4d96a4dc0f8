#pragma once
// Groups attitude samples into #SKM batches for a .kmall recording, as a processing unit does:
// about one second (at most kMaxSkmSamples) per batch, the batch stamped with its first sample's
// time (encode_skm). A reader that orders datagrams by header time and interpolates without
// extrapolating (MB-System's format 261) then has, at every ping, the samples on both sides of
// the ping time, provided no ping falls between two batches. So a batch is never closed between
// two samples a ping lies between: a boundary is chosen, moved past every ping that falls in it,
// and written once a ping (or a second of samples) past it shows that no later ping can.
// Not thread safe.

#include <functional>
#include <span>
#include <vector>

#include "src/model/nav.hpp"
#include "src/model/time.hpp"

namespace mbemu::protocols::kmall {

class SkmBatcher {
 public:
  using Out = std::function<void(std::span<const model::AttitudeSample>)>;
  /// `out` receives each batch (1 .. kMaxSkmSamples samples, in arrival order).
  explicit SkmBatcher(Out out);

  /// A sample, in time order.
  void attitude(const model::AttitudeSample& a);
  /// A ping's time (the time in its #MRZ header), pings in time order.
  void ping(model::UtcNs t_ping_utc_ns);
  /// Writes what is held (at the end of a file).
  void finish();

 private:
  static constexpr std::size_t kMaxPings = 64;  ///< ping times kept (a second's worth and more)
  /// True when held_[i] is a second or more after the first held sample, or at the limit.
  [[nodiscard]] bool past_batch(std::size_t i) const noexcept;
  /// True when a ping known so far lies in the gap before held_[i]: (held_[i-1], held_[i]].
  [[nodiscard]] bool ping_in_gap_before(std::size_t i) const noexcept;
  void try_close();
  void write(std::size_t n);

  Out out_;
  std::vector<model::AttitudeSample> held_;
  std::vector<model::UtcNs> pings_;  ///< ping times not older than held_.front()
  std::size_t boundary_ = 0;         ///< 0: none chosen; else the next batch starts at held_[boundary_]
};

}  // namespace mbemu::protocols::kmall
