#pragma once
// mbemud's core: the ping loop and the wiring of inputs -> navigation buffer -> sonar -> outputs,
// the run-time controls (Modbus, SIGHUP), status counters and the console status line.
//
// Real-time model (architecture.md): one io_context thread runs every handler here; the ping
// scheduler fires on absolute deadlines of the injected Clock; each ping is computed on the
// PingWorker's thread from a preallocated job and comes back to the io thread, which applies the
// output faults and hands it to every Output. Navigation is checked for staleness at each
// deadline: with on_stale = stop the ping is skipped (counted), with flag it is computed and its
// position/attitude status set nonzero.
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
#include "src/daemon/config.hpp"
#include "src/daemon/control.hpp"
#include "src/daemon/ping_worker.hpp"
#include "src/daemon/ports.hpp"
#include "src/daemon/scheduler.hpp"
#include "src/daemon/timing.hpp"
#include "src/model/installation.hpp"
#include "src/sim/nav_buffer.hpp"

namespace mbemu::daemon {

class ModbusServer;

class Daemon final : public NavSink {
 public:
  struct Counters {
    std::uint64_t deadlines = 0;       ///< scheduler firings while pinging
    std::uint64_t pings_submitted = 0;
    std::uint64_t pings_out = 0;       ///< pings handed to the outputs
    std::uint64_t missed = 0;          ///< deadlines skipped because the loop woke too late
    std::uint64_t overruns = 0;        ///< deadlines with every job still in flight
    std::uint64_t skipped_stale = 0;   ///< deadlines not pinged: navigation stale (on_stale stop)
    std::uint64_t flagged_stale = 0;   ///< pings sent with flagged navigation (on_stale flag)
    std::uint64_t nav_invalid = 0;     ///< pings the engine computed without usable navigation
    std::uint64_t nav_dropped_fault = 0;  ///< samples dropped by the nav_dropout fault
    std::uint64_t nav_out_of_order = 0;   ///< samples not newer than the newest held
    std::uint64_t positions = 0;
    std::uint64_t attitudes = 0;
    std::uint64_t headings = 0;
    std::uint64_t svp_loads = 0;
    std::uint64_t svp_rejected = 0;
    std::uint64_t injected_losses = 0;
    std::uint64_t reloads = 0;
    std::uint64_t zda_used = 0;        ///< clock messages used for the sonar clock
    std::uint64_t zda_ignored = 0;     ///< clock messages not used (source system, other input)
    std::uint64_t clock_steps = 0;     ///< sonar clock steps (the first setting included)
    std::uint64_t pps_edges = 0;       ///< 1PPS edges seen on the ZDA input
    std::uint64_t pps_off_grid = 0;    ///< edges off the 1 s grid (+-20 ms): not used
    std::uint64_t pps_used = 0;        ///< ZDA paired with an edge (offset from the edge)
    std::uint64_t zda_unpaired = 0;    ///< ZDA without its edge while 1PPS runs (not used)
  };

  /// `clock` is the local clock; the daemon's sonar clock (sonar_clock()) runs on it with the
  /// offset that config.clock estimates. engine computes pings (on the worker thread); nav is
  /// shared with it. Nothing starts before
  /// start(). Throws model::ConfigError when the Modbus port cannot be bound.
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
  /// Stops pinging, waits (on the io thread) for the jobs in flight, flushes attitude, closes
  /// the outputs (recordings complete) and the inputs, then calls `done`. Idempotent.
  void shutdown(std::function<void()> done);
  [[nodiscard]] bool shut_down() const noexcept { return shut_down_; }

  /// No ping job in flight: for simulated-time tests that wait for the worker.
  [[nodiscard]] bool idle() const noexcept;

  [[nodiscard]] ControlState controls() const noexcept { return controls_; }
  void apply_controls(const ControlState& c);
  [[nodiscard]] StatusSnapshot status() const;
  void reset_error_counters() noexcept;
  /// A new profile for the sonar (file watch, UDP, SIGHUP). `source` names it in the log.
  void set_svp(model::SoundVelocityProfile profile, const std::string& source);
  void count_svp_rejected() noexcept { ++counters_.svp_rejected; }
  /// Sends the installation and the current profile to every output again, as a sonar does on
  /// request (K-Controller 454, SIS 4 $SMR20): KMALL #IIP/#IOP/#SVP, .all 'U'
  /// (its encoder writes the installation datagram once), 7k 7001/7030/1010.
  void announce();
  /// Applies what can change at run time from a freshly read configuration (SIGHUP) and logs
  /// what needs a restart.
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
  /// The status line (what the console shows and the log prints each interval).
  [[nodiscard]] std::string status_line() const;

