// ping.realtime_priority: the configuration key and SCHED_FIFO for a thread. Whether the
// system grants real-time scheduling depends on privileges: both outcomes are checked for
// consistency (granted: the thread is SCHED_FIFO at that priority; refused: a reason and the
// thread's policy unchanged).

#include <pthread.h>
#include <sched.h>

#include <catch2/catch.hpp>

#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "src/daemon/config.hpp"
#include "src/daemon/realtime.hpp"
#include "tests/daemon/config_support.hpp"

namespace {

const char* const kConfig = R"(terrain:
  file: /data/bathy.tif
ping:
  realtime_priority: 20
navigation:
  inputs:
    - {name: gnss, type: udp, listen_port: 5602}
)";

std::string with(const std::string& from, const std::string& to) {
  std::string s = kConfig;
  s.replace(s.find(from), from.size(), to);
  return s;
}

/// A thread parked until release(), to have its scheduling set and read.
class ParkedThread {
 public:
  ParkedThread() : thread_([this] {
    std::unique_lock<std::mutex> lock(m_);
    cv_.wait(lock, [this] { return released_; });
  }) {}
  ~ParkedThread() {
    {
      const std::lock_guard<std::mutex> lock(m_);
      released_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  ParkedThread(const ParkedThread&) = delete;
  ParkedThread& operator=(const ParkedThread&) = delete;
  [[nodiscard]] pthread_t handle() { return thread_.native_handle(); }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool released_ = false;
  std::thread thread_;
};

int policy_of(pthread_t t, int& priority) {
  int policy = -1;
  sched_param p{};
  REQUIRE(pthread_getschedparam(t, &policy, &p) == 0);
  priority = p.sched_priority;
  return policy;
}

}  // namespace

TEST_CASE("ping.realtime_priority parses, defaults to off, and refuses values out of 0..99",
          "[daemon]") {
  CHECK(mbemu::daemon::parse_config(kConfig, "rt.yaml", "/etc").ping.realtime_priority == 20);
  const std::string off = with("ping:\n  realtime_priority: 20\n", "");
  CHECK(mbemu::daemon::parse_config(off, "rt.yaml", "/etc").ping.realtime_priority == 0);
  for (const char* bad : {"realtime_priority: 100", "realtime_priority: -1",
                          "realtime_priority: high"}) {
    const auto e = mbemu::test::config_rejection(with("realtime_priority: 20", bad), "rt.yaml");
    CHECK(e.file() == "rt.yaml");
    CHECK(e.key() == "ping.realtime_priority");
    CHECK(e.line() == 4);
  }
}

TEST_CASE("SCHED_FIFO is set on a thread when granted, and refused with a reason otherwise",
          "[daemon]") {
  ParkedThread t;
  int prio = -1;
  const int before = policy_of(t.handle(), prio);
  REQUIRE(before == SCHED_OTHER);

  // Outside the range: refused before asking the system.
  for (const int bad : {0, 100}) {
    const std::string why = mbemu::daemon::set_realtime_priority(t.handle(), bad);
    CHECK(why.find("range") != std::string::npos);
    CHECK(policy_of(t.handle(), prio) == SCHED_OTHER);
  }

  const std::string why = mbemu::daemon::set_realtime_priority(t.handle(), 3);
  if (why.empty()) {
    CHECK(policy_of(t.handle(), prio) == SCHED_FIFO);
    CHECK(prio == 3);
  } else {
    WARN("real-time scheduling refused here: " << why);
    CHECK(policy_of(t.handle(), prio) == SCHED_OTHER);
  }
}
