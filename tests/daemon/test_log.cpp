// The log queue behind the stderr sink: a stalled writer never blocks the logging thread, drops
// are counted and reported on the next line that gets through, and flush writes everything out.

#include <catch2/catch.hpp>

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
