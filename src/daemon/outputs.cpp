#include "src/daemon/outputs.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <variant>
#include <vector>

#include "protocols/swath_reference.hpp"
#include "protocols/synthesis.hpp"
#include "protocols/all/udp_sender.hpp"
#include "protocols/kmall/encoder.hpp"
#include "protocols/kmall/file_writer.hpp"
#include "protocols/kmall/format.hpp"
#include "protocols/kmall/udp_sender.hpp"
#include "protocols/kmall/water_column.hpp"
#include "protocols/s7k/records.hpp"
#include "protocols/s7k/server.hpp"
#include "protocols/s7k/water_column.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/recording_writer.hpp"
#include "src/model/config_error.hpp"

namespace mbemu::daemon {
namespace {

using model::ConfigError;

/// Rethrows a ConfigError of the protocols library under our configuration key.
template <typename F>
auto with_key(const std::string& file, const std::string& section, F&& make) {
  try {
    return make();
  } catch (const ConfigError& e) {
    throw ConfigError(file, 0, section + (e.key().empty() ? "" : "." + e.key()), e.what());
  } catch (const std::exception& e) {
    throw ConfigError(file, 0, section, e.what());
  }
}

/// The profile's temperature at `depth_m` (its nearest point that has one), else
/// `water_temperature_c` (NaN when neither is known).
double temperature_at_c(const model::SoundVelocityProfile& svp, double depth_m,
                        double water_temperature_c) noexcept {
  double best_c = water_temperature_c;
  double best_dz_m = std::numeric_limits<double>::infinity();
  for (const model::SvpPoint& pt : svp.points) {
    if (pt.temperature_c == 0.0) continue;  // the model's "unset"
    const double dz_m = std::abs(pt.depth_m - depth_m);
    if (dz_m < best_dz_m) {
      best_dz_m = dz_m;
      best_c = pt.temperature_c;
    }
  }
  return best_c;
}

/// 7610 (the 7k server's and the .s7k recording's): the sound speed at the transducer the ping
/// was steered with, and the water temperature there (the profile's, else the configured water's).
model::SurfaceSoundSpeed surface_sound_speed_of(const model::Ping& p,
                                                const model::SoundVelocityProfile& svp,
                                                double water_temperature_c) noexcept {
  model::SurfaceSoundSpeed ss;
  ss.t_utc_ns = p.t_utc_ns;
  ss.speed_m_s = static_cast<double>(p.sound_speed_at_tx_m_s);
  ss.temperature_c = temperature_at_c(svp, p.tx_transducer_depth_m, water_temperature_c);
  return ss;
}

// ---- KMALL over UDP -------------------------------------------------------------------------
class KmallUdpOutput final : public Output {
 public:
  KmallUdpOutput(boost::asio::io_context& io, const protocols::kmall::UdpSenderConfig& c,
                 Clock& clock, double installation_interval_s,
                 protocols::kmall::Revision revision)
      : sender_(io, c), clock_(clock), timer_(clock.make_timer(io)),
        interval_ns_(model::seconds_to_ns(installation_interval_s)), revision_(revision) {
    buf_.reserve(1 << 16);
    settings_.tx_sectors.resize(1);
  }
  ~KmallUdpOutput() override { timer_->cancel(); }
  [[nodiscard]] const std::string& name() const noexcept override { return name_; }
  /// At start and on request: #IIP, and #IOP once a ping has told the runtime settings.
  void installation(const model::Installation& inst) override {
    inst_ = inst;
    id_ = protocols::kmall::identity_of(inst);
    send_installation();
    if (interval_ns_ > 0 && !periodic_) {
      periodic_ = true;
      next_utc_ns_ = clock_.now_utc_ns() + interval_ns_;
      timer_->wait_until(next_utc_ns_, [this] { on_interval(); });
    }
  }
  void ping(const model::Ping& p) override {
    // A runtime setting changed (or the first ping): the listeners get #IIP and #IOP again.
    if (keep_settings(p)) send_installation();
    buf_.clear();
    protocols::kmall::encode_mrz(swaths_.refer(p), buf_, revision_);
    (void)sender_.send(buf_);
  }
  void position(const model::PositionSample& f) override {
    buf_.clear();
    protocols::kmall::encode_spo(f, id_, buf_);
    (void)sender_.send(buf_);
  }
  void attitude(std::span<const model::AttitudeSample> s) override {
    while (!s.empty()) {
      const std::size_t n = std::min(s.size(), protocols::kmall::kMaxSkmSamples);
      buf_.clear();
      protocols::kmall::encode_skm(s.first(n), id_, buf_);
      (void)sender_.send(buf_);
      s = s.subspan(n);
    }
  }
  void svp(const model::SoundVelocityProfile& p) override {
    buf_.clear();
    protocols::kmall::encode_svp(p, id_, buf_);
    (void)sender_.send(buf_);
  }
  void clock(const model::ClockSample& c) override {
    buf_.clear();
    protocols::kmall::encode_scl(c, id_, buf_);
    (void)sender_.send(buf_);
  }
  /// One #MWC per receive fan; above 64 000 bytes the sender partitions it (EMdgmMpartition).
  void water_column(const model::WaterColumn& wc) override {
    wc_buf_.clear();
    protocols::kmall::encode_mwc(wc, wc_buf_, revision_);
    (void)sender_.send(wc_buf_);
  }
  void count_injected_loss() noexcept override { ++injected_; }
  [[nodiscard]] OutputCounters counters() const override {
    const auto& s = sender_.stats();
    OutputCounters c;
    c.sent = s.datagrams_sent;
    c.dropped = s.dropped_would_block + s.dropped_error + s.dropped_oversize + injected_;
    c.bytes = s.bytes_sent;
    return c;
  }
  void close() noexcept override {
    closed_ = true;
    timer_->cancel();
  }

