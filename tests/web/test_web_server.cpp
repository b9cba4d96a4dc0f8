// The web console's HTTP and WebSocket API on loopback, in front of a real Daemon (FlatEngine
// pings at 10 Hz, the daemon's io loop on its own thread): the status JSON, 401/403/200, the
// Host check, controls reaching the control model, a stalled client losing frames (counted)
// while pings go on, and ten clients at once. Every wait is a bounded loop.

#include "src/daemon/asio.hpp"  // first: see its comment

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive, see test_svp_sources
#endif

#include <catch2/catch.hpp>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <chrono>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "src/daemon/daemon.hpp"
#include "src/daemon/log.hpp"
#include "src/web/console.hpp"
#include "tests/daemon/doubles.hpp"

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
namespace test = mbemu::test;
using mbemu::daemon::ControlState;

namespace {

constexpr const char* kToken = "test-token-0123456789";

struct Reply {
  unsigned status = 0;
  std::string body;
  nlohmann::json json() const { return nlohmann::json::parse(body, nullptr, false); }
};

/// One HTTP request to 127.0.0.1:port; host "" = 127.0.0.1:port.
Reply request(std::uint16_t port, http::verb verb, const std::string& target,
              const std::string& body = "", const std::string& auth = "",
              const std::string& origin = "", std::string host = "") {
  asio::io_context io;
  beast::tcp_stream s(io);
  s.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  s.expires_after(std::chrono::seconds(10));
  http::request<http::string_body> req{verb, target, 11};
  req.set(http::field::host, host.empty() ? "127.0.0.1:" + std::to_string(port) : host);
  if (!auth.empty()) req.set(http::field::authorization, auth);
  if (!origin.empty()) req.set(http::field::origin, origin);
  if (!body.empty()) req.set(http::field::content_type, "application/json");
  req.body() = body;
  req.prepare_payload();
  http::write(s, req);
  beast::flat_buffer buf;
  http::response<http::string_body> res;
  http::read(s, buf, res);
  return {res.result_int(), res.body()};
}

Reply post_control(std::uint16_t port, const std::string& body, const std::string& auth,
                   const std::string& origin = "") {
  return request(port, http::verb::post, "/api/control", body, auth, origin);
}

/// A daemon pinging every 0.1 s (no navigation needed: stale pings are flagged, not stopped)
/// with its web console, the daemon's io loop on its own thread.
struct ConsoleRig {
  asio::io_context io;
  mbemu::daemon::RealClock clock;
  std::unique_ptr<mbemu::daemon::Daemon> daemon;
  std::unique_ptr<mbemu::web::WebConsole> console;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  std::thread thread;

  /// Runs f on the daemon's io thread and waits for it.
  template <class F>
  auto on_io(F f) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto result = task.get_future();
    asio::post(io, [&task] { task(); });
    return result.get();
  }

  explicit ConsoleRig(mbemu::web::WebServerConfig web = {}) {
    mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::error);
    mbemu::daemon::DaemonConfig cfg;
    cfg.navigation.on_stale = mbemu::daemon::OnStale::flag;
    cfg.kcontroller.enabled = false;
    auto nav = std::make_shared<mbemu::sim::NavBuffer>();
    mbemu::model::SoundVelocityProfile svp;
    svp.points = {{0.0, 1480.0, 0, 0}, {100.0, 1470.0, 0, 0}};
    daemon = std::make_unique<mbemu::daemon::Daemon>(
        io, clock, cfg, std::make_unique<test::FlatEngine>(nav, 0.1), nav,
        mbemu::model::Installation{}, svp);
    web.guard.port = 0;
    web.guard.token = kToken;
    console = std::make_unique<mbemu::web::WebConsole>(io, *daemon, nullptr, web, "test.yaml");
    daemon->start();
    work.emplace(io.get_executor());
    thread = std::thread([this] { io.run(); });
  }
  ~ConsoleRig() {
    on_io([this] {
      console->stop();
      daemon->shutdown([] {});
    });
    work.reset();
    io.stop();
    thread.join();
    console.reset();
    daemon.reset();
    mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::info);
  }
  [[nodiscard]] std::uint16_t port() const { return console->server().port(); }
  [[nodiscard]] ControlState controls() { return on_io([this] { return daemon->controls(); }); }
  [[nodiscard]] std::uint64_t pings() {
    return on_io([this] { return daemon->counters().pings_out; });
  }
};

/// Polls `done` every 20 ms, at most `tries` times; returns whether it became true.
template <class Done>
bool wait_for(Done done, int tries = 500) {
  for (int i = 0; i < tries; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return done();
}

const std::string kBearer = std::string("Bearer ") + kToken;

}  // namespace

