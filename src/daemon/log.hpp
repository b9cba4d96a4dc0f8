#pragma once
// The daemon's logging facade: a level check that costs one relaxed atomic load before anything is
// formatted, and one sink (stderr by default, replaceable for tests). Nothing on the per-ping path
// logs; counters are reported by the 1 Hz status timer instead.
// Thread safety: every function may be called from any thread; the sink is serialised.

#include <atomic>
#include <cstdint>
#include <functional>
#include <sstream>
#include <string>
#include <string_view>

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
/// console status line; pass an empty function to restore stderr.
using LogSink = std::function<void(LogLevel, std::string_view line)>;
void set_log_sink(LogSink sink);

/// Writes one line through the sink, prefixed with the wall-clock time and the level.
void log_write(LogLevel level, std::string_view message);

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
