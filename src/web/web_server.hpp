#pragma once
// The web console's server: Boost.Beast HTTP and WebSocket on its own io_context and thread,
// never on the daemon's io thread or the ping worker.
//   Pages: the embedded assets (assets.hpp). API (docs/web.md): GET /api/status, /api/ping,
//   /api/chart, /api/hillshade.png, /api/track, /api/controls; POST /api/control (JSON change),
//   POST /api/svp (a profile file's text); GET /ws upgrades to the update stream.
//   Guard (http_guard.hpp): Host and Origin on every request (403), the token on every POST
//   (401); reads need no token.
//   Updates: every update_interval_s (>= 0.1 s: at most 10 a second) the newest status and ping
//   of the ConsoleFeed become one JSON frame shared by every WebSocket; each client has a queue
//   of queue_frames; when it is full the oldest waiting frame is dropped and counted, so a slow
//   or stalled browser loses frames and never holds anything else up.
// Controls and profiles go to the WebBackend (the daemon's control model, on its io thread);
// its answer comes back to the web thread.
// Thread safety: construct and destroy on one thread; counters() from any thread.

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "src/daemon/control_model.hpp"
#include "src/geo/terrain.hpp"
#include "src/model/svp.hpp"
#include "src/web/feed.hpp"
#include "src/web/http_guard.hpp"
#include "src/web/json_views.hpp"

namespace mbemu::web {

/// What the console does to the daemon. Called on the web thread; implementations hand the work
/// to the daemon's io thread and call `done` from there (never inline while holding locks).
class WebBackend {
 public:
  virtual ~WebBackend() = default;
  /// Applies a change through the control model (ControlSource::web); done(applied, controls).
  virtual void apply(const daemon::ControlChange& change,
                     std::function<void(bool applied, daemon::ControlState now)> done) = 0;
  /// Pushes a checked profile through the control model; done() once it is.
  virtual void push_svp(model::SoundVelocityProfile profile, std::function<void()> done) = 0;
  /// A profile upload could not be read (counted with the daemon's rejected profiles).
  virtual void svp_rejected() = 0;
};

struct WebServerConfig {
  GuardConfig guard;                 ///< bind address, port (0 = any free port), token
  double update_interval_s = 0.1;    ///< WebSocket updates; values below 0.1 are raised to 0.1
  std::size_t queue_frames = 4;      ///< frames waiting per client, >= 1
  std::size_t max_clients = 32;      ///< WebSockets at once; more are answered 503
  int send_buffer_bytes = 0;         ///< SO_SNDBUF of each client socket; 0 = the system's
  std::size_t track_points = 20000;  ///< ship track kept for /api/track (oldest dropped)
};

/// The server's counters (atomics: read from any thread).
struct WebCounters {
  std::atomic<std::uint64_t> http_requests{0};
  std::atomic<std::uint64_t> ws_accepted{0};
  std::atomic<std::uint32_t> ws_clients{0};      ///< connected now
  std::atomic<std::uint64_t> ws_refused_full{0}; ///< upgrades refused: max_clients reached
  std::atomic<std::uint64_t> updates{0};         ///< update frames made
  std::atomic<std::uint64_t> frames_sent{0};     ///< frames written to clients (all clients)
  std::atomic<std::uint64_t> frames_dropped{0};  ///< frames dropped from full client queues
  std::array<std::atomic<std::uint64_t>, kGuardResults> refused{};  ///< by GuardResult
  std::array<std::atomic<std::uint64_t>, kControlParses> control_refused{};  ///< by ControlParse
  std::atomic<std::uint64_t> controls_applied{0};  ///< POST /api/control that changed something
  std::atomic<std::uint64_t> svp_pushed{0};
  std::atomic<std::uint64_t> svp_rejected{0};
  std::atomic<std::uint64_t> bad_requests{0};    ///< unreadable requests, unknown paths, methods
};

class WebServer {
 public:
  /// Binds and starts the thread. `file` names the configuration in errors: throws
  /// model::ConfigError (key web.port) when the address cannot be bound. terrain may be null.
  WebServer(WebServerConfig config, ConsoleFeed& feed, WebBackend& backend,
            std::shared_ptr<const geo::Terrain> terrain, const std::string& file);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  /// Closes every connection and joins the thread. Idempotent.
  void stop();
  /// The port as bound.
  [[nodiscard]] std::uint16_t port() const noexcept;
  [[nodiscard]] const std::string& token() const noexcept;
  /// http://<host>:<port>/?token=<token> (127.0.0.1 for a wildcard bind).
  [[nodiscard]] std::string url() const;
  [[nodiscard]] const WebCounters& counters() const noexcept;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace mbemu::web
