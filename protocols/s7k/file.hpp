#pragma once
// .s7k recordings (DFD section 7): records without network frames, starting with a 7200 file
// header (then 7001 configuration and 7030 installation) and ending with a 7300 catalogue of every
// record before it. FileWriter is the RecordSink behind s7k_codec().make_writer; decode_recording
// is behind s7k_codec().decode. Neither is thread safe; decode_recording never throws on input.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <span>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/swath_reference.hpp"
#include "protocols/s7k/records.hpp"
#include "protocols/s7k/water_column.hpp"

namespace mbemu::protocols::s7k {

/// Records one file catalogues at most (a 7300 entry is 48 bytes in the file and 40 in memory):
/// past it wants_new_file() is true, and the daemon's recorder starts a new file at the next ping
/// boundary, so the catalogue stays bounded when rotation by size and age is off.
inline constexpr std::size_t kMaxCatalogEntries = 1'000'000;

struct FileWriterOptions {
  bool recorded = true;         ///< DRF flags bit 15 ("recorded data")
  /// What a WaterColumn record becomes: 7018 (default) or 7042 with `compressed`'s flags.
  WaterColumnRecord water_column = WaterColumnRecord::beamformed_7018;
  CompressedWaterColumnOptions compressed;
  std::uint16_t enumerator = 0;
  std::size_t max_catalog_entries = kMaxCatalogEntries;  ///< see kMaxCatalogEntries (>= 1)
};

/// Writes records as an .s7k file through `out` (append only). Per record kind:
/// Ping -> 7000, 7004, 7027 (+ a new 7030 when the ping's waterline differs from the last one);
/// PositionSample -> 1003, 1015; AttitudeBlock -> 1016 (split at 255 samples / 65 s) then 1012
/// and 1013 of its last sample; SoundVelocityProfile -> 1009; SurfaceSoundSpeed -> 7610;
/// Installation -> 7030; WaterColumn -> 7018 or 7042 (options.water_column); ClockSample and monostate are not carried by 7k files and are skipped.
/// The 7200 is written before the first record (its time is that record's); finish() writes 7300.
/// Because `out` cannot seek, the 7200's catalogue pointer stays zero in the bytes sent: after
/// finish(), start_rewrite() is the 7200 with the pointer filled in from the offsets catalogued
/// while writing (the daemon's recorder writes it over the file's start); or callers call
/// finalize_file() after closing the file (mbemu tools do), or patch_file_header() on bytes in
/// memory. The catalogue grows by one entry per record; wants_new_file() once it holds
/// options.max_catalog_entries.
class FileWriter final : public RecordSink {
 public:
  FileWriter(std::function<void(std::span<const std::uint8_t>)> out,
             const model::Installation& installation, FileWriterOptions options = {});
  void write(const Record& record) override;
  void finish() override;
  /// After finish(): the 7200 with the 7300's offset and size (empty before).
  [[nodiscard]] std::span<const std::uint8_t> start_rewrite() const noexcept override;
  [[nodiscard]] bool wants_new_file() const noexcept override {
    return catalog_.size() >= options_.max_catalog_entries;
  }

  [[nodiscard]] std::uint64_t bytes_written() const noexcept { return offset_; }
  /// Offset and size of the 7300 once finish() ran (0 before).
  [[nodiscard]] std::uint64_t catalog_offset() const noexcept { return catalog_offset_; }
  [[nodiscard]] std::uint32_t catalog_size() const noexcept { return catalog_size_; }
  [[nodiscard]] std::size_t records_written() const noexcept { return catalog_.size(); }

 private:
  void start(model::UtcNs t_utc_ns, float frequency_hz);
  void flush();  // sends buf_ (one or more whole records) and catalogues them

  std::function<void(std::span<const std::uint8_t>)> out_;
  model::Installation installation_;
  FileWriterOptions options_;
  Source source_;
  std::vector<std::uint8_t> buf_;
  std::vector<CatalogEntry> catalog_;
  std::vector<std::uint8_t> header_;  ///< the 7200 as written; patched by finish()
  std::uint64_t offset_ = 0;
  std::uint64_t catalog_offset_ = 0;
  std::uint32_t catalog_size_ = 0;
  model::UtcNs last_t_utc_ns_ = 0;
  double last_heading_deg_ = std::numeric_limits<double>::quiet_NaN();  ///< NaN until known
  OwnTransmitTimes own_transmit_;  ///< 7k: every ping at its own transmit
  bool started_ = false;
  bool finished_ = false;
};

/// Patches the 7200 at the start of the file at `path` with the offset and size of the last 7300
/// record in it (walking the record sizes). False when the file is not such an .s7k file.
/// Throws std::runtime_error naming the file on I/O errors.
bool finalize_file(const std::filesystem::path& path);

/// Decodes a recording (see Codec::decode): 7000 and 7004 are remembered and joined with the
/// following 7027 of the same ping into one Ping; 1003 and a 1015 of the same time become one
/// position; 1012 (+ a 1013 of the same time) becomes an attitude sample unless a preceding 1016
/// already holds that time; 7030 (+ 7001 serial) becomes the Installation; 7018 and 7042 become a
/// WaterColumn (7018 with the sample rate and sound speed of the 7000 of the same ping).
void decode_recording(std::span<const std::uint8_t> bytes,
                      const std::function<void(const Decoded&)>& on_datagram);

/// True when `head` starts with a DRF sync pattern of protocol version 1..5.
[[nodiscard]] bool sniff(std::span<const std::uint8_t> head) noexcept;

}  // namespace mbemu::protocols::s7k
