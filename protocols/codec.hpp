#pragma once
// The format-neutral face of every vendor codec (kmall/, all/, s7k/): records in and out of
// recordings, so that `mbemu decode` and `mbemu convert` and the daemon's file recorder are written
// once. Wire input never throws: a bad datagram is reported with a status and skipped.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "src/model/installation.hpp"
#include "src/model/nav.hpp"
#include "src/model/ping.hpp"
#include "src/model/svp.hpp"
#include "src/model/water_column.hpp"

namespace mbemu::protocols {

enum class Format : std::uint8_t { kmall, all, s7k };
[[nodiscard]] std::string_view format_name(Format f) noexcept;  // "kmall", "all", "s7k"

enum class DecodeStatus : std::uint8_t {
  ok = 0,
  truncated,      ///< the datagram runs past the end of the input
  bad_length,     ///< a length field is impossible (too small, too large, inconsistent)
  bad_trailer,    ///< KMALL closing length differs from the opening one
  bad_checksum,   ///< .all 16-bit sum or 7k u32 sum mismatch
  bad_sync,       ///< missing STX/ETX or 7k sync pattern
  bad_partition,  ///< KMALL partition numbers impossible
  bad_field,      ///< a field value is impossible (counts exceeding the datagram, ...)
  unsupported,    ///< a valid datagram of a type or version this decoder does not translate
};
[[nodiscard]] std::string_view status_name(DecodeStatus s) noexcept;  // "ok", "truncated", ...

/// Attitude samples of one datagram (KMALL #SKM, .all 'A', 7k 1016 carry many).
using AttitudeBlock = std::vector<model::AttitudeSample>;

/// What a datagram translates to. monostate: nothing format-neutral (e.g. a 7k 7200 header).
/// WaterColumn: one receive fan's water column (KMALL #MWC, .all 'k' re-joined, 7k 7018 / 7042).
using Record = std::variant<std::monostate, model::Ping, model::PositionSample, AttitudeBlock,
                            model::SoundVelocityProfile, model::SurfaceSoundSpeed,
                            model::ClockSample, model::Installation, model::WaterColumn>;

/// "ping N, B beams, S samples" of a water column, for decode listings.
[[nodiscard]] std::string water_column_summary(const model::WaterColumn& wc);

struct DatagramInfo {
  std::size_t offset = 0;         ///< byte offset in the input
  Format format = Format::kmall;
  std::string type;               ///< "#MRZ", "X", "7027", ...
  model::UtcNs t_utc_ns = 0;
  std::size_t size = 0;           ///< bytes the datagram occupies in the input
  DecodeStatus status = DecodeStatus::ok;
  std::string detail;             ///< human-readable reason / key fields
};

struct Decoded {
  DatagramInfo info;
  Record record;
};

/// Writes records as one recording file of a format. Not thread safe.
class RecordSink {
 public:
  virtual ~RecordSink() = default;
  virtual void write(const Record& record) = 0;
  /// Completes the file (catalogue, closing records). No writes after it.
  virtual void finish() = 0;
  /// After finish(): bytes to write over the start of the file, for formats whose header points
  /// forward into the file (s7k: the 7200 with the 7300's offset and size, known from what was
  /// written, no re-reading). Empty when nothing is to be rewritten (the default).
  [[nodiscard]] virtual std::span<const std::uint8_t> start_rewrite() const noexcept { return {}; }
  /// True when the format's own limit for one file is reached (s7k: the catalogue's entry cap):
  /// a recorder should start a new file at the next ping boundary. Writing on is still valid.
  [[nodiscard]] virtual bool wants_new_file() const noexcept { return false; }
};

struct Codec {
  Format format;
  std::string_view extension;  ///< ".kmall", ".all", ".s7k"
  /// True when the bytes look like a recording of this format (start of a file).
  bool (*sniff)(std::span<const std::uint8_t> head) noexcept;
  /// Decodes a whole recording; calls on_datagram for every datagram, good or bad, in order;
  /// after a bad one it resynchronises at the next plausible datagram start. Never throws.
  void (*decode)(std::span<const std::uint8_t> bytes,
                 const std::function<void(const Decoded&)>& on_datagram);
  /// A writer appending the file's bytes to `out` (flushed by the caller).
  std::unique_ptr<RecordSink> (*make_writer)(std::function<void(std::span<const std::uint8_t>)> out,
                                             const model::Installation& installation);
  /// Completes a recording file after it was written and closed, where the format needs to go
  /// back in the file (s7k: the 7200 header's pointer to the closing 7300 catalogue), by reading
  /// the file back. nullptr where nothing is needed. Returns false for a file that is not of this
  /// format. A writer that keeps its file open uses RecordSink::start_rewrite() instead.
  bool (*finalize_file)(const std::filesystem::path& path) = nullptr;
  /// Where a recorder puts WaterColumn records: a companion file with this extension and the
  /// same name beside the recording (".kmwcd" beside ".kmall" as SIS 5 does, ".wcd" beside
  /// ".all" as SIS 4 does), written through this codec's own writer; empty: in the recording
  /// itself (".s7k").
  std::string_view water_column_extension = {};
};

// Each format provides its codec (protocols/<format>/codec.cpp).
[[nodiscard]] const Codec& kmall_codec();
[[nodiscard]] const Codec& all_codec();
[[nodiscard]] const Codec& s7k_codec();

/// The codec of a format name ("kmall", "all", "s7k"); nullptr for any other name.
[[nodiscard]] const Codec* codec_for_name(std::string_view name);
/// The codec whose extension ends `path` (".kmall", ".all", ".s7k", or a water-column companion
/// ".kmwcd", ".wcd"); nullptr for none.
[[nodiscard]] const Codec* codec_for_path(std::string_view path);
/// The format of a recording: the codec whose sniff accepts its first 64 KiB; when none does (a
/// corrupt start), the codec that decodes the most datagrams of it as ok; nullptr when none
/// decodes any. Never throws on the bytes.
[[nodiscard]] const Codec* detect_codec(std::span<const std::uint8_t> bytes);

}  // namespace mbemu::protocols
