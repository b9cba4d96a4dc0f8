#pragma once
// One input stream's decoding: bytes -> lexer -> parsers -> model samples with UTC times,
// counted per message type and status. Used by every transport and by the log reader.
//
// Times:
//  - a full date and time in the message (ZDA, RMC, KMB) is taken as is and becomes the
//    stream's time reference;
//  - a bare time of day (GGA, GST, PASHR) is placed on the day that puts it within 12 h of the
//    reference (so a midnight rollover between a ZDA and the next GGA works); before any
//    reference exists the arrival UTC serves, when known and allowed; otherwise the sample is
//    dropped as no_time;
//  - a message without time (HDT, VTG, $PSXN,23, TSS1, EM3000) takes its arrival UTC, or, for
//    file input without arrival times, the latest time the stream stated.
//  - with options.time_gate.max_offset_s > 0 (live inputs), a stated time too far from its
//    arrival is dropped as implausible_time and does not become the reference; a jump of the
//    source's time, once confirmed (drivers::TimeGate), is accepted and reported to
//    handlers.time_jump before the sample that confirmed it.
// With options.max_frames_per_s > 0, frames over that rate (steady arrival clock) are dropped
// before decoding as rate_limited (type `other`).
//
// Samples go to the handlers (any may be empty). Handler arguments are valid during the call
// only. An AttitudeSample's heading_deg / heave_up_m are NaN when the format does not carry
// them (TSS1 has no heading; $PSXN,23 may leave fields empty): merge heading from HDT.
// PositionSample::sog_m_s is negative when no speed arrived within merge_max_age_s. Not thread safe: one decoder per input, used from one thread (the io_context's).

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>

#include "drivers/lexer.hpp"
#include "drivers/nav_message.hpp"
#include "drivers/rate_limit.hpp"
#include "drivers/time_gate.hpp"
#include "src/model/nav.hpp"

namespace mbemu::drivers {

/// True heading alone (HDT, HDG, THS), degrees clockwise from true north, 0..360.
struct HeadingSample {
  model::UtcNs t_utc_ns = 0;
  model::UtcNs t_received_utc_ns = 0;
  double heading_deg = 0.0;
};

/// Speed and course over ground alone (VTG).
struct VelocitySample {
  model::UtcNs t_utc_ns = 0;
  double sog_m_s = 0.0;
  double cog_deg = 0.0;  ///< true, 0..360
};

/// Position 1-sigma errors (GST), metres.
struct PositionErrorSample {
  model::UtcNs t_utc_ns = 0;
  double lat_sigma_m = 0.0;
  double lon_sigma_m = 0.0;
  double height_sigma_m = 0.0;
};

/// AttitudeSample::status bits set by the decoder.
namespace attitude_status {
constexpr std::uint32_t kReduced = 1U << 0;  ///< the sensor reports reduced accuracy
constexpr std::uint32_t kInvalid = 1U << 1;  ///< the sensor reports the values invalid
}  // namespace attitude_status

/// The outcome of decoding one frame.
struct DecodeResult {
  ParseStatus status = ParseStatus::bad_frame;
  MessageType type = MessageType::other;
  model::UtcNs t_utc_ns = 0;  ///< time given to its samples (0 = none)
  const NavMessage* message = nullptr;  ///< valid during the callback
};

/// Counts per message type and status since construction.
struct NavCounters {
  std::array<std::array<std::uint64_t, kParseStatusCount>, kMessageTypeCount> by_type{};
  std::array<std::uint64_t, kParseStatusCount> by_status{};
  [[nodiscard]] std::uint64_t count(MessageType t, ParseStatus s) const noexcept {
    return by_type[static_cast<std::size_t>(t)][static_cast<std::size_t>(s)];
  }
  [[nodiscard]] std::uint64_t count(ParseStatus s) const noexcept {
    return by_status[static_cast<std::size_t>(s)];
  }
  /// Frames that were intact (checksum/framing passed), whether decoded or not.
  [[nodiscard]] std::uint64_t intact() const noexcept;
  [[nodiscard]] std::uint64_t intact(MessageType t) const noexcept;
  /// Frames dropped as broken (bad checksum, missing checksum, bad framing, bad fields ...).
  [[nodiscard]] std::uint64_t rejected() const noexcept;
};

/// Appends the nonzero counts as one line for a status log, e.g.
/// "GGA ok=10 bad_checksum=1; HDT ok=5; lexer garbage_bytes=3 oversize_lines=1".
void append_summary(std::string& out, const NavCounters& counters, const LexerCounters& lexer);

struct NavHandlers {
  std::function<void(const model::PositionSample&)> position;
  std::function<void(const model::AttitudeSample&)> attitude;
  std::function<void(const HeadingSample&)> heading;
  std::function<void(const VelocitySample&)> velocity;
  std::function<void(const model::ClockSample&)> clock;
  std::function<void(const PositionErrorSample&)> position_error;
  /// Every frame with its result, after the sample handlers (logs, replay, diagnostics).
  std::function<void(const Frame&, const DecodeResult&)> frame;
  /// The source's time jumped (confirmed): samples from before the jump no longer order with
  /// the ones that follow. `offset_ns` is the source's new offset from the arrival clock.
  std::function<void(model::UtcNs t_stated_utc_ns, std::int64_t offset_ns)> time_jump;
};

struct NavDecoderOptions {
  LexerOptions lexer;
  /// Resolve a bare time of day against the arrival UTC when the stream has given no date yet.
  bool date_from_arrival = true;
  /// RMC also yields a position sample when no GGA arrived within this time (s); GGA wins
  /// otherwise, so a GGA+RMC feed gives one position per epoch.
  double rmc_position_after_gga_s = 3.0;
  /// Speed/course (VTG, RMC) and GST errors older than this (s) are not merged into positions.
  double merge_max_age_s = 2.0;
  /// Plausibility of stated times against the arrival (off by default: logs).
  TimeGateOptions time_gate;
  /// Frames per second decoded at most (0 = no limit).
  double max_frames_per_s = 0.0;
};

class NavDecoder {
 public:
  explicit NavDecoder(NavDecoderOptions options = {}, NavHandlers handlers = {});

