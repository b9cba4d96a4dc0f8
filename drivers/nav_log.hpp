#pragma once
// Recorded navigation logs: read a whole file into model samples with the times the log states,
// and replay it with its original timing (1x, Nx, or as fast as possible), optionally moved to
// another origin so that any track can be flown over any terrain.
//
// Line logs (the default): one frame per line; '#' comment lines (gpsd logs) and blank lines are
// skipped; a logger time stamp prefix "2014-08-01T00:00:00.164337Z " (openrvdas) is the
// frame's arrival time. Times of samples: see NavDecoder (ZDA/RMC/logger stamp, never the time
// the file was read). Before decoding, the log is scanned for its first full date (ZDA, RMC) so
// that sentences before it get the right day. Binary logs (EM3000/KMB byte streams) are read as
// one stream. A gzip-compressed file (by its magic bytes) is read through zlib.
//
// Replay keeps the log's pacing across a backward jump of its times (more than 1 s): the
// timeline is re-anchored at the frame after the jump, so nothing is sent in a burst.
// NavLog is a plain value; NavReplay reads one NavLog (keep it alive) and is not thread safe.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/nav_decoder.hpp"

namespace mbemu::drivers {

/// One frame of a log, in file order.
struct LogEntry {
  model::UtcNs t_utc_ns = 0;         ///< replay time: logger stamp, else the frame's time, else
                                     ///< the latest time before it (0 when none is known yet)
  model::UtcNs t_logged_utc_ns = 0;  ///< the logger stamp (0 = none)
  std::string frame;                 ///< the frame's bytes, text without CR LF
  FrameKind kind = FrameKind::nmea;
  MessageType type = MessageType::other;
  ParseStatus status = ParseStatus::bad_frame;
  std::size_t line = 0;              ///< 1-based line (line logs), 0 for binary logs
};

struct NavLog {
  std::string source;  ///< file name (for messages)
  std::vector<LogEntry> entries;
  std::vector<model::PositionSample> positions;
  std::vector<model::AttitudeSample> attitudes;
  std::vector<HeadingSample> headings;
  std::vector<VelocitySample> velocities;
  std::vector<model::ClockSample> clocks;
  std::vector<PositionErrorSample> position_errors;
  NavCounters counters;
  LexerCounters lexer;
  std::size_t lines = 0;          ///< lines read (line logs)
  std::size_t comment_lines = 0;  ///< '#' comments and blank lines skipped
  std::size_t stamped_lines = 0;  ///< lines with a logger time stamp
};

struct NavLogOptions {
  LexerOptions lexer;          ///< frame kinds the log may hold
  bool binary = false;         ///< read as one byte stream (no lines, comments or stamps)
  /// A time within 12 h of the log's times (e.g. noon of the survey day), for logs whose
  /// sentences carry only times of day and no ZDA/RMC; nullopt = find it in the log.
  std::optional<model::UtcNs> time_reference_utc_ns;
  bool keep_raw = true;        ///< keep raw_sentence in positions
};

/// Parses a logger time stamp "YYYY-MM-DDThh:mm:ss[.f...]Z" at the start of `line`; on success
/// returns the time and sets `rest` to what follows the stamp and one space.
[[nodiscard]] std::optional<model::UtcNs> parse_logger_stamp(std::string_view line,
                                                             std::string_view& rest) noexcept;

/// Decodes a whole log held in memory. Never throws for bad content (it is counted).
[[nodiscard]] NavLog parse_nav_log(std::string_view content, std::string source,
                                   const NavLogOptions& options = {});
/// Reads and decodes a log file (gzip-compressed or not); throws model::ConfigError when the
/// file cannot be read or decompressed.
[[nodiscard]] NavLog read_nav_log(const std::filesystem::path& path,
                                  const NavLogOptions& options = {});

struct ReplayOptions {
  /// 1 = original timing, N = N times faster, 0 = as fast as possible (all offsets 0).
  double rate = 1.0;
  /// Move the track so that its first position lands here (degrees): every GGA/RMC/GLL/GNS and
  /// KMB position is shifted by the same lat/lon difference (sentences get new checksums).
  std::optional<double> origin_lat_deg;
  std::optional<double> origin_lon_deg;
  /// Move the log in time so that its first frame is at this UTC (e.g. now, for a live
  /// consumer): sentence times and dates (GGA/RMC/ZDA/GST/GNS/GLL/PASHR) and KMB times are
  /// rewritten. The shift is rounded to 10 ms, so that hhmmss.ss times stay exact.
  std::optional<model::UtcNs> start_utc_ns;
  /// Start again after the last frame, forever. Each lap is moved in time by the log's span
  /// plus one second (rounded up to whole seconds), so times keep increasing.
  bool loop = false;
  bool include_unsupported = true;  ///< also send intact frames we do not decode (GSV, AIS ...)
  bool include_broken = false;      ///< also send frames that failed their checksum or framing
};

/// One frame to send at `offset_ns` after the replay started (steady clock).
struct ReplayItem {
  const LogEntry* entry = nullptr;
  std::string_view bytes;       ///< the frame, moved in space/time when asked, no CR LF
  std::int64_t offset_ns = 0;   ///< non-decreasing
  model::UtcNs t_utc_ns = 0;    ///< the entry's log time, moved by time_shift_ns()
};

/// Throws model::ConfigError (naming the log) when replaying `log` with `options` would send
/// nothing, or when the log has no time to pace (rate > 0) or to move (start_utc_ns) by.
void require_replayable(const NavLog& log, const ReplayOptions& options);

class NavReplay {
 public:
  NavReplay(const NavLog& log, ReplayOptions options);
  /// The next frame, or nullopt at the end (never with loop, unless the log has no frame to
  /// send). `bytes` stays valid until the next call.
  [[nodiscard]] std::optional<ReplayItem> next();
  void rewind() noexcept;
  [[nodiscard]] double shift_lat_deg() const noexcept { return dlat_deg_; }
  [[nodiscard]] double shift_lon_deg() const noexcept { return dlon_deg_; }
  [[nodiscard]] std::int64_t time_shift_ns() const noexcept { return dt_ns_; }
  [[nodiscard]] std::uint64_t laps() const noexcept { return laps_; }
  /// Replay length of one lap at the chosen rate (ns).
  [[nodiscard]] std::int64_t duration_ns() const noexcept;
  /// Frames the options send (one lap).
  [[nodiscard]] std::size_t frames_to_send() const noexcept;
  /// Some frame to send has a time (logger stamp, or a time the stream stated): without one
  /// there is no timing to replay nor a time to move.
  [[nodiscard]] bool timed() const noexcept { return t0_utc_ns_ != 0; }

 private:
  [[nodiscard]] bool wanted(const LogEntry& e) const noexcept;
  const NavLog& log_;
  ReplayOptions options_;
  std::size_t next_ = 0;
  model::UtcNs t0_utc_ns_ = 0;
  std::int64_t last_offset_ns_ = 0;
  double dlat_deg_ = 0.0;
  double dlon_deg_ = 0.0;
  std::int64_t dt_ns_ = 0;
  std::int64_t lap_ns_ = 0;         ///< log time between the starts of two laps
  std::int64_t lap_offset_ns_ = 0;  ///< replay offset of the current lap's start
  model::UtcNs anchor_utc_ns_ = 0;     ///< log time of the current segment's first frame
  std::int64_t anchor_offset_ns_ = 0;  ///< its replay offset
  model::UtcNs last_t_utc_ns_ = 0;     ///< log time of the previous timed frame
  std::uint64_t laps_ = 0;
  std::string scratch_;
};

}  // namespace mbemu::drivers
