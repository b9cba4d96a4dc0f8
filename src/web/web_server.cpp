#include "src/daemon/asio.hpp"  // first: see its comment

#include "src/web/web_server.hpp"

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <list>
#include <mutex>
#include <optional>
#include <thread>

#include "src/daemon/log.hpp"
#include "src/geo/svp_file.hpp"
#include "src/model/config_error.hpp"
#include "src/web/assets.hpp"
#include "src/web/chart.hpp"

namespace mbemu::web {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;
using Respond = std::function<void(Response)>;

namespace {

constexpr std::size_t kMaxBodyBytes = 1U << 20;  // an SVP file fits many times
constexpr auto kHttpTimeout = std::chrono::seconds(30);

std::string_view header(const Request& r, http::field f) {
  const auto it = r.find(f);
  return it == r.end() ? std::string_view() : std::string_view(it->value().data(), it->value().size());
}

Response make_response(const Request& req, http::status status, std::string body,
                       std::string_view type) {
  Response res{status, req.version()};
  res.set(http::field::server, "mbemud");
  res.set(http::field::content_type, beast::string_view(type.data(), type.size()));
  res.set(http::field::cache_control, "no-store");
  res.set("X-Content-Type-Options", "nosniff");
  res.set("X-Frame-Options", "DENY");
  res.keep_alive(req.keep_alive());
  res.body() = std::move(body);
  res.prepare_payload();
  return res;
}

Response json_response(const Request& req, http::status status, const nlohmann::json& j) {
  return make_response(req, status, j.dump(), "application/json");
}

Response error_response(const Request& req, http::status status, const std::string& why) {
  return json_response(req, status, {{"error", why}});
}

}  // namespace

class WsSession;

struct WebServer::Impl : std::enable_shared_from_this<WebServer::Impl> {
  WebServerConfig config;
  ConsoleFeed& feed;
  WebBackend& backend;
  std::shared_ptr<const geo::Terrain> terrain;
  Hillshade hillshade;
  WebCounters counters;
  asio::io_context io;
  tcp::acceptor acceptor{io};
  asio::steady_timer tick{io};
  std::thread thread;
  bool stopped = false;
  std::uint16_t port = 0;
  // Web thread only.
  std::list<std::shared_ptr<WsSession>> sessions;
  std::uint64_t status_seen = 0;
  std::uint64_t ping_seen = 0;
  StatusSample status_sample;
  PingSample ping_sample;
  std::deque<TrackPoint> track;
  std::string status_text = "{}";  ///< the last status JSON (without the web counters)
  nlohmann::json status_cached = nlohmann::json::object();
  nlohmann::json ping_cached;      ///< null until the first ping

  Impl(WebServerConfig c, ConsoleFeed& f, WebBackend& b, std::shared_ptr<const geo::Terrain> t)
      : config(std::move(c)), feed(f), backend(b), terrain(std::move(t)) {}

  void accept();
  void on_tick();
  void schedule_tick();
  void handle(Request req, Respond respond);
  void upgrade(beast::tcp_stream stream, Request req);
  void remove(const WsSession* s);
  [[nodiscard]] nlohmann::json web_json() const;
  [[nodiscard]] nlohmann::json full_status() const;
  void control(const Request& req, Respond respond);
  void svp(const Request& req, Respond respond);
};

// One browser's WebSocket: a bounded queue of shared frames.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(WebServer::Impl& server, beast::tcp_stream stream)
      : server_(server), ws_(std::move(stream)) {}

  void start(Request req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& r) { r.set(http::field::server, "mbemud"); }));
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
      if (ec) {
        self->server_.remove(self.get());
        return;
      }
      self->open_ = true;
      self->read();
    });
  }

  /// Queues a frame; a full queue loses its oldest waiting frame (counted).
  void enqueue(const std::shared_ptr<const std::string>& frame) {
    if (!open_) return;
    const std::size_t cap = std::max<std::size_t>(1, server_.config.queue_frames);
    if (queue_.size() >= cap + (writing_ ? 1 : 0)) {
      // The frame being written (front, when writing) stays; the oldest waiting one goes.
      queue_.erase(queue_.begin() + (writing_ ? 1 : 0));
      ++dropped_;
      ++server_.counters.frames_dropped;
    }
    queue_.push_back(frame);
    if (!writing_) write_next();
  }

  void close() {
    open_ = false;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

 private:
  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      if (ec) {
        self->open_ = false;
        self->server_.remove(self.get());
        return;
      }
      self->in_.consume(n);  // the page sends nothing we use
      self->read();
    });
  }

  void write_next() {
    writing_ = true;
    ws_.text(true);
    ws_.async_write(asio::buffer(*queue_.front()),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      self->writing_ = false;
                      if (!self->queue_.empty()) self->queue_.pop_front();
                      if (ec) {
                        self->open_ = false;
                        self->server_.remove(self.get());
                        return;
                      }
                      ++self->server_.counters.frames_sent;
                      if (!self->queue_.empty()) self->write_next();
                    });
  }

  WebServer::Impl& server_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer in_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  bool writing_ = false;
  bool open_ = false;
  std::uint64_t dropped_ = 0;
};