TEST_CASE("GET /api/status gives the ping count, pinging and the status page's figures",
          "[web][daemon]") {
  ConsoleRig rig;
  std::uint64_t first = 0;
  REQUIRE(wait_for([&] {
    const nlohmann::json j = request(rig.port(), http::verb::get, "/api/status").json();
    first = j.value("pings", 0ULL);
    return first > 0;
  }));
  const Reply r = request(rig.port(), http::verb::get, "/api/status");
  REQUIRE(r.status == 200);
  const nlohmann::json j = r.json();
  CHECK(j.at("pinging") == true);
  CHECK(j.at("pings").is_number_unsigned());
  CHECK(j.contains("ping_rate_hz"));
  CHECK(j.contains("missed_pings"));
  CHECK(j.contains("worker_cpu_share"));
  CHECK(j.at("clock").at("source") == "system");
  CHECK(j.at("controls").at("pinging") == true);
  CHECK(j.at("web").at("frames_dropped") == 0);
  // The count rises.
  CHECK(wait_for([&] {
    return request(rig.port(), http::verb::get, "/api/status").json().value("pings", 0ULL) > first;
  }));
  // The pages are served without a token.
  const Reply page = request(rig.port(), http::verb::get, "/");
  CHECK(page.status == 200);
  CHECK(page.body.find("<canvas id=\"swath\"") != std::string::npos);
  CHECK(request(rig.port(), http::verb::get, "/console.js").status == 200);
  CHECK(request(rig.port(), http::verb::get, "/nothing").status == 404);
}

TEST_CASE("POST /api/control: 401 without the token, 403 from a foreign Origin, 200 with it",
          "[web][daemon]") {
  ConsoleRig rig;
  CHECK(post_control(rig.port(), R"({"pinging": false})", "").status == 401);
  CHECK(post_control(rig.port(), R"({"pinging": false})", "Bearer wrong-token-000000").status == 401);
  CHECK(post_control(rig.port(), R"({"pinging": false})", kBearer, "http://evil.example").status ==
        403);
  CHECK(rig.controls().pinging);  // nothing refused reached the control model
  const Reply ok = post_control(rig.port(), R"({"pinging": false})", kBearer,
                                "http://127.0.0.1:" + std::to_string(rig.port()));
  REQUIRE(ok.status == 200);
  CHECK(ok.json().at("applied") == true);
  CHECK(ok.json().at("controls").at("pinging") == false);
  CHECK_FALSE(rig.controls().pinging);
  const auto& c = rig.console->server().counters();
  CHECK(c.refused[static_cast<std::size_t>(mbemu::web::GuardResult::no_token)] == 2);
  CHECK(c.refused[static_cast<std::size_t>(mbemu::web::GuardResult::bad_origin)] == 1);
}

TEST_CASE("A foreign Host header is refused (no DNS rebinding), reads included", "[web][daemon]") {
  ConsoleRig rig;
  const std::string evil = "evil.example:" + std::to_string(rig.port());
  CHECK(request(rig.port(), http::verb::get, "/api/status", "", "", "", evil).status == 403);
  CHECK(request(rig.port(), http::verb::post, "/api/control", R"({"pinging": false})", kBearer, "",
                evil).status == 403);
  CHECK(rig.controls().pinging);
  CHECK(request(rig.port(), http::verb::get, "/api/status", "", "", "",
                "localhost:" + std::to_string(rig.port())).status == 200);
}

TEST_CASE("Controls from the web go through the control model: rate, swath, faults, profile",
          "[web][daemon]") {
  ConsoleRig rig;
  const Reply r = post_control(rig.port(), R"({"max_rate_hz": 4, "max_angle_port_deg": 45,
      "max_angle_stbd_deg": 50, "nav_dropout": true, "svp_bias_m_s": 2.5, "roll_bias_deg": 0.5,
      "pitch_bias_deg": -0.25, "datagram_loss_percent": 10})", kBearer);
  REQUIRE(r.status == 200);
  const ControlState s = rig.controls();
  CHECK(s.max_rate_hz == Approx(4.0));
  CHECK(s.max_angle_port_deg == Approx(45.0));
  CHECK(s.max_angle_stbd_deg == Approx(50.0));
  CHECK(s.faults.nav_dropout);
  CHECK(s.faults.svp_bias_m_s == Approx(2.5));
  CHECK(s.faults.roll_bias_deg == Approx(0.5));
  CHECK(s.faults.pitch_bias_deg == Approx(-0.25));
  CHECK(s.faults.datagram_loss_percent == Approx(10.0));
  // A bad body is refused and changes nothing.
  CHECK(post_control(rig.port(), R"({"roll_bias_deg": 50})", kBearer).status == 400);
  CHECK(rig.controls().faults.roll_bias_deg == Approx(0.5));
  // A profile upload is pushed through the control model as the web's.
  const Reply svp = request(rig.port(), http::verb::post, "/api/svp", "0,1500\n50,1490\n100,1485\n",
                            kBearer);
  CHECK(svp.status == 200);
  CHECK(rig.on_io([&] {
    return rig.daemon->control().profiles_from(mbemu::daemon::ControlSource::web);
  }) == 1);
  CHECK(request(rig.port(), http::verb::post, "/api/svp", "not a profile", kBearer).status == 400);
  CHECK(request(rig.port(), http::verb::post, "/api/svp", "0,1500\n100,1490\n", "").status == 401);
}

