// The web console's pure parts: who may talk to it (Host, Origin, token), the control bodies it
// accepts, its configuration keys, the hillshade PNG.

#include <catch2/catch.hpp>

#include <string>

#include "src/daemon/config.hpp"
#include "src/model/config_error.hpp"
#include "src/web/chart.hpp"
#include "src/web/http_guard.hpp"
#include "src/web/json_views.hpp"

using namespace mbemu::web;

namespace {

GuardConfig guard(std::string address = "127.0.0.1", std::uint16_t port = 8080) {
  GuardConfig g;
  g.bind_address = std::move(address);
  g.port = port;
  g.token = "0123456789abcdef0123456789abcdef";
  return g;
}

}  // namespace

TEST_CASE("The Host header must name the console's loopback address and port", "[web]") {
  const GuardConfig g = guard();
  CHECK(host_allowed("127.0.0.1:8080", g));
  CHECK(host_allowed("localhost:8080", g));
  CHECK(host_allowed("LOCALHOST:8080", g));
  CHECK(host_allowed("[::1]:8080", g));
  // DNS rebinding: a foreign name that resolves to 127.0.0.1.
  CHECK_FALSE(host_allowed("evil.example:8080", g));
  CHECK_FALSE(host_allowed("127.0.0.1:8081", g));
  CHECK_FALSE(host_allowed("127.0.0.1", g));
  CHECK_FALSE(host_allowed("", g));
  // A bound address other than loopback is allowed by that address only; a wildcard adds none.
  CHECK(host_allowed("192.168.1.20:8080", guard("192.168.1.20")));
  CHECK_FALSE(host_allowed("192.168.1.21:8080", guard("192.168.1.20")));
  CHECK_FALSE(host_allowed("0.0.0.0:8080", guard("0.0.0.0")));
  CHECK(host_allowed("127.0.0.1", guard("127.0.0.1", 80)));
}

TEST_CASE("An Origin other than the console's own is refused", "[web]") {
  const GuardConfig g = guard();
  CHECK(origin_allowed("", g));  // no Origin: curl, scripts
  CHECK(origin_allowed("http://127.0.0.1:8080", g));
  CHECK(origin_allowed("http://localhost:8080", g));
  CHECK_FALSE(origin_allowed("http://evil.example", g));
  CHECK_FALSE(origin_allowed("http://127.0.0.1:9999", g));
  CHECK_FALSE(origin_allowed("https://127.0.0.1:8080", g));
  CHECK_FALSE(origin_allowed("null", g));
}

TEST_CASE("Controls need the bearer token; Host and Origin are checked first", "[web]") {
  const GuardConfig g = guard();
  const std::string ok = "Bearer " + g.token;
  CHECK(bearer_ok(ok, g));
  CHECK_FALSE(bearer_ok("Bearer 0123456789abcdef0123456789abcdee", g));
  CHECK_FALSE(bearer_ok("Bearer ", g));
  CHECK_FALSE(bearer_ok(g.token, g));
  CHECK(check_request("127.0.0.1:8080", "", ok, true, g) == GuardResult::ok);
  CHECK(check_request("127.0.0.1:8080", "", "", true, g) == GuardResult::no_token);
  CHECK(check_request("127.0.0.1:8080", "", "", false, g) == GuardResult::ok);  // reads
  CHECK(check_request("127.0.0.1:8080", "http://evil.example", ok, true, g) == GuardResult::bad_origin);
  CHECK(check_request("evil.example:8080", "", ok, true, g) == GuardResult::bad_host);
  // A token nobody set never matches.
  GuardConfig none = g;
  none.token.clear();
  CHECK_FALSE(bearer_ok("Bearer ", none));
}

TEST_CASE("Random tokens are 32 hex digits and differ", "[web]") {
  const std::string a = random_token(), b = random_token();
  CHECK(a.size() == 32);
  CHECK(a.find_first_not_of("0123456789abcdef") == std::string::npos);
  CHECK(a != b);
}

