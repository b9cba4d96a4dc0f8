#pragma once
// KMALL decoders: framing checks, one datagram to a format-neutral Record, and a walker over a
// whole recording or UDP capture that resynchronises after corrupt bytes and re-joins partitioned
// M datagrams. Wire input never throws and never reads out of bounds; every call advances.
// Functions are pure and thread safe; decode_stream keeps its reassembly state on its own stack.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>

#include "protocols/codec.hpp"
#include "protocols/kmall/format.hpp"

namespace mbemu::protocols::kmall {

/// Checks the datagram framed at `at`: a plausible type code, a length of at least 24 bytes and
/// at most kMaxDatagramBytes that fits the input, and an equal trailing length. Fills `header`
/// when at least 20 bytes are there.
[[nodiscard]] DecodeStatus check_frame(std::span<const std::uint8_t> bytes, std::size_t at,
                                       Header& header) noexcept;

/// Decodes one framed, unpartitioned datagram (exactly its bytes). `offset` is reported in info.
/// Types decoded: #MRZ (versions 0-3) -> Ping, #SPO -> PositionSample, #SKM -> AttitudeBlock,
/// #SVP -> SoundVelocityProfile, #SVT -> SurfaceSoundSpeed (its first sample), #SCL ->
/// ClockSample, #IIP -> Installation, #MWC (versions 0-2) -> WaterColumn, #IOP -> monostate (ok). Anything else: unsupported.
[[nodiscard]] Decoded decode_datagram(std::span<const std::uint8_t> datagram, std::size_t offset);

/// Walks `bytes` (a .kmall file or a concatenation of UDP payloads): calls on_datagram for every
/// datagram, good or bad. After a bad frame it reports the skipped bytes once and continues at the
/// next offset where a valid frame starts. Partitioned M datagrams are re-joined (see
/// partition.hpp): each part is reported (monostate, detail "part k/n"), and the whole datagram
/// once complete, with the offset of its first part; rejected sequences report bad_partition.
void decode_stream(std::span<const std::uint8_t> bytes,
                   const std::function<void(const Decoded&)>& on_datagram);

/// Parses #IIP install_txt into `out` (model name, serial numbers, offsets, waterline). Unknown
/// keys are ignored. Returns false when no key at all was recognised.
bool parse_installation_text(std::string_view text, model::Installation& out);

/// True when the bytes start with a KMALL datagram with a valid frame.
[[nodiscard]] bool sniff(std::span<const std::uint8_t> head) noexcept;

}  // namespace mbemu::protocols::kmall
