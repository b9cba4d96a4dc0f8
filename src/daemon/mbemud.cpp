#include "src/daemon/mbemud.hpp"

#include <filesystem>

#include "protocols/codec.hpp"
#include "src/core/tracer_factory.hpp"
#include "src/daemon/inputs.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/outputs.hpp"
#include "src/daemon/sim_engine.hpp"
#include "src/geo/svp_file.hpp"
#include "src/geo/terrain.hpp"
#include "src/model/config_error.hpp"
#include "src/sim/preset.hpp"
#include "src/sim/sim_config.hpp"

namespace mbemu::daemon {
namespace {

using model::ConfigError;

model::SoundVelocityProfile constant_profile(double speed_m_s) {
  model::SoundVelocityProfile p;
  p.points = {{0.0, speed_m_s, 0.0, 0.0}, {12'000.0, speed_m_s, 0.0, 0.0}};
  return p;
}

// Kongsberg's formats only for Kongsberg sonars (sim::writes_kongsberg_formats): a Teledyne
// preset with KMALL or .all enabled is a configuration error naming the output's key.
void check_vendor_formats(const DaemonConfig& c, const sim::SonarPreset& preset,
                          const std::string& preset_file) {
  if (sim::writes_kongsberg_formats(preset.vendor)) return;
  const std::string why = preset.model_name + " (" + preset_file + ") is a " +
                          sim::to_string(preset.vendor) +
                          " sonar: Kongsberg's formats (KMALL, .all) are for Kongsberg sonars only; "
                          "use the 7k outputs (s7k_server, recording format s7k)";
  const auto& o = c.outputs;
  if (o.kmall_udp.enabled)
    throw ConfigError(c.file, o.kmall_udp.line, "outputs.kmall_udp.enabled",
                      why + " and set outputs.kmall_udp.enabled: false (it is on by default)");
  if (o.all_udp.enabled) throw ConfigError(c.file, o.all_udp.line, "outputs.all_udp.enabled", why);
  if (o.recording.enabled && (o.recording.kmall || o.recording.all))
    throw ConfigError(c.file, o.recording.line, "outputs.recording.formats",
                      why + " (kmall is the default format)");
}

}  // namespace

Environment load_environment(const DaemonConfig& c) {
  Environment env;
  // Sonar: a whole simulation file, or a preset with an ideal installation and no errors.
  const std::string base = std::filesystem::path(c.file).parent_path().string();
  if (!c.sonar.simulation_file.empty()) {
    sim::SimulationConfig s = sim::load_simulation_config(c.sonar.simulation_file);
    env.sonar = std::move(s.sonar);
    env.sonar_source = s.file;
  } else {
    const std::string preset_path = sim::find_preset(
        c.sonar.preset_file.empty() ? c.sonar.preset : c.sonar.preset_file,
        {base, base + "/../config"}, c.file);
    env.sonar.preset = sim::load_preset(preset_path);
    env.sonar.installation.model_name = env.sonar.preset.model_name;
    env.sonar.installation.model_number = env.sonar.preset.model_number;
    env.sonar.seed = c.sonar.seed;
    env.sonar_source = preset_path;
  }
  env.sonar.installation.ship_name = c.sonar.ship_name;
  env.sonar.water_column = c.water_column;
  sim::validate_water_column(env.sonar.water_column, env.sonar.preset, c.file);
  check_vendor_formats(c, env.sonar.preset, env.sonar_source);

  // Water.
  if (!c.sound_velocity.profile_file.empty())
    env.svp = geo::load_svp(c.sound_velocity.profile_file);
  else
    env.svp = constant_profile(c.sound_velocity.constant_speed_m_s);

  // Terrain.
  geo::TerrainOptions to;
  to.depth_positive = c.terrain.depth_positive;
  to.cell_m = c.terrain.cell_m;
  to.band = c.terrain.band;
  env.terrain = std::make_shared<const geo::Terrain>(geo::load_terrain(c.terrain.file, to));
  return env;
}

std::unique_ptr<KongsbergCommands> make_kongsberg_commands(const DaemonConfig& cfg,
                                                           const model::Installation& inst,
                                                           Daemon& d) {
  KControllerHooks h;
  h.set_pinging = [&d](bool on) {
    ControlChange change;
    change.pinging = on;
    d.control().apply(change, ControlSource::kcontroller);
  };
  h.pinging = [&d] { return d.control().state().pinging; };
  h.push_svp = [&d](model::SoundVelocityProfile p, const std::string& source) {
    d.push_svp(std::move(p), ControlSource::kcontroller, source);
  };
  h.svp_rejected = [&d] { d.count_svp_rejected(); };
  h.resend_installation_and_svp = [&d] { d.announce(); };
  h.set_recording = [&d](bool on) {
    ControlChange change;
    change.recording = on;
    d.control().apply(change, ControlSource::kcontroller);
  };
  h.set_water_column = [&d](bool on) {
    ControlChange change;
    change.water_column = on;
    d.control().apply(change, ControlSource::kcontroller);
  };
  h.data_destination = cfg.outputs.kmall_udp.destination;
  SounderIdentity who;
  who.type = "EM" + std::to_string(inst.model_number);
  who.name = cfg.kcontroller.sounder_name.empty()
                 ? who.type + "_" + std::to_string(inst.system_id)
                 : cfg.kcontroller.sounder_name;
  who.model_number = inst.model_number;
  who.system_id = inst.system_id;
  who.description = inst.model_name + " (mbemu)";
  return std::make_unique<KongsbergCommands>(std::move(h), std::move(who));
}

Mbemud::Mbemud(boost::asio::io_context& io, Clock& clock, DaemonConfig config) {
  env_ = load_environment(config);
  std::shared_ptr<const core::Tracer> tracer;
  try {
    tracer = core::make_tracer("hasrm", env_.terrain->shared_height_field());
  } catch (const std::exception& e) {
    throw ConfigError(config.file, 0, "terrain.file", e.what());
  }
  // Objects on the seabed: placed once (ConfigError on a bad one), switched at run time.
  std::shared_ptr<SceneControl> scene;
  if (!config.scene.objects.empty()) {
    std::vector<sim::PlacedObject> placed = sim::place_all(config.scene, *env_.terrain);
    std::size_t triangles = 0;
    for (const sim::PlacedObject& o : placed) triangles += o.tracer->mesh().triangle_count();
    MBEMU_LOG(LogLevel::info, "scene: " << placed.size() << " objects, " << triangles
                                        << " triangles");
    scene = std::make_shared<SceneControl>(env_.terrain, tracer, std::move(placed));
    tracer = scene->initial();
  }
  auto nav = std::make_shared<sim::NavBuffer>(8192, sim::NavLimits{config.navigation.stale_after_s});
  auto engine = std::make_unique<SimEngine>(env_.sonar, tracer, env_.terrain,
                                            geo::to_layers(env_.svp), nav, std::move(scene));
  const std::string file = config.file;
  const DaemonConfig cfg = config;
  daemon_ = std::make_unique<Daemon>(io, clock, std::move(config), std::move(engine), nav,
                                     env_.sonar.installation, env_.svp);
  // Everything downstream runs on the sonar's time (local clock + the ZDA offset when set).
  SonarClock& sonar = daemon_->sonar_clock();
  const auto& out = cfg.outputs;
  if (out.kmall_udp.enabled) daemon_->add_output(make_kmall_udp_output(io, out.kmall_udp, sonar, file));
  if (out.all_udp.enabled)
    daemon_->add_output(make_all_udp_output(io, out.all_udp, env_.sonar.installation, file));
  if (out.s7k_server.enabled) {
    const S7kSonarFacts facts{env_.sonar.preset.frequency_hz, env_.sonar.water.temperature_c};
    daemon_->add_output(make_s7k_server_output(io, out.s7k_server, facts, sonar, file));
  }
  if (out.recording.enabled) {
    const std::string& ship = cfg.sonar.ship_name;
    const double water_c = env_.sonar.water.temperature_c;  // the 7610's, as the 7k server's
    if (out.recording.kmall)
      daemon_->add_output(make_recording_output(protocols::kmall_codec(), out.recording, ship, sonar, file));
    if (out.recording.all)
      daemon_->add_output(make_recording_output(protocols::all_codec(), out.recording, ship, sonar, file));
    if (out.recording.s7k)
      daemon_->add_output(make_recording_output(protocols::s7k_codec(), out.recording, ship, sonar,
                                                file, 0, water_c));
  }
  for (std::size_t i = 0; i < cfg.navigation.inputs.size(); ++i)
    daemon_->add_input(make_input(io, sonar, cfg.navigation.inputs[i], *daemon_, file, i));
  if (!cfg.sound_velocity.watch_file.empty())
    svp_watch_ = std::make_unique<SvpFileWatch>(io, sonar, cfg.sound_velocity.watch_file,
                                                cfg.sound_velocity.watch_interval_s, *daemon_);
  kongsberg_ = make_kongsberg_commands(cfg, env_.sonar.installation, *daemon_);
  daemon_->set_kongsberg(kongsberg_.get());
  if (cfg.sound_velocity.udp_listen)
    svp_udp_ = std::make_unique<SvpUdpListener>(io, *cfg.sound_velocity.udp_listen, *daemon_, file,
                                                kongsberg_.get());
  if (cfg.kcontroller.enabled) {
    kcontroller_ = std::make_unique<KControllerServer>(io, cfg.kcontroller, *kongsberg_, file);
    kongsberg_->set_command_port(kcontroller_->port());
  }
}

Mbemud::~Mbemud() {
  daemon_->set_kongsberg(nullptr);  // kongsberg_ goes first
  if (svp_watch_) svp_watch_->stop();
  if (svp_udp_) svp_udp_->stop();
  if (kcontroller_) kcontroller_->stop();
}

void Mbemud::shutdown(std::function<void()> done) {
  if (svp_watch_) svp_watch_->stop();
  if (svp_udp_) svp_udp_->stop();
  if (kcontroller_) kcontroller_->stop();
  daemon_->shutdown(std::move(done));
}

}  // namespace mbemu::daemon
