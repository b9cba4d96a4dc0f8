#pragma once
// 7k water column records (DFD v3.12; field tables in docs/formats-s7k.md):
//  - 7018 Beamformed Data: magnitude (u16) and phase (i16, radians x 10430) of every beam at every
//    sample from range 0, SAMPLE-MAJOR as the DFD orders it (all beams of sample 0, then sample 1,
//    ...); every beam has the same number of samples, so beams that start later or end earlier
//    are padded with magnitude 0, phase 0. Written by default.
//  - 7042 Compressed Water Column Data: beam-major, selectable, with the flags of
//    CompressedWaterColumnOptions (bit 0 truncation after the bottom detection + 10 %, bit 1
//    magnitude only, bit 2 8-bit dB magnitude and 8-bit phase, bits 4-7 / 8-11 down-sampling).
// Levels: protocols/water_column_levels.hpp. The samples are at the 7000's sample rate (7018
// carries none; the recording decoder takes it from the 7000 of the same ping); 7042 states its
// effective rate. Decoders never throw on wire bytes; thread safe.

#include <cstdint>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/s7k/frame.hpp"
#include "protocols/s7k/records.hpp"
#include "src/model/water_column.hpp"

namespace mbemu::protocols::s7k {

inline constexpr std::uint32_t kBeamformed = 7018;
inline constexpr std::uint32_t kCompressedWaterColumn = 7042;
inline constexpr std::size_t kBeamformedRthBytes = 52;
inline constexpr std::size_t kCompressedRthBytes = 44;

// 7042 flag bits.
inline constexpr std::uint32_t k7042TruncateAfterBottom = 1U << 0U;
inline constexpr std::uint32_t k7042MagnitudeOnly = 1U << 1U;
inline constexpr std::uint32_t k7042EightBit = 1U << 2U;
inline constexpr std::uint32_t k7042Bits32 = 1U << 12U;
inline constexpr std::uint32_t k7042FactorAvailable = 1U << 13U;
inline constexpr std::uint32_t k7042SegmentNumbers = 1U << 14U;
inline constexpr std::uint32_t k7042FirstSampleRxDelay = 1U << 15U;

enum class Downsampling : std::uint8_t { none = 0, middle = 1, peak = 2, average = 3 };

struct CompressedWaterColumnOptions {
  bool magnitude_only = false;          ///< bit 1
  bool eight_bit = false;               ///< bit 2
  bool truncate_after_bottom = false;   ///< bit 0 (beams without a detection keep every sample)
  Downsampling downsampling = Downsampling::none;
  std::uint8_t downsampling_divisor = 1;  ///< 2 .. 15 when downsampling is on (else ignored)
  /// The flags field these options give.
  [[nodiscard]] std::uint32_t flags() const noexcept;
  bool operator==(const CompressedWaterColumnOptions&) const = default;
};

/// Which record a WaterColumn becomes in .s7k files and for 7k clients.
enum class WaterColumnRecord : std::uint8_t { beamformed_7018, compressed_7042 };

void encode_beamformed(std::vector<std::uint8_t>& out, const model::WaterColumn& wc, const Source& src);
void encode_compressed_water_column(std::vector<std::uint8_t>& out, const model::WaterColumn& wc,
                                    const CompressedWaterColumnOptions& options, const Source& src);

/// 7018 into `out` (cleared): beams 0..N-1 with start 0 and S samples each, phase bits16,
/// sample_rate_hz left as it was (the caller's 7000). bad_field: counts exceeding the record.
[[nodiscard]] DecodeStatus decode_beamformed(const RecordView& v, model::WaterColumn& out);
/// 7042 into `out` (cleared): per beam its samples from the first sample F; the record's
/// effective sample rate; phase off (bit 1), bits8 (bit 2) or bits16. bad_field: counts exceeding
/// the record, a 32-bit magnitude combined with 8-bit (the DFD forbids it).
[[nodiscard]] DecodeStatus decode_compressed_water_column(const RecordView& v, model::WaterColumn& out);

}  // namespace mbemu::protocols::s7k