 private:
  void send_installation() {
    const model::UtcNs now = clock_.now_utc_ns();
    buf_.clear();
    protocols::kmall::encode_iip(inst_, now, buf_, revision_);
    (void)sender_.send(buf_);
    if (!have_settings_) return;
    buf_.clear();
    protocols::kmall::encode_iop(settings_, now, buf_);
    (void)sender_.send(buf_);
  }
  void on_interval() {
    if (closed_) return;
    send_installation();
    next_utc_ns_ += interval_ns_;  // absolute deadlines; a late wake skips to the next one
    const model::UtcNs now = clock_.now_utc_ns();
    if (next_utc_ns_ <= now) next_utc_ns_ = now + interval_ns_;
    timer_->wait_until(next_utc_ns_, [this] { on_interval(); });
  }
  /// Copies what #IOP reports from a ping; true when it differs from what was kept (or none
  /// was). Ping rate and sound speed at the transducer follow the water, not the operator, so
  /// they are reported but do not count as a change.
  bool keep_settings(const model::Ping& p) noexcept {
    const float f_hz = p.tx_sectors.empty() ? 0.0F : p.tx_sectors.front().centre_frequency_hz;
    const bool changed = !have_settings_ ||
                         p.max_coverage_port_deg != settings_.max_coverage_port_deg ||
                         p.max_coverage_stbd_deg != settings_.max_coverage_stbd_deg ||
                         p.min_depth_m != settings_.min_depth_m ||
                         p.max_depth_m != settings_.max_depth_m ||
                         p.depth_mode != settings_.depth_mode ||
                         f_hz != settings_.tx_sectors.front().centre_frequency_hz;
    settings_.system_id = p.system_id;
    settings_.model_number = p.model_number;
    settings_.max_coverage_port_deg = p.max_coverage_port_deg;
    settings_.max_coverage_stbd_deg = p.max_coverage_stbd_deg;
    settings_.min_depth_m = p.min_depth_m;
    settings_.max_depth_m = p.max_depth_m;
    settings_.depth_mode = p.depth_mode;
    settings_.ping_rate_hz = p.ping_rate_hz;
    settings_.absorption_db_per_km = p.absorption_db_per_km;
    settings_.sound_speed_at_tx_m_s = p.sound_speed_at_tx_m_s;
    settings_.tx_sectors.front().centre_frequency_hz = f_hz;
    have_settings_ = true;
    return changed;
  }

