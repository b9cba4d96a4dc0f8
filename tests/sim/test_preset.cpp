#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "src/model/config_error.hpp"
#include "src/sim/preset.hpp"
#include "src/sim/sim_config.hpp"

using namespace mbemu;

namespace {
std::string config_dir() { return std::string(MBEMU_REPO_DATA_DIR) + "/../config"; }

/// Runs f, expecting a ConfigError; returns it.
template <typename F>
model::ConfigError config_error_of(F f) {
  try {
    f();
  } catch (const model::ConfigError& e) {
    return e;
  }
  FAIL("no ConfigError thrown");
  return model::ConfigError("", 0, "", "");
}
}  // namespace

TEST_CASE("Every shipped sonar preset loads with its vendor's figures", "[sim]") {
  const auto load = [](const char* name) {
    return sim::load_preset(sim::find_preset(name, {config_dir()}));
  };
  const sim::SonarPreset em2040 = load("em2040");
  CHECK(em2040.beams_per_swath == 400);
  CHECK(em2040.swaths_per_ping == 2);
  CHECK(em2040.swath_deg == 140.0);
  CHECK(em2040.min_frequency_hz == 200'000.0);
  CHECK(em2040.max_frequency_hz == 400'000.0);
  CHECK(em2040.max_ping_rate_hz == 50.0);
  CHECK(load("seabat_t50").beams_per_swath == 1024);
  const sim::SonarPreset paper = load("paper128");
  CHECK(paper.beams_per_swath == 128);
  CHECK(paper.swath_deg == 120.0);
  CHECK(paper.beam_width_along_deg == 1.0);
  CHECK(paper.beam_width_across_deg == 1.0);
  CHECK(load("em712").model_number == 712);
  CHECK(load("em304").model_number == 304);
}

TEST_CASE("The example simulation config loads with its preset and errors", "[sim]") {
  const sim::SimulationConfig c = sim::load_simulation_config(config_dir() + "/sim-example.yaml");
  CHECK(c.sonar.preset.model_name == "EM2040");
  CHECK(c.sonar.preset.rays_per_beam == 9);  // overridden
  CHECK(c.sonar.seed == 42);
  CHECK(c.sonar.installation.rx.x_m == 1.0);
  CHECK(c.sonar.installation.waterline_z_m == -0.5);
  CHECK(c.sonar.errors.roll_deg.bias == 0.01);
  CHECK(c.sonar.errors.heading_deg.gauss_markov_tau_s == 120.0);
  CHECK(c.sonar.errors.speckle);
}

TEST_CASE("Bad preset YAML names the file, the line and the key", "[sim]") {
  SECTION("syntax error") {
    const auto e = config_error_of([] { (void)sim::parse_preset("beams_per_swath: 10\nswath_deg: [1,\n", "p.yaml"); });
    CHECK(e.file() == "p.yaml");
    CHECK(e.line() >= 2);
  }
  SECTION("wrong type") {
    const auto e = config_error_of([] {
      (void)sim::parse_preset("model_name: X\nswath_deg: wide\n", "p.yaml");
    });
    CHECK(e.line() == 2);
    CHECK(e.key() == "swath_deg");
  }
  SECTION("out of range") {
    const auto e = config_error_of([] {
      (void)sim::parse_preset("model_name: X\n\nbeams_per_swath: 5000\n", "p.yaml");
    });
    CHECK(e.line() == 3);
    CHECK(e.key() == "beams_per_swath");
  }
  SECTION("range check of a derived value") {
    const auto e = config_error_of([] {
      (void)sim::parse_preset("frequency_hz: 500000\nmin_frequency_hz: 200000\nmax_frequency_hz: 400000\n", "p.yaml");
    });
    CHECK(e.line() == 1);
    CHECK(e.key() == "frequency_hz");
  }
  SECTION("unknown key") {
    const auto e = config_error_of([] {
      (void)sim::parse_preset("model_name: X\nswath: 120\n", "p.yaml");
    });
    CHECK(e.line() == 2);
    CHECK(e.key() == "swath");
    CHECK(std::string(e.what()).find("p.yaml:2: swath") != std::string::npos);
  }
  SECTION("missing file") {
    const auto e = config_error_of([] { (void)sim::load_preset("/nonexistent/x.yaml"); });
    CHECK(e.file() == "/nonexistent/x.yaml");
  }
}

TEST_CASE("Bad simulation configs name the nested key and its line", "[sim]") {
  const std::string dir = config_dir();
  SECTION("error channel with a negative sigma") {
    const auto e = config_error_of([&] {
      (void)sim::parse_simulation_config(
          "sonar: em2040\nerrors:\n  roll_deg:\n    white_sigma: -1\n", "s.yaml", dir);
    });
    CHECK(e.key() == "errors.roll_deg.white_sigma");
    CHECK(e.line() == 4);
  }
  SECTION("unknown installation key") {
    const auto e = config_error_of([&] {
      (void)sim::parse_simulation_config(
          "sonar: em2040\ninstallation:\n  rx: {x_m: 1, yy_m: 2}\n", "s.yaml", dir);
    });
    CHECK(e.key() == "installation.rx.yy_m");
    CHECK(e.line() == 3);
  }
  SECTION("unknown sonar") {
    const auto e = config_error_of([&] {
      (void)sim::parse_simulation_config("seed: 1\nsonar: em9999\n", "s.yaml", dir);
    });
    CHECK(e.key() == "sonar");
    CHECK(e.line() == 2);
  }
  SECTION("missing sonar") {
    const auto e = config_error_of([&] { (void)sim::parse_simulation_config("seed: 1\n", "s.yaml", dir); });
    CHECK(e.key() == "sonar");
  }
}

TEST_CASE("Preset transmit sectors parse, default to one, and bad layouts name the key",
          "[sim]") {
  const std::string base = "beams_per_swath: 11\nswath_deg: 120\nfrequency_hz: 300000\n"
                           "min_frequency_hz: 200000\nmax_frequency_hz: 400000\n";
  const sim::SonarPreset one = sim::parse_preset(base, "one.yaml");
  CHECK(one.tx_sectors.empty());
  REQUIRE(one.resolved_tx_sectors().size() == 1);
  CHECK(one.resolved_tx_sectors()[0].centre_frequency_hz == 300000.0);
  const sim::SonarPreset three = sim::parse_preset(
      base + "tx_sectors:\n"
             "  - {across_from_deg: -60, across_to_deg: -50, centre_frequency_hz: 260000}\n"
             "  - {across_from_deg: -50, across_to_deg: 50, centre_frequency_hz: 320000, "
             "transmit_delay_s: 0.01, tilt_deg: 1.5}\n"
             "  - {across_from_deg: 50, across_to_deg: 60, centre_frequency_hz: 260000}\n",
      "three.yaml");
  REQUIRE(three.tx_sectors.size() == 3);
  CHECK(three.tx_sectors[1].transmit_delay_s == 0.01);
  CHECK(three.tx_sectors[1].tilt_deg == 1.5);
  CHECK(three.tx_sector_of(-55.0) == 0);
  CHECK(three.tx_sector_of(-50.0) == 1);
  CHECK(three.tx_sector_of(60.0) == 2);
  const auto fails = [&](const std::string& sectors, const std::string& what) {
    INFO(sectors);
    CHECK_THROWS_WITH(sim::parse_preset(base + sectors, "bad.yaml"),
                      Catch::Contains("tx_sectors") && Catch::Contains(what));
  };
  fails("tx_sectors:\n  - {across_from_deg: -60, across_to_deg: 0}\n"
        "  - {across_from_deg: 5, across_to_deg: 60}\n", "contiguous");
  fails("tx_sectors:\n  - {across_from_deg: -40, across_to_deg: 60}\n", "cover the swath");
  fails("tx_sectors:\n  - {across_from_deg: -60, across_to_deg: 60, centre_frequency_hz: 1e6}\n",
        "min_frequency_hz");
  fails("tx_sectors:\n  - {across_from_deg: -60, across_to_deg: 60, transmit_delay_s: 0.1}\n",
        "transmit first");
  fails("tx_sectors:\n  - {across_from_deg: -60, across_to_deg: 60, colour: red}\n", "colour");
  fails("tx_sectors: 3\n", "list");
}

TEST_CASE("The Kongsberg presets carry the sector layouts of the real files", "[sim]") {
  const auto load = [](const std::string& key) {
    return sim::load_preset(sim::find_preset(key, {}, "test"));
  };
  // EM 2040 (300 kHz mode): the versionF sample's 3 sectors, 260 / 320 / 260 kHz, 101 us.
  const sim::SonarPreset em2040 = load("em2040");
  REQUIRE(em2040.tx_sectors.size() == 3);
  CHECK(em2040.tx_sectors[0].centre_frequency_hz == 260000.0);
  CHECK(em2040.tx_sectors[1].centre_frequency_hz == 320000.0);
  CHECK(em2040.tx_sectors[2].centre_frequency_hz == 260000.0);
  // EM 2040 (600 kHz mode): the versionH sample's 2 sectors, 575 / 605 kHz, 600 us.
  const sim::SonarPreset em2040_600 = load("em2040_600khz");
  REQUIRE(em2040_600.tx_sectors.size() == 2);
  CHECK(em2040_600.tx_sectors[0].centre_frequency_hz == 575000.0);
  CHECK(em2040_600.tx_sectors[1].centre_frequency_hz == 605000.0);
  CHECK(em2040_600.resolved_tx_sectors()[0].signal_length_s == Approx(0.0006));
  // The deep-water sonars transmit their sectors one after the other.
  for (const char* key : {"em712", "em304"}) {
    const sim::SonarPreset p = load(key);
    INFO(key);
    REQUIRE(p.tx_sectors.size() > 1);
    double max_delay_s = 0.0;
    for (const auto& t : p.tx_sectors) max_delay_s = std::max(max_delay_s, t.transmit_delay_s);
    CHECK(max_delay_s > 0.0);
  }
  // The SeaBat T50 has one transmit fan.
  CHECK(load("seabat_t50").resolved_tx_sectors().size() == 1);
}