TEST_CASE("A control body becomes the change it asks for; bad bodies say why", "[web]") {
  mbemu::daemon::ControlChange c;
  std::string why;
  REQUIRE(parse_control(R"({"pinging": false, "max_rate_hz": 5, "nav_dropout": true,
                            "datagram_loss_percent": 12.5})", c, why) == ControlParse::ok);
  CHECK(c.pinging == false);
  CHECK(c.max_rate_hz == Approx(5.0));
  CHECK(c.nav_dropout == true);
  CHECK(c.datagram_loss_percent == Approx(12.5));
  CHECK_FALSE(c.roll_bias_deg.has_value());
  REQUIRE(parse_control("{}", c, why) == ControlParse::ok);
  CHECK(c.empty());
  CHECK(parse_control("{\"pinging\": ", c, why) == ControlParse::bad_json);
  CHECK(parse_control("[1]", c, why) == ControlParse::not_object);
  CHECK(parse_control(R"({"warp": 9})", c, why) == ControlParse::unknown_key);
  CHECK(why.find("warp") != std::string::npos);
  CHECK(parse_control(R"({"pinging": "no"})", c, why) == ControlParse::bad_type);
  CHECK(parse_control(R"({"roll_bias_deg": 11})", c, why) == ControlParse::out_of_range);
  CHECK(parse_control(R"({"max_angle_port_deg": -1})", c, why) == ControlParse::out_of_range);
}

TEST_CASE("Every control reads back under the key it is set with", "[web]") {
  mbemu::daemon::ControlState s;
  s.pinging = false;
  s.faults.svp_bias_m_s = 3.5;
  const nlohmann::json j = controls_json(s);
  CHECK(j.at("pinging") == false);
  CHECK(j.at("svp_bias_m_s") == 3.5);
  for (const auto& field : control_schema_json()) {
    INFO(field.dump());
    CHECK(j.contains(field.at("key").get<std::string>()));
  }
}

TEST_CASE("The web section's keys are read and checked", "[web]") {
  const std::string base = "terrain: {file: t.tif}\nnavigation: {inputs: [{name: g, type: udp, listen_port: 5602}]}\n";
  const auto cfg = mbemu::daemon::parse_config(
      base + "web: {enabled: true, bind_address: 127.0.0.2, port: 0, token: abcdefghijklmnop}\n",
      "c.yaml", ".");
  CHECK(cfg.web.enabled);
  CHECK(cfg.web.bind.address == "127.0.0.2");
  CHECK(cfg.web.bind.port == 0);
  CHECK(cfg.web.token == "abcdefghijklmnop");
  const auto defaults = mbemu::daemon::parse_config(base, "c.yaml", ".");
  CHECK_FALSE(defaults.web.enabled);
  CHECK(defaults.web.bind.address == "127.0.0.1");
  CHECK(defaults.web.bind.port == 8080);
  try {
    (void)mbemu::daemon::parse_config(base + "web:\n  token: short\n", "c.yaml", ".");
    FAIL("a short token was accepted");
  } catch (const mbemu::model::ConfigError& e) {
    CHECK(std::string(e.what()).find("web.token") != std::string::npos);
    CHECK(std::string(e.what()).find("c.yaml:4") != std::string::npos);
  }
}

TEST_CASE("The hillshade is a PNG of the grid's size, holes transparent", "[web]") {
  std::vector<float> depth(20 * 30, 50.0F);
  for (std::size_t j = 0; j < 30; ++j) depth[10 * 30 + j] = 60.0F;  // a trench along one row
  depth[0] = std::nanf("");
  const mbemu::core::HeightField field(20, 30, 1000.0, 2000.0, 5.0, depth);
  const Hillshade h = make_hillshade(field, 100);
  REQUIRE(h.png.size() > 33);
  CHECK(h.png[1] == 'P');
  CHECK(h.png[2] == 'N');
  CHECK(h.width_px == 30);
  CHECK(h.height_px == 20);
  CHECK(h.north_min_m == Approx(1000.0));
  CHECK(h.north_max_m == Approx(1095.0));
  CHECK(h.east_max_m == Approx(2145.0));
  CHECK(h.depth_min_m == Approx(50.0));
  CHECK(h.depth_max_m == Approx(60.0));
  // Decimated to the longest side asked for.
  const Hillshade small = make_hillshade(field, 10);
  CHECK(small.width_px == 10);
}
