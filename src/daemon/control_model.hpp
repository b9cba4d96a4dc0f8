#pragma once
// The one control model of the daemon: every run-time control (Modbus writes, SIGHUP, and the
// K-Controller text commands and web console to come) applies a *change* here — only the fields
// that caller sets — so callers never overwrite each other's settings. The model logs each
// effective change once, naming its source, and notifies the daemon once per change.
// Profiles (SVP) are pushed through it too (push_profile): every profile source (file watch, the
// UDP listener, K-Controller sentences, SIGHUP) has one entry point, is logged once and counted
// by source; the daemon uses the profile from the next ping.
// SIGHUP's rule (reload_change): only the keys whose value changed in the file since the file was
// last loaded are applied; a value set through Modbus survives a reload that did not touch it.
// Thread safety: the io thread only.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "src/daemon/config.hpp"
#include "src/daemon/control.hpp"
#include "src/model/svp.hpp"

namespace mbemu::daemon {

/// Who changes the controls (named in the log).
/// `api`: a direct call (tools, tests). `svp_file`: sound_velocity.watch_file; `svp_udp`: a
/// profile file's text on sound_velocity.udp_listen (Kongsberg sentences on any port are
/// `kcontroller`).
enum class ControlSource : std::uint8_t { modbus, sighup, kcontroller, web, api, svp_file, svp_udp, count_ };
inline constexpr std::size_t kControlSources = static_cast<std::size_t>(ControlSource::count_);
[[nodiscard]] const char* control_source_name(ControlSource s) noexcept;

/// A change of one scene object (ControlState::objects[index]).
struct ObjectChange {
  std::uint16_t index = 0;
  std::optional<bool> visible;
  std::optional<double> north_offset_m;  ///< from its configured position (grid north, m)
  std::optional<double> east_offset_m;
};

/// A change: the fields set are applied, the others stay as they are.
struct ControlChange {
  std::optional<bool> pinging;
  std::optional<double> max_rate_hz;
  std::optional<double> fixed_interval_s;
  std::optional<double> max_angle_port_deg;
  std::optional<double> max_angle_stbd_deg;
  std::optional<bool> nav_dropout;
  std::optional<double> svp_bias_m_s;
  std::optional<double> roll_bias_deg;
  std::optional<double> pitch_bias_deg;
  std::optional<double> datagram_loss_percent;
  std::optional<bool> recording;
  std::optional<std::uint16_t> object_select;
  std::vector<ObjectChange> objects;  ///< changes of objects past object_count are ignored
  std::optional<bool> water_column;
  [[nodiscard]] bool empty() const noexcept;
};

/// The fields in which `to` differs from `from` (values compared to 1e-9).
[[nodiscard]] ControlChange control_diff(const ControlState& from, const ControlState& to) noexcept;
/// The controls a configuration file sets (pinging from ping.start_pinging).
[[nodiscard]] ControlState controls_from_config(const DaemonConfig& c) noexcept;
/// SIGHUP: the controls whose keys changed between the file as last loaded and as read now
/// (ping.start_pinging is a start-up setting and never changes pinging at a reload).
[[nodiscard]] ControlChange reload_change(const DaemonConfig& previous_file,
                                          const DaemonConfig& fresh_file) noexcept;

class ControlModel {
 public:
  /// Called once per effective change with the state before and after.
  using Notify = std::function<void(const ControlState& before, const ControlState& after)>;
  /// Called once per profile pushed (checked by its source), to be used from the next ping.
  using ProfileNotify = std::function<void(model::SoundVelocityProfile profile)>;
  ControlModel(ControlState initial, Notify notify, ProfileNotify profile_notify = nullptr);

  [[nodiscard]] const ControlState& state() const noexcept { return state_; }
  /// Applies the fields set in `change`; logs and notifies once when anything changed. Returns
  /// whether it did.
  bool apply(const ControlChange& change, ControlSource source);
  /// A new sound velocity profile from `source`; `origin` (file, sender) names it in the log.
  /// Logged once, counted under its source, handed to the daemon.
  void push_profile(model::SoundVelocityProfile profile, ControlSource source,
                    const std::string& origin);
  /// Profiles pushed from `source` since start.
  [[nodiscard]] std::uint64_t profiles_from(ControlSource source) const noexcept {
    return profiles_[static_cast<std::size_t>(source)];
  }

 private:
  ControlState state_;
  Notify notify_;
  ProfileNotify profile_notify_;
  std::array<std::uint64_t, kControlSources> profiles_{};
};

}  // namespace mbemu::daemon