  /// Bytes that arrived at `t` (stream input: serial, TCP, file chunks).
  void feed(std::span<const std::uint8_t> bytes, ArrivalStamp t);
  /// One UDP datagram: like feed, then a sentence without line end is ended.
  void feed_datagram(std::span<const std::uint8_t> bytes, ArrivalStamp t);
  /// End of input: ends a sentence in progress.
  void flush();
  /// Decodes one frame that is already cut (the lexer's, or a log line's).
  DecodeResult decode(const Frame& frame);

  /// A time close to the stream's times (within 12 h), e.g. noon of a day given by the user or
  /// the first ZDA of a log: bare times of day resolve against it until the stream gives its own.
  void set_time_reference(model::UtcNs t_utc_ns) noexcept { reference_utc_ns_ = t_utc_ns; }
  [[nodiscard]] std::optional<model::UtcNs> time_reference() const noexcept {
    return reference_utc_ns_;
  }
  /// Forgets partial frames (after a reconnect); counters and time reference are kept.
  void reset_stream() noexcept { lexer_.reset(); }

  [[nodiscard]] const NavCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const LexerCounters& lexer_counters() const noexcept { return lexer_.counters(); }
  [[nodiscard]] NavHandlers& handlers() noexcept { return handlers_; }

 private:
  ParseStatus parse_frame(const Frame& frame) noexcept;
  std::optional<model::UtcNs> resolve_time_of_day(std::int64_t tod_ns, ArrivalStamp t) noexcept;
  std::optional<model::UtcNs> untimed(ArrivalStamp t) const noexcept;
  ParseStatus emit(const Frame& frame, model::UtcNs t_utc_ns);

  NavDecoderOptions options_;
  NavHandlers handlers_;
  Lexer lexer_;
  TimeGate time_gate_;
  RateLimit rate_limit_;
  NavCounters counters_;
  NavMessage msg_;
  std::optional<model::UtcNs> reference_utc_ns_;
  // Latest values merged into later samples.
  model::UtcNs last_gga_utc_ns_ = 0;
  bool have_gga_ = false;
  VelocitySample last_velocity_{};
  bool have_velocity_ = false;
  PositionErrorSample last_error_{};
  bool have_error_ = false;
  std::array<std::uint8_t, 4> psxn_quality_{};
  // Reused sample objects (raw_sentence keeps its capacity).
  model::PositionSample position_;
  model::ClockSample clock_;
};

}  // namespace mbemu::drivers
