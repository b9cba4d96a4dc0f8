#pragma once
// The .all water column datagram 'k' (EM 3000-era layout of the EM datagram formats manual
// 850-160692; field table in docs/formats.md "'k' water column"), and its re-joining: a PU splits
// one ping's water column over several 'k' datagrams ("number of datagrams", "datagram number"),
// each within a UDP payload, whole beams only. Amplitudes in 0.5 dB steps; 'k' carries no phase.
// Conventions: beam pointing angle 0.01 deg positive to PORT (model: starboard positive);
// heave 0.01 m positive DOWN; centre frequency in 10 Hz; sampling frequency in 0.01 Hz; the
// beam-number byte is the beam index modulo 256 (decoders take the beams in datagram order).
// Pure functions; thread safe; decoders never throw on wire bytes.

#include <cstddef>
#include <cstdint>
#include <span>

#include "protocols/all/datagrams.hpp"
#include "protocols/all/frame.hpp"
#include "src/model/water_column.hpp"

namespace mbemu::protocols::all {

inline constexpr std::size_t kWcHeaderBytes = 24;  ///< after the common header, before the sectors
inline constexpr std::size_t kWcTxBytes = 6;
inline constexpr std::size_t kWcBeamBytes = 10;    ///< before the beam's amplitudes
/// Default bound of one 'k' (STX .. checksum): a SIS 4 PU keeps each within a UDP payload.
inline constexpr std::size_t kWcMaxDatagramBytes = 64'000;

/// How many 'k' datagrams `wc` needs when each holds at most max_bytes (STX .. checksum) of whole
/// beams (a beam too long for one datagram has its samples cut to fit). At least 1.
[[nodiscard]] std::uint16_t water_column_datagrams(const model::WaterColumn& wc,
                                                   std::size_t max_bytes = kWcMaxDatagramBytes) noexcept;

/// Writes the 'k' number `datagram_number` (1-based) of water_column_datagrams(wc, max_bytes):
/// the beams from `first_beam` that fit; returns the index of the first beam not written.
std::size_t encode_water_column(DatagramBuilder& b, const model::WaterColumn& wc, SystemIds ids,
                                std::size_t first_beam, std::uint16_t datagram_number,
                                std::uint16_t datagrams,
                                std::size_t max_bytes = kWcMaxDatagramBytes);

/// One decoded 'k': its beams as a WaterColumn (first_sample re this datagram), and its place.
struct WaterColumnPart {
  std::uint16_t datagram_number = 1;
  std::uint16_t datagrams = 1;
  std::uint16_t total_beams = 0;  ///< Nrx of the whole ping
};
/// Decodes one 'k' (checked with check_datagram) into `out` (cleared first). bad_field for counts
/// that exceed the datagram or impossible datagram numbers.
[[nodiscard]] DecodeStatus decode_water_column(const DatagramView& d, model::WaterColumn& out,
                                               WaterColumnPart& part);

/// Appends the beams and samples of `part` to `whole` (same ping: the caller checks).
void append_water_column(model::WaterColumn& whole, const model::WaterColumn& part);

}  // namespace mbemu::protocols::all