// One HTTP connection: requests in turn, until it upgrades or closes.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(WebServer::Impl& server, tcp::socket socket)
      : server_(server), stream_(std::move(socket)) {}

  void read() {
    parser_.emplace();
    parser_->body_limit(kMaxBodyBytes);
    stream_.expires_after(kHttpTimeout);
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       self->on_read(ec);
                     });
  }

 private:
  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == asio::error::operation_aborted) {
      close();
      return;
    }
    if (ec) {  // unreadable request (wire input): counted, answered, closed
      ++server_.counters.bad_requests;
      Request dummy;
      dummy.version(11);
      dummy.keep_alive(false);
      write(error_response(dummy, http::status::bad_request, "unreadable request"));
      return;
    }
    Request req = parser_->release();
    ++server_.counters.http_requests;
    if (websocket::is_upgrade(req) && req.target() == "/ws") {
      stream_.expires_never();
      server_.upgrade(std::move(stream_), std::move(req));
      return;
    }
    server_.handle(std::move(req), [self = shared_from_this()](Response res) {
      self->write(std::move(res));
    });
  }

  void write(Response res) {
    auto sp = std::make_shared<Response>(std::move(res));
    stream_.expires_after(kHttpTimeout);
    http::async_write(stream_, *sp,
                      [self = shared_from_this(), sp](beast::error_code ec, std::size_t) {
                        if (ec || sp->need_eof()) {
                          self->close();
                          return;
                        }
                        self->read();
                      });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  WebServer::Impl& server_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

void WebServer::Impl::accept() {
  acceptor.async_accept([self = shared_from_this()](beast::error_code ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted || self->stopped) return;
    if (!ec) {
      beast::error_code ignored;
      socket.set_option(tcp::no_delay(true), ignored);
      if (self->config.send_buffer_bytes > 0)
        socket.set_option(asio::socket_base::send_buffer_size(self->config.send_buffer_bytes),
                          ignored);
      std::make_shared<HttpSession>(*self, std::move(socket))->read();
    }
    self->accept();
  });
}

void WebServer::Impl::schedule_tick() {
  const double s = std::max(0.1, config.update_interval_s);
  tick.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s)));
  tick.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (!ec && !self->stopped) self->on_tick();
  });
}

void WebServer::Impl::on_tick() {
  // Take the newest status and ping (never waits on the publisher: it never waits on us).
  const bool new_status = feed.status.read_if_newer(status_seen, status_sample);
  const bool new_ping = feed.ping.read_if_newer(ping_seen, ping_sample);
  if (new_status) status_cached = status_json(status_sample);
  nlohmann::json frame = {{"type", "update"}};
  if (new_ping) {
    TrackPoint point;
    bool placed = false;
    if (terrain) {
      point.north_m = std::nan("");
      ping_cached = ping_json(ping_sample, terrain.get(), &point);
      placed = std::isfinite(point.north_m);
    } else {
      ping_cached = ping_json(ping_sample, nullptr, nullptr);
    }
    frame["ping"] = ping_cached;
    if (placed) {
      track.push_back(point);
      while (track.size() > std::max<std::size_t>(1, config.track_points)) track.pop_front();
      frame["track"] = track_point_json(point);
    }
  }
  if ((new_status || new_ping) && !sessions.empty()) {
    frame["status"] = full_status();
    auto text = std::make_shared<const std::string>(frame.dump());
    ++counters.updates;
    for (const auto& s : sessions) s->enqueue(text);
  }
  schedule_tick();
}

nlohmann::json WebServer::Impl::web_json() const {
  nlohmann::json refused = nlohmann::json::object();
  for (std::size_t i = 1; i < kGuardResults; ++i)
    refused[guard_result_name(static_cast<GuardResult>(i))] = counters.refused[i].load();
  nlohmann::json bad_controls = nlohmann::json::object();
  for (std::size_t i = 1; i < kControlParses; ++i)
    bad_controls[control_parse_name(static_cast<ControlParse>(i))] =
        counters.control_refused[i].load();
  return {{"clients", counters.ws_clients.load()},
          {"frames_sent", counters.frames_sent.load()},
          {"frames_dropped", counters.frames_dropped.load()},
          {"http_requests", counters.http_requests.load()},
          {"refused", std::move(refused)},
          {"controls_refused", std::move(bad_controls)},
          {"controls_applied", counters.controls_applied.load()},
          {"svp_pushed", counters.svp_pushed.load()},
          {"svp_rejected", counters.svp_rejected.load()},
          {"bad_requests", counters.bad_requests.load()}};
}