  // NavSink
  void position(const model::PositionSample& fix) override;
  void attitude(const model::AttitudeSample& att) override;
  void heading(model::UtcNs t_utc_ns, double heading_deg) override;
  void clock(const model::ClockSample& clock, const std::string& input_name) override;
  void pps_edge(model::UtcNs t_local_utc_ns, const std::string& input_name) override;
  /// 1PPS on the ZDA input sets the offset now (fresh edges paired with ZDA).
  [[nodiscard]] bool pps_in_use() const noexcept { return pps_in_use_; }

  /// The sonar's time (local clock + offset): what pings, datagrams, recordings and inputs use.
  [[nodiscard]] SonarClock& sonar_clock() noexcept { return sonar_clock_; }
  /// Sonar time minus local time (s).
  [[nodiscard]] double clock_offset_s() const noexcept {
    return static_cast<double>(sonar_clock_.offset_ns()) * 1e-9;
  }

 private:
  void start_pinging();
  void on_deadline();
  void on_done(PingJob& job);
  void on_status();
  void flush_attitude();
  void maybe_finish_shutdown();
  [[nodiscard]] double nav_age_s(model::UtcNs t_utc_ns) const;
  /// ping.realtime_priority: SCHED_FIFO for the io thread (the caller) and the worker.
  void apply_realtime_priority();
  [[nodiscard]] bool withhold_datagram() noexcept;
  void set_clock_offset(std::int64_t offset_ns, bool step);
  /// Falls back to ZDA alone when the newest trusted edge is older than kPpsStale (logged).
  void check_pps_fresh(model::UtcNs now_local_ns);
  void set_pps_in_use(bool in_use, const char* why);

  boost::asio::io_context& io_;
  SonarClock sonar_clock_;
  Clock& clock_;  ///< sonar_clock_
  DaemonConfig config_;
  std::unique_ptr<PingEngine> engine_;
  std::shared_ptr<sim::NavBuffer> nav_;
  model::Installation installation_;
  std::shared_ptr<const model::SoundVelocityProfile> svp_;
  std::uint64_t svp_version_ = 1;
  ControlState controls_;
  std::vector<std::unique_ptr<NavInput>> inputs_;
  std::vector<std::unique_ptr<Output>> outputs_;
  std::unique_ptr<ModbusServer> modbus_;
  std::unique_ptr<PingWorker> worker_;
  std::unique_ptr<Timer> ping_timer_;
  std::unique_ptr<Timer> status_timer_;
  PingScheduler scheduler_;
  double physics_interval_s_ = 1.0;
  std::uint64_t sequence_ = 0;
  model::UtcNs status_deadline_utc_ns_ = 0;
  std::uint64_t pings_at_last_status_ = 0;
  model::UtcNs last_status_utc_ns_ = 0;
  double measured_rate_hz_ = 0.0;
  double last_depth_m_ = 0.0;
  bool nav_stale_ = false;
  model::UtcNs newest_attitude_full_utc_ns_ = 0;  ///< newest attitude with roll/pitch
  model::AttitudeSample last_attitude_;
  std::vector<model::AttitudeSample> attitude_batch_;  ///< capacity reserved at construction
  std::uint64_t loss_state_ = 0x9E3779B97F4A7C15ULL;
  std::vector<std::int64_t> zda_offsets_ns_;  ///< ring of the last clock.window offsets
  std::size_t zda_next_ = 0;
  bool clock_set_ = false;
  model::UtcNs last_clock_adjust_local_ns_ = 0;
  // 1PPS on the ZDA input (config: navigation.inputs[].pps, checked to be clock.zda_input).
  std::string pps_input_;                  ///< "" = no 1PPS configured
  model::UtcNs pps_edge_local_ns_ = 0;     ///< newest edge, trusted or not (local time)
  bool pps_have_edge_ = false;
  model::UtcNs pps_trusted_local_ns_ = 0;  ///< newest trusted edge (on the 1 s grid)
  bool pps_have_trusted_ = false;
  bool pps_trusted_used_ = false;          ///< it was paired with a ZDA already
  bool pps_in_use_ = false;
  Counters counters_;
  TimingStats timing_;
  bool started_ = false;
  bool shutting_down_ = false;
  bool shut_down_ = false;
  std::function<void()> shutdown_done_;
};

}  // namespace mbemu::daemon
