#pragma once
// A pseudo-terminal pair made by socat, for the serial tests (tests only).

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

namespace mbemu::test {

/// A pseudo-terminal pair made by socat, its ends linked as dir/ttyA and dir/ttyB; socat is
/// stopped when this goes out of scope, also when a REQUIRE fails (an orphaned socat keeps
/// CTest's output pipe open), and dies with the test process (PR_SET_PDEATHSIG).
class SocatPair {
 public:
  static constexpr const char* kSocat = "/usr/bin/socat";
  /// ok() is false where socat is not installed or the links did not appear within 5 s.
  explicit SocatPair(const std::filesystem::path& dir)
      : a_((dir / "ttyA").string()), b_((dir / "ttyB").string()) {
    if (!std::filesystem::exists(kSocat)) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      const std::string pa = "pty,raw,echo=0,link=" + a_;
      const std::string pb = "pty,raw,echo=0,link=" + b_;
      ::execl(kSocat, kSocat, pa.c_str(), pb.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    for (int i = 0; i < 50 && pid_ > 0 && !ok(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ~SocatPair() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  SocatPair(const SocatPair&) = delete;
  SocatPair& operator=(const SocatPair&) = delete;

  [[nodiscard]] bool installed() const { return std::filesystem::exists(kSocat); }
  [[nodiscard]] bool ok() const {
    return pid_ > 0 && std::filesystem::exists(a_) && std::filesystem::exists(b_);
  }
  [[nodiscard]] const std::string& a() const { return a_; }
  [[nodiscard]] const std::string& b() const { return b_; }

 private:
  std::string a_;
  std::string b_;
  pid_t pid_ = -1;
};

}  // namespace mbemu::test
