#include "src/daemon/log.hpp"

#include <chrono>
#include <cstdio>
#include <mutex>

#include "src/model/time.hpp"

namespace mbemu::daemon {

namespace detail {
std::atomic<std::uint8_t> g_log_level{static_cast<std::uint8_t>(LogLevel::info)};
}  // namespace detail

namespace {

std::mutex& sink_mutex() {
  static std::mutex m;
  return m;
}
LogSink& sink() {
  static LogSink s;
  return s;
}

}  // namespace

bool parse_log_level(std::string_view text, LogLevel& out) noexcept {
  for (LogLevel l : {LogLevel::debug, LogLevel::info, LogLevel::warning, LogLevel::error,
                     LogLevel::off}) {
    if (text == log_level_name(l)) {
      out = l;
      return true;
    }
  }
  return false;
}

std::string_view log_level_name(LogLevel level) noexcept {
  switch (level) {
    case LogLevel::debug: return "debug";
    case LogLevel::info: return "info";
    case LogLevel::warning: return "warning";
    case LogLevel::error: return "error";
    case LogLevel::off: return "off";
  }
  return "?";
}

void set_log_level(LogLevel level) noexcept {
  detail::g_log_level.store(static_cast<std::uint8_t>(level), std::memory_order_relaxed);
}

void set_log_sink(LogSink s) {
  const std::lock_guard<std::mutex> lock(sink_mutex());
  sink() = std::move(s);
}

void log_write(LogLevel level, std::string_view message) {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const model::UtcNs t_utc_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now).count();
  std::string line = model::to_iso8601(t_utc_ns);
  line += ' ';
  line += log_level_name(level);
  line += ": ";
  line += message;
  const std::lock_guard<std::mutex> lock(sink_mutex());
  if (sink()) {
    sink()(level, line);
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
}

}  // namespace mbemu::daemon
