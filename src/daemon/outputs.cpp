#include "src/daemon/outputs.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <variant>
#include <vector>

#include "protocols/swath_reference.hpp"
#include "protocols/all/udp_sender.hpp"
#include "protocols/kmall/encoder.hpp"
#include "protocols/kmall/file_writer.hpp"
#include "protocols/kmall/format.hpp"
#include "protocols/kmall/udp_sender.hpp"
#include "protocols/s7k/records.hpp"
#include "protocols/s7k/server.hpp"
#include "src/daemon/log.hpp"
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

// ---- KMALL over UDP -------------------------------------------------------------------------
class KmallUdpOutput final : public Output {
 public:
  KmallUdpOutput(boost::asio::io_context& io, const protocols::kmall::UdpSenderConfig& c,
                 Clock& clock, protocols::kmall::Revision revision)
      : sender_(io, c), clock_(clock), revision_(revision) {
    buf_.reserve(1 << 16);
  }
  [[nodiscard]] const std::string& name() const noexcept override { return name_; }
  void installation(const model::Installation& inst) override {
    id_ = protocols::kmall::identity_of(inst);
    buf_.clear();
    protocols::kmall::encode_iip(inst, clock_.now_utc_ns(), buf_, revision_);
    (void)sender_.send(buf_);
  }
  void ping(const model::Ping& p) override {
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
  void count_injected_loss() noexcept override { ++injected_; }
  [[nodiscard]] OutputCounters counters() const override {
    const auto& s = sender_.stats();
    OutputCounters c;
    c.sent = s.datagrams_sent;
    c.dropped = s.dropped_would_block + s.dropped_error + s.dropped_oversize + injected_;
    c.bytes = s.bytes_sent;
    return c;
  }
  void close() noexcept override {}

 private:
  std::string name_ = "kmall_udp";
  protocols::kmall::UdpSender sender_;
  Clock& clock_;
  protocols::kmall::Revision revision_;
  protocols::kmall::Identity id_;
  protocols::SwathReferencer swaths_;  // later swaths of a ping re its first, as a PU sends them
  std::vector<std::uint8_t> buf_;
  std::uint64_t injected_ = 0;
};

// ---- .all over UDP --------------------------------------------------------------------------
class AllUdpOutput final : public Output {
 public:
  AllUdpOutput(boost::asio::io_context& io, const std::string& host, std::uint16_t port,
               const model::Installation& inst)
      : sender_(io, host, port, inst) {}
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
  std::uint64_t injected_ = 0;
};

// ---- 7k server ------------------------------------------------------------------------------
class S7kServerOutput final : public Output {
 public:
  S7kServerOutput(boost::asio::io_context& io, protocols::s7k::ServerOptions options,
                  Clock& clock)
      : server_(io, std::move(options), latest_.provider()), clock_(clock) {
    server_.start();
    buf_.reserve(1 << 16);
  }
  [[nodiscard]] const std::string& name() const noexcept override { return name_; }
  [[nodiscard]] std::uint16_t port() const noexcept { return server_.port(); }
  void installation(const model::Installation& inst) override {
    inst_ = inst;
    src_.device_id = protocols::s7k::device_id_for_model(inst.model_number);
    const model::UtcNs t = clock_.now_utc_ns();
    buf_.clear();
    protocols::s7k::encode_configuration(buf_, inst_, t, src_);
    out();
    buf_.clear();
    protocols::s7k::encode_installation(buf_, inst_, 300'000.0F, t, src_);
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
    // 7610: the sound speed at the transducer the ping was steered with.
    model::SurfaceSoundSpeed ss;
    ss.t_utc_ns = p.t_utc_ns;
    ss.speed_m_s = static_cast<double>(p.sound_speed_at_tx_m_s);
    buf_.clear();
    protocols::s7k::encode_surface_sound_speed(buf_, ss, src_);
    out();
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
    buf_.clear();
    protocols::s7k::encode_sound_velocity_profile(buf_, p, src_);
    out();
  }
  void count_injected_loss() noexcept override { ++injected_; }
  [[nodiscard]] OutputCounters counters() const override {
    const auto s = server_.counters();
    OutputCounters c;
    c.sent = s.records_published;
    c.dropped = s.records_dropped + injected_;
    c.bytes = s.bytes_sent;
    c.clients = static_cast<std::uint32_t>(server_.client_count());
    if (s.bad_frames + s.bad_records + s.commands_naked > 0)
      c.detail = "bad frames " + std::to_string(s.bad_frames) + ", bad records " +
                 std::to_string(s.bad_records) + ", NAKs " + std::to_string(s.commands_naked);
    return c;
  }
  void close() noexcept override {
    try {
      server_.stop();
    } catch (...) {
    }
  }

 private:
  void out() {
    latest_.keep(buf_);
    (void)server_.publish(buf_);
  }
  std::string name_ = "s7k_server";
  protocols::s7k::LatestRecords latest_;  // before server_: the server's provider reads it
  protocols::s7k::SonarServer server_;
  Clock& clock_;
  protocols::s7k::Source src_;
  model::Installation inst_;
  double last_heading_deg_ = std::numeric_limits<double>::quiet_NaN();  ///< NaN until known
  std::vector<std::uint8_t> buf_;
  std::uint64_t injected_ = 0;
};

// ---- Recording ------------------------------------------------------------------------------
class RecordingOutput final : public Output {
 public:
  RecordingOutput(const protocols::Codec& codec, RecordingConfig config, std::string ship,
                  Clock& clock)
      : codec_(codec), config_(std::move(config)), ship_(std::move(ship)), clock_(clock),
        name_("record_" + std::string(protocols::format_name(codec.format))) {}
  ~RecordingOutput() override { close(); }
  [[nodiscard]] const std::string& name() const noexcept override { return name_; }
  void installation(const model::Installation& inst) override {
    inst_ = inst;
    have_inst_ = true;
  }
  void ping(const model::Ping& p) override {
    maybe_rotate();
    write_as(p);
  }
  void position(const model::PositionSample& f) override { write_as(f); }
  void attitude(std::span<const model::AttitudeSample> s) override {
    if (!open_or_keep()) return;
    if (!std::holds_alternative<protocols::AttitudeBlock>(rec_)) rec_ = protocols::AttitudeBlock{};
    std::get<protocols::AttitudeBlock>(rec_).assign(s.begin(), s.end());
    write_record();
  }
  void svp(const model::SoundVelocityProfile& p) override {
    last_svp_ = p;
    have_svp_ = true;
    write_as(p);
  }
  void clock(const model::ClockSample& c) override { write_as(c); }
  void count_injected_loss() noexcept override { ++injected_; }
  [[nodiscard]] OutputCounters counters() const override {
    OutputCounters c;
    c.sent = records_;
    c.dropped = write_errors_ + injected_;
    c.bytes = bytes_total_;
    c.detail = current_.empty() ? "no file" : current_;
    return c;
  }
  void close() noexcept override { close_file(); }