  std::string name_ = "kmall_udp";
  protocols::kmall::UdpSender sender_;
  Clock& clock_;
  std::unique_ptr<Timer> timer_;
  std::int64_t interval_ns_;
  model::UtcNs next_utc_ns_ = 0;
  bool periodic_ = false;
  bool closed_ = false;
  model::Installation inst_;
  model::Ping settings_;  ///< the runtime settings of the newest ping (one tx sector, no beams)
  bool have_settings_ = false;
  protocols::kmall::Revision revision_;
  protocols::kmall::Identity id_;
  protocols::SwathReferencer swaths_;  // later swaths of a ping re its first, as a PU sends them
  std::vector<std::uint8_t> buf_;
  std::vector<std::uint8_t> wc_buf_;   // the #MWC (its own buffer: it is far bigger than the rest)
  std::uint64_t injected_ = 0;
};

// ---- .all over UDP --------------------------------------------------------------------------
class AllUdpOutput final : public Output {
 public:
  AllUdpOutput(boost::asio::io_context& io, const protocols::UdpDestination& destination,
               const model::Installation& inst)
      : sender_(io, destination, inst) {}
  [[nodiscard]] const std::string& name() const noexcept override { return name_; }
  void installation(const model::Installation& inst) override { send_as(inst); }
  void ping(const model::Ping& p) override { send_as(p); }
  void position(const model::PositionSample& f) override { send_as(f); }
  void attitude(std::span<const model::AttitudeSample> s) override {
    if (!std::holds_alternative<protocols::AttitudeBlock>(rec_)) rec_ = protocols::AttitudeBlock{};
    auto& block = std::get<protocols::AttitudeBlock>(rec_);
    block.assign(s.begin(), s.end());  // keeps its capacity
    sender_.send(rec_);
  }
  void svp(const model::SoundVelocityProfile& p) override { send_as(p); }
  void clock(const model::ClockSample& c) override { send_as(c); }
  /// The 'k' datagrams of the fan, each within a UDP payload.
  void water_column(const model::WaterColumn& wc) override {
    std::get<model::WaterColumn>(wc_rec_) = wc;  // its own record: vectors keep their capacity
    sender_.send(wc_rec_);
  }
  void count_injected_loss() noexcept override { ++injected_; }
  [[nodiscard]] OutputCounters counters() const override {
    const auto& s = sender_.stats();
    OutputCounters c;
    c.sent = s.datagrams_sent;
    c.dropped = s.datagrams_dropped + injected_;
    c.bytes = s.bytes_sent;
    return c;
  }
  void close() noexcept override {
    try {
      sender_.finish();
    } catch (...) {
    }
  }

