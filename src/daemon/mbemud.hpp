#pragma once
// Assembly of a whole mbemud from its configuration: terrain and tracer, sound velocity, the
// simulated sonar, the navigation buffer, the daemon core, its inputs, outputs and profile
// sources. Start-up errors throw model::ConfigError naming file, line and key; nothing is left
// half started (every piece is owned here and torn down in reverse order).
// Thread safety: build and use on the io thread.

#include <memory>
#include <string>
#include <vector>

#include "src/daemon/asio.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/config.hpp"
#include "src/daemon/daemon.hpp"
#include "src/daemon/kcontroller.hpp"
#include "src/daemon/svp_sources.hpp"
#include "src/model/installation.hpp"
#include "src/model/svp.hpp"
#include "src/sim/sonar.hpp"

namespace mbemu::daemon {

/// What a configuration resolves to before anything opens a socket (--check-config loads this).
struct Environment {
  std::shared_ptr<const geo::Terrain> terrain;
  model::SoundVelocityProfile svp;  ///< the true water and the sonar's initial profile
  sim::SonarConfig sonar;
  std::string sonar_source;         ///< the preset or simulation file used
};

/// Loads terrain, profile and sonar preset/simulation files. Throws model::ConfigError.
[[nodiscard]] Environment load_environment(const DaemonConfig& config);

/// The Kongsberg text handler of the K-Controller and profile ports, its hooks wired to the
/// daemon's control model: 458/457 toggle ControlState::pinging, 473 ON/OFF
/// ControlState::recording, profiles are pushed as ControlSource::kcontroller, 454/$SMR20 go to
/// announce(); the water column is not switchable at run time yet. The sounder is named by
/// kcontroller.sounder_name or EM<model>_<system id>.
[[nodiscard]] std::unique_ptr<KongsbergCommands> make_kongsberg_commands(
    const DaemonConfig& config, const model::Installation& installation, Daemon& daemon);

class Mbemud {
 public:
  /// Builds everything and opens every socket, port and file; call start() to run.
  Mbemud(boost::asio::io_context& io, Clock& clock, DaemonConfig config);
  ~Mbemud();
  Mbemud(const Mbemud&) = delete;
  Mbemud& operator=(const Mbemud&) = delete;

  void start() { daemon_->start(); }
  /// Stops the profile sources and shuts the daemon down (files complete), then `done`.
  void shutdown(std::function<void()> done);
  [[nodiscard]] Daemon& daemon() noexcept { return *daemon_; }
  [[nodiscard]] const Environment& environment() const noexcept { return env_; }
  [[nodiscard]] std::uint16_t svp_udp_port() const noexcept {
    return svp_udp_ ? svp_udp_->port() : 0;
  }
  /// The K-Controller port as bound (0 when disabled).
  [[nodiscard]] std::uint16_t kcontroller_port() const noexcept {
    return kcontroller_ ? kcontroller_->port() : 0;
  }
  /// What the K-Controller and profile ports did with Kongsberg text.
  [[nodiscard]] const KongsbergCommands& kongsberg() const noexcept { return *kongsberg_; }

 private:
  Environment env_;
  std::unique_ptr<Daemon> daemon_;
  std::unique_ptr<SvpFileWatch> svp_watch_;
  std::unique_ptr<KongsbergCommands> kongsberg_;
  std::unique_ptr<SvpUdpListener> svp_udp_;
  std::unique_ptr<KControllerServer> kcontroller_;
};

}  // namespace mbemu::daemon
