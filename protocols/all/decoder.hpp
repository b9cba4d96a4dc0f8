#pragma once
// Decoding of .all recordings and single .all datagrams into the format-neutral records.
//
// A recording is walked datagram by datagram (4-byte length first). Every datagram is reported,
// good or bad: a bad length, STX, ETX or checksum is reported with its offset and the walker
// continues after it when the bytes there plausibly start a datagram (length, STX, type), else
// it searches forward byte by byte for the next valid datagram (length, STX, ETX and checksum
// consistent) and reports the skipped bytes as one bad datagram. It always advances and never reads out of bounds.
//
// Pings: 'X' (xyz) and 'N' (ranges, angles) of one ping are merged into one model::Ping, as are
// 'D' and 'f'; when both are present and adjacent, the first of the pair is reported without a
// record ("merged ...") and the second carries the Ping. A 'Y' (seabed image) of the same ping
// that follows at once adds its samples to that Ping and is reported after it without a record. Each ping gets the latitude, longitude,
// roll, pitch and heave interpolated (linearly, in time) from the recording's 'P' and 'A'
// datagrams (the first/last sample where the ping is outside their span; position_status and
// attitude_status 1 where the recording has none), and the waterline of the last 'I'.
// Thread safe (no shared state); never throws except std::bad_alloc.

#include <cstdint>
#include <functional>
#include <span>

#include "protocols/all/datagrams.hpp"
#include "protocols/codec.hpp"

namespace mbemu::protocols::all {

/// Decodes one datagram given from STX to the end of its checksum (a UDP payload, or a file
/// datagram without its length). `offset` is copied into out.info. Updates ctx from 'I'/'i'.
void decode_datagram(std::span<const std::uint8_t> stx_to_end, std::size_t offset,
                     DecodeContext& ctx, Decoded& out);

/// Decodes a whole recording (see the file comment).
void decode_recording(std::span<const std::uint8_t> bytes,
                      const std::function<void(const Decoded&)>& on_datagram);

/// True when the bytes start with a plausible file-framed .all datagram.
[[nodiscard]] bool sniff_recording(std::span<const std::uint8_t> head) noexcept;

}  // namespace mbemu::protocols::all