 private:
  /// Copies a value into the reused record (vector members keep their capacity) and sends it.
  template <typename T>
  void send_as(const T& v) {
    if (auto* held = std::get_if<T>(&rec_)) {
      *held = v;
    } else {
      rec_ = v;
    }
    sender_.send(rec_);
  }
  std::string name_ = "all_udp";
  protocols::all::UdpSender sender_;
  protocols::Record rec_;
  protocols::Record wc_rec_{model::WaterColumn{}};
  std::uint64_t injected_ = 0;
};

// ---- 7k server ------------------------------------------------------------------------------
class S7kServerOutput final : public Output {
 public:
  S7kServerOutput(boost::asio::io_context& io, protocols::s7k::ServerOptions options,
                  const S7kSonarFacts& sonar, bool altitude, const S7kWaterColumnConfig& water_column,
                  Clock& clock)
      : server_(io, with_clock(std::move(options), clock), latest_.provider()),
        clock_(clock),
        sonar_(sonar),
        altitude_(altitude),
        water_column_(water_column) {
    server_.start();
    buf_.reserve(1 << 16);
  }
  [[nodiscard]] const std::string& name() const noexcept override { return name_; }
  [[nodiscard]] std::uint16_t port() const noexcept { return server_.port(); }
  void installation(const model::Installation& inst) override {
    inst_ = inst;
    src_.device_id = protocols::s7k::device_id_for_model(inst.model_number);
    server_.set_source(src_.device_id, src_.enumerator);
    const model::UtcNs t = clock_.now_utc_ns();
    buf_.clear();
    protocols::s7k::encode_configuration(buf_, inst_, t, src_);
    out();
    buf_.clear();
    protocols::s7k::encode_installation(buf_, inst_, static_cast<float>(sonar_.frequency_hz), t, src_);
    out();
  }
  void ping(const model::Ping& p) override {
    buf_.clear();
    protocols::s7k::encode_sonar_settings(buf_, p, src_);
    out();
    buf_.clear();
    protocols::s7k::encode_beam_geometry(buf_, p, src_);
    out();
    buf_.clear();
    protocols::s7k::encode_raw_detection(buf_, p, src_);
    out();
    const model::SurfaceSoundSpeed ss = surface_sound_speed_of(p, svp_, sonar_.water_temperature_c);
    buf_.clear();
    protocols::s7k::encode_surface_sound_speed(buf_, ss, src_);
    out();
    // 1008: the transducer's depth below the water surface, as measured (not corrected).
    protocols::s7k::Depth d;
    d.t_utc_ns = p.t_utc_ns;
    d.depth_m = p.tx_transducer_depth_m;
    buf_.clear();
    protocols::s7k::encode_depth(buf_, d, src_);
    out();
    if (altitude_) publish_altitude(p);
  }
  void position(const model::PositionSample& f) override {
    buf_.clear();
    protocols::s7k::encode_position(buf_, f, src_);
    out();
    buf_.clear();
    protocols::s7k::encode_navigation(buf_, f, last_heading_deg_, src_);  // 1015
    out();
  }
  void attitude(std::span<const model::AttitudeSample> s) override {
    if (!s.empty()) {
      // 1012 and 1013 carry the newest sample, for clients that subscribe to those instead of 1016.
      const model::AttitudeSample& newest = s.back();
      buf_.clear();
      protocols::s7k::encode_roll_pitch_heave(buf_, newest, src_);
      out();
      if (std::isfinite(newest.heading_deg)) {  // TSS1 and PSXN-less feeds carry no heading
        last_heading_deg_ = newest.heading_deg;
        buf_.clear();
        protocols::s7k::encode_heading(buf_, newest, src_);
        out();
      }
    }
    while (!s.empty()) {
      std::size_t n = protocols::s7k::max_attitude_samples(s);
      if (n == 0) n = 1;
      buf_.clear();
      protocols::s7k::encode_attitude(buf_, s.first(n), src_);
      out();
      s = s.subspan(n);
    }
  }
  void svp(const model::SoundVelocityProfile& p) override {
    svp_ = p;
    buf_.clear();
    protocols::s7k::encode_sound_velocity_profile(buf_, p, src_);
    out();
    buf_.clear();
    protocols::s7k::encode_ctd(buf_, p, p.t_utc_ns != 0 ? p.t_utc_ns : clock_.now_utc_ns(), src_);
    out();
  }
  /// 7018 (or 7042, outputs.s7k_server.water_column) to the clients subscribed to it; records
  /// over the packet size go out fragmented.
  void water_column(const model::WaterColumn& wc) override {
    wc_buf_.clear();
    if (water_column_.record == protocols::s7k::WaterColumnRecord::compressed_7042) {
      protocols::s7k::encode_compressed_water_column(wc_buf_, wc, water_column_.compressed, src_);
    } else {
      protocols::s7k::encode_beamformed(wc_buf_, wc, src_);
    }
    (void)server_.publish(wc_buf_);  // not kept for 1050: a single-record request gets the ping's
  }
  void count_injected_loss() noexcept override { ++injected_; }
  [[nodiscard]] OutputCounters counters() const override {
    const auto s = server_.counters();
    OutputCounters c;
    c.sent = s.records_published;
    c.dropped = s.records_dropped + injected_;
    c.bytes = s.bytes_sent;
    c.clients = static_cast<std::uint32_t>(server_.client_count());
    if (s.bad_frames + s.bad_records + s.commands_naked + s.clients_timed_out + s.accept_errors > 0)
      c.detail = "bad frames " + std::to_string(s.bad_frames) + ", bad records " +
                 std::to_string(s.bad_records) + ", NAKs " + std::to_string(s.commands_naked) +
                 ", idle clients closed " + std::to_string(s.clients_timed_out) +
                 ", accept errors " + std::to_string(s.accept_errors);
    return c;
  }
  void close() noexcept override {
    try {
      server_.stop();
    } catch (...) {
    }
  }

