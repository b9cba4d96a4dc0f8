#pragma once
// The PingEngine over sim::Sonar: the simulated multibeam computing each ping on the worker
// thread from the shared navigation buffer, the terrain and the sound velocity profiles.
// Per job it applies what the controls ask: a new operator profile or a wrong-SVP bias
// (the sonar's own profile: the operator's cast plus svp_bias_m_s; the true water stays the
// configured profile), an attitude bias (the sonar is rebuilt with the bias added to its
// attitude error model: allocation only when the bias changes), and the swath limits (beams
// pointing beyond max_angle_port/stbd_deg are reported invalid, out_of_range).
// Objects on the seabed (with a SceneControl): each job's ControlState::objects is handed to the
// scene control, which builds a new scene off the ping path; a scene it has ready is swapped in
// before the ping (the sonar is rebuilt with it: allocation only when the objects change).
// Thread safety: compute() on one thread (the worker); construction on any.

#include <memory>

#include "src/daemon/ping_worker.hpp"
#include "src/daemon/scene_control.hpp"
#include "src/geo/terrain.hpp"
#include "src/sim/sonar.hpp"

namespace mbemu::daemon {

class SimEngine final : public PingEngine {
 public:
  /// Throws what sim::Sonar's constructor throws (model::ConfigError for a bad preset).
  SimEngine(sim::SonarConfig config, std::shared_ptr<const core::Tracer> tracer,
            std::shared_ptr<const geo::Terrain> terrain, core::SvpLayers true_svp,
            std::shared_ptr<const sim::NavBuffer> nav,
            std::shared_ptr<SceneControl> scene = nullptr);
  void compute(PingJob& job) noexcept override;
  [[nodiscard]] double initial_interval_s() const noexcept override;
  [[nodiscard]] const sim::Sonar& sonar() const noexcept { return *sonar_; }

 private:
  void rebuild(double roll_bias_deg, double pitch_bias_deg) noexcept;

  sim::SonarConfig base_;
  std::shared_ptr<const core::Tracer> tracer_;
  std::shared_ptr<const geo::Terrain> terrain_;
  core::SvpLayers true_svp_;
  std::shared_ptr<const sim::NavBuffer> nav_;
  std::shared_ptr<SceneControl> scene_;  // null: no objects
  std::unique_ptr<sim::Sonar> sonar_;
  std::uint64_t svp_version_ = 0;
  double svp_bias_m_s_ = 0.0;
  double roll_bias_deg_ = 0.0;
  double pitch_bias_deg_ = 0.0;
  core::SvpLayers sonar_svp_;  ///< what the sonar was last given (rebuilds reuse it)
  bool have_sonar_svp_ = false;
};

/// Marks soundings beyond the swath limits invalid (0 = no limit on that side). Port angles are
/// negative (beam angles re vertical, starboard positive).
void apply_swath_limit(model::Ping& ping, double max_port_deg, double max_stbd_deg) noexcept;

}  // namespace mbemu::daemon
