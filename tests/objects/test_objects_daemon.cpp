// Objects at run time: the control model's object changes, the Modbus object registers and the
// scene swapped between pings by SceneControl / SimEngine.

#include <catch2/catch.hpp>

#include <chrono>
#include <thread>

#include "src/core/hasrm.hpp"
#include "src/daemon/control.hpp"
#include "src/daemon/control_model.hpp"
#include "src/daemon/scene_control.hpp"
#include "src/daemon/sim_engine.hpp"
#include "tests/objects/objects_fixtures.hpp"
#include "tests/sim/sim_fixtures.hpp"

using namespace mbemu;
using namespace mbemu::daemon;

namespace {

ControlState three_objects() {
  ControlState s;
  s.object_count = 3;
  s.objects[1] = {true, 12.0, -4.0};
  s.objects[2].visible = false;
  return s;
}

/// A Modbus PDU writing `values` to holding registers from `first` (FC 16).
std::vector<std::uint8_t> write_registers(int first, std::vector<std::int16_t> values) {
  std::vector<std::uint8_t> pdu = {0x10, 0, static_cast<std::uint8_t>(first), 0,
                                   static_cast<std::uint8_t>(values.size()),
                                   static_cast<std::uint8_t>(2 * values.size())};
  for (std::int16_t v : values) {
    const auto u = static_cast<std::uint16_t>(v);
    pdu.push_back(static_cast<std::uint8_t>(u >> 8));
    pdu.push_back(static_cast<std::uint8_t>(u & 0xFF));
  }
  return pdu;
}

/// What the Modbus server does with a write: encode, apply, decode.
ControlState after_write(const ControlState& before, const std::vector<std::uint8_t>& pdu) {
  std::array<std::uint8_t, reg::kCoilCount> coils{};
  std::array<std::uint16_t, reg::kHoldCount> holding{};
  encode_controls(before, coils, holding);
  REQUIRE(check_request(pdu) == RequestCheck::write);
  apply_write(pdu, coils, holding);
  ControlState after = before;
  decode_controls(coils, holding, after);
  return after;
}

}  // namespace

TEST_CASE("The object registers read back and set the selected object", "[daemon]") {
  const ControlState s = three_objects();
  std::array<std::uint8_t, reg::kCoilCount> coils{};
  std::array<std::uint16_t, reg::kHoldCount> holding{};
  ControlState sel = s;
  sel.object_select = 1;
  encode_controls(sel, coils, holding);
  CHECK(holding[reg::kHoldObjectSelect] == 1);
  CHECK(holding[reg::kHoldObjectVisible] == 1);
  CHECK(holding[reg::kHoldObjectNorthOffsetM] == 12);
  CHECK(static_cast<std::int16_t>(holding[reg::kHoldObjectEastOffsetM]) == -4);
  // Select 2 and move it in one write.
  const ControlState moved = after_write(s, write_registers(reg::kHoldObjectSelect, {2, 1, 150, -30}));
  CHECK(moved.object_select == 2);
  CHECK(moved.objects[2] == ObjectControl{true, 150.0, -30.0});
  CHECK(moved.objects[1] == s.objects[1]);
  // A selection alone changes no object.
  const ControlState selected = after_write(s, write_registers(reg::kHoldObjectSelect, {1}));
  CHECK(selected.object_select == 1);
  for (std::size_t i = 0; i < 3; ++i) CHECK(selected.objects[i] == s.objects[i]);
  // Hide the selected object.
  const ControlState hidden = after_write(selected, write_registers(reg::kHoldObjectVisible, {0}));
  CHECK_FALSE(hidden.objects[1].visible);
  CHECK(hidden.objects[1].north_offset_m == 12.0);
  // Out of range: refused before anything is applied.
  CHECK(check_request(write_registers(reg::kHoldObjectVisible, {2})) == RequestCheck::bad_value);
  CHECK(check_request(write_registers(reg::kHoldObjectNorthOffsetM, {10001})) == RequestCheck::bad_value);
  CHECK(check_request(write_registers(reg::kHoldObjectSelect, {64})) == RequestCheck::bad_value);
}

