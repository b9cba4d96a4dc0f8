// mbemud configuration: a good file parses with its defaults; every bad file is rejected with a
// ConfigError naming the file, the line and the dotted key.

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "src/daemon/config.hpp"
#include "src/daemon/mbemud.hpp"
#include "tests/daemon/config_support.hpp"
#include "src/model/config_error.hpp"

using mbemu::daemon::DaemonConfig;
using mbemu::daemon::InputType;
using mbemu::daemon::OnStale;
using mbemu::daemon::parse_config;
using mbemu::model::ConfigError;

namespace {

const char* const kGood = R"(# a minimal but complete configuration
sonar:
  preset: em2040
  ship_name: TESTSHIP
terrain:
  file: ../data/terrain/JD211_public_Release_1-4_UTM.bag
ping:
  max_rate_hz: 50
navigation:
  stale_after_s: 2.5
  on_stale: flag
  inputs:
    - name: gnss
      type: udp
      listen_address: 127.0.0.1
      listen_port: 5602
    - name: nav
      type: builtin
      builtin:
        waypoints_deg: [[65.3083, -168.4078], [65.3076, -168.3671]]
        speed_m_s: 3
outputs:
  kmall_udp:
    destination_port: 6020
  recording:
    enabled: true
    directory: /tmp/rec
    formats: [kmall, s7k]
)";

/// Parses `text` expecting a ConfigError; returns it.
ConfigError reject(const std::string& text) { return mbemu::test::config_rejection(text, "bad.yaml"); }

/// kGood with `from` replaced by `to` (which must occur).
std::string good_with(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  s.replace(at, from.size(), to);
  return s;
}

}  // namespace

TEST_CASE("A complete configuration parses with its values and defaults", "[daemon]") {
  const DaemonConfig c = parse_config(kGood, "good.yaml", "/etc/mbemu");
  CHECK(c.sonar.preset == "em2040");
  CHECK(c.sonar.ship_name == "TESTSHIP");
  CHECK(c.terrain.file == "/etc/data/terrain/JD211_public_Release_1-4_UTM.bag");
  CHECK(c.ping.max_rate_hz == 50.0);
  CHECK(c.ping.interval_s == 0.0);
  CHECK(c.navigation.stale_after_s == 2.5);
  CHECK(c.navigation.on_stale == OnStale::flag);
  REQUIRE(c.navigation.inputs.size() == 2);
  CHECK(c.navigation.inputs[0].type == InputType::udp);
  CHECK(c.navigation.inputs[0].listen.port == 5602);
  CHECK(c.navigation.inputs[0].line == 13);
  CHECK(c.navigation.inputs[1].type == InputType::builtin);
  REQUIRE(c.navigation.inputs[1].builtin.waypoints_deg.size() == 2);
  CHECK(c.navigation.inputs[1].builtin.waypoints_deg[1].second == -168.3671);
  CHECK(c.navigation.inputs[1].builtin.speed_m_s == 3.0);
  CHECK(c.outputs.kmall_udp.enabled);
  CHECK(c.outputs.kmall_udp.destination.address == "127.0.0.1");
  CHECK(c.outputs.kmall_udp.destination.port == 6020);
  CHECK_FALSE(c.outputs.all_udp.enabled);
  CHECK_FALSE(c.outputs.s7k_server.enabled);
  CHECK(c.outputs.s7k_server.bind.port == 7000);
  CHECK(c.outputs.recording.enabled);
  CHECK(c.outputs.recording.directory == "/tmp/rec");
  CHECK(c.outputs.recording.kmall);
  CHECK_FALSE(c.outputs.recording.all);
  CHECK(c.outputs.recording.s7k);
  CHECK_FALSE(c.modbus.enabled);
  CHECK(c.modbus.bind.port == 1502);
  CHECK(c.status.log_interval_s == 1.0);
}

TEST_CASE("An unknown key is an error naming its line and dotted key", "[daemon]") {
  const auto e = reject(good_with("    speed_m_s: 3\n", "    speed_m_s: 3\n        sped_knots: 4\n"));
  CHECK(e.file() == "bad.yaml");
  CHECK(e.key() == "navigation.inputs[1].builtin.sped_knots");
  CHECK(e.line() == 22);
  const auto top = reject(std::string(kGood) + "extra_section: 1\n");
  CHECK(top.key() == "extra_section");
  CHECK(top.line() == 29);
}

TEST_CASE("A value of the wrong type is an error naming its key", "[daemon]") {
  const auto e = reject(good_with("max_rate_hz: 50", "max_rate_hz: fast"));
  CHECK(e.key() == "ping.max_rate_hz");
  CHECK(e.line() == 8);
  CHECK(std::string(e.what()).find("fast") != std::string::npos);
  const auto b = reject(good_with("enabled: true", "enabled: maybe"));
  CHECK(b.key() == "outputs.recording.enabled");
  CHECK(b.line() == 26);
}

