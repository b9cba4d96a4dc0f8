#pragma once
// mbemud's core: the thin wiring between the daemon's parts, each with one job:
//   PingLoop (ping_loop.hpp)        deadlines -> stale rule -> job -> worker
//   PingWorker (ping_worker.hpp)    computes the job on its thread, posts it back
//   on_done (here)                  output faults, nadir depth, the ping to every Output
//   NavFanout (nav_fanout.hpp)      navigation to the outputs at a bounded rate
//   ClockDiscipline (clock_discipline.hpp)  ZDA/1PPS samples -> slew/step of the sonar clock
//   ControlModel (control_model.hpp)        every run-time control (Modbus, SIGHUP, ...)
//   status.hpp                      counters, the status line and the status log line
// Real-time model (architecture.md): one io_context thread runs every handler here; the ping
// loop fires on absolute deadlines of the sonar clock; each ping is computed on the PingWorker's
// thread from a preallocated job and comes back to the io thread, which applies the output
// faults and hands it to every Output.
// Faults: nav_dropout drops every incoming navigation sample (so navigation goes stale);
// datagram_loss_percent withholds that share of pings from each output (deterministic sequence);
// svp_bias, roll/pitch bias and the swath limits travel to the engine in each job.
// Thread safety: every member function on the io thread, except construction and destruction.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "src/daemon/asio.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/clock_discipline.hpp"
#include "src/daemon/config.hpp"
#include "src/daemon/control.hpp"
#include "src/daemon/control_model.hpp"
#include "src/daemon/nav_fanout.hpp"
#include "src/daemon/ping_loop.hpp"
#include "src/daemon/ping_worker.hpp"
#include "src/daemon/ports.hpp"
#include "src/daemon/status.hpp"
#include "src/daemon/timing.hpp"
#include "src/model/installation.hpp"
#include "src/sim/nav_buffer.hpp"

namespace mbemu::daemon {

class KongsbergCommands;
class ModbusServer;

class Daemon final : public NavSink {
 public:
  using Counters = DaemonCounters;

  /// `clock` is the local clock; the daemon's sonar clock (sonar_clock()) runs on it with the
  /// offset that the clock discipline decides (config.clock). engine computes pings (on the
  /// worker thread); nav is shared with it. Nothing starts before start(). Throws
  /// model::ConfigError when the Modbus port cannot be bound.
  Daemon(boost::asio::io_context& io, Clock& clock, DaemonConfig config,
         std::unique_ptr<PingEngine> engine, std::shared_ptr<sim::NavBuffer> nav,
         model::Installation installation, model::SoundVelocityProfile initial_svp);
  ~Daemon() override;
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  void add_input(std::unique_ptr<NavInput> input);
  void add_output(std::unique_ptr<Output> output);

  /// Announces the installation to the outputs, starts the status timer and, when configured,
  /// pinging (first deadline: now rounded up to the next whole interval of 1 ms).
  void start();
  /// Stops pinging, waits (on the io thread) for the jobs in flight, flushes navigation, closes
  /// the outputs (recordings complete) and the inputs, then calls `done`. Idempotent.
  void shutdown(std::function<void()> done);
  [[nodiscard]] bool shut_down() const noexcept { return shut_down_; }

  /// No ping job in flight: for simulated-time tests that wait for the worker.
  [[nodiscard]] bool idle() const noexcept;

  /// The controls in force, and the one model every control source changes them through.
  [[nodiscard]] ControlState controls() const noexcept { return control_.state(); }
  [[nodiscard]] ControlModel& control() noexcept { return control_; }
  [[nodiscard]] StatusSnapshot status() const;
  void reset_error_counters() noexcept;
  /// A new profile for the sonar, from any source: through the control model
  /// (ControlModel::push_profile), which logs and counts it; used from the next ping.
  void push_svp(model::SoundVelocityProfile profile, ControlSource source,
                const std::string& origin) {
    control_.push_profile(std::move(profile), source, origin);
  }
  void count_svp_rejected() noexcept { ++counters_.svp_rejected; }
  /// Sends the installation and the current profile to every output again, as a sonar does on
  /// request (K-Controller 454, SIS 4 $SMR20): KMALL #IIP/#IOP/#SVP, .all 'U'
  /// (its encoder writes the installation datagram once), 7k 7001/7030/1010.
  void announce();
  /// SIGHUP: applies the controls whose keys changed in the file since it was last loaded
  /// (control_model.hpp), the other run-time settings, and logs what needs a restart.
  void reload(const DaemonConfig& fresh);

  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }
  [[nodiscard]] const TimingStats& timing() const noexcept { return timing_; }
  [[nodiscard]] const DaemonConfig& config() const noexcept { return config_; }
  [[nodiscard]] const std::vector<std::unique_ptr<Output>>& outputs() const noexcept {
    return outputs_;
  }
  [[nodiscard]] const std::vector<std::unique_ptr<NavInput>>& inputs() const noexcept {
    return inputs_;
  }
  [[nodiscard]] const ModbusServer* modbus() const noexcept { return modbus_.get(); }
  /// The K-Controller text handler whose counters the status log line shows (owned by the caller,
  /// outliving the daemon's status timer), or nullptr.
  void set_kongsberg(const KongsbergCommands* commands) noexcept { kongsberg_ = commands; }
  /// Sees every ping handed to the outputs (the web console's feed), on the io thread, after the
  /// outputs; it must be cheap (copy what it needs, format nothing). nullptr: none.
  using PingObserver = std::function<void(const model::Ping&)>;
  void set_ping_observer(PingObserver observer) { ping_observer_ = std::move(observer); }
  /// What the status texts (and the web console's status page) show; its spans point into the
  /// daemon: use it on the io thread, at once.
  [[nodiscard]] StatusView status_view() const;
  /// CPU time the ping worker's thread has used since it started (s); < 0 when unknown.
  [[nodiscard]] double worker_cpu_s() const noexcept;
  /// Hands one receive fan's water column to every output (after its ping: call it once the
  /// ping went out): KMALL #MWC over UDP, .all 'k' over UDP, 7018 to subscribed 7k clients, the
  /// recordings' .kmwcd / .wcd / .s7k. The datagram-loss fault withholds it like a ping.
  void send_water_column(const model::WaterColumn& wc);
  /// The status line (what the console shows and the log prints each interval).
  [[nodiscard]] std::string status_line() const;
  /// The full status log line (the status timer writes it at info level).
  [[nodiscard]] std::string status_log_line() const;