TEST_CASE("The control model applies object changes and ignores unknown objects", "[daemon]") {
  int notified = 0;
  ControlModel m(three_objects(), [&](const ControlState&, const ControlState&) { ++notified; });
  ControlChange c;
  c.objects.push_back({2, true, 5.0, std::nullopt});
  c.objects.push_back({7, false, std::nullopt, std::nullopt});  // past object_count
  REQUIRE(m.apply(c, ControlSource::web));
  CHECK(notified == 1);
  CHECK(m.state().objects[2] == ObjectControl{true, 5.0, 0.0});
  CHECK(m.state().objects[7] == ObjectControl{});
  const ControlChange d = control_diff(three_objects(), m.state());
  REQUIRE(d.objects.size() == 1);
  CHECK(d.objects[0].index == 2);
  CHECK(d.objects[0].visible == true);
  CHECK(d.objects[0].north_offset_m == 5.0);
  CHECK_FALSE(d.objects[0].east_offset_m);
  CHECK_FALSE(m.apply(c, ControlSource::web));  // nothing new
  DaemonConfig cfg;
  cfg.scene = test::scene_of(
      "    - {name: a, box_m: [1, 1, 1], x_north_m: 0, y_east_m: 0}\n"
      "    - {name: b, box_m: [1, 1, 1], x_north_m: 5, y_east_m: 0, visible: false}\n");
  const ControlState from = controls_from_config(cfg);
  CHECK(from.object_count == 2);
  CHECK(from.objects[0].visible);
  CHECK_FALSE(from.objects[1].visible);
}

TEST_CASE("Objects shown, hidden and moved at run time change the next pings' soundings",
          "[daemon]") {
  constexpr model::UtcNs kT0 = 1'700'000'000LL * model::kNsPerSecond;
  const auto field = test::field_of([](double, double) { return 50.0; }, 400.0, 2.0);
  const auto terrain = test::terrain_of(field);
  const sim::SceneConfig scene = test::scene_of(
      "    - {name: c1, box_m: [30, 30, 4], x_north_m: 0, y_east_m: 0, visible: false}\n");
  auto control = std::make_shared<SceneControl>(terrain, std::make_shared<core::HasrmTracer>(field),
                                                sim::place_all(scene, *terrain));
  auto nav = std::make_shared<sim::NavBuffer>();
  test::fill_track(*nav, *terrain, kT0, 30.0, 0.0, [](double) { return 0.0; });
  sim::SonarConfig sc;
  sc.preset = test::test_preset(21, 30.0, 1);
  sc.installation = test::plain_installation();
  SimEngine engine(sc, control->initial(), terrain, core::SvpLayers::constant(1500.0), nav, control);
  PingJob job;
  job.request.controls.object_count = 1;
  job.request.controls.objects[0].visible = false;
  int pings = 0;
  // Pings until the nadir depth is `depth_m` (the scene is built on another thread): at most 500.
  const auto nadir_becomes = [&](double depth_m) {
    for (int k = 0; k < 500; ++k, ++pings) {
      job.request.t_utc_ns = kT0 + model::kNsPerSecond + pings * 10'000'000LL;
      engine.compute(job);
      REQUIRE(job.nav_valid);
      if (std::abs(static_cast<double>(job.ping.soundings[10].z_m) - depth_m) < 0.01) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  };
  CHECK(nadir_becomes(50.0));
  job.request.controls.objects[0].visible = true;  // shown
  CHECK(nadir_becomes(46.0));
  job.request.controls.objects[0].north_offset_m = 200.0;  // moved away from under the ship
  CHECK(nadir_becomes(50.0));
  job.request.controls.objects[0].north_offset_m = 0.0;  // and back
  CHECK(nadir_becomes(46.0));
  CHECK(control->builds() == 3);
  job.request.controls.objects[0].east_offset_m = 9000.0;  // off the terrain: refused, stays
  CHECK(nadir_becomes(46.0));  // a ping hands the request over
  for (int k = 0; k < 500 && control->moves_refused() == 0; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  CHECK(control->moves_refused() == 1);
  CHECK(nadir_becomes(46.0));
}