TEST_CASE("Out-of-range values are errors naming their key", "[daemon]") {
  CHECK(reject(good_with("listen_port: 5602", "listen_port: 70000")).key() ==
        "navigation.inputs[0].listen_port");
  CHECK(reject(good_with("stale_after_s: 2.5", "stale_after_s: -1")).key() ==
        "navigation.stale_after_s");
  CHECK(reject(good_with("speed_m_s: 3", "speed_m_s: 0")).line() == 21);
  const auto wp = reject(good_with("[65.3083, -168.4078]", "[95.0, -168.4078]"));
  CHECK(wp.key() == "navigation.inputs[1].builtin.waypoints_deg[0]");
  CHECK(wp.line() == 20);
}

TEST_CASE("Missing and inconsistent entries are errors naming their key", "[daemon]") {
  const auto no_terrain = reject(good_with(
      "terrain:\n  file: ../data/terrain/JD211_public_Release_1-4_UTM.bag\n", ""));
  CHECK(no_terrain.key() == "terrain");
  const auto dup = reject(good_with("name: nav", "name: gnss"));
  CHECK(dup.key() == "navigation.inputs[1].name");
  CHECK(dup.line() == 17);
  const auto type = reject(good_with("type: udp", "type: carrier_pigeon"));
  CHECK(type.key() == "navigation.inputs[0].type");
  CHECK(std::string(type.what()).find("carrier_pigeon") != std::string::npos);
  const auto fmt = reject(good_with("[kmall, s7k]", "[kmall, xtf]"));
  CHECK(fmt.key() == "outputs.recording.formats");
  CHECK(fmt.line() == 28);
  const auto stale = reject(good_with("on_stale: flag", "on_stale: ignore"));
  CHECK(stale.key() == "navigation.on_stale");
}

TEST_CASE("A YAML syntax error names its line", "[daemon]") {
  const auto e = reject(good_with("  max_rate_hz: 50\n", "  max_rate_hz: [50\n"));
  CHECK(e.file() == "bad.yaml");
  CHECK(e.line() >= 8);
  CHECK(std::string(e.what()).find("bad.yaml:") == 0);
}

TEST_CASE("A missing configuration file is an error naming the file", "[daemon]") {
  try {
    (void)mbemu::daemon::load_config("/nonexistent/mbemud.yaml");
    FAIL("accepted a missing file");
  } catch (const ConfigError& e) {
    CHECK(e.file() == "/nonexistent/mbemud.yaml");
  }
}

TEST_CASE("The 7k server's idle timeout and altitude keys parse, with their defaults and range",
          "[daemon]") {
  const DaemonConfig d = parse_config(kGood, "good.yaml", "/etc/mbemu");
  CHECK(d.outputs.s7k_server.idle_timeout_s == 30.0);
  CHECK_FALSE(d.outputs.s7k_server.altitude);
  const DaemonConfig c = parse_config(
      good_with("outputs:\n", "outputs:\n  s7k_server: {enabled: true, idle_timeout_s: 5, altitude: true}\n"),
      "good.yaml", "/etc/mbemu");
  CHECK(c.outputs.s7k_server.enabled);
  CHECK(c.outputs.s7k_server.idle_timeout_s == 5.0);
  CHECK(c.outputs.s7k_server.altitude);
  const auto e = reject(good_with("outputs:\n", "outputs:\n  s7k_server: {idle_timeout_s: -1}\n"));
  CHECK(e.key() == "outputs.s7k_server.idle_timeout_s");
}

TEST_CASE("The navigation rates to the outputs parse, default, and are range-checked", "[daemon]") {
  const DaemonConfig d = parse_config(kGood, "good.yaml", "/etc/mbemu");
  CHECK(d.outputs.position_rate_hz == 20.0);
  CHECK(d.outputs.attitude_rate_hz == 10.0);
  const std::string with_rates = good_with("outputs:\n", "outputs:\n  position_rate_hz: 5\n  attitude_rate_hz: 2\n");
  const DaemonConfig r = parse_config(with_rates, "good.yaml", "/etc/mbemu");
  CHECK(r.outputs.position_rate_hz == 5.0);
  CHECK(r.outputs.attitude_rate_hz == 2.0);
  const auto e = reject(good_with("outputs:\n", "outputs:\n  position_rate_hz: 0\n"));
  CHECK(e.key() == "outputs.position_rate_hz");
  CHECK(e.line() == 23);
  CHECK(e.file() == "bad.yaml");
}

