#include "src/daemon/sim_engine.hpp"

#include "src/daemon/log.hpp"
#include "src/geo/svp_file.hpp"

namespace mbemu::daemon {

SimEngine::SimEngine(sim::SonarConfig config, std::shared_ptr<const core::Tracer> tracer,
                     std::shared_ptr<const geo::Terrain> terrain, core::SvpLayers true_svp,
                     std::shared_ptr<const sim::NavBuffer> nav,
                     std::shared_ptr<SceneControl> scene)
    : base_(std::move(config)), tracer_(std::move(tracer)), terrain_(std::move(terrain)),
      true_svp_(std::move(true_svp)), nav_(std::move(nav)), scene_(std::move(scene)) {
  sonar_ = std::make_unique<sim::Sonar>(base_, tracer_, terrain_, true_svp_);
}

double SimEngine::initial_interval_s() const noexcept { return sonar_->next_ping_interval_s(); }

void SimEngine::rebuild(double roll_bias_deg, double pitch_bias_deg) noexcept {
  try {
    sim::SonarConfig c = base_;
    c.errors.roll_deg.bias += roll_bias_deg;
    c.errors.pitch_deg.bias += pitch_bias_deg;
    auto s = std::make_unique<sim::Sonar>(std::move(c), tracer_, terrain_, true_svp_);
    if (have_sonar_svp_) s->set_sonar_svp(sonar_svp_);
    sonar_ = std::move(s);
    roll_bias_deg_ = roll_bias_deg;
    pitch_bias_deg_ = pitch_bias_deg;
  } catch (const std::exception& e) {
    MBEMU_LOG(LogLevel::error, "sonar: attitude bias not applied: " << e.what());
    roll_bias_deg_ = roll_bias_deg;  // do not retry every ping
    pitch_bias_deg_ = pitch_bias_deg;
  }
}

void SimEngine::compute(PingJob& job) noexcept {
  const PingRequest& r = job.request;
  const FaultConfig& f = r.controls.faults;
  if (scene_) {
    scene_->request(r.controls.objects);
    if (auto t = scene_->take_ready()) {  // objects shown, hidden or moved: swap the scene in
      tracer_ = std::move(t);
      rebuild(roll_bias_deg_, pitch_bias_deg_);
    }
  }
  if (f.roll_bias_deg != roll_bias_deg_ || f.pitch_bias_deg != pitch_bias_deg_)
    rebuild(f.roll_bias_deg, f.pitch_bias_deg);
  if (r.svp && (r.svp_version != svp_version_ || f.svp_bias_m_s != svp_bias_m_s_)) {
    try {
      model::SoundVelocityProfile p = *r.svp;
      for (auto& pt : p.points) pt.speed_m_s += f.svp_bias_m_s;
      sonar_svp_ = geo::to_layers(p);
      have_sonar_svp_ = true;
      sonar_->set_sonar_svp(sonar_svp_);
    } catch (const std::exception& e) {
      MBEMU_LOG(LogLevel::error, "sonar: profile not applied: " << e.what());
    }
    svp_version_ = r.svp_version;
    svp_bias_m_s_ = f.svp_bias_m_s;
  }
  const bool want_wc = r.controls.water_column;
  const sim::PingStatus st =
      sonar_->ping(r.t_utc_ns, *nav_, job.ping, want_wc ? &job.water_column : nullptr);
  job.nav_valid = st == sim::PingStatus::ok;
  job.has_water_column = want_wc && job.nav_valid && !job.water_column.beams.empty();
  apply_swath_limit(job.ping, r.controls.max_angle_port_deg, r.controls.max_angle_stbd_deg);
  job.next_interval_s = sonar_->next_ping_interval_s();
}

void apply_swath_limit(model::Ping& ping, double max_port_deg, double max_stbd_deg) noexcept {
  if (max_port_deg <= 0.0 && max_stbd_deg <= 0.0) return;
  for (model::Sounding& s : ping.soundings) {
    const double a = static_cast<double>(s.beam_angle_re_vertical_deg);
    const bool out = (max_port_deg > 0.0 && a < -max_port_deg) ||
                     (max_stbd_deg > 0.0 && a > max_stbd_deg);
    if (out && s.invalid_reason == model::InvalidReason::none) {
      s.invalid_reason = model::InvalidReason::out_of_range;
      s.detection_type = model::DetectionType::rejected;
    }
  }
  if (max_port_deg > 0.0)
    ping.max_coverage_port_deg = std::min(ping.max_coverage_port_deg, static_cast<float>(max_port_deg));
  if (max_stbd_deg > 0.0)
    ping.max_coverage_stbd_deg = std::min(ping.max_coverage_stbd_deg, static_cast<float>(max_stbd_deg));
}

}  // namespace mbemu::daemon
