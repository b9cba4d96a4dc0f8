#include "src/daemon/daemon.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "src/daemon/log.hpp"
#include "src/daemon/modbus_server.hpp"
#include "src/daemon/realtime.hpp"
#include "src/geo/svp_file.hpp"
#include "src/model/config_error.hpp"

namespace mbemu::daemon {
namespace {

constexpr std::size_t kAttitudeBatch = 1024;
// 1PPS: a ZDA arriving within this long after a trusted edge names that edge's second; an edge
// is trusted when it comes a whole number of seconds (within the tolerance) after the newest
// trusted edge, or 1 s after the edge before it when there is no recent trusted one; with no
// trusted edge for kPpsStaleNs the clock falls back to ZDA alone.
constexpr model::UtcNs kPpsPairWindowNs = model::kNsPerSecond;
constexpr model::UtcNs kPpsGridToleranceNs = 20'000'000;
constexpr model::UtcNs kPpsStaleNs = 2 * model::kNsPerSecond;

ControlState controls_from(const DaemonConfig& c, bool pinging) {
  ControlState s;
  s.pinging = pinging;
  s.max_rate_hz = c.ping.max_rate_hz;
  s.fixed_interval_s = c.ping.interval_s;
  s.max_angle_port_deg = c.sonar.max_angle_port_deg;
  s.max_angle_stbd_deg = c.sonar.max_angle_stbd_deg;
  s.faults = c.faults;
  return s;
}

bool any_fault(const FaultConfig& f) noexcept {
  return f.nav_dropout || f.svp_bias_m_s != 0.0 || f.roll_bias_deg != 0.0 ||
         f.pitch_bias_deg != 0.0 || f.datagram_loss_percent > 0.0;
}

}  // namespace

Daemon::Daemon(boost::asio::io_context& io, Clock& clock, DaemonConfig config,
               std::unique_ptr<PingEngine> engine, std::shared_ptr<sim::NavBuffer> nav,
               model::Installation installation, model::SoundVelocityProfile initial_svp)
    : io_(io), sonar_clock_(clock), clock_(sonar_clock_), config_(std::move(config)), engine_(std::move(engine)),
      nav_(std::move(nav)), installation_(std::move(installation)),
      svp_(std::make_shared<const model::SoundVelocityProfile>(std::move(initial_svp))),
      controls_(controls_from(config_, config_.ping.start_pinging)) {
  attitude_batch_.reserve(kAttitudeBatch);
  zda_offsets_ns_.reserve(static_cast<std::size_t>(config_.clock.window));
  if (config_.clock.source == ClockSource::zda)
    for (const InputConfig& in : config_.navigation.inputs)
      if (in.pps == PpsLine::dcd) pps_input_ = in.name;
  physics_interval_s_ = engine_->initial_interval_s();
  ping_timer_ = clock_.make_timer(io_);
  status_timer_ = clock_.make_timer(io_);
  worker_ = std::make_unique<PingWorker>(
      io_, *engine_, static_cast<std::size_t>(config_.ping.job_slots),
      [this](PingJob& job) { on_done(job); }, [this] { return clock_.now_utc_ns(); });
  if (config_.modbus.enabled) {
    ModbusServer::Hooks hooks;
    hooks.controls = [this] { return controls_; };
    hooks.apply = [this](const ControlState& c) { apply_controls(c); };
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
  last_status_utc_ns_ = now;
  status_deadline_utc_ns_ = now + model::seconds_to_ns(config_.status.log_interval_s);
  status_timer_->wait_until(status_deadline_utc_ns_, [this] { on_status(); });
  MBEMU_LOG(LogLevel::info, "mbemud: " << installation_.model_name << " serial "
                                       << installation_.serial_number << ", " << inputs_.size()
                                       << " input(s), " << outputs_.size() << " output(s)"
                                       << (modbus_ ? ", Modbus on port " +
                                                         std::to_string(modbus_->port())
                                                   : std::string()));
  if (config_.ping.realtime_priority > 0) apply_realtime_priority();
  if (controls_.pinging) start_pinging();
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

void Daemon::start_pinging() {
  if (shutting_down_ || scheduler_.running()) return;
  constexpr model::UtcNs kMs = 1'000'000;
  const model::UtcNs now = clock_.now_utc_ns();
  const model::UtcNs first = (now / kMs + 1) * kMs;
  scheduler_.start(first);
  ping_timer_->wait_until(first, [this] { on_deadline(); });
}

double Daemon::nav_age_s(model::UtcNs t_utc_ns) const {
  const model::UtcNs pos = nav_->position_newest_utc_ns();
  const model::UtcNs att = nav_->attitude_newest_utc_ns();
  // Two samples of each are needed to interpolate (NavBuffer does not use a single sample).
  if (nav_->position_count() < 2 || nav_->attitude_count() < 2) return -1.0;
  // A sample stamped after t (an input clock slightly ahead of ours) is fresh, not stale.
  return std::max(0.0, model::seconds_between(std::min(pos, att), t_utc_ns));
}

void Daemon::on_deadline() {
  const model::UtcNs now = clock_.now_utc_ns();
  const double interval_s = choose_interval_s(
      IntervalPolicy{controls_.fixed_interval_s, controls_.max_rate_hz}, physics_interval_s_);
  const ScheduleTick tick = scheduler_.fire(now, interval_s);
  ++counters_.deadlines;
  counters_.missed += tick.missed;
  timing_.wake_jitter.add(tick.lateness_ns);
  ping_timer_->wait_until(scheduler_.deadline_utc_ns(), [this] { on_deadline(); });

  const double age_s = nav_age_s(tick.ping_utc_ns);
  const bool stale = age_s < 0.0 || age_s > config_.navigation.stale_after_s;
  if (stale != nav_stale_ || counters_.deadlines == 1) {
    // Logged on transitions only (and at the first deadline), never per ping.
    if (stale)
      MBEMU_LOG(LogLevel::warning,
                "navigation stale (" << (age_s < 0.0 ? std::string("no samples yet")
                                                     : "age " + std::to_string(age_s) + " s")
                                     << "): "
                                     << (config_.navigation.on_stale == OnStale::stop
                                             ? "pinging paused"
                                             : "pinging with flagged quality"));
    else if (counters_.deadlines > 1)
      MBEMU_LOG(LogLevel::info, "navigation back (age " << age_s << " s)");
  }
  nav_stale_ = stale;
  if (nav_stale_ && config_.navigation.on_stale == OnStale::stop) {
    ++counters_.skipped_stale;
    return;
  }
  PingJob* job = worker_->acquire();
  if (job == nullptr) {
    ++counters_.overruns;
    return;
  }
  job->request.sequence = sequence_++;
  job->request.t_utc_ns = tick.ping_utc_ns;
  job->request.deadline_utc_ns = tick.ping_utc_ns;
  job->request.controls = controls_;
  job->request.nav_stale = nav_stale_;
  job->request.svp = svp_;
  job->request.svp_version = svp_version_;
  worker_->submit(job);
  ++counters_.pings_submitted;
}

bool Daemon::withhold_datagram() noexcept {
  const double loss = controls_.faults.datagram_loss_percent;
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
  if (std::isfinite(job.next_interval_s) && job.next_interval_s > 0.0)
    physics_interval_s_ = job.next_interval_s;
  // Nadir sounding: the valid beam pointing closest to the vertical.
  float best = 1e9F;
  for (const model::Sounding& s : ping.soundings) {
    if (s.valid() && std::abs(s.beam_angle_re_vertical_deg) < best) {
      best = std::abs(s.beam_angle_re_vertical_deg);
      last_depth_m_ = static_cast<double>(s.z_m - ping.z_water_level_re_ref_m);
    }
  }
  flush_attitude();
  for (auto& o : outputs_) {
    if (withhold_datagram()) {
      o->count_injected_loss();
      ++counters_.injected_losses;
    } else {
      o->ping(ping);
    }
  }
  ++counters_.pings_out;
  const model::UtcNs sent = clock_.now_utc_ns();
  timing_.send_after_compute.add(sent - job.computed_utc_ns);
  timing_.send_after_deadline.add(sent - job.request.deadline_utc_ns);
  worker_->release(&job);
  maybe_finish_shutdown();
}

void Daemon::flush_attitude() {
  if (attitude_batch_.empty()) return;
  for (auto& o : outputs_) o->attitude(attitude_batch_);
  attitude_batch_.clear();
}

void Daemon::position(const model::PositionSample& fix) {
  if (shutting_down_) return;
  if (controls_.faults.nav_dropout) {
    ++counters_.nav_dropped_fault;
    return;
  }
  if (!nav_->push(fix)) {
    ++counters_.nav_out_of_order;
    return;
  }
  ++counters_.positions;
  for (auto& o : outputs_) o->position(fix);
}

void Daemon::attitude(const model::AttitudeSample& att) {
  if (shutting_down_) return;
  if (controls_.faults.nav_dropout) {
    ++counters_.nav_dropped_fault;
    return;
  }
  if (!nav_->push(att)) {
    ++counters_.nav_out_of_order;
    return;
  }
  ++counters_.attitudes;
  newest_attitude_full_utc_ns_ = att.t_utc_ns;
  last_attitude_ = att;
  if (attitude_batch_.size() == attitude_batch_.capacity()) flush_attitude();
  attitude_batch_.push_back(att);
}

void Daemon::heading(model::UtcNs t_utc_ns, double heading_deg) {
  if (shutting_down_) return;
  if (controls_.faults.nav_dropout) {
    ++counters_.nav_dropped_fault;
    return;
  }
  ++counters_.headings;
  // A full attitude stream carries its own heading; a heading alone stands in only without one.
  if (newest_attitude_full_utc_ns_ != 0 &&
      model::seconds_between(newest_attitude_full_utc_ns_, t_utc_ns) <=
          config_.navigation.stale_after_s)
    return;
  model::AttitudeSample a = last_attitude_;
  a.t_utc_ns = t_utc_ns;
  a.heading_deg = heading_deg;
  if (!nav_->push(a)) ++counters_.nav_out_of_order;
}

void Daemon::clock(const model::ClockSample& c, const std::string& input_name) {
  MBEMU_LOG(LogLevel::debug, "clock message from " << input_name << ": stated "
                                                   << model::to_iso8601(c.t_utc_ns) << ", arrived "
                                                   << model::to_iso8601(c.t_received_utc_ns));
  const ClockConfig& k = config_.clock;
  if (shutting_down_ || k.source != ClockSource::zda ||
      (!k.zda_input.empty() && k.zda_input != input_name)) {
    ++counters_.zda_ignored;
    return;
  }
  // The arrival was stamped on the sonar clock in this same handler: remove the offset to get
  // the local time, so the estimate does not feed back on itself.
  const std::int64_t offset_now_ns = sonar_clock_.offset_ns();
  const model::UtcNs arrival_local_ns = c.t_received_utc_ns - offset_now_ns;
  std::int64_t raw_ns = c.t_utc_ns - arrival_local_ns;
  if (!pps_input_.empty()) {
    check_pps_fresh(arrival_local_ns);
    const model::UtcNs after_edge_ns = arrival_local_ns - pps_trusted_local_ns_;
    if (pps_have_trusted_ && !pps_trusted_used_ && after_edge_ns >= 0 &&
        after_edge_ns < kPpsPairWindowNs) {
      // The edge marked the start of the second this ZDA names: the offset is exact but for the
      // edge's stamping latency (which, like a ZDA's delay, only makes it smaller).
      pps_trusted_used_ = true;
      ++counters_.pps_used;
      const model::UtcNs named_ns = c.t_utc_ns - c.t_utc_ns % model::kNsPerSecond;
      raw_ns = named_ns - pps_trusted_local_ns_;
      if (!pps_in_use_) set_pps_in_use(true, "edges paired with ZDA");
    } else if (pps_in_use_) {
      // 1PPS runs but this ZDA has no trusted edge of its own (missed, or off the grid): its
      // own arrival would pull the clock back by its delay, so the clock stays as it is.
      ++counters_.zda_unpaired;
      model::ClockSample out = c;
      out.pps_in_use = true;
      for (auto& o : outputs_) o->clock(out);
      return;
    }
  }
  ++counters_.zda_used;
  const auto window = static_cast<std::size_t>(k.window);
  if (zda_offsets_ns_.size() < window) {
    zda_offsets_ns_.push_back(raw_ns);
  } else {
    zda_offsets_ns_[zda_next_] = raw_ns;
    zda_next_ = (zda_next_ + 1) % window;
  }
  // Delay in transit and the truncation of the stated time only make an offset smaller: the
  // largest of the window is the least disturbed.
  const std::int64_t estimate_ns = *std::max_element(zda_offsets_ns_.begin(), zda_offsets_ns_.end());
  const std::int64_t diff_ns = estimate_ns - offset_now_ns;
  if (!clock_set_ || std::abs(model::seconds_between(0, diff_ns)) > k.max_step_s) {
    clock_set_ = true;
    last_clock_adjust_local_ns_ = arrival_local_ns;
    set_clock_offset(estimate_ns, true);
  } else {
    const double elapsed_s = std::max(0.0, model::seconds_between(last_clock_adjust_local_ns_,
                                                                  arrival_local_ns));
    last_clock_adjust_local_ns_ = arrival_local_ns;
    const std::int64_t max_change_ns = model::seconds_to_ns(elapsed_s * k.slew_rate_ppm * 1e-6);
    set_clock_offset(offset_now_ns + std::clamp(diff_ns, -max_change_ns, max_change_ns), false);
  }
  // The outputs log the message as the sonar used it: arrival on the adjusted sonar time.
  model::ClockSample out = c;
  out.t_received_utc_ns = arrival_local_ns + sonar_clock_.offset_ns();
  out.pps_in_use = pps_in_use_;
  for (auto& o : outputs_) o->clock(out);
}

void Daemon::pps_edge(model::UtcNs t_local_utc_ns, const std::string& input_name) {
  if (shutting_down_ || pps_input_.empty() || input_name != pps_input_) return;
  ++counters_.pps_edges;
  // A pulse is trusted when it keeps the 1 s grid: a glitch on the line is never paired with a
  // ZDA, and a missed pulse costs nothing (the next one is 2 s after the trusted one).
  const bool recent = pps_have_trusted_ &&
                      t_local_utc_ns - pps_trusted_local_ns_ <= kPpsStaleNs + kPpsGridToleranceNs;
  bool trusted = false;
  if (recent || pps_have_edge_) {
    const model::UtcNs since_ns =
        t_local_utc_ns - (recent ? pps_trusted_local_ns_ : pps_edge_local_ns_);
    const model::UtcNs seconds = (since_ns + model::kNsPerSecond / 2) / model::kNsPerSecond;
    trusted = seconds >= 1 && (recent || seconds == 1) &&
              std::abs(since_ns - seconds * model::kNsPerSecond) <= kPpsGridToleranceNs;
  }
  pps_have_edge_ = true;
  pps_edge_local_ns_ = t_local_utc_ns;
  if (!trusted) {
    ++counters_.pps_off_grid;
    return;
  }
  pps_have_trusted_ = true;
  pps_trusted_local_ns_ = t_local_utc_ns;
  pps_trusted_used_ = false;
}

void Daemon::check_pps_fresh(model::UtcNs now_local_ns) {
  if (pps_in_use_ && now_local_ns - pps_trusted_local_ns_ > kPpsStaleNs)
    set_pps_in_use(false, "no edge for 2 s");
}

void Daemon::set_pps_in_use(bool in_use, const char* why) {
  pps_in_use_ = in_use;
  // The window holds offsets of one kind only: from edges, or from ZDA arrivals.
  zda_offsets_ns_.clear();
  zda_next_ = 0;
  if (in_use)
    MBEMU_LOG(LogLevel::info, "clock: 1PPS on " << pps_input_ << " in use (" << why
                                                << "): the offset comes from the edges");
  else
    MBEMU_LOG(LogLevel::warning, "clock: 1PPS on " << pps_input_ << " lost (" << why
                                                   << "): ZDA alone sets the clock");
}

void Daemon::set_clock_offset(std::int64_t offset_ns, bool step) {
  const std::int64_t delta_ns = offset_ns - sonar_clock_.offset_ns();
  sonar_clock_.set_offset_ns(offset_ns);
  if (!step) return;
  ++counters_.clock_steps;
  MBEMU_LOG(LogLevel::info, "clock: sonar time stepped by " << model::seconds_between(0, delta_ns)
                                                            << " s to local + "
                                                            << clock_offset_s() << " s ("
                                                            << (pps_in_use_ ? "ZDA and 1PPS" : "ZDA")
                                                            << ")");
  // Timers armed before the step would fire at the old local instants: re-arm them on the new
  // time. The ping grid restarts from the stepped time.
  last_status_utc_ns_ += delta_ns;
  if (started_ && !shutting_down_) {
    status_deadline_utc_ns_ =
        clock_.now_utc_ns() + model::seconds_to_ns(config_.status.log_interval_s);
    status_timer_->wait_until(status_deadline_utc_ns_, [this] { on_status(); });
    if (scheduler_.running()) {
      ping_timer_->cancel();
      scheduler_.stop();
      start_pinging();
    }
  }
}

void Daemon::apply_controls(const ControlState& c) {
  const bool was = controls_.pinging;
  if (std::abs(c.max_angle_port_deg - controls_.max_angle_port_deg) > 1e-9 ||
      std::abs(c.max_angle_stbd_deg - controls_.max_angle_stbd_deg) > 1e-9 ||
      std::abs(c.max_rate_hz - controls_.max_rate_hz) > 1e-9 ||
      std::abs(c.fixed_interval_s - controls_.fixed_interval_s) > 1e-9 ||
      !(c.faults == controls_.faults) || c.pinging != was) {
    MBEMU_LOG(LogLevel::info,
              "controls: pinging " << (c.pinging ? "on" : "off") << ", max rate " << c.max_rate_hz
                                   << " Hz, interval " << c.fixed_interval_s << " s, swath "
                                   << c.max_angle_port_deg << "/" << c.max_angle_stbd_deg
                                   << " deg, faults: nav dropout " << c.faults.nav_dropout
                                   << ", svp bias " << c.faults.svp_bias_m_s << " m/s, roll bias "
                                   << c.faults.roll_bias_deg << " deg, pitch bias "
                                   << c.faults.pitch_bias_deg << " deg, loss "
                                   << c.faults.datagram_loss_percent << " %");
  }
  controls_ = c;
  if (!was && c.pinging) start_pinging();
  if (was && !c.pinging) {
    ping_timer_->cancel();
    scheduler_.stop();
  }
}

StatusSnapshot Daemon::status() const {
  StatusSnapshot s;
  s.ping_count = counters_.pings_out;
  s.ping_rate_hz = measured_rate_hz_;
  s.nav_age_s = nav_age_s(clock_.now_utc_ns());
  s.nav_seen = s.nav_age_s >= 0.0;
  s.nav_stale = !s.nav_seen || s.nav_age_s > config_.navigation.stale_after_s;
  s.last_depth_m = last_depth_m_;
  s.pinging = controls_.pinging && !shutting_down_;
  s.fault_active = any_fault(controls_.faults);
  s.missed_pings = counters_.missed;
  for (const auto& in : inputs_) s.input_rejected += in->counters().rejected;
  for (const auto& o : outputs_) {
    const OutputCounters oc = o->counters();
    s.output_dropped += oc.dropped;
    s.s7k_clients += oc.clients;
  }
  if (modbus_) s.control_rejected = modbus_->counters().writes_refused + modbus_->counters().bad_frames;
  s.svp_loads = static_cast<std::uint32_t>(counters_.svp_loads);
  return s;
}

void Daemon::reset_error_counters() noexcept {
  counters_.missed = 0;
  counters_.overruns = 0;
  counters_.skipped_stale = 0;
  counters_.flagged_stale = 0;
  counters_.nav_invalid = 0;
  counters_.nav_out_of_order = 0;
  counters_.svp_rejected = 0;
  MBEMU_LOG(LogLevel::info, "controls: daemon error counters reset");
}

void Daemon::set_svp(model::SoundVelocityProfile profile, const std::string& source) {
  const std::size_t n = profile.points.size();
  const double bottom_m = n > 0 ? profile.points.back().depth_m : 0.0;
  const double surface_m_s = n > 0 ? profile.points.front().speed_m_s : 0.0;
  if (profile.t_utc_ns == 0) profile.t_utc_ns = clock_.now_utc_ns();  // dated when taken into use
  svp_ = std::make_shared<const model::SoundVelocityProfile>(std::move(profile));
  ++svp_version_;
  ++counters_.svp_loads;
  for (auto& o : outputs_) o->svp(*svp_);
  MBEMU_LOG(LogLevel::info, "sound velocity profile from " << source << ": " << n
                                                           << " points to " << bottom_m
                                                           << " m, surface " << surface_m_s
                                                           << " m/s; used from the next ping");
}

void Daemon::announce() {
  for (auto& o : outputs_) {
    o->installation(installation_);
    o->svp(*svp_);
  }
}

void Daemon::reload(const DaemonConfig& fresh) {
  ++counters_.reloads;
  ControlState c = controls_from(fresh, controls_.pinging);
  apply_controls(c);
  config_.ping = fresh.ping;
  config_.sonar.max_angle_port_deg = fresh.sonar.max_angle_port_deg;
  config_.sonar.max_angle_stbd_deg = fresh.sonar.max_angle_stbd_deg;
  config_.faults = fresh.faults;
  config_.navigation.stale_after_s = fresh.navigation.stale_after_s;
  config_.navigation.on_stale = fresh.navigation.on_stale;
  config_.status = fresh.status;
  LogLevel level = LogLevel::info;
  if (parse_log_level(fresh.status.log_level, level)) set_log_level(level);
  if (!fresh.sound_velocity.profile_file.empty()) {
    try {
      set_svp(geo::load_svp(fresh.sound_velocity.profile_file),
              fresh.sound_velocity.profile_file + " (reload)");
    } catch (const model::ConfigError& e) {
      ++counters_.svp_rejected;
      MBEMU_LOG(LogLevel::error, "reload: " << e.what() << " (the previous profile stays)");
    }
  }
  std::string restart;
  if (!(fresh.terrain == config_.terrain)) restart += " terrain";
  SonarConfig a = fresh.sonar;
  SonarConfig b = config_.sonar;
  a.max_angle_port_deg = b.max_angle_port_deg = 0.0;
  a.max_angle_stbd_deg = b.max_angle_stbd_deg = 0.0;
  if (!(a == b)) restart += " sonar";
  if (!(fresh.navigation.inputs == config_.navigation.inputs)) restart += " navigation.inputs";
  if (!(fresh.outputs == config_.outputs)) restart += " outputs";
  if (!(fresh.modbus == config_.modbus)) restart += " modbus";
  if (!(fresh.kcontroller == config_.kcontroller)) restart += " kcontroller";
  ClockConfig ka = fresh.clock;
  ClockConfig kb = config_.clock;
  ka.line = kb.line = 0;
  if (!(ka == kb)) restart += " clock";
  if (fresh.sound_velocity.watch_file != config_.sound_velocity.watch_file ||
      !(fresh.sound_velocity.udp_listen == config_.sound_velocity.udp_listen))
    restart += " sound_velocity (watch/udp)";
  MBEMU_LOG(LogLevel::info, "reload: applied ping, swath, faults, stale settings, status"
                                << (restart.empty() ? std::string()
                                                    : "; changed but need a restart:" + restart));
}

std::string Daemon::status_line() const {
  const StatusSnapshot s = status();
  std::ostringstream os;
  os << std::fixed << std::setprecision(1);
  os << (s.pinging ? "pinging" : "stopped") << " | pings " << s.ping_count << " ("
     << s.ping_rate_hz << " Hz) | nav ";
  if (!s.nav_seen)
    os << "none";
  else
    os << std::setprecision(2) << s.nav_age_s << " s" << (s.nav_stale ? " STALE" : "")
       << std::setprecision(1);
  os << " | depth " << s.last_depth_m << " m";
  if (config_.clock.source == ClockSource::system)
    os << " | clock system";
  else if (!clock_set_)
    os << " | clock zda (none yet)";
  else
    os << " | clock " << (pps_in_use_ ? "zda+pps " : "zda ") << std::showpos
       << std::setprecision(3) << clock_offset_s() << " s" << std::noshowpos
       << std::setprecision(1);
  if (s.missed_pings || counters_.overruns || counters_.skipped_stale)
    os << " | missed " << s.missed_pings << " overrun " << counters_.overruns << " stale "
       << counters_.skipped_stale;
  for (const auto& o : outputs_) {
    const OutputCounters oc = o->counters();
    os << " | " << o->name() << ' ' << oc.sent;
    if (oc.dropped) os << " (-" << oc.dropped << ")";
    if (oc.clients) os << " [" << oc.clients << " cl]";
  }
  if (s.fault_active) os << " | FAULT";
  return os.str();
}

void Daemon::on_status() {
  const model::UtcNs now = clock_.now_utc_ns();
  const double dt_s = model::seconds_between(last_status_utc_ns_, now);
  if (dt_s > 0.0)
    measured_rate_hz_ = static_cast<double>(counters_.pings_out - pings_at_last_status_) / dt_s;
  pings_at_last_status_ = counters_.pings_out;
  last_status_utc_ns_ = now;
  if (!controls_.pinging) flush_attitude();
  if (!pps_input_.empty()) check_pps_fresh(sonar_clock_.base().now_utc_ns());

  if (log_enabled(LogLevel::info)) {
    std::ostringstream os;
    os << "status: " << status_line() << " | submitted " << counters_.pings_submitted
       << " nav_invalid " << counters_.nav_invalid << " flagged " << counters_.flagged_stale
       << " | zda " << counters_.zda_used << " used, " << counters_.zda_ignored << " ignored, "
       << counters_.clock_steps << " steps";
    if (!pps_input_.empty())
      os << ", pps " << counters_.pps_edges << " edges (" << counters_.pps_off_grid
         << " off grid), " << counters_.pps_used << " used, " << counters_.zda_unpaired
         << " zda unpaired";
    for (const auto& in : inputs_) {
      const InputCounters ic = in->counters();
      os << " | in " << in->name() << (ic.connected ? "" : " (disconnected)") << ": "
         << ic.accepted << " ok, " << ic.rejected << " rejected";
      for (const NamedCount& r : ic.rejected_by_reason) os << ' ' << r.name << '=' << r.count;
    }
    for (const auto& o : outputs_) {
      const OutputCounters oc = o->counters();
      os << " | out " << o->name() << ": " << oc.sent << " sent, " << oc.dropped << " dropped, "
         << oc.bytes << " B";
      if (oc.clients) os << ", " << oc.clients << " clients";
      if (!oc.detail.empty()) os << ", " << oc.detail;
    }
    if (modbus_) {
      const auto& m = modbus_->counters();
      os << " | modbus: " << modbus_->clients() << " clients, " << m.requests << " requests, "
         << m.writes_refused << " refused, " << m.bad_frames << " bad frames";
    }
    log_write(LogLevel::info, os.str());
  }
  if (config_.status.console_status) {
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
  ping_timer_->cancel();
  status_timer_->cancel();
  scheduler_.stop();
  if (modbus_) modbus_->close();
  for (auto& in : inputs_) in->close();
  MBEMU_LOG(LogLevel::info, "mbemud: stopping (" << worker_->in_flight() << " ping(s) in flight)");
  maybe_finish_shutdown();
}

void Daemon::maybe_finish_shutdown() {
  if (!shutting_down_ || shut_down_ || worker_->in_flight() != 0) return;
  flush_attitude();
  for (auto& o : outputs_) o->close();
  worker_->stop();
  shut_down_ = true;
  if (config_.status.console_status) {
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