  // NavSink
  void position(const model::PositionSample& fix) override;
  void attitude(const model::AttitudeSample& att) override;
  void heading(model::UtcNs t_utc_ns, double heading_deg) override;
  void clock(const model::ClockSample& clock, const std::string& input_name) override;
  void pps_edge(model::UtcNs t_local_utc_ns, const std::string& input_name) override;
  /// Starts the navigation buffer again (the jumped input's samples no longer order with it).
  void time_jump(const std::string& input_name) override;
  /// 1PPS on the ZDA input sets the offset now (fresh edges paired with ZDA).
  [[nodiscard]] bool pps_in_use() const noexcept { return discipline_ && discipline_->pps_in_use(); }
  /// The clock discipline (clock.source zda), or nullptr (system).
  [[nodiscard]] const ClockDiscipline* clock_discipline() const noexcept { return discipline_.get(); }

  /// The sonar's time (local clock + offset): what pings, datagrams, recordings and inputs use.
  [[nodiscard]] SonarClock& sonar_clock() noexcept { return sonar_clock_; }
  /// Sonar time minus local time (s).
  [[nodiscard]] double clock_offset_s() const noexcept {
    return static_cast<double>(sonar_clock_.offset_ns()) * 1e-9;
  }

 private:
  void on_controls(const ControlState& before, const ControlState& after);
  /// The control model's profile: dated when undated, to the outputs, used from the next ping.
  void on_profile(model::SoundVelocityProfile profile);
  /// navigation.stale_after_s and on_stale (start and SIGHUP) to the buffer and the ping loop.
  void apply_navigation_settings();
  void on_done(PingJob& job);
  void on_status();
  void maybe_finish_shutdown();
  /// ping.realtime_priority: SCHED_FIFO for the io thread (the caller) and the worker.
  void apply_realtime_priority();
  [[nodiscard]] bool withhold_datagram() noexcept;
  /// Applies a clock discipline decision; after a step the timers continue on the new time.
  void apply_clock(const ClockDecision& decision);
  [[nodiscard]] bool nav_refused() noexcept;

  boost::asio::io_context& io_;
  SonarClock sonar_clock_;
  Clock& clock_;  ///< sonar_clock_
  DaemonConfig config_;
  DaemonConfig loaded_file_;  ///< the file as last loaded (SIGHUP applies what changed since)
  std::unique_ptr<PingEngine> engine_;
  std::shared_ptr<sim::NavBuffer> nav_;
  model::Installation installation_;
  std::shared_ptr<const model::SoundVelocityProfile> svp_;
  std::uint64_t svp_version_ = 1;
  Counters counters_;
  TimingStats timing_;
  ControlModel control_;
  std::vector<std::unique_ptr<NavInput>> inputs_;
  std::vector<std::unique_ptr<Output>> outputs_;
  std::unique_ptr<ModbusServer> modbus_;
  const KongsbergCommands* kongsberg_ = nullptr;
  PingObserver ping_observer_;
  std::unique_ptr<PingWorker> worker_;
  std::unique_ptr<PingLoop> ping_loop_;
  std::unique_ptr<NavFanout> fanout_;
  std::unique_ptr<ClockDiscipline> discipline_;  ///< clock.source zda only
  std::string pps_input_;                        ///< the ZDA input's 1PPS ("" = none)
  std::unique_ptr<Timer> status_timer_;
  model::UtcNs status_deadline_utc_ns_ = 0;
  RateMeter rate_;
  double last_depth_m_ = 0.0;
  bool full_attitude_seen_ = false;  ///< an attitude with roll/pitch arrived since start
  model::AttitudeSample last_attitude_;
  std::uint64_t loss_state_ = 0x9E3779B97F4A7C15ULL;
  bool started_ = false;
  bool shutting_down_ = false;
  bool shut_down_ = false;
  /// stdout is a terminal (at construction): status.console_status writes only there, so that
  /// a service's journal or a redirected file gets no carriage-return status lines.
  bool stdout_is_terminal_ = false;
  std::function<void()> shutdown_done_;
};

}  // namespace mbemu::daemon
