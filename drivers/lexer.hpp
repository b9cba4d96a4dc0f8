#pragma once
// A byte-at-a-time lexer that cuts a byte stream (serial, TCP, UDP payloads, files) into frames:
// NMEA and proprietary sentences ("$..."/"!..." up to CR or LF), TSS1 lines (":..."), EM attitude
// 1000/3000 binary frames (status byte + 0x90 + 8 bytes) and KM binary frames ("#KMB" + length).
//
// It resynchronises after garbage the way gpsd's packet layer does: bytes outside a frame are
// counted and skipped; a start character inside a sentence ends the broken sentence (counted)
// and starts a new one; a binary candidate that fails its sync or range checks gives its bytes
// back to be scanned again from the second byte. A line longer than max_line_bytes is never
// buffered whole: its first max_line_bytes are dropped with a count and the rest is skipped up to
// the next line end or start character.
//
// The lexer does not check checksums (the parsers do). Each frame is stamped with the arrival
// time of its first byte. Steady state does not allocate (buffers are reserved once).
// Not thread safe: one lexer per input stream.

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "src/model/time.hpp"

namespace mbemu::drivers {

/// When bytes arrived: UTC (ns since the epoch) and a steady clock (ns, arbitrary origin)
/// read together. 0 means unknown (file input without a logger time stamp).
struct ArrivalStamp {
  model::UtcNs utc_ns = 0;
  std::int64_t steady_ns = 0;
};

enum class FrameKind : std::uint8_t { nmea, tss1, em3000, kmb, count_ };
constexpr std::size_t kFrameKindCount = static_cast<std::size_t>(FrameKind::count_);

/// One frame. `bytes` (and text()) stay valid only during the callback.
struct Frame {
  FrameKind kind = FrameKind::nmea;
  std::span<const std::uint8_t> bytes;  ///< the whole frame; text frames without CR/LF
  ArrivalStamp arrival;                 ///< when its first byte arrived
  [[nodiscard]] std::string_view text() const noexcept {
    return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
  }
};

/// Which frame kinds a stream may carry (binary kinds are off by default: a port is configured
/// for them) and the longest text line kept.
struct LexerOptions {
  bool nmea = true;
  bool tss1 = true;
  bool em3000 = false;
  bool kmb = false;
  std::size_t max_line_bytes = 512;  ///< NMEA allows 82; proprietary sentences run longer
};

/// Counts since construction (or reset_counters). Monotonic; read from the owning thread.
struct LexerCounters {
  std::uint64_t bytes = 0;                 ///< bytes fed
  std::array<std::uint64_t, kFrameKindCount> frames{};  ///< frames emitted, per kind
  std::uint64_t garbage_bytes = 0;         ///< bytes outside any frame (CR/LF excluded)
  std::uint64_t interrupted = 0;           ///< sentences cut short by a new start character
  std::uint64_t bad_chars = 0;             ///< sentences dropped for a non-printable byte
  std::uint64_t oversize_lines = 0;        ///< lines longer than max_line_bytes, dropped
  std::uint64_t rejected_binary = 0;       ///< binary candidates that failed sync/range checks
  std::uint64_t truncated_binary = 0;      ///< binary frames incomplete at flush()
};

class Lexer {
 public:
  explicit Lexer(LexerOptions options = {});

  /// Feeds bytes that arrived at `t`; calls on_frame(const Frame&) for each complete frame.
  template <typename OnFrame>
  void feed(std::span<const std::uint8_t> in, ArrivalStamp t, OnFrame&& on_frame) {
    counters_.bytes += in.size();
    for (const std::uint8_t b : in) {
      run(b, t, on_frame);
      while (rescan_head_ < rescan_.size()) run(rescan_[rescan_head_++], t, on_frame);
      rescan_.clear();
      rescan_head_ = 0;
    }
  }
  template <typename OnFrame>
  void feed(std::string_view in, ArrivalStamp t, OnFrame&& on_frame) {
    feed(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(in.data()), in.size()),
         t, on_frame);
  }

  /// End of a datagram or of a file: a sentence in progress ends as if its line end had arrived
  /// (devices often send one sentence per datagram without CR LF); a partial binary frame is
  /// dropped and counted.
  template <typename OnFrame>
  void flush(OnFrame&& on_frame) {
    if (end_of_input()) emit(on_frame);
  }

  /// Forgets any partial frame (after a reconnect). Counters are kept.
  void reset() noexcept;
  [[nodiscard]] const LexerCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const LexerOptions& options() const noexcept { return options_; }

 private:
  enum class State : std::uint8_t { idle, text, discard, em, kmb };

  template <typename OnFrame>
  void run(std::uint8_t b, ArrivalStamp t, OnFrame& on_frame) {
    if (step(b, t)) emit(on_frame);
  }
  template <typename OnFrame>
  void emit(OnFrame& on_frame) {
    ++counters_.frames[static_cast<std::size_t>(kind_)];
    on_frame(Frame{kind_, std::span<const std::uint8_t>(buf_.data(), buf_.size()), frame_t_});
    buf_.clear();
  }
  /// Processes one byte; true when a frame is complete in buf_ (kind_, frame_t_).
  bool step(std::uint8_t b, ArrivalStamp t) noexcept;
  bool start(std::uint8_t b, ArrivalStamp t) noexcept;
  void begin(State s, FrameKind k, std::uint8_t b, ArrivalStamp t) noexcept;
  /// Gives back all but the first byte of the buffered candidate to be scanned again.
  void reject() noexcept;
  /// Ends the current frame at end of input; true when a text frame is ready to emit.
  bool end_of_input() noexcept;

  LexerOptions options_;
  LexerCounters counters_;
  State state_ = State::idle;
  FrameKind kind_ = FrameKind::nmea;
  ArrivalStamp frame_t_;
  std::size_t kmb_length_ = 0;
  std::vector<std::uint8_t> buf_;     ///< the frame being built (reserved, never grows past cap)
  std::vector<std::uint8_t> rescan_;  ///< bytes given back by a rejected binary candidate
  std::size_t rescan_head_ = 0;
};

}  // namespace mbemu::drivers
