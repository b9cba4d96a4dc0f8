#pragma once
// KMALL M-datagram partitioning for UDP (EMdgmMpartition) and its reassembly.
//
// A PU splits an M datagram (#MRZ, #MWC) larger than 64 000 bytes into parts of at most 64 000
// bytes. Every part = its own 20-byte header (type, version, systemID, echoSounderID and time of
// the whole datagram; numBytesDgm = the part's size) + {u16 numOfDgms, u16 dgmNum (1-based)} + the
// next slice of the whole datagram's bytes from offset 24 up to its trailer + the part's size
// again. Re-joining concatenates the slices and sets the partition to 1/1; files hold only whole
// datagrams. mbemu ends part 1 of an #MRZ on a sounding boundary (pingInfo, sectors, rxInfo and as
// many whole soundings as fit), because some receivers decode only part 1; later parts are full.
// Not thread safe (a Reassembler per receiving thread).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "src/model/time.hpp"

namespace mbemu::protocols::kmall {

/// How a datagram is cut: number of parts and slice sizes (bytes of the body per part).
struct PartPlan {
  std::uint16_t parts = 1;
  std::size_t first_slice_bytes = 0;  ///< body bytes in part 1
  std::size_t slice_bytes = 0;        ///< body bytes in parts 2..n (the last may hold fewer)
  std::size_t body_bytes = 0;         ///< total body bytes (datagram size - 28)
};

/// Plans the parts of a framed datagram for payloads of at most max_part_bytes (>= 1024).
/// A datagram that fits, or one that is not an M datagram, gets one part. parts == 0 when the
/// datagram would need more than kMaxPartitions parts or is malformed.
[[nodiscard]] PartPlan plan_parts(std::span<const std::uint8_t> datagram,
                                  std::size_t max_part_bytes) noexcept;

/// Writes part `k` (1-based) of the plan into `out` (cleared first; capacity reused).
/// For a one-part plan it copies the datagram unchanged.
void build_part(std::span<const std::uint8_t> datagram, const PartPlan& plan, std::uint16_t k,
                std::vector<std::uint8_t>& out);

/// Re-joins partitioned M datagrams arriving in order (as UDP payloads).
class Reassembler {
 public:
  enum class Result : std::uint8_t {
    whole,        ///< an unpartitioned datagram (1/1): datagram() is the input itself
    part_stored,  ///< a part kept, more expected
    complete,     ///< the last part arrived: datagram() is the re-joined datagram
    rejected,     ///< impossible partition numbers, a missing or out-of-order part, a type or
                  ///< time that differs from part 1, or a malformed frame; the pending ping is dropped
  };

  /// Takes one framed datagram or part (its exact bytes).
  Result add(std::span<const std::uint8_t> part);
  /// The whole datagram after `whole` or `complete`; valid until the next add().
  [[nodiscard]] std::span<const std::uint8_t> datagram() const noexcept { return out_; }
  /// Drops a pending incomplete datagram (e.g. at the end of a capture); true when one was pending.
  bool drop_pending() noexcept;
  [[nodiscard]] bool pending() const noexcept { return expected_next_ != 0; }
  [[nodiscard]] std::uint64_t rejected_count() const noexcept { return rejected_; }

 private:
  std::vector<std::uint8_t> buffer_;   // part 1 header + slices so far
  std::span<const std::uint8_t> out_;
  std::uint16_t total_parts_ = 0;
  std::uint16_t expected_next_ = 0;    // 0 = nothing pending
  std::uint32_t type_ = 0;
  model::UtcNs t_utc_ns_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace mbemu::protocols::kmall
