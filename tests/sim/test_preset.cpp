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