TEST_CASE("A stalled WebSocket client loses frames (counted) and pings go on", "[web][daemon]") {
  mbemu::web::WebServerConfig web;
  web.send_buffer_bytes = 4096;  // small kernel buffers: the stall shows within a few frames
  web.queue_frames = 2;
  ConsoleRig rig(web);
  // A client that completes the handshake and then never reads.
  asio::io_context io;
  tcp::socket raw(io);
  raw.open(tcp::v4());
  raw.set_option(asio::socket_base::receive_buffer_size(2048));
  raw.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), rig.port()));
  websocket::stream<tcp::socket> ws(std::move(raw));
  ws.handshake("127.0.0.1:" + std::to_string(rig.port()), "/ws");
  REQUIRE(wait_for([&] { return rig.console->server().counters().ws_clients == 1; }));
  const auto& counters = rig.console->server().counters();
  REQUIRE(wait_for([&] { return counters.frames_dropped > 0; }, 1500));
  // Pinging was not held up by the stalled browser: the count keeps rising.
  const std::uint64_t pings = rig.pings();
  CHECK(wait_for([&] { return rig.pings() > pings + 3; }));
  // The status reports the drops.
  CHECK(request(rig.port(), http::verb::get, "/api/status").json().at("web").at("frames_dropped") >
        0);
}

TEST_CASE("Ten WebSocket clients at once each receive the updates", "[web][daemon]") {
  ConsoleRig rig;
  asio::io_context io;
  std::vector<std::unique_ptr<websocket::stream<beast::tcp_stream>>> clients;
  for (int i = 0; i < 10; ++i) {
    auto ws = std::make_unique<websocket::stream<beast::tcp_stream>>(io);
    beast::get_lowest_layer(*ws).connect(
        tcp::endpoint(asio::ip::make_address("127.0.0.1"), rig.port()));
    beast::get_lowest_layer(*ws).expires_after(std::chrono::seconds(20));
    ws->handshake("127.0.0.1:" + std::to_string(rig.port()), "/ws");
    clients.push_back(std::move(ws));
  }
  REQUIRE(wait_for([&] { return rig.console->server().counters().ws_clients == 10; }));
  for (auto& ws : clients) {
    // Each client reads until an update carries a ping (bounded: 50 frames).
    bool saw_ping = false;
    for (int n = 0; n < 50 && !saw_ping; ++n) {
      beast::flat_buffer buf;
      ws->read(buf);
      const nlohmann::json j = nlohmann::json::parse(beast::buffers_to_string(buf.data()));
      CHECK(j.at("type") == "update");
      CHECK(j.at("status").contains("pings"));
      saw_ping = j.contains("ping");
    }
    CHECK(saw_ping);
  }
  CHECK(rig.console->server().counters().frames_dropped == 0);
}

TEST_CASE("The WebSocket refuses a page from another origin", "[web][daemon]") {
  ConsoleRig rig;
  const auto upgrade = [&](const std::string& origin) {
    asio::io_context io;
    beast::tcp_stream s(io);
    s.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), rig.port()));
    s.expires_after(std::chrono::seconds(10));
    http::request<http::empty_body> req{http::verb::get, "/ws", 11};
    req.set(http::field::host, "127.0.0.1:" + std::to_string(rig.port()));
    req.set(http::field::connection, "Upgrade");
    req.set(http::field::upgrade, "websocket");
    req.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
    req.set(http::field::sec_websocket_version, "13");
    req.set(http::field::origin, origin);
    http::write(s, req);
    beast::flat_buffer buf;
    http::response<http::string_body> res;
    http::read(s, buf, res);
    return res.result_int();
  };
  CHECK(upgrade("http://evil.example") == 403);
  CHECK(rig.console->server().counters().ws_clients == 0);
  CHECK(upgrade("http://127.0.0.1:" + std::to_string(rig.port())) == 101);
}