 private:
  template <typename T>
  void write_as(const T& v) {
    if (!open_or_keep()) return;
    if (auto* held = std::get_if<T>(&rec_)) {
      *held = v;
    } else {
      rec_ = v;
    }
    write_record();
  }
  void write_record() {
    try {
      writer_->write(rec_);
      ++records_;
    } catch (const std::exception& e) {
      ++write_errors_;
      MBEMU_LOG(LogLevel::debug, name_ << ": record not written: " << e.what());
    }
    const model::UtcNs now = clock_.now_utc_ns();
    if (now - last_flush_utc_ns_ >= model::kNsPerSecond) {
      std::fflush(file_);
      last_flush_utc_ns_ = now;
    }
  }
  bool open_or_keep() {
    if (closed_) return false;
    if (file_ != nullptr) return true;
    if (!have_inst_) return false;
    opened_utc_ns_ = clock_.now_utc_ns();
    const std::filesystem::path path =
        std::filesystem::path(config_.directory) /
        recording_file_name(line_, opened_utc_ns_, ship_, codec_.extension);
    file_ = std::fopen(path.c_str(), "wb");
    if (file_ == nullptr) {
      ++write_errors_;
      if (!open_failed_logged_)
        MBEMU_LOG(LogLevel::error, name_ << ": cannot create " << path.string());
      open_failed_logged_ = true;
      return false;
    }
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
    current_ = path.string();
    file_bytes_ = 0;
    auto sink = [this](std::span<const std::uint8_t> b) {
      if (std::fwrite(b.data(), 1, b.size(), file_) != b.size()) ++write_errors_;
      file_bytes_ += b.size();
      bytes_total_ += b.size();
    };
    writer_ = codec_.format == protocols::Format::kmall
                  ? protocols::kmall::make_file_writer(sink, inst_, config_.kmall_revision)
                  : codec_.make_writer(sink, inst_);
    MBEMU_LOG(LogLevel::info, name_ << ": recording to " << current_);
    if (have_svp_) {
      rec_ = last_svp_;
      write_record();
    }
    return true;
  }
  void maybe_rotate() {
    if (file_ == nullptr) return;
    const bool by_time = config_.rotate_after_s > 0.0 &&
                         model::seconds_between(opened_utc_ns_, clock_.now_utc_ns()) >=
                             config_.rotate_after_s;
    const bool by_size = config_.rotate_after_mb > 0.0 &&
                         static_cast<double>(file_bytes_) >= config_.rotate_after_mb * 1e6;
    if (!by_time && !by_size) return;
    close_file();
    closed_ = false;
    ++line_;
  }
  void close_file() noexcept {
    if (file_ != nullptr) {
      try {
        writer_->finish();
      } catch (...) {
        ++write_errors_;
      }
      writer_.reset();
      if (std::fclose(file_) != 0) ++write_errors_;
      file_ = nullptr;
      // Formats that point back into the file (s7k: 7200 -> 7300 catalogue) finish it here.
      if (codec_.finalize_file != nullptr) {
        try {
          if (!codec_.finalize_file(current_)) ++write_errors_;
        } catch (...) {
          ++write_errors_;
        }
      }
      MBEMU_LOG(LogLevel::info, name_ << ": closed " << current_ << " (" << file_bytes_
                                      << " bytes)");
    }
    closed_ = true;
  }