nlohmann::json WebServer::Impl::full_status() const {
  nlohmann::json j = status_cached;
  if (j.empty()) j = {{"pings", 0}, {"pinging", false}};
  j["web"] = web_json();
  return j;
}

void WebServer::Impl::upgrade(beast::tcp_stream stream, Request req) {
  const GuardResult g = check_request(header(req, http::field::host),
                                      header(req, http::field::origin), {}, false, config.guard);
  const auto refuse = [&](http::status status, const std::string& why) {
    auto res = std::make_shared<Response>(error_response(req, status, why));
    res->keep_alive(false);
    auto s = std::make_shared<beast::tcp_stream>(std::move(stream));
    http::async_write(*s, *res, [s, res](beast::error_code, std::size_t) {
      beast::error_code ec;
      s->socket().shutdown(tcp::socket::shutdown_both, ec);
    });
  };
  if (g != GuardResult::ok) {
    ++counters.refused[static_cast<std::size_t>(g)];
    refuse(http::status::forbidden, guard_result_name(g));
    return;
  }
  if (sessions.size() >= config.max_clients) {
    ++counters.ws_refused_full;
    refuse(http::status::service_unavailable, "too many clients");
    return;
  }
  auto s = std::make_shared<WsSession>(*this, std::move(stream));
  sessions.push_back(s);
  ++counters.ws_accepted;
  counters.ws_clients = static_cast<std::uint32_t>(sessions.size());
  s->start(std::move(req));
}

void WebServer::Impl::remove(const WsSession* s) {
  sessions.remove_if([s](const std::shared_ptr<WsSession>& p) { return p.get() == s; });
  counters.ws_clients = static_cast<std::uint32_t>(sessions.size());
}

void WebServer::Impl::handle(Request req, Respond respond) {
  const bool is_post = req.method() == http::verb::post;
  const GuardResult g =
      check_request(header(req, http::field::host), header(req, http::field::origin),
                    header(req, http::field::authorization), is_post, config.guard);
  if (g != GuardResult::ok) {
    ++counters.refused[static_cast<std::size_t>(g)];
    if (g == GuardResult::no_token) {
      Response res = error_response(req, http::status::unauthorized,
                                    "controls need Authorization: Bearer <token>");
      res.set(http::field::www_authenticate, "Bearer");
      respond(std::move(res));
    } else {
      respond(error_response(req, http::status::forbidden, guard_result_name(g)));
    }
    return;
  }
  const std::string target(req.target());
  const std::string path = target.substr(0, target.find('?'));
  if (is_post) {
    if (path == "/api/control") return control(req, std::move(respond));
    if (path == "/api/svp") return svp(req, std::move(respond));
    ++counters.bad_requests;
    respond(error_response(req, http::status::not_found, "no such control"));
    return;
  }
  if (req.method() != http::verb::get && req.method() != http::verb::head) {
    ++counters.bad_requests;
    respond(error_response(req, http::status::method_not_allowed, "GET or POST"));
    return;
  }
  if (path == "/api/status") return respond(json_response(req, http::status::ok, full_status()));
  if (path == "/api/ping") return respond(json_response(req, http::status::ok, ping_cached));
  if (path == "/api/chart") return respond(json_response(req, http::status::ok, chart_json(hillshade)));
  if (path == "/api/controls")
    return respond(json_response(req, http::status::ok,
                                 {{"schema", control_schema_json()},
                                  {"controls", status_cached.value("controls", nlohmann::json())}}));
  if (path == "/api/track") {
    nlohmann::json points = nlohmann::json::array();
    for (const TrackPoint& t : track) points.push_back(track_point_json(t));
    return respond(json_response(req, http::status::ok, {{"points", std::move(points)}}));
  }
  if (path == "/api/hillshade.png") {
    if (hillshade.png.empty()) return respond(error_response(req, http::status::not_found, "no terrain"));
    return respond(make_response(
        req, http::status::ok,
        std::string(hillshade.png.begin(), hillshade.png.end()), "image/png"));
  }
  if (const Asset* a = find_asset(path)) {
    return respond(make_response(
        req, http::status::ok,
        std::string(reinterpret_cast<const char*>(a->bytes.data()), a->bytes.size()),
        a->content_type));
  }
  ++counters.bad_requests;
  respond(error_response(req, http::status::not_found, "not found"));
}

