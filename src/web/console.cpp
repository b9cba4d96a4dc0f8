#include "src/daemon/asio.hpp"  // first: see its comment

#include "src/web/console.hpp"

#include <algorithm>
#include <chrono>

#include "src/daemon/clock_discipline.hpp"
#include "src/daemon/log.hpp"

namespace mbemu::web {
namespace {

constexpr auto kStatusPeriod = std::chrono::milliseconds(200);

BeamClass beam_class(const model::Sounding& s) noexcept {
  if (!s.valid()) return BeamClass::invalid;
  if (s.detection_type == model::DetectionType::extra) return BeamClass::extra;
  return s.detection_method == model::DetectionMethod::phase ? BeamClass::phase
                                                             : BeamClass::amplitude;
}

}  // namespace

WebServerConfig server_config(const daemon::WebConfig& web) {
  WebServerConfig c;
  c.guard.bind_address = web.bind.address;
  c.guard.port = web.bind.port;
  c.guard.token = web.token;
  return c;
}

WebConsole::WebConsole(boost::asio::io_context& io, daemon::Daemon& daemon,
                       std::shared_ptr<const geo::Terrain> terrain, WebServerConfig config,
                       const std::string& file)
    : io_(io), daemon_(daemon), status_timer_(io) {
  ping_interval_ns_ = model::seconds_to_ns(std::max(0.1, config.update_interval_s));
  server_ = std::make_unique<WebServer>(std::move(config), feed_, *this, std::move(terrain), file);
  daemon_.set_ping_observer([this](const model::Ping& p) { on_ping(p); });
  publish_status();
  schedule_status();
}

WebConsole::~WebConsole() { stop(); }

void WebConsole::stop() {
  if (stopped_) return;
  stopped_ = true;
  *alive_ = false;
  daemon_.set_ping_observer(nullptr);
  status_timer_.cancel();
  server_->stop();
}

void WebConsole::on_ping(const model::Ping& ping) {
  // Decimation: what a person can see; the rest costs one comparison.
  if (ping.t_utc_ns - last_ping_utc_ns_ < ping_interval_ns_ && ping.t_utc_ns >= last_ping_utc_ns_)
    return;
  last_ping_utc_ns_ = ping.t_utc_ns;
  PingSample& p = ping_buffer_;
  p.sequence = daemon_.counters().pings_out;
  p.ping_counter = ping.ping_counter;
  p.t_utc_ns = ping.t_utc_ns;
  p.lat_deg = ping.lat_deg;
  p.lon_deg = ping.lon_deg;
  p.heading_deg = ping.heading_deg;
  p.beams.resize(ping.soundings.size());
  for (std::size_t i = 0; i < ping.soundings.size(); ++i) {
    const model::Sounding& s = ping.soundings[i];
    BeamSample& b = p.beams[i];
    b.across_m = s.y_m;
    b.depth_m = s.z_m - ping.z_water_level_re_ref_m;
    b.delta_lat_deg = s.delta_lat_deg;
    b.delta_lon_deg = s.delta_lon_deg;
    b.quality = s.quality_factor;
    b.beam_class = beam_class(s);
  }
  if (feed_.ping.publish(p))
    ++pings_published_;
  else
    ++feed_.pings_not_published;
}

void WebConsole::publish_status() {
  StatusSample& s = status_buffer_;
  const daemon::StatusView v = daemon_.status_view();
  s.snapshot = v.snapshot;
  s.counters = daemon_.counters();
  s.controls = daemon_.controls();
  s.clock_offset_s = v.clock_offset_s;
  s.pps_configured = v.pps_configured;
  if (v.clock == nullptr) {
    s.clock_source = "system";
    s.clock_set = true;
  } else {
    s.clock_source = v.clock->pps_in_use() ? "zda+pps" : "zda";
    s.clock_set = v.clock->clock_set();
    s.pps_edges = v.clock->counters().pps_edges;
    s.pps_used = v.clock->counters().pps_used;
  }
  // CPU share of the ping worker over the last period.
  const auto now = std::chrono::steady_clock::now();
  const double cpu_s = daemon_.worker_cpu_s();
  if (last_cpu_s_ >= 0.0 && cpu_s >= 0.0) {
    const double wall_s = std::chrono::duration<double>(now - last_cpu_at_).count();
    if (wall_s > 0.0) s.worker_cpu_share = std::clamp((cpu_s - last_cpu_s_) / wall_s, 0.0, 1.0);
  }
  last_cpu_s_ = cpu_s;
  last_cpu_at_ = now;
  s.inputs.resize(v.inputs.size());
  for (std::size_t i = 0; i < v.inputs.size(); ++i) {
    s.inputs[i].name = v.inputs[i]->name();
    s.inputs[i].counters = v.inputs[i]->counters();
  }
  s.outputs.resize(v.outputs.size());
  for (std::size_t i = 0; i < v.outputs.size(); ++i) {
    s.outputs[i].name = v.outputs[i]->name();
    s.outputs[i].counters = v.outputs[i]->counters();
  }
  (void)feed_.status.publish(s);  // the next period publishes again when the reader held it
}

void WebConsole::schedule_status() {
  status_timer_.expires_after(kStatusPeriod);
  status_timer_.async_wait([this, alive = alive_](const boost::system::error_code& ec) {
    if (ec || !*alive) return;
    publish_status();
    schedule_status();
  });
}

void WebConsole::apply(const daemon::ControlChange& change,
                       std::function<void(bool, daemon::ControlState)> done) {
  boost::asio::post(io_, [this, alive = alive_, change, done = std::move(done)] {
    if (!*alive) return;
    const bool applied = daemon_.control().apply(change, daemon::ControlSource::web);
    publish_status();  // the pages see the change at the next update
    done(applied, daemon_.controls());
  });
}

void WebConsole::push_svp(model::SoundVelocityProfile profile, std::function<void()> done) {
  boost::asio::post(io_, [this, alive = alive_, profile = std::move(profile),
                          done = std::move(done)]() mutable {
    if (!*alive) return;
    daemon_.push_svp(std::move(profile), daemon::ControlSource::web, "web console upload");
    publish_status();
    done();
  });
}

void WebConsole::svp_rejected() {
  boost::asio::post(io_, [this, alive = alive_] {
    if (*alive) daemon_.count_svp_rejected();
  });
}

}  // namespace mbemu::web
