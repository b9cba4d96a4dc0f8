#include "src/daemon/control_model.hpp"

#include <algorithm>
#include <cmath>

#include "src/daemon/log.hpp"

namespace mbemu::daemon {
namespace {

bool differs(double a, double b) noexcept { return std::abs(a - b) > 1e-9; }

template <typename T>
void take(const std::optional<T>& v, T& into) noexcept {
  if (v) into = *v;
}

}  // namespace

const char* control_source_name(ControlSource s) noexcept {
  switch (s) {
    case ControlSource::modbus: return "modbus";
    case ControlSource::sighup: return "reload";
    case ControlSource::kcontroller: return "k-controller";
    case ControlSource::web: return "web";
    case ControlSource::api: return "api";
    case ControlSource::svp_file: return "svp-file";
    case ControlSource::svp_udp: return "svp-udp";
    case ControlSource::count_: break;
  }
  return "?";
}

bool ControlChange::empty() const noexcept {
  return !pinging && !max_rate_hz && !fixed_interval_s && !max_angle_port_deg &&
         !max_angle_stbd_deg && !nav_dropout && !svp_bias_m_s && !roll_bias_deg &&
         !pitch_bias_deg && !datagram_loss_percent && !recording && !object_select &&
         objects.empty() && !water_column;
}

ControlChange control_diff(const ControlState& from, const ControlState& to) noexcept {
  ControlChange c;
  if (from.pinging != to.pinging) c.pinging = to.pinging;
  if (differs(from.max_rate_hz, to.max_rate_hz)) c.max_rate_hz = to.max_rate_hz;
  if (differs(from.fixed_interval_s, to.fixed_interval_s)) c.fixed_interval_s = to.fixed_interval_s;
  if (differs(from.max_angle_port_deg, to.max_angle_port_deg))
    c.max_angle_port_deg = to.max_angle_port_deg;
  if (differs(from.max_angle_stbd_deg, to.max_angle_stbd_deg))
    c.max_angle_stbd_deg = to.max_angle_stbd_deg;
  const FaultConfig& f = from.faults;
  const FaultConfig& t = to.faults;
  if (f.nav_dropout != t.nav_dropout) c.nav_dropout = t.nav_dropout;
  if (differs(f.svp_bias_m_s, t.svp_bias_m_s)) c.svp_bias_m_s = t.svp_bias_m_s;
  if (differs(f.roll_bias_deg, t.roll_bias_deg)) c.roll_bias_deg = t.roll_bias_deg;
  if (differs(f.pitch_bias_deg, t.pitch_bias_deg)) c.pitch_bias_deg = t.pitch_bias_deg;
  if (differs(f.datagram_loss_percent, t.datagram_loss_percent))
    c.datagram_loss_percent = t.datagram_loss_percent;
  if (from.recording != to.recording) c.recording = to.recording;
  if (from.object_select != to.object_select) c.object_select = to.object_select;
  for (std::uint16_t i = 0; i < to.object_count && i < kMaxObjects; ++i) {
    const ObjectControl& a = from.objects[i];
    const ObjectControl& b = to.objects[i];
    ObjectChange o;
    o.index = i;
    if (a.visible != b.visible) o.visible = b.visible;
    if (differs(a.north_offset_m, b.north_offset_m)) o.north_offset_m = b.north_offset_m;
    if (differs(a.east_offset_m, b.east_offset_m)) o.east_offset_m = b.east_offset_m;
    if (o.visible || o.north_offset_m || o.east_offset_m) {
      try {
        c.objects.push_back(o);
      } catch (...) {  // out of memory: this object's change is lost, not the others'
      }
    }
  }
  if (from.water_column != to.water_column) c.water_column = to.water_column;
  return c;
}

ControlState controls_from_config(const DaemonConfig& c) noexcept {
  ControlState s;
  s.pinging = c.ping.start_pinging;
  s.max_rate_hz = c.ping.max_rate_hz;
  s.fixed_interval_s = c.ping.interval_s;
  s.max_angle_port_deg = c.sonar.max_angle_port_deg;
  s.max_angle_stbd_deg = c.sonar.max_angle_stbd_deg;
  s.faults = c.faults;
  s.object_count = static_cast<std::uint16_t>(std::min(c.scene.objects.size(), kMaxObjects));
  for (std::size_t i = 0; i < s.object_count; ++i) s.objects[i].visible = c.scene.objects[i].visible;
  s.water_column = c.water_column.enabled;
  return s;
}

ControlChange reload_change(const DaemonConfig& previous_file,
                            const DaemonConfig& fresh_file) noexcept {
  ControlChange c = control_diff(controls_from_config(previous_file), controls_from_config(fresh_file));
  c.pinging.reset();
  return c;
}

ControlModel::ControlModel(ControlState initial, Notify notify, ProfileNotify profile_notify)
    : state_(initial), notify_(std::move(notify)), profile_notify_(std::move(profile_notify)) {}

bool ControlModel::apply(const ControlChange& change, ControlSource source) {
  ControlState next = state_;
  take(change.pinging, next.pinging);
  take(change.max_rate_hz, next.max_rate_hz);
  take(change.fixed_interval_s, next.fixed_interval_s);
  take(change.max_angle_port_deg, next.max_angle_port_deg);
  take(change.max_angle_stbd_deg, next.max_angle_stbd_deg);
  take(change.nav_dropout, next.faults.nav_dropout);
  take(change.svp_bias_m_s, next.faults.svp_bias_m_s);
  take(change.roll_bias_deg, next.faults.roll_bias_deg);
  take(change.pitch_bias_deg, next.faults.pitch_bias_deg);
  take(change.datagram_loss_percent, next.faults.datagram_loss_percent);
  take(change.recording, next.recording);
  take(change.object_select, next.object_select);
  for (const ObjectChange& o : change.objects) {
    if (o.index >= next.object_count) continue;
    ObjectControl& into = next.objects[o.index];
    take(o.visible, into.visible);
    take(o.north_offset_m, into.north_offset_m);
    take(o.east_offset_m, into.east_offset_m);
  }
  take(change.water_column, next.water_column);
  if (control_diff(state_, next).empty()) return false;
  const ControlState before = state_;
  state_ = next;
  const ControlState& c = state_;
  MBEMU_LOG(LogLevel::info,
            "controls (" << control_source_name(source) << "): pinging "
                         << (c.pinging ? "on" : "off") << ", recording "
                         << (c.recording ? "on" : "off") << ", water column "
                         << (c.water_column ? "on" : "off") << ", max rate " << c.max_rate_hz
                         << " Hz, interval " << c.fixed_interval_s << " s, swath "
                         << c.max_angle_port_deg << "/" << c.max_angle_stbd_deg
                         << " deg, faults: nav dropout " << c.faults.nav_dropout << ", svp bias "
                         << c.faults.svp_bias_m_s << " m/s, roll bias " << c.faults.roll_bias_deg
                         << " deg, pitch bias " << c.faults.pitch_bias_deg << " deg, loss "
                         << c.faults.datagram_loss_percent << " %");
  for (std::size_t i = 0; i < c.object_count; ++i) {
    const ObjectControl& a = before.objects[i];
    const ObjectControl& b = c.objects[i];
    if (a == b) continue;
    MBEMU_LOG(LogLevel::info, "object " << i << " (" << control_source_name(source) << "): "
                                        << (b.visible ? "shown" : "hidden") << ", moved "
                                        << b.north_offset_m << " m north, " << b.east_offset_m
                                        << " m east of its configured place");
  }
  if (notify_) notify_(before, state_);
  return true;
}

void ControlModel::push_profile(model::SoundVelocityProfile profile, ControlSource source,
                                const std::string& origin) {
  const std::size_t n = profile.points.size();
  const double bottom_m = n > 0 ? profile.points.back().depth_m : 0.0;
  const double surface_m_s = n > 0 ? profile.points.front().speed_m_s : 0.0;
  ++profiles_[static_cast<std::size_t>(source)];
  MBEMU_LOG(LogLevel::info, "sound velocity profile (" << control_source_name(source) << ") from "
                                                       << origin << ": " << n << " points to "
                                                       << bottom_m << " m, surface "
                                                       << surface_m_s
                                                       << " m/s; used from the next ping");
  if (profile_notify_) profile_notify_(std::move(profile));
}

}  // namespace mbemu::daemon