  const protocols::Codec& codec_;
  RecordingConfig config_;
  std::string ship_;
  Clock& clock_;
  std::string name_;
  model::Installation inst_;
  bool have_inst_ = false;
  model::SoundVelocityProfile last_svp_;
  bool have_svp_ = false;
  std::unique_ptr<protocols::RecordSink> writer_;
  protocols::Record rec_;
  std::FILE* file_ = nullptr;
  std::string current_;
  int line_ = 0;
  model::UtcNs opened_utc_ns_ = 0;
  model::UtcNs last_flush_utc_ns_ = 0;
  std::uint64_t file_bytes_ = 0;
  std::uint64_t bytes_total_ = 0;
  std::uint64_t records_ = 0;
  std::uint64_t write_errors_ = 0;
  std::uint64_t injected_ = 0;
  bool closed_ = false;
  bool open_failed_logged_ = false;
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

std::unique_ptr<Output> make_kmall_udp_output(boost::asio::io_context& io,
                                              const UdpOutputConfig& config, Clock& clock,
                                              const std::string& config_file) {
  protocols::kmall::UdpSenderConfig c;
  c.address = config.destination.address;
  c.port = config.destination.port;
  c.multicast_ttl = config.multicast_ttl;
  c.multicast_interface = config.multicast_interface_address;
  return with_key(config_file, "outputs.kmall_udp",
                  [&] { return std::make_unique<KmallUdpOutput>(io, c, clock, config.kmall_revision); });
}

std::unique_ptr<Output> make_all_udp_output(boost::asio::io_context& io,
                                            const UdpOutputConfig& config,
                                            const model::Installation& installation,
                                            const std::string& config_file) {
  return with_key(config_file, "outputs.all_udp", [&] {
    return std::make_unique<AllUdpOutput>(io, config.destination.address, config.destination.port,
                                          installation);
  });
}

std::unique_ptr<Output> make_s7k_server_output(boost::asio::io_context& io,
                                               const S7kServerConfig& config, Clock& clock,
                                               const std::string& config_file) {
  protocols::s7k::ServerOptions o;
  o.bind_address = config.bind.address;
  o.port = config.bind.port;
  o.max_clients = static_cast<std::size_t>(config.max_clients);
  return with_key(config_file, "outputs.s7k_server",
                  [&] { return std::make_unique<S7kServerOutput>(io, o, clock); });
}

std::uint16_t s7k_server_port(const Output& output) noexcept {
  const auto* s = dynamic_cast<const S7kServerOutput*>(&output);
  return s != nullptr ? s->port() : 0;
}

std::unique_ptr<Output> make_recording_output(const protocols::Codec& codec,
                                              const RecordingConfig& config,
                                              const std::string& ship_name, Clock& clock,
                                              const std::string& config_file) {
  std::error_code ec;
  std::filesystem::create_directories(config.directory, ec);
  if (ec)
    throw ConfigError(config_file, 0, "outputs.recording.directory",
                      "cannot create '" + config.directory + "': " + ec.message());
  return std::make_unique<RecordingOutput>(codec, config, ship_name, clock);
}

}  // namespace mbemu::daemon
