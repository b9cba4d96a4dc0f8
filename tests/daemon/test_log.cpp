// The log queue behind the stderr sink: a stalled writer never blocks the logging thread, drops
// are counted and reported on the next line that gets through, and flush writes everything out.

#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "src/daemon/log.hpp"

TEST_CASE("A full log queue drops lines and the next line written reports how many", "[daemon]") {
  std::mutex m;
  std::vector<std::string> written;
  mbemu::daemon::LogQueue q(2, [&](std::string_view l) {
    const std::lock_guard<std::mutex> lock(m);
    written.emplace_back(l);
  });
  q.pause(true);  // a stalled terminal
  CHECK(q.push("one"));
  CHECK(q.push("two"));
  for (int i = 0; i < 3; ++i) CHECK_FALSE(q.push("lost"));
  CHECK(q.dropped() == 3);
  q.pause(false);
  q.flush();
  CHECK(q.push("three"));
  CHECK(q.push("four"));
  q.flush();
  const std::lock_guard<std::mutex> lock(m);
  REQUIRE(written.size() == 4);
  CHECK(written[0] == "one");
  CHECK(written[1] == "two");
  CHECK(written[2] == "three (3 log lines dropped)");
  CHECK(written[3] == "four");
}

TEST_CASE("Destroying a log queue writes out the lines still queued", "[daemon]") {
  std::vector<std::string> written;
  {
    mbemu::daemon::LogQueue q(8, [&](std::string_view l) { written.emplace_back(l); });
    q.pause(true);
    for (int i = 0; i < 5; ++i) CHECK(q.push("line " + std::to_string(i)));
  }  // the thread is joined: `written` is complete
  REQUIRE(written.size() == 5);
  CHECK(written.front() == "line 0");
  CHECK(written.back() == "line 4");
}

TEST_CASE("Log lines for the journal carry the syslog priority and no time stamp", "[daemon]") {
  using mbemu::daemon::format_log_line;
  using mbemu::daemon::LogFormat;
  using mbemu::daemon::LogLevel;
  const std::int64_t t_utc_ns = 1'700'000'000LL * 1'000'000'000LL;
  CHECK(format_log_line(LogFormat::journal, LogLevel::debug, t_utc_ns, "d") == "<7>debug: d");
  CHECK(format_log_line(LogFormat::journal, LogLevel::info, t_utc_ns, "i") == "<6>info: i");
  CHECK(format_log_line(LogFormat::journal, LogLevel::warning, t_utc_ns, "w") == "<4>warning: w");
  CHECK(format_log_line(LogFormat::journal, LogLevel::error, t_utc_ns, "e") == "<3>error: e");
  CHECK(format_log_line(LogFormat::timestamped, LogLevel::info, t_utc_ns, "i") ==
        "2023-11-14T22:13:20.000000Z info: i");
}

TEST_CASE("Only the stream JOURNAL_STREAM names is taken for the journal", "[daemon]") {
  using mbemu::daemon::is_journal_stream;
  std::FILE* f = std::tmpfile();
  REQUIRE(f != nullptr);
  const int fd = ::fileno(f);
  struct stat st {};
  REQUIRE(::fstat(fd, &st) == 0);
  const std::string mine = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  const std::string other = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino + 1);
  CHECK(is_journal_stream(fd, mine.c_str()));
  CHECK_FALSE(is_journal_stream(fd, other.c_str()));  // stderr redirected after systemd set it
  CHECK_FALSE(is_journal_stream(fd, nullptr));
  CHECK_FALSE(is_journal_stream(fd, ""));
  CHECK_FALSE(is_journal_stream(fd, (mine + "x").c_str()));
  CHECK_FALSE(is_journal_stream(-1, mine.c_str()));
  std::fclose(f);
}
