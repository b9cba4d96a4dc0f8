#include "src/daemon/log.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>

#include "src/model/time.hpp"

namespace mbemu::daemon {

namespace detail {
std::atomic<std::uint8_t> g_log_level{static_cast<std::uint8_t>(LogLevel::info)};
}  // namespace detail

namespace {

std::atomic<LogFormat> g_log_format{LogFormat::timestamped};

/// sd-daemon(3) priority of a level (syslog's: debug 7, info 6, warning 4, error 3).
char journal_priority(LogLevel level) noexcept {
  switch (level) {
    case LogLevel::debug: return '7';
    case LogLevel::info: return '6';
    case LogLevel::warning: return '4';
    case LogLevel::error:
    case LogLevel::off: return '3';
  }
  return '6';
}

constexpr std::size_t kStderrQueueLines = 1024;

std::mutex& sink_mutex() {
  static std::mutex m;
  return m;
}
LogSink& sink() {
  static LogSink s;
  return s;
}

void write_stderr(std::string_view line) {
  std::fwrite(line.data(), 1, line.size(), stderr);
  std::fputc('\n', stderr);
}

/// The stderr queue: made on first use, written out and stopped at exit (after which lines go
/// to stderr directly). Guarded by sink_mutex().
LogQueue* g_stderr_queue = nullptr;
bool g_stderr_queue_stopped = false;

void stop_stderr_queue() {
  LogQueue* q = nullptr;
  {
    const std::lock_guard<std::mutex> lock(sink_mutex());
    q = g_stderr_queue;
    g_stderr_queue = nullptr;
    g_stderr_queue_stopped = true;
  }
  delete q;  // writes out what is queued
}

}  // namespace

// ---- LogQueue -----------------------------------------------------------------------------------

LogQueue::LogQueue(std::size_t capacity, std::function<void(std::string_view)> write_line)
    : write_line_(std::move(write_line)), slots_(capacity == 0 ? 1 : capacity),
      thread_([this] { run(); }) {}

LogQueue::~LogQueue() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    paused_ = false;
  }
  wake_.notify_one();
  thread_.join();
}

bool LogQueue::push(std::string_view line) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (stop_ || count_ == slots_.size()) {
      ++pending_drops_;
      ++dropped_;
      return false;
    }
    Slot& s = slots_[(head_ + count_) % slots_.size()];
    s.line.assign(line);  // keeps the slot's capacity
    s.dropped_before = pending_drops_;
    pending_drops_ = 0;
    ++count_;
    ++pushed_;
  }
  wake_.notify_one();
  return true;
}

void LogQueue::flush() {
  std::unique_lock<std::mutex> lock(mutex_);
  const std::uint64_t wanted = pushed_;
  written_cv_.wait(lock, [&] { return written_ >= wanted; });
}

void LogQueue::pause(bool paused) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    paused_ = paused;
  }
  wake_.notify_one();
}

std::uint64_t LogQueue::dropped() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

void LogQueue::run() {
  std::string line;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return (count_ > 0 && !paused_) || (stop_ && count_ == 0); });
    if (count_ == 0) break;  // stopped and drained
    // Take the line out under the lock (swap: both strings keep their capacity).
    Slot& s = slots_[head_];
    line.swap(s.line);
    const std::uint64_t dropped_before = s.dropped_before;
    head_ = (head_ + 1) % slots_.size();
    --count_;
    lock.unlock();
    if (dropped_before > 0) line += " (" + std::to_string(dropped_before) + " log lines dropped)";
    write_line_(line);
    lock.lock();
    ++written_;
    written_cv_.notify_all();
  }
}

// ---- Facade -------------------------------------------------------------------------------------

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

void set_log_format(LogFormat format) noexcept {
  g_log_format.store(format, std::memory_order_relaxed);
}

std::string format_log_line(LogFormat format, LogLevel level, std::int64_t t_utc_ns,
                            std::string_view message) {
  std::string line;
  if (format == LogFormat::journal) {
    line = {'<', journal_priority(level), '>'};
  } else {
    line = model::to_iso8601(t_utc_ns);
    line += ' ';
  }
  line += log_level_name(level);
  line += ": ";
  line += message;
  return line;
}

bool is_journal_stream(int fd, const char* journal_stream) noexcept {
  if (journal_stream == nullptr) return false;
  const std::string_view text(journal_stream);
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos) return false;
  unsigned long long device = 0;
  unsigned long long inode = 0;
  const char* dev_end = text.data() + colon;
  const char* ino_end = text.data() + text.size();
  const auto d = std::from_chars(text.data(), dev_end, device);
  const auto i = std::from_chars(dev_end + 1, ino_end, inode);
  if (d.ec != std::errc() || d.ptr != dev_end || i.ec != std::errc() || i.ptr != ino_end)
    return false;
  struct stat st {};
  if (::fstat(fd, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == device &&
         static_cast<unsigned long long>(st.st_ino) == inode;
}

bool is_terminal(int fd) noexcept { return ::isatty(fd) == 1; }

void log_write(LogLevel level, std::string_view message) {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const model::UtcNs t_utc_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now).count();
  const std::string line =
      format_log_line(g_log_format.load(std::memory_order_relaxed), level, t_utc_ns, message);
  const std::lock_guard<std::mutex> lock(sink_mutex());
  if (sink()) {
    sink()(level, line);
    return;
  }
  if (g_stderr_queue == nullptr && !g_stderr_queue_stopped) {
    g_stderr_queue = new LogQueue(kStderrQueueLines, &write_stderr);
    std::atexit(&stop_stderr_queue);
  }
  if (g_stderr_queue != nullptr) {
    (void)g_stderr_queue->push(line);
  } else {
    write_stderr(line);
  }
}

void log_flush() {
  LogQueue* q = nullptr;
  {
    const std::lock_guard<std::mutex> lock(sink_mutex());
    q = g_stderr_queue;
  }
  if (q != nullptr) q->flush();
}

}  // namespace mbemu::daemon
