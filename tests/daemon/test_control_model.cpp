// The control model: each source applies a change of the fields it sets, so a Modbus setting
// survives a SIGHUP that did not touch its key, a key changed in the file still takes effect, and
// every effective change is notified once.

#include <catch2/catch.hpp>

#include "src/daemon/config.hpp"
#include "src/daemon/control_model.hpp"

using mbemu::daemon::ControlChange;
using mbemu::daemon::ControlModel;
using mbemu::daemon::ControlSource;
using mbemu::daemon::ControlState;
using mbemu::daemon::DaemonConfig;

namespace {

DaemonConfig file_config() {
  DaemonConfig c;
  c.ping.max_rate_hz = 10.0;
  c.sonar.max_angle_port_deg = 60.0;
  c.sonar.max_angle_stbd_deg = 60.0;
  return c;
}

/// Modbus writes whole register blocks: its change is what differs from the state in force.
void modbus_write(ControlModel& m, void (*edit)(ControlState&)) {
  ControlState c = m.state();
  edit(c);
  m.apply(mbemu::daemon::control_diff(m.state(), c), ControlSource::modbus);
}

}  // namespace

TEST_CASE("Modbus then a SIGHUP of an unrelated key keeps the Modbus value", "[daemon]") {
  const DaemonConfig loaded = file_config();
  int notified = 0;
  ControlModel m(mbemu::daemon::controls_from_config(loaded),
                 [&](const ControlState&, const ControlState&) { ++notified; });
  modbus_write(m, [](ControlState& c) { c.max_rate_hz = 2.5; });
  REQUIRE(m.state().max_rate_hz == 2.5);
  // The file changes only the roll bias.
  DaemonConfig fresh = loaded;
  fresh.faults.roll_bias_deg = 0.3;
  m.apply(mbemu::daemon::reload_change(loaded, fresh), ControlSource::sighup);
  CHECK(m.state().max_rate_hz == 2.5);
  CHECK(m.state().faults.roll_bias_deg == 0.3);
  CHECK(m.state().max_angle_port_deg == 60.0);
  CHECK(notified == 2);
}

TEST_CASE("A SIGHUP that changes a key overrides what Modbus set for it", "[daemon]") {
  const DaemonConfig loaded = file_config();
  ControlModel m(mbemu::daemon::controls_from_config(loaded), {});
  modbus_write(m, [](ControlState& c) {
    c.max_angle_port_deg = 45.0;
    c.pinging = false;
  });
  DaemonConfig fresh = loaded;
  fresh.sonar.max_angle_port_deg = 50.0;
  fresh.ping.start_pinging = true;  // a start-up setting: never restarts pinging at a reload
  m.apply(mbemu::daemon::reload_change(loaded, fresh), ControlSource::sighup);
  CHECK(m.state().max_angle_port_deg == 50.0);
  CHECK_FALSE(m.state().pinging);
}

TEST_CASE("An empty or ineffective change is neither applied nor notified", "[daemon]") {
  int notified = 0;
  ControlModel m(ControlState{}, [&](const ControlState&, const ControlState&) { ++notified; });
  CHECK_FALSE(m.apply(ControlChange{}, ControlSource::web));
  ControlChange same;
  same.pinging = m.state().pinging;
  CHECK_FALSE(m.apply(same, ControlSource::kcontroller));
  ControlChange stop;
  stop.pinging = false;
  ControlState before_seen;
  ControlState after_seen;
  ControlModel n(ControlState{}, [&](const ControlState& b, const ControlState& a) {
    before_seen = b;
    after_seen = a;
    ++notified;
  });
  CHECK(n.apply(stop, ControlSource::kcontroller));
  CHECK(notified == 1);
  CHECK(before_seen.pinging);
  CHECK_FALSE(after_seen.pinging);
}