void WebServer::Impl::control(const Request& req, Respond respond) {
  daemon::ControlChange change;
  std::string why;
  const ControlParse p = parse_control(req.body(), change, why);
  if (p != ControlParse::ok) {
    ++counters.control_refused[static_cast<std::size_t>(p)];
    respond(error_response(req, http::status::bad_request, why));
    return;
  }
  std::weak_ptr<Impl> weak = weak_from_this();
  const unsigned version = req.version();
  const bool keep_alive = req.keep_alive();
  backend.apply(change, [weak, version, keep_alive, respond](bool applied, daemon::ControlState now) {
    const auto self = weak.lock();
    if (!self) return;
    asio::post(self->io, [self, version, keep_alive, respond, applied, now] {
      if (applied) ++self->counters.controls_applied;
      Request r;
      r.version(version);
      r.keep_alive(keep_alive);
      respond(json_response(r, http::status::ok,
                            {{"applied", applied}, {"controls", controls_json(now)}}));
    });
  });
}

void WebServer::Impl::svp(const Request& req, Respond respond) {
  model::SoundVelocityProfile profile;
  try {
    profile = geo::parse_svp(req.body(), "web console upload");
  } catch (const std::exception& e) {
    ++counters.svp_rejected;
    backend.svp_rejected();
    respond(error_response(req, http::status::bad_request, e.what()));
    return;
  }
  std::weak_ptr<Impl> weak = weak_from_this();
  const unsigned version = req.version();
  const bool keep_alive = req.keep_alive();
  const std::size_t points = profile.points.size();
  backend.push_svp(std::move(profile), [weak, version, keep_alive, respond, points] {
    const auto self = weak.lock();
    if (!self) return;
    asio::post(self->io, [self, version, keep_alive, respond, points] {
      ++self->counters.svp_pushed;
      Request r;
      r.version(version);
      r.keep_alive(keep_alive);
      respond(json_response(r, http::status::ok, {{"pushed", true}, {"points", points}}));
    });
  });
}

WebServer::WebServer(WebServerConfig config, ConsoleFeed& feed, WebBackend& backend,
                     std::shared_ptr<const geo::Terrain> terrain, const std::string& file)
    : impl_(std::make_shared<Impl>(std::move(config), feed, backend, std::move(terrain))) {
  Impl& s = *impl_;
  if (s.config.guard.token.empty()) s.config.guard.token = random_token();
  if (s.terrain) s.hillshade = make_hillshade(s.terrain->height_field(), 800);
  try {
    const tcp::endpoint at(asio::ip::make_address(s.config.guard.bind_address), s.config.guard.port);
    s.acceptor.open(at.protocol());
    s.acceptor.set_option(asio::socket_base::reuse_address(true));
    s.acceptor.bind(at);
    s.acceptor.listen();
  } catch (const std::exception& e) {
    throw model::ConfigError(file, 0, "web.port",
                             "cannot listen on " + s.config.guard.bind_address + ":" +
                                 std::to_string(s.config.guard.port) + ": " + e.what());
  }
  s.port = s.acceptor.local_endpoint().port();
  s.config.guard.port = s.port;  // Host and Origin name the port as bound
  s.accept();
  s.schedule_tick();
  s.thread = std::thread([&s] {
    pthread_setname_np(pthread_self(), "mbemud-web");  // named for top, perf and the benchmark
    s.io.run();
  });
}

WebServer::~WebServer() { stop(); }

void WebServer::stop() {
  Impl& s = *impl_;
  if (!s.thread.joinable()) return;
  // On the web thread: close everything, then stop once the aborted handlers have run.
  asio::post(s.io, [&s] {
    s.stopped = true;
    beast::error_code ec;
    s.acceptor.close(ec);
    s.tick.cancel();
    for (const auto& session : s.sessions) session->close();
    s.sessions.clear();
    s.counters.ws_clients = 0;
    asio::post(s.io, [&s] { s.io.stop(); });
  });
  s.thread.join();
  // Run what completed meanwhile (aborted operations), so no handler keeps the server alive.
  s.io.restart();
  s.io.poll();
}

std::uint16_t WebServer::port() const noexcept { return impl_->port; }
const std::string& WebServer::token() const noexcept { return impl_->config.guard.token; }
const WebCounters& WebServer::counters() const noexcept { return impl_->counters; }

std::string WebServer::url() const {
  const std::string& a = impl_->config.guard.bind_address;
  const bool any = a == "0.0.0.0" || a == "::";
  const std::string host = any ? "127.0.0.1" : (a.find(':') != std::string::npos ? "[" + a + "]" : a);
  return "http://" + host + ":" + std::to_string(impl_->port) + "/?token=" + impl_->config.guard.token;
}

}  // namespace mbemu::web
