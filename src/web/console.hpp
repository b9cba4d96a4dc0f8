#pragma once
// The web console of one daemon: the publisher on the daemon's io thread (every ping seen,
// at most one in update_interval_s copied into the feed; a status sample 5 times a second) and
// the WebServer on its own thread, whose controls and profile uploads come back to the io
// thread and go through the daemon's control model as ControlSource::web.
// The ping path's cost: one time comparison per ping, and one copy of the beams (no
// allocation once the buffers have grown) into a slot the web thread never holds for long.
// Thread safety: construct, use and destroy on the daemon's io thread (destroy after the io
// loop has stopped, or on it).

#include <cstdint>
#include <memory>
#include <string>

#include "src/daemon/asio.hpp"
#include "src/daemon/config.hpp"
#include "src/daemon/daemon.hpp"
#include "src/geo/terrain.hpp"
#include "src/web/feed.hpp"
#include "src/web/web_server.hpp"

namespace mbemu::web {

/// The server settings from the configuration's web section (token "" = a random one).
[[nodiscard]] WebServerConfig server_config(const daemon::WebConfig& web);

class WebConsole final : public WebBackend {
 public:
  /// Binds the console (throws model::ConfigError naming web.port when it cannot) and starts
  /// publishing. `terrain` (may be null) gives the chart and the true seabed.
  WebConsole(boost::asio::io_context& io, daemon::Daemon& daemon,
             std::shared_ptr<const geo::Terrain> terrain, WebServerConfig config,
             const std::string& file);
  ~WebConsole() override;
  WebConsole(const WebConsole&) = delete;
  WebConsole& operator=(const WebConsole&) = delete;

  /// Stops publishing and closes the server. Idempotent.
  void stop();
  [[nodiscard]] const WebServer& server() const noexcept { return *server_; }
  [[nodiscard]] std::string url() const { return server_->url(); }
  [[nodiscard]] std::uint64_t pings_published() const noexcept { return pings_published_; }

  // WebBackend (called on the web thread)
  void apply(const daemon::ControlChange& change,
             std::function<void(bool applied, daemon::ControlState now)> done) override;
  void push_svp(model::SoundVelocityProfile profile, std::function<void()> done) override;
  void svp_rejected() override;

 private:
  void on_ping(const model::Ping& ping);
  void publish_status();
  void schedule_status();

  boost::asio::io_context& io_;
  daemon::Daemon& daemon_;
  ConsoleFeed feed_;
  std::unique_ptr<WebServer> server_;
  boost::asio::steady_timer status_timer_;
  model::UtcNs ping_interval_ns_ = 100'000'000;
  model::UtcNs last_ping_utc_ns_ = 0;
  std::uint64_t pings_published_ = 0;
  PingSample ping_buffer_;      ///< filled here, swapped into the slot
  StatusSample status_buffer_;
  double last_cpu_s_ = -1.0;
  std::chrono::steady_clock::time_point last_cpu_at_;
  bool stopped_ = false;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);  ///< for work posted to io_
};

}  // namespace mbemu::web