 private:
  static protocols::s7k::ServerOptions with_clock(protocols::s7k::ServerOptions o, Clock& clock) {
    o.now_utc_ns = [&clock] { return clock.now_utc_ns(); };
    o.on_warning = [](const std::string& m) { MBEMU_LOG(LogLevel::warning, m); };
    return o;
  }
  /// 1006: the transducer's height above the seafloor under it (the valid sounding nearest the
  /// vertical); nothing when the ping has no valid sounding.
  void publish_altitude(const model::Ping& p) {
    const model::Sounding* nadir = nullptr;
    for (const model::Sounding& s : p.soundings) {
      if (!s.valid()) continue;
      if (nadir == nullptr ||
          std::abs(s.beam_angle_re_vertical_deg) < std::abs(nadir->beam_angle_re_vertical_deg)) {
        nadir = &s;
      }
    }
    if (nadir == nullptr) return;
    protocols::s7k::Altitude a;
    a.t_utc_ns = p.t_utc_ns;
    a.altitude_m = static_cast<double>(nadir->z_m) - static_cast<double>(p.z_water_level_re_ref_m) -
                   static_cast<double>(p.tx_transducer_depth_m);
    buf_.clear();
    protocols::s7k::encode_altitude(buf_, a, src_);
    out();
  }
  void out() {
    latest_.keep(buf_);
    (void)server_.publish(buf_);
  }
  std::string name_ = "s7k_server";
  protocols::s7k::LatestRecords latest_;  // before server_: the server's provider reads it
  protocols::s7k::SonarServer server_;
  Clock& clock_;
  S7kSonarFacts sonar_;
  bool altitude_ = false;
  S7kWaterColumnConfig water_column_;
  protocols::s7k::Source src_;
  model::Installation inst_;
  model::SoundVelocityProfile svp_;
  double last_heading_deg_ = std::numeric_limits<double>::quiet_NaN();  ///< NaN until known
  std::vector<std::uint8_t> buf_;
  std::vector<std::uint8_t> wc_buf_;  // the 7018
  std::uint64_t injected_ = 0;
};

// ---- Recording ------------------------------------------------------------------------------
/// Hands every record to a RecordingWriter (its own thread writes, flushes, rotates and completes
/// the files); the io thread only copies into the writer's ring.
class RecordingOutput final : public Output {
 public:
  RecordingOutput(const protocols::Codec& codec, const RecordingConfig& config,
                  const std::string& ship, Clock& clock, std::size_t queue_records,
                  double water_temperature_c)
      : name_("record_" + std::string(protocols::format_name(codec.format))),
        s7k_(codec.format == protocols::Format::s7k), water_temperature_c_(water_temperature_c),
        writer_(codec, config, ship, clock, name_, queue_records) {}
  ~RecordingOutput() override { close(); }
  [[nodiscard]] const std::string& name() const noexcept override { return name_; }
  [[nodiscard]] RecordingWriter& writer() noexcept { return writer_; }
  void installation(const model::Installation& inst) override { (void)writer_.push(inst); }
  /// Off: the file in progress is completed and closed; nothing is recorded. On: the next record
  /// opens a new file, which starts with the installation and the profile in use (as the writer
  /// keeps both), the profile pushed while off included.
  void set_recording(bool on) override {
    if (on == recording_) return;
    recording_ = on;
    if (!on) {
      (void)writer_.end_file();
    } else if (svp_changed_) {
      (void)writer_.push(svp_);
      svp_changed_ = false;
    }
  }
  void ping(const model::Ping& p) override {
    if (!recording_) return;
    if (s7k_) {
      // MB-System's 7k reader keeps only the second of two swaths of one ping number unless a
      // navigation record comes between them (docs/interop.md): as `mbemu simulate` does, a
      // 1003/1015 at the later swath's own time goes first when no position came since.
      const bool nav_between = p.swath_along_position > 0 && !position_since_ping_;
      if (nav_between) position_ = protocols::position_of(p);
      // What the 7k server streams: a 7610 per ping, ahead of it in the ping's file.
      speed_ = surface_sound_speed_of(p, svp_, water_temperature_c_);
      (void)writer_.push(p, nav_between ? &position_ : nullptr, &speed_);
    } else {
      (void)writer_.push(p);
    }
    position_since_ping_ = false;
  }
  void position(const model::PositionSample& f) override {
    if (!recording_) return;
    (void)writer_.push(f);
    position_since_ping_ = true;
  }
  void attitude(std::span<const model::AttitudeSample> s) override {
    if (recording_) (void)writer_.push(s);
  }
  void svp(const model::SoundVelocityProfile& p) override {
    svp_ = p;  // the .s7k 7610's temperature comes from it
    svp_changed_ = !recording_;
    if (recording_) (void)writer_.push(p);
  }
  void clock(const model::ClockSample& c) override {
    if (recording_) (void)writer_.push(c);
  }
  void water_column(const model::WaterColumn& wc) override {
    if (recording_) (void)writer_.push(wc);
  }
  void count_injected_loss() noexcept override { ++injected_; }
  [[nodiscard]] OutputCounters counters() const override {
    const RecordingWriterCounters w = writer_.counters();
    OutputCounters c;
    c.sent = w.records;
    c.dropped = w.dropped_queue_full + w.write_errors + injected_;
    c.bytes = w.bytes;
    c.detail = writer_.current_file();
    if (c.detail.empty()) c.detail = recording_ ? "no file" : "paused";
    if (w.dropped_queue_full > 0)
      c.detail += ", queue full " + std::to_string(w.dropped_queue_full);
    if (w.write_errors > 0) c.detail += ", write errors " + std::to_string(w.write_errors);
    if (w.dropped_water_column > 0)
      c.detail += ", water column dropped " + std::to_string(w.dropped_water_column);
    return c;
  }
  void close() noexcept override { writer_.close(); }

