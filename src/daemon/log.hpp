#pragma once
// The daemon's logging facade: a level check that costs one relaxed atomic load before anything is
// formatted, and one sink (stderr by default, replaceable for tests). Nothing on the per-ping path
// logs; counters are reported by the 1 Hz status timer instead. The stderr sink never blocks the
// caller on the terminal: lines go into a bounded LogQueue drained by a log thread; a full queue
// drops the line, and the next line written says "(N log lines dropped)". At exit (and on
// log_flush) the queue is written out.
// Thread safety: every function may be called from any thread; the sink is serialised.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace mbemu::daemon {

enum class LogLevel : std::uint8_t { debug = 0, info = 1, warning = 2, error = 3, off = 4 };

/// Parses "debug", "info", "warning", "error", "off"; false for anything else.
[[nodiscard]] bool parse_log_level(std::string_view text, LogLevel& out) noexcept;
[[nodiscard]] std::string_view log_level_name(LogLevel level) noexcept;

namespace detail {
extern std::atomic<std::uint8_t> g_log_level;
}  // namespace detail

[[nodiscard]] inline bool log_enabled(LogLevel level) noexcept {
  return static_cast<std::uint8_t>(level) >= detail::g_log_level.load(std::memory_order_relaxed);
}
void set_log_level(LogLevel level) noexcept;

/// Receives each formatted line (without newline). Replacing the sink is for tests and the
/// console status line: a replaced sink is called synchronously, on the logging thread, under a
/// lock; pass an empty function to restore stderr (through the log queue).
using LogSink = std::function<void(LogLevel, std::string_view line)>;
void set_log_sink(LogSink sink);

/// How a line starts. `timestamped`: "2026-12-17T12:00:00.000000000Z info: ..." (a terminal or a
/// file). `journal`: "<6>info: ..." — the sd-daemon priority prefix (debug 7, info 6, warning 4,
/// error 3) and no time, which journald adds itself (stderr connected to the journal).
enum class LogFormat : std::uint8_t { timestamped, journal };
void set_log_format(LogFormat format) noexcept;
/// One log line (without newline) of `message` at `level`, written at t_utc_ns.
[[nodiscard]] std::string format_log_line(LogFormat format, LogLevel level, std::int64_t t_utc_ns,
                                          std::string_view message);
/// True when `fd` is the stream systemd connected to the journal: `journal_stream` is the value
/// of $JOURNAL_STREAM ("DEVICE:INODE", may be nullptr) and matches fstat(fd).
[[nodiscard]] bool is_journal_stream(int fd, const char* journal_stream) noexcept;
/// True when `fd` is a terminal (the console status line is written only there).
[[nodiscard]] bool is_terminal(int fd) noexcept;

/// Writes one line through the sink, formatted by format_log_line (the format last set).
void log_write(LogLevel level, std::string_view message);
/// Blocks until every line queued for stderr is written.
void log_flush();

/// Lines handed to a writer thread through a bounded queue of `capacity` lines (each slot keeps
/// its string's capacity). push() never waits for the writer: when the queue is full the line is
/// dropped and counted, and the next line that gets through carries " (N log lines dropped)".
/// Thread safety: push(), flush() and pause() from any thread; `write_line` runs on the queue's
/// own thread.
class LogQueue {
 public:
  LogQueue(std::size_t capacity, std::function<void(std::string_view line)> write_line);
  ~LogQueue();  // writes out what is queued, then joins
  LogQueue(const LogQueue&) = delete;
  LogQueue& operator=(const LogQueue&) = delete;
  /// False when the line was dropped (queue full or stopped).
  bool push(std::string_view line);
  /// Blocks until everything queued before the call is written. Not while paused.
  void flush();
  /// Stops the writer from taking lines (test hook: a stalled terminal). The destructor unpauses.
  void pause(bool paused);
  [[nodiscard]] std::uint64_t dropped() const;

 private:
  struct Slot {
    std::string line;
    std::uint64_t dropped_before = 0;  ///< lines dropped just before this one
  };
  void run();

  std::function<void(std::string_view)> write_line_;
  std::vector<Slot> slots_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::uint64_t pending_drops_ = 0;  ///< dropped since the last line queued
  std::uint64_t dropped_ = 0;
  std::uint64_t pushed_ = 0;
  std::uint64_t written_ = 0;
  bool stop_ = false;
  bool paused_ = false;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable written_cv_;
  std::thread thread_;  ///< last: starts after the members above
};

}  // namespace mbemu::daemon

/// MBEMU_LOG(LogLevel::info, "x=" << x): formats only when the level is enabled.
#define MBEMU_LOG(level, stream_expr)                                  \
  do {                                                                 \
    if (::mbemu::daemon::log_enabled(level)) {                         \
      std::ostringstream mbemu_log_os_;                                \
      mbemu_log_os_ << stream_expr;                                    \
      ::mbemu::daemon::log_write(level, mbemu_log_os_.str());          \
    }                                                                  \
  } while (false)
