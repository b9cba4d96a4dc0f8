#pragma once
// Ways an operator pushes a new sound velocity profile while mbemud runs:
//  - SvpFileWatch: a file (CSV, Kongsberg .asvp, CARIS .svp) checked every watch_interval_s;
//    when its modification time or size changes, and the change is at least one interval old
//    (so a file being written is not read half way), it is read and handed to the daemon;
//  - SvpUdpListener: one profile per UDP datagram, as the text of such a file (an SVP editor
//    sending a cast to SIS sends the .asvp text), or Kongsberg text handed to KongsbergCommands
//    (S00/S01/S10/S12 profile sentences as Sound Speed Manager sends them to SIS 4, and SIS 4's
//    $SMR20 profile request).
// A profile that does not load is logged with file and line, counted, and the previous profile
// stays in use. Thread safety: io thread only.

#include <memory>
#include <string>

#include "src/daemon/asio.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/config.hpp"
#include "src/daemon/udp_text_port.hpp"

namespace mbemu::daemon {

class Daemon;
class KongsbergCommands;

class SvpFileWatch {
 public:
  SvpFileWatch(boost::asio::io_context& io, Clock& clock, std::string path, double interval_s,
               Daemon& daemon);
  void stop() noexcept;

 private:
  void check();
  std::string path_;
  std::int64_t interval_ns_;
  Clock& clock_;
  Daemon& daemon_;
  std::unique_ptr<Timer> timer_;
  model::UtcNs next_utc_ns_ = 0;
  long long seen_mtime_ = 0;       ///< of the last profile loaded (or present at start)
  long long seen_size_ = -1;
  long long pending_mtime_ = 0;    ///< a change seen, waiting one interval
  long long pending_size_ = -1;
  bool stopped_ = false;
};

class SvpUdpListener {
 public:
  /// Throws model::ConfigError (key sound_velocity.udp_listen_address) when it cannot bind.
  /// Datagrams starting with '$' go to `kongsberg` when given.
  SvpUdpListener(boost::asio::io_context& io, const Endpoint& listen, Daemon& daemon,
                 const std::string& config_file, KongsbergCommands* kongsberg = nullptr);
  void stop() noexcept { port_.stop(); }
  [[nodiscard]] std::uint16_t port() const noexcept { return port_.port(); }

 private:
  void on_text(std::string_view text, const std::string& source, std::string& reply);
  Daemon& daemon_;
  KongsbergCommands* kongsberg_;
  UdpTextPort port_;  // last: its handler uses the members above
};

}  // namespace mbemu::daemon
