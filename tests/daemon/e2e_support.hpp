#pragma once
// Helpers of the end-to-end tests (tests only): NMEA sentences written here independently of
// the drivers, free loopback ports, temporary directories and decoding of recordings.

#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "protocols/codec.hpp"
#include "src/daemon/asio.hpp"
#include "src/model/time.hpp"

namespace mbemu::test {

/// "$BODY*hh\r\n" with the XOR checksum of BODY.
inline std::string nmea(const std::string& body) {
  unsigned sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X\r\n", sum);
  return "$" + body + tail;
}

/// hhmmss.ss of a UTC time.
inline std::string nmea_time(model::UtcNs t_utc_ns) {
  const model::CivilTime c = model::to_civil(t_utc_ns);
  char b[16];
  std::snprintf(b, sizeof b, "%02d%02d%02d.%02d", c.hour, c.minute, c.second,
                static_cast<int>(c.nanosecond / 10'000'000));
  return b;
}

inline model::UtcNs system_utc_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// A loopback port free at the time of the call (bound and released).
inline std::uint16_t free_port(bool tcp) {
  boost::asio::io_context io;
  if (tcp) {
    boost::asio::ip::tcp::acceptor a(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
    return a.local_endpoint().port();
  }
  boost::asio::ip::udp::socket s(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  return s.local_endpoint().port();
}

/// A fresh directory under the system's temporary directory.
inline std::filesystem::path temp_dir(const std::string& stem) {
  std::string tmpl = (std::filesystem::temp_directory_path() / (stem + "-XXXXXX")).string();
  char* made = ::mkdtemp(tmpl.data());
  if (made == nullptr) throw std::runtime_error("mkdtemp failed");
  return made;
}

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

inline std::vector<std::uint8_t> read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

/// Every datagram of a recording, decoded by its codec.
inline std::vector<protocols::Decoded> decode_all(const protocols::Codec& codec,
                                                  std::span<const std::uint8_t> bytes) {
  std::vector<protocols::Decoded> out;
  codec.decode(bytes, [&](const protocols::Decoded& d) { out.push_back(d); });
  return out;
}

/// The single file in `dir` with extension `ext` ("" when there is none or several).
inline std::filesystem::path only_file(const std::filesystem::path& dir, const std::string& ext) {
  std::filesystem::path found;
  int n = 0;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return found;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ext) {
      found = e.path();
      ++n;
    }
  return n == 1 ? found : std::filesystem::path();
}

}  // namespace mbemu::test
