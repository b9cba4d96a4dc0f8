#pragma once
// KMALL #MWC (multibeam water column), one datagram per receive fan, after Kongsberg's EMdgmFormat
// (field table in docs/formats.md "#MWC"). dgmVersion follows the selected revision: 0 (rev F:
// 12-byte beam entries), 1 (G, H) and 2 (I), the last two with the 16-byte beam entry that adds
// detectedRangeInSamplesHighResolution. Amplitudes in 0.5 dB steps; phase off / 8-bit / 16-bit
// as WaterColumn::phase says. Files hold whole datagrams; the UDP sender partitions an #MWC
// above 64 000 bytes like any M datagram (partition.hpp).
// Pure functions; thread safe on distinct outputs; the decoder never throws on wire bytes.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/kmall/format.hpp"
#include "src/model/water_column.hpp"

namespace mbemu::protocols::kmall {

inline constexpr std::uint16_t kMwcTxInfoBytes = 12;
inline constexpr std::uint16_t kMwcTxSectorBytes = 16;
inline constexpr std::uint16_t kMwcRxInfoBytes = 16;
inline constexpr std::uint8_t kMwcBeamBytes = 16;    ///< versions 1 and 2
inline constexpr std::uint8_t kMwcBeamBytesV0 = 12;  ///< version 0 (rev F)

/// #MWC dgmVersion of a revision (F 0, G 1, H 1, I 2).
[[nodiscard]] constexpr std::uint8_t mwc_version(Revision r) noexcept {
  switch (r) {
    case Revision::F: return 0;
    case Revision::G:
    case Revision::H: return 1;
    case Revision::I: return 2;
  }
  return 2;
}

/// Appends one whole #MWC (partition 1/1) of `wc` to `out`. Header time = wc.t_utc_ns.
/// Counts and sample numbers above the u16 fields are clamped; amplitudes and phases clamp to
/// their ranges (protocols/water_column_levels.hpp).
void encode_mwc(const model::WaterColumn& wc, std::vector<std::uint8_t>& out,
                Revision revision = kDefaultRevision);

/// Decodes one whole #MWC (exactly its bytes, partition 1/1) into `out` (cleared first).
/// bad_partition for a part; bad_field for struct sizes or counts that exceed the datagram,
/// or a phaseFlag above 2; `why` says which.
[[nodiscard]] DecodeStatus decode_mwc(std::span<const std::uint8_t> datagram, const Header& header,
                                      model::WaterColumn& out, std::string& why);

}  // namespace mbemu::protocols::kmall
