#include "src/daemon/daemon.hpp"

#include <pthread.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "src/daemon/log.hpp"
#include "src/daemon/modbus_server.hpp"
#include "src/daemon/realtime.hpp"
#include "src/geo/svp_file.hpp"
#include "src/model/config_error.hpp"

namespace mbemu::daemon {

Daemon::Daemon(boost::asio::io_context& io, Clock& clock, DaemonConfig config,
               std::unique_ptr<PingEngine> engine, std::shared_ptr<sim::NavBuffer> nav,
               model::Installation installation, model::SoundVelocityProfile initial_svp)
    : io_(io), sonar_clock_(clock), clock_(sonar_clock_), config_(std::move(config)),
      loaded_file_(config_), engine_(std::move(engine)), nav_(std::move(nav)),
      installation_(std::move(installation)),
      svp_(std::make_shared<const model::SoundVelocityProfile>(std::move(initial_svp))),
      control_(controls_from_config(config_),
               [this](const ControlState& before, const ControlState& after) {
                 on_controls(before, after);
               },
               [this](model::SoundVelocityProfile p) { on_profile(std::move(p)); }) {
  if (config_.clock.source == ClockSource::zda) {
    for (const InputConfig& in : config_.navigation.inputs)
      if (in.pps == PpsLine::dcd) pps_input_ = in.name;
    discipline_ = std::make_unique<ClockDiscipline>(config_.clock, pps_input_);
  }
  stdout_is_terminal_ = is_terminal(STDOUT_FILENO);
  status_timer_ = clock_.make_timer(io_);
  worker_ = std::make_unique<PingWorker>(
      io_, *engine_, static_cast<std::size_t>(config_.ping.job_slots),
      [this](PingJob& job) { on_done(job); }, [this] { return clock_.now_utc_ns(); });
  ping_loop_ = std::make_unique<PingLoop>(clock_, clock_.make_timer(io_), *worker_, *nav_, control_,
                                          counters_, timing_, [this](PingRequest& r) {
                                            r.svp = svp_;
                                            r.svp_version = svp_version_;
                                          });
  apply_navigation_settings();
  ping_loop_->set_physics_interval_s(engine_->initial_interval_s());
  fanout_ = std::make_unique<NavFanout>(clock_, clock_.make_timer(io_), outputs_, counters_,
                                        config_.outputs.position_rate_hz,
                                        config_.outputs.attitude_rate_hz);
  if (config_.modbus.enabled) {
    // Modbus writes whole register blocks: only what differs from the state in force is its change.
    ModbusServer::Hooks hooks;
    hooks.controls = [this] { return control_.state(); };
    hooks.apply = [this](const ControlState& c) {
      control_.apply(control_diff(control_.state(), c), ControlSource::modbus);
    };
    hooks.status = [this] { return status(); };
    hooks.reset_counters = [this] { reset_error_counters(); };
    modbus_ = std::make_unique<ModbusServer>(io_, config_.modbus, std::move(hooks), config_.file);
  }
}

Daemon::~Daemon() {
  if (worker_) worker_->stop();
}

void Daemon::add_input(std::unique_ptr<NavInput> input) { inputs_.push_back(std::move(input)); }
void Daemon::add_output(std::unique_ptr<Output> output) { outputs_.push_back(std::move(output)); }

bool Daemon::idle() const noexcept { return worker_->in_flight() == 0; }

void Daemon::start() {
  if (started_) return;
  started_ = true;
  const model::UtcNs now = clock_.now_utc_ns();
  // A profile file without a time of its own (CSV) is dated when the sonar takes it into use, as
  // SIS dates a profile it receives; datagrams then never carry the 1970 epoch.
  if (svp_->t_utc_ns == 0) {
    model::SoundVelocityProfile dated = *svp_;
    dated.t_utc_ns = now;
    svp_ = std::make_shared<const model::SoundVelocityProfile>(std::move(dated));
  }
  announce();
  rate_.reset(now, counters_.pings_out);
  status_deadline_utc_ns_ = now + model::seconds_to_ns(config_.status.log_interval_s);
  status_timer_->wait_until(status_deadline_utc_ns_, [this] { on_status(); });
  MBEMU_LOG(LogLevel::info, "mbemud: " << installation_.model_name << " serial "
                                       << installation_.serial_number << ", " << inputs_.size()
                                       << " input(s), " << outputs_.size() << " output(s)"
                                       << (modbus_ ? ", Modbus on port " +
                                                         std::to_string(modbus_->port())
                                                   : std::string()));
  if (config_.ping.realtime_priority > 0) apply_realtime_priority();
  if (control_.state().pinging) ping_loop_->start();
}

void Daemon::apply_realtime_priority() {
  // start() runs on the io thread (the one that runs the io_context).
  const int prio = config_.ping.realtime_priority;
  const std::string io_error = set_realtime_priority(pthread_self(), prio);
  const std::string worker_error = set_realtime_priority(worker_->native_thread(), prio);
  if (io_error.empty() && worker_error.empty()) {
    MBEMU_LOG(LogLevel::info, "mbemud: io and ping threads at SCHED_FIFO priority " << prio);
  } else {
    MBEMU_LOG(LogLevel::warning,
              "mbemud: real-time priority " << prio << " refused ("
                                            << (io_error.empty() ? worker_error : io_error)
                                            << "): running at normal priority");
  }
}

void Daemon::on_controls(const ControlState& before, const ControlState& after) {
  if (!started_ || shutting_down_) return;
  if (!before.pinging && after.pinging) ping_loop_->start();
  if (before.pinging && !after.pinging) ping_loop_->stop();
  if (before.recording != after.recording)
    for (auto& o : outputs_) o->set_recording(after.recording);
}

bool Daemon::withhold_datagram() noexcept {
  const double loss = control_.state().faults.datagram_loss_percent;
  if (loss <= 0.0) return false;
  // xorshift64*: a fixed sequence, so a test run loses the same datagrams every time.
  loss_state_ ^= loss_state_ >> 12;
  loss_state_ ^= loss_state_ << 25;
  loss_state_ ^= loss_state_ >> 27;
  const std::uint64_t r = loss_state_ * 0x2545F4914F6CDD1DULL;
  const double u = static_cast<double>(r >> 11) * (1.0 / 9007199254740992.0);
  return u * 100.0 < loss;
}

void Daemon::on_done(PingJob& job) {
  model::Ping& ping = job.ping;
  timing_.compute.add(job.computed_utc_ns - job.request.deadline_utc_ns);
  if (!job.nav_valid) ++counters_.nav_invalid;
  if (job.request.nav_stale) {
    ping.position_status = std::max<std::uint8_t>(ping.position_status, 1);
    ping.attitude_status = std::max<std::uint8_t>(ping.attitude_status, 1);
    ++counters_.flagged_stale;
  }
  ping_loop_->set_physics_interval_s(job.next_interval_s);
  // Nadir sounding: the valid beam pointing closest to the vertical.
  float best = 1e9F;
  for (const model::Sounding& s : ping.soundings) {
    if (s.valid() && std::abs(s.beam_angle_re_vertical_deg) < best) {
      best = std::abs(s.beam_angle_re_vertical_deg);
      last_depth_m_ = static_cast<double>(s.z_m - ping.z_water_level_re_ref_m);
    }
  }
  fanout_->flush_attitude();  // the attitude up to the ping goes out before it
  for (auto& o : outputs_) {
    if (withhold_datagram()) {
      o->count_injected_loss();
      ++counters_.injected_losses;
    } else {
      o->ping(ping);
    }
  }
  if (ping_observer_) ping_observer_(ping);
  ++counters_.pings_out;
  if (job.has_water_column) {
    // Late (computed after the next ping was due): its water column is dropped and counted; the
    // bathymetry above went out.
    const model::UtcNs late_ns = model::seconds_to_ns(std::max(job.next_interval_s, 1e-3));
    if (job.computed_utc_ns - job.request.deadline_utc_ns > late_ns) {
      ++counters_.water_column_late;
    } else {
      send_water_column(job.water_column);
    }
  }
  const model::UtcNs sent = clock_.now_utc_ns();
  timing_.send_after_compute.add(sent - job.computed_utc_ns);
  timing_.send_after_deadline.add(sent - job.request.deadline_utc_ns);
  worker_->release(&job);
  maybe_finish_shutdown();
}

void Daemon::send_water_column(const model::WaterColumn& wc) {
  for (auto& o : outputs_) {
    if (withhold_datagram()) {
      o->count_injected_loss();
      ++counters_.injected_losses;
    } else {
      o->water_column(wc);
    }
  }
  ++counters_.water_column_out;
}

bool Daemon::nav_refused() noexcept {
  if (shutting_down_) return true;
  if (!control_.state().faults.nav_dropout) return false;
  ++counters_.nav_dropped_fault;
  return true;
}

void Daemon::position(const model::PositionSample& fix) {
  if (nav_refused()) return;
  if (!nav_->push(fix)) {
    ++counters_.nav_out_of_order;
    return;
  }
  ++counters_.positions;
  fanout_->position(fix);
}

void Daemon::attitude(const model::AttitudeSample& att) {
  if (nav_refused()) return;
  // Set before the push: a stream whose first sample shares its stamp with a stand-in pushed
  // just before (HDT then $PSXN,23 of one burst) loses that sample, never the stream.
  full_attitude_seen_ = true;
  if (!nav_->push(att)) {
    ++counters_.nav_out_of_order;
    return;
  }
  ++counters_.attitudes;
  last_attitude_ = att;
  fanout_->attitude(att);
}

void Daemon::heading(model::UtcNs t_utc_ns, double heading_deg) {
  if (nav_refused()) return;
  ++counters_.headings;
  // A full attitude stream carries its own heading; a heading alone stands in only without one.
  // Once one has arrived it stays the source, also across a gap or a restart: a stand-in carries
  // the last roll/pitch. (Stand-ins pushed first, at the stamp of each burst's $PSXN,23, made the
  // buffer drop every $PSXN,23 as not newer; the first one stamped 6 ms after its HDT then gave
  // a pitch rate of the whole change from the stand-ins' 0 over those 6 ms.)
  if (full_attitude_seen_) return;
  model::AttitudeSample a = last_attitude_;
  a.t_utc_ns = t_utc_ns;
  a.heading_deg = heading_deg;
  if (!nav_->push(a)) ++counters_.nav_out_of_order;
}

void Daemon::apply_navigation_settings() {
  // The one rule of usable navigation (sim::nav_usability) takes its limits from the buffer,
  // which the sonar reads too; the ping loop only decides what a stale deadline does.
  nav_->set_limits(sim::NavLimits{config_.navigation.stale_after_s});
  ping_loop_->set_on_stale(config_.navigation.on_stale);
}

void Daemon::time_jump(const std::string& input_name) {
  if (shutting_down_) return;
  ++counters_.nav_restarts;
  nav_->clear();
  MBEMU_LOG(LogLevel::info, "navigation restarts: the time of input " << input_name << " jumped");
}

void Daemon::clock(const model::ClockSample& c, const std::string& input_name) {
  MBEMU_LOG(LogLevel::debug, "clock message from " << input_name << ": stated "
                                                   << model::to_iso8601(c.t_utc_ns) << ", arrived "
                                                   << model::to_iso8601(c.t_received_utc_ns));
  const ClockConfig& k = config_.clock;
  if (shutting_down_ || !discipline_ || (!k.zda_input.empty() && k.zda_input != input_name)) {
    ++counters_.zda_ignored;
    return;
  }
  // The arrival was stamped on the sonar clock in this same handler: remove the offset to get
  // the local time, so the estimate does not feed back on itself.
  const model::UtcNs arrival_local_ns = c.t_received_utc_ns - sonar_clock_.offset_ns();
  apply_clock(discipline_->zda(c.t_utc_ns, arrival_local_ns, sonar_clock_.offset_ns()));
  // The outputs log the message as the sonar used it: arrival on the (adjusted) sonar time.
  model::ClockSample out = c;
  out.t_received_utc_ns = arrival_local_ns + sonar_clock_.offset_ns();
  out.pps_in_use = discipline_->pps_in_use();
  for (auto& o : outputs_) o->clock(out);
}

void Daemon::pps_edge(model::UtcNs t_local_utc_ns, const std::string& input_name) {
  if (shutting_down_ || !discipline_ || pps_input_.empty() || input_name != pps_input_) return;
  discipline_->edge(t_local_utc_ns);
}

void Daemon::apply_clock(const ClockDecision& d) {
  if (d.action == ClockAction::none) return;
  const std::int64_t delta_ns = d.offset_ns - sonar_clock_.offset_ns();
  sonar_clock_.set_offset_ns(d.offset_ns);
  if (d.action == ClockAction::slew) return;
  MBEMU_LOG(LogLevel::info, "clock: sonar time stepped by " << model::seconds_between(0, delta_ns)
                                                            << " s to local + "
                                                            << clock_offset_s() << " s ("
                                                            << (pps_in_use() ? "ZDA and 1PPS" : "ZDA")
                                                            << ")");
  // Timers armed before the step would fire at the old local instants: re-arm them on the new
  // time. The status grid moves with the step; the ping grid is kept (its next point on the new
  // time), never restarted.
  rate_.shift(delta_ns);
  if (started_ && !shutting_down_) {
    status_deadline_utc_ns_ += delta_ns;
    status_timer_->wait_until(status_deadline_utc_ns_, [this] { on_status(); });
    ping_loop_->realign();
    fanout_->rearm();
  }
}

StatusSnapshot Daemon::status() const {
  StatusSnapshot s;
  s.ping_count = counters_.pings_out;
  s.ping_rate_hz = rate_.rate_hz();
  const sim::NavCheck nav = nav_->check(clock_.now_utc_ns());
  s.nav_age_s = nav.age_s;
  s.nav_seen = s.nav_age_s >= 0.0;
  s.nav_stale = navigation_stale(nav);
  s.last_depth_m = last_depth_m_;
  s.pinging = control_.state().pinging && !shutting_down_;
  s.fault_active = any_fault(control_.state().faults);
  s.missed_pings = counters_.missed;
  add_io_totals(s, inputs_, outputs_, modbus_.get());
  s.svp_loads = static_cast<std::uint32_t>(counters_.svp_loads);
  return s;
}

StatusView Daemon::status_view() const {
  StatusView v;
  v.snapshot = status();
  v.counters = &counters_;
  v.clock = discipline_.get();
  v.pps_configured = !pps_input_.empty();
  v.clock_offset_s = clock_offset_s();
  v.inputs = inputs_;
  v.outputs = outputs_;
  v.modbus = modbus_.get();
  v.kongsberg = kongsberg_;
  v.control = &control_;
  return v;
}

double Daemon::worker_cpu_s() const noexcept {
  clockid_t id{};
  if (pthread_getcpuclockid(worker_->native_thread(), &id) != 0) return -1.0;
  timespec ts{};
  if (clock_gettime(id, &ts) != 0) return -1.0;
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

std::string Daemon::status_line() const { return format_status_line(status_view()); }
std::string Daemon::status_log_line() const { return format_status_log(status_view()); }

void Daemon::reset_error_counters() noexcept {
  counters_.missed = 0;
  counters_.overruns = 0;
  counters_.skipped_stale = 0;
  counters_.flagged_stale = 0;
  counters_.nav_invalid = 0;
  counters_.nav_out_of_order = 0;
  counters_.svp_rejected = 0;
  counters_.water_column_late = 0;
  MBEMU_LOG(LogLevel::info, "controls: daemon error counters reset");
}

void Daemon::on_profile(model::SoundVelocityProfile profile) {
  if (profile.t_utc_ns == 0) profile.t_utc_ns = clock_.now_utc_ns();  // dated when taken into use
  svp_ = std::make_shared<const model::SoundVelocityProfile>(std::move(profile));
  ++svp_version_;
  ++counters_.svp_loads;
  for (auto& o : outputs_) o->svp(*svp_);
}

void Daemon::announce() {
  for (auto& o : outputs_) {
    o->installation(installation_);
    o->svp(*svp_);
  }
}

void Daemon::reload(const DaemonConfig& fresh) {
  ++counters_.reloads;
  // Controls: only the keys changed in the file since it was last loaded (a Modbus-set value
  // survives a reload that did not touch its key).
  control_.apply(reload_change(loaded_file_, fresh), ControlSource::sighup);
  std::string restart;
  if (fresh.ping.job_slots != config_.ping.job_slots) restart += " ping.job_slots";
  if (fresh.ping.realtime_priority != config_.ping.realtime_priority)
    restart += " ping.realtime_priority";
  config_.ping.interval_s = fresh.ping.interval_s;
  config_.ping.max_rate_hz = fresh.ping.max_rate_hz;
  config_.ping.start_pinging = fresh.ping.start_pinging;
  config_.sonar.max_angle_port_deg = fresh.sonar.max_angle_port_deg;
  config_.sonar.max_angle_stbd_deg = fresh.sonar.max_angle_stbd_deg;
  config_.faults = fresh.faults;
  config_.navigation.stale_after_s = fresh.navigation.stale_after_s;
  config_.navigation.on_stale = fresh.navigation.on_stale;
  apply_navigation_settings();
  config_.status = fresh.status;
  LogLevel level = LogLevel::info;
  if (parse_log_level(fresh.status.log_level, level)) set_log_level(level);
  if (!fresh.sound_velocity.profile_file.empty()) {
    try {
      push_svp(geo::load_svp(fresh.sound_velocity.profile_file), ControlSource::sighup,
               fresh.sound_velocity.profile_file);
    } catch (const model::ConfigError& e) {
      ++counters_.svp_rejected;
      MBEMU_LOG(LogLevel::error, "reload: " << e.what() << " (the previous profile stays)");
    }
  }
  if (!(fresh.terrain == config_.terrain)) restart += " terrain";
  if (!(fresh.scene == config_.scene)) restart += " scene";
  SonarConfig a = fresh.sonar;
  SonarConfig b = config_.sonar;
  a.max_angle_port_deg = b.max_angle_port_deg = 0.0;
  a.max_angle_stbd_deg = b.max_angle_stbd_deg = 0.0;
  if (!(a == b)) restart += " sonar";
  if (!(fresh.navigation.inputs == config_.navigation.inputs)) restart += " navigation.inputs";
  if (!(fresh.outputs == config_.outputs)) restart += " outputs";
  if (!(fresh.modbus == config_.modbus)) restart += " modbus";
  if (!(fresh.kcontroller == config_.kcontroller)) restart += " kcontroller";
  WebConfig wa = fresh.web;
  WebConfig wb = config_.web;
  wa.line = wb.line = 0;
  if (!(wa == wb)) restart += " web";
  ClockConfig ka = fresh.clock;
  ClockConfig kb = config_.clock;
  ka.line = kb.line = 0;
  if (!(ka == kb)) restart += " clock";
  if (fresh.sound_velocity.watch_file != config_.sound_velocity.watch_file ||
      !(fresh.sound_velocity.udp_listen == config_.sound_velocity.udp_listen))
    restart += " sound_velocity (watch/udp)";
  loaded_file_ = fresh;
  MBEMU_LOG(LogLevel::info, "reload: applied the changed controls (ping rate/interval, swath, "
                            "faults), stale settings, status"
                                << (restart.empty() ? std::string()
                                                    : "; changed but need a restart:" + restart));
}

void Daemon::on_status() {
  const model::UtcNs now = clock_.now_utc_ns();
  rate_.update(now, counters_.pings_out);
  if (discipline_ && !pps_input_.empty()) discipline_->check_pps_fresh(sonar_clock_.base().now_utc_ns());
  if (log_enabled(LogLevel::info)) log_write(LogLevel::info, status_log_line());
  if (config_.status.console_status && stdout_is_terminal_) {
    std::printf("\r\033[K%s", status_line().c_str());
    std::fflush(stdout);
  }
  status_deadline_utc_ns_ += model::seconds_to_ns(config_.status.log_interval_s);
  if (status_deadline_utc_ns_ <= now)  // woke very late: keep the grid, skip what passed
    status_deadline_utc_ns_ = now + model::seconds_to_ns(config_.status.log_interval_s);
  if (!shutting_down_) status_timer_->wait_until(status_deadline_utc_ns_, [this] { on_status(); });
}

void Daemon::shutdown(std::function<void()> done) {
  if (shut_down_) {
    if (done) done();
    return;
  }
  if (shutting_down_) {
    // A second request: keep the first callback, chain this one.
    auto first = std::move(shutdown_done_);
    shutdown_done_ = [first = std::move(first), done = std::move(done)] {
      if (first) first();
      if (done) done();
    };
    return;
  }
  shutting_down_ = true;
  shutdown_done_ = std::move(done);
  ping_loop_->stop();
  status_timer_->cancel();
  if (modbus_) modbus_->close();
  for (auto& in : inputs_) in->close();
  MBEMU_LOG(LogLevel::info, "mbemud: stopping (" << worker_->in_flight() << " ping(s) in flight)");
  maybe_finish_shutdown();
}

void Daemon::maybe_finish_shutdown() {
  if (!shutting_down_ || shut_down_ || worker_->in_flight() != 0) return;
  fanout_->close();
  for (auto& o : outputs_) o->close();
  worker_->stop();
  shut_down_ = true;
  if (config_.status.console_status && stdout_is_terminal_) {
    std::printf("\r\033[K%s\n", status_line().c_str());
    std::fflush(stdout);
  }
  MBEMU_LOG(LogLevel::info, "mbemud: stopped after " << counters_.pings_out << " pings; "
                                                     << counters_.missed << " missed");
  auto done = std::move(shutdown_done_);
  shutdown_done_ = nullptr;
  if (done) done();
}

}  // namespace mbemu::daemon