TEST_CASE("A Teledyne preset with a Kongsberg format enabled is an error naming the output's key",
          "[daemon]") {
  // The SeaBat T50 (model number 50, vendor teledyne): MB-System reads no .all record of model 50,
  // so KMALL and .all are refused at load; the 7k outputs are what it offers.
  auto outcome = [](const std::string& text) -> std::string {
    const DaemonConfig c = parse_config(text, "t50.yaml", "/etc/mbemu");
    try {
      (void)mbemu::daemon::load_environment(c);
    } catch (const ConfigError& e) {
      return e.file() + ":" + std::to_string(e.line()) + ": " + e.key();
    }
    return "accepted";
  };
  auto edit = [](std::string s, const std::string& from, const std::string& to) {
    const auto at = s.find(from);
    REQUIRE(at != std::string::npos);
    return s.replace(at, from.size(), to);
  };
  const std::string t50 = good_with("preset: em2040", "preset: seabat_t50");
  // kmall_udp is on by default (its section's first key is at line 24).
  CHECK(outcome(t50) == "t50.yaml:24: outputs.kmall_udp.enabled");
  const std::string kmall_off = edit(t50, "    destination_port: 6020\n", "    enabled: false\n");
  // The recording's formats [kmall, s7k] (section from line 26).
  CHECK(outcome(kmall_off) == "t50.yaml:26: outputs.recording.formats");
  const std::string only_s7k = edit(kmall_off, "[kmall, s7k]", "[s7k]");
  // Past the vendor check the next error is this test's missing terrain, not an output.
  CHECK(outcome(only_s7k).find("outputs.") == std::string::npos);
  CHECK(outcome(edit(only_s7k, "  recording:\n", "  all_udp:\n    enabled: true\n  recording:\n")) ==
        "t50.yaml:26: outputs.all_udp.enabled");
  // An EM 2040 with the same outputs is not refused for its formats.
  CHECK(outcome(kGood).find("outputs.") == std::string::npos);
}

TEST_CASE("outputs kmall_revision chooses the KMALL revision, I by default", "[daemon]") {
  const DaemonConfig d = parse_config(kGood, "good.yaml", "/etc/mbemu");
  CHECK(d.outputs.kmall_udp.kmall_revision == mbemu::protocols::kmall::Revision::I);
  CHECK(d.outputs.recording.kmall_revision == mbemu::protocols::kmall::Revision::I);
  const DaemonConfig f = parse_config(
      good_with("    destination_port: 6020\n", "    destination_port: 6020\n    kmall_revision: F\n"),
      "good.yaml", "/etc/mbemu");
  CHECK(f.outputs.kmall_udp.kmall_revision == mbemu::protocols::kmall::Revision::F);
  const DaemonConfig h = parse_config(
      good_with("    enabled: true\n", "    enabled: true\n    kmall_revision: H\n"), "good.yaml",
      "/etc/mbemu");
  CHECK(h.outputs.recording.kmall_revision == mbemu::protocols::kmall::Revision::H);
  const auto bad = reject(good_with("    destination_port: 6020\n",
                                    "    destination_port: 6020\n    kmall_revision: E\n"));
  CHECK(bad.key() == "outputs.kmall_udp.kmall_revision");
  CHECK(bad.line() == 25);
  // .all has no KMALL revision.
  const auto all = reject(std::string(kGood) + "  all_udp:\n    kmall_revision: I\n");
  CHECK(all.key() == "outputs.all_udp.kmall_revision");
}

TEST_CASE("The 7k water-column record is 7018 by default, or 7042 with its flags", "[daemon]") {
  namespace s7 = mbemu::protocols::s7k;
  const DaemonConfig d = parse_config(kGood, "good.yaml", "/etc/mbemu");
  CHECK(d.outputs.s7k_server.water_column.record == s7::WaterColumnRecord::beamformed_7018);
  CHECK(d.outputs.recording.s7k_water_column.record == s7::WaterColumnRecord::beamformed_7018);
  const DaemonConfig c = parse_config(
      std::string(kGood) +
          "  s7k_server:\n    water_column: {record: 7042, eight_bit: true, magnitude_only: true,"
          " downsampling: peak, downsampling_divisor: 4, truncate_after_bottom: true}\n",
      "good.yaml", "/etc/mbemu");
  const auto& w = c.outputs.s7k_server.water_column;
  CHECK(w.record == s7::WaterColumnRecord::compressed_7042);
  CHECK(w.compressed.flags() == (s7::k7042TruncateAfterBottom | s7::k7042MagnitudeOnly |
                                 s7::k7042EightBit | (4U << 4U) | 0x200U));
  const auto bad = reject(std::string(kGood) + "  s7k_server:\n    water_column: {record: 7019}\n");
  CHECK(bad.key() == "outputs.s7k_server.water_column.record");
  const auto div = reject(std::string(kGood) +
                          "  s7k_server:\n    water_column: {downsampling_divisor: 16}\n");
  CHECK(div.key() == "outputs.s7k_server.water_column.downsampling_divisor");
}