 private:
  std::string name_;
  bool s7k_;
  double water_temperature_c_;  ///< the 7610's when the profile has none (NaN: unknown)
  bool recording_ = true;
  bool svp_changed_ = false;    ///< a profile came while paused: recorded on resume
  model::SoundVelocityProfile svp_;  ///< the profile in use
  bool position_since_ping_ = false;
  model::PositionSample position_;   ///< scratch: a later swath's position (.s7k)
  model::SurfaceSoundSpeed speed_;   ///< scratch: the ping's 7610 (.s7k)
  RecordingWriter writer_;
  std::uint64_t injected_ = 0;
};

}  // namespace

std::string recording_file_name(int line_number, model::UtcNs t_utc_ns,
                                const std::string& ship_name, std::string_view extension) {
  const model::CivilTime c = model::to_civil(t_utc_ns);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d_%04d%02d%02d_%02d%02d%02d_", line_number % 10000, c.year,
                c.month, c.day, c.hour, c.minute, c.second);
  return std::string(buf) + ship_name + std::string(extension);
}

namespace {
/// The destination and multicast settings of a UDP output's configuration.
void set_destination(const UdpOutputConfig& config, protocols::UdpDestination& d) {
  d.address = config.destination.address;
  d.port = config.destination.port;
  d.multicast_ttl = config.multicast_ttl;
  d.multicast_interface = config.multicast_interface_address;
}
}  // namespace

std::unique_ptr<Output> make_kmall_udp_output(boost::asio::io_context& io,
                                              const UdpOutputConfig& config, Clock& clock,
                                              const std::string& config_file) {
  protocols::kmall::UdpSenderConfig c;
  set_destination(config, c);
  return with_key(config_file, "outputs.kmall_udp", [&] {
    return std::make_unique<KmallUdpOutput>(io, c, clock, config.installation_interval_s,
                                            config.kmall_revision);
  });
}

std::unique_ptr<Output> make_all_udp_output(boost::asio::io_context& io,
                                            const UdpOutputConfig& config,
                                            const model::Installation& installation,
                                            const std::string& config_file) {
  protocols::UdpDestination d;
  set_destination(config, d);
  return with_key(config_file, "outputs.all_udp",
                  [&] { return std::make_unique<AllUdpOutput>(io, d, installation); });
}

std::unique_ptr<Output> make_s7k_server_output(boost::asio::io_context& io,
                                               const S7kServerConfig& config,
                                               const S7kSonarFacts& sonar, Clock& clock,
                                               const std::string& config_file) {
  protocols::s7k::ServerOptions o;
  o.bind_address = config.bind.address;
  o.port = config.bind.port;
  o.max_clients = static_cast<std::size_t>(config.max_clients);
  o.idle_timeout_s = config.idle_timeout_s;
  return with_key(config_file, "outputs.s7k_server", [&] {
    return std::make_unique<S7kServerOutput>(io, o, sonar, config.altitude, config.water_column, clock);
  });
}

std::uint16_t s7k_server_port(const Output& output) noexcept {
  const auto* s = dynamic_cast<const S7kServerOutput*>(&output);
  return s != nullptr ? s->port() : 0;
}

std::unique_ptr<Output> make_recording_output(const protocols::Codec& codec,
                                              const RecordingConfig& config,
                                              const std::string& ship_name, Clock& clock,
                                              const std::string& config_file,
                                              std::size_t queue_records,
                                              double water_temperature_c) {
  std::error_code ec;
  std::filesystem::create_directories(config.directory, ec);
  if (ec)
    throw ConfigError(config_file, 0, "outputs.recording.directory",
                      "cannot create '" + config.directory + "': " + ec.message());
  return std::make_unique<RecordingOutput>(codec, config, ship_name, clock, queue_records,
                                           water_temperature_c);
}

RecordingWriter* recording_writer(Output& output) noexcept {
  auto* r = dynamic_cast<RecordingOutput*>(&output);
  return r != nullptr ? &r->writer() : nullptr;
}

}  // namespace mbemu::daemon
