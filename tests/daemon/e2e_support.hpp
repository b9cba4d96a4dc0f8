#pragma once
// Helpers of the end-to-end tests (tests only): NMEA sentences written here independently of
// the drivers, free loopback ports, temporary directories and decoding of recordings.

#include <sys/socket.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "protocols/codec.hpp"
#include "src/daemon/asio.hpp"
#include "src/model/time.hpp"
#include "tests/socat_pair.hpp"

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

/// The recording ring (records) for tests on simulated time: they drive time much faster than
/// real time, and on a loaded machine the writer thread may fall behind by a whole run, which
/// the daemon's 256-record ring would (rightly) drop. This holds every record of such a test.
inline constexpr std::size_t kSimTimeRecordingQueue = 4096;

/// A fresh directory under the system's temporary directory.
inline std::filesystem::path temp_dir(const std::string& stem) {
  std::string tmpl = (std::filesystem::temp_directory_path() / (stem + "-XXXXXX")).string();
  char* made = ::mkdtemp(tmpl.data());
  if (made == nullptr) throw std::runtime_error("mkdtemp failed");
  return made;
}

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
