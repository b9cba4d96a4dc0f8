#include "src/daemon/inputs.hpp"

#include <chrono>
#include <cmath>

#include "drivers/nav_decoder.hpp"
#include "drivers/nav_generator.hpp"
#include "drivers/nav_log.hpp"
#include "drivers/transports.hpp"
#include "src/daemon/log.hpp"
#include "src/model/config_error.hpp"

namespace mbemu::daemon {
namespace {

using model::ConfigError;

std::int64_t steady_now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// Bytes from a transport through a NavDecoder into the sink.
class DecoderInput final : public NavInput {
 public:
  /// Arrival stamps on `clock`, 1PPS edges on `local`.
  DecoderInput(Clock& clock, Clock& local, const InputConfig& c, NavSink& sink)
      : name_(c.name), clock_(clock), local_(local), sink_(sink) {
    drivers::NavDecoderOptions o;
    o.lexer.nmea = c.nmea;
    o.lexer.tss1 = c.tss1;
    o.lexer.em3000 = c.em3000;
    o.lexer.kmb = c.kmb;
    o.lexer.max_line_bytes = c.max_line_bytes;
    o.time_gate.max_offset_s = c.max_time_offset_s;
    o.max_frames_per_s = c.max_frames_per_s;
    drivers::NavHandlers h;
    h.position = [&sink](const model::PositionSample& p) { sink.position(p); };
    h.attitude = [&sink](const model::AttitudeSample& a) { sink.attitude(a); };
    h.heading = [&sink](const drivers::HeadingSample& s) { sink.heading(s.t_utc_ns, s.heading_deg); };
    h.clock = [&sink, this](const model::ClockSample& s) { sink.clock(s, name_); };
    h.time_jump = [&sink, this](model::UtcNs t_stated_utc_ns, std::int64_t offset_ns) {
      ++time_jumps_;
      MBEMU_LOG(LogLevel::warning, "input " << name_ << ": its time jumped (confirmed): now "
                                            << model::to_iso8601(t_stated_utc_ns) << ", "
                                            << model::seconds_between(0, offset_ns)
                                            << " s from the sonar clock; navigation restarts");
      sink.time_jump(name_);
    };
    decoder_ = std::make_unique<drivers::NavDecoder>(o, std::move(h));
  }
  ~DecoderInput() override { close(); }

  [[nodiscard]] drivers::StampClock stamp_clock() {
    return [this] { return drivers::ArrivalStamp{clock_.now_utc_ns(), steady_now_ns()}; };
  }
  drivers::NavDecoder& decoder() noexcept { return *decoder_; }

  void start_serial(boost::asio::io_context& io, const InputConfig& c) {
    drivers::SerialOptions o;
    o.device = c.device;
    o.baud = c.baud_rate_bd;
    o.parity = c.parity == Parity::none  ? drivers::Parity::none
               : c.parity == Parity::odd ? drivers::Parity::odd
                                         : drivers::Parity::even;
    o.stop_bits = c.stop_bits == 2 ? drivers::StopBits::two : drivers::StopBits::one;
    o.char_size = c.data_bits;
    serial_ = std::make_unique<drivers::SerialInput>(io, o, *decoder_, stamp_clock());
    serial_->start();
    if (c.pps == PpsLine::dcd) {
      // Edges on the local clock (the sonar clock's base), read on the watcher's thread.
      auto source = std::make_unique<drivers::DcdPpsSource>(
          io, c.device, [&local = local_] { return local.now_utc_ns(); });
      pps_ = std::make_unique<PpsWatch>(std::move(source), sink_, name_);
      (void)pps_->start();  // unavailable: logged, ZDA alone sets the clock
    }
  }
  void start_udp(boost::asio::io_context& io, const InputConfig& c) {
    drivers::UdpInputOptions o;
    o.bind_address = c.listen.address;
    o.port = c.listen.port;
    o.multicast_group = c.multicast_group;
    o.multicast_interface = c.multicast_interface_address;
    udp_ = std::make_unique<drivers::UdpInput>(io, o, *decoder_, stamp_clock());
    udp_->start();
  }
  void start_tcp(boost::asio::io_context& io, const InputConfig& c) {
    drivers::TcpClientOptions o;
    o.host = c.connect.address;
    o.port = c.connect.port;
    o.backoff_initial_s = c.reconnect_interval_s;
    o.backoff_max_s = std::max(c.reconnect_interval_s, 10.0);
    tcp_ = std::make_unique<drivers::TcpClientInput>(io, o, *decoder_, stamp_clock());
    tcp_->start();
  }
  void start_file(boost::asio::io_context& io, const InputConfig& c) {
    drivers::NavLogOptions lo;
    lo.lexer.nmea = c.nmea;
    lo.lexer.tss1 = c.tss1;
    lo.lexer.em3000 = c.em3000;
    lo.lexer.kmb = c.kmb;
    lo.lexer.max_line_bytes = c.max_line_bytes;
    log_ = std::make_unique<drivers::NavLog>(drivers::read_nav_log(c.file, lo));
    drivers::ReplayOptions ro;
    ro.rate = c.speed_factor;
    ro.loop = c.loop;
    ro.start_utc_ns = clock_.now_utc_ns();  // the log is moved to start now
    if (c.translate_to_deg) {
      ro.origin_lat_deg = c.translate_to_deg->first;
      ro.origin_lon_deg = c.translate_to_deg->second;
    }
    drivers::require_replayable(*log_, ro);
    replay_ = std::make_unique<drivers::FileReplayInput>(io, *log_, ro, *decoder_, true,
                                                         stamp_clock());
    replay_->start([name = name_] { MBEMU_LOG(LogLevel::info, "input " << name << ": replay ended"); });
  }
  [[nodiscard]] std::uint16_t udp_port() const { return udp_ ? udp_->local_port() : 0; }

  [[nodiscard]] const std::string& name() const noexcept override { return name_; }
  [[nodiscard]] InputCounters counters() const override {
    InputCounters ic;
    const drivers::NavCounters& n = decoder_->counters();
    ic.accepted = n.count(drivers::ParseStatus::ok);
    for (std::size_t s = 0; s < drivers::kParseStatusCount; ++s) {
      const auto st = static_cast<drivers::ParseStatus>(s);
      if (st == drivers::ParseStatus::ok || n.by_status[s] == 0) continue;
      const NamedCount reason{drivers::to_string(st), n.by_status[s]};
      if (drivers::frame_ignored(st)) {
        ic.ignored += reason.count;
        ic.ignored_by_reason.push_back(reason);
      } else {
        ic.rejected += reason.count;
        ic.rejected_by_reason.push_back(reason);
      }
    }
    ic.time_jumps = time_jumps_;
    const drivers::LexerCounters& l = decoder_->lexer_counters();
    const std::pair<std::string_view, std::uint64_t> lexer[] = {
        {"garbage_bytes", l.garbage_bytes}, {"interrupted", l.interrupted},
        {"bad_chars", l.bad_chars},         {"oversize_lines", l.oversize_lines},
        {"rejected_binary", l.rejected_binary}};
    for (const auto& [why, count] : lexer) {
      if (count == 0) continue;
      // Garbage is counted in bytes, not frames: reported, not added to the frame count.
      if (why != "garbage_bytes") ic.rejected += count;
      ic.rejected_by_reason.push_back({why, count});
    }
    if (tcp_) ic.connected = tcp_->connected();
    return ic;
  }
  void close() noexcept override {
    if (pps_) pps_->close();
    if (serial_) serial_->stop();
    if (udp_) udp_->stop();
    if (tcp_) tcp_->stop();
    if (replay_) replay_->stop();
  }

 private:
  std::string name_;
  Clock& clock_;
  Clock& local_;
  NavSink& sink_;
  std::unique_ptr<drivers::NavDecoder> decoder_;
  std::unique_ptr<drivers::NavLog> log_;
  std::unique_ptr<drivers::SerialInput> serial_;
  std::unique_ptr<drivers::UdpInput> udp_;
  std::unique_ptr<drivers::TcpClientInput> tcp_;
  std::unique_ptr<drivers::FileReplayInput> replay_;
  std::unique_ptr<PpsWatch> pps_;
  std::uint64_t time_jumps_ = 0;
};

/// The built-in navigation source sampled on absolute deadlines of the daemon clock.
class BuiltinInput final : public NavInput {
 public:
  BuiltinInput(boost::asio::io_context& io, Clock& clock, const InputConfig& c, NavSink& sink)
      : name_(c.name), clock_(clock), sink_(sink),
        period_ns_(std::max<std::int64_t>(model::seconds_to_ns(1.0 / c.builtin.output_rate_hz), 1000)) {
    drivers::NavGeneratorConfig g;
    for (const auto& [lat, lon] : c.builtin.waypoints_deg) g.waypoints.push_back({lat, lon});
    g.speed_m_s = c.builtin.speed_m_s;
    g.seed = c.builtin.seed;
    g.loop = true;
    g.motion.roll_deg = {c.builtin.roll_amplitude_deg, c.builtin.roll_period_s};
    g.motion.pitch_deg = {c.builtin.pitch_amplitude_deg, c.builtin.pitch_period_s};
    g.motion.heave_m = {c.builtin.heave_amplitude_m, c.builtin.heave_period_s};
    g.motion.yaw_deg = {c.builtin.yaw_amplitude_deg, c.builtin.yaw_period_s};
    // Samples on a grid of the period, the vessel at the first waypoint at the first sample.
    next_utc_ns_ = (clock_.now_utc_ns() / period_ns_) * period_ns_;
    g.start_utc_ns = next_utc_ns_;
    generator_ = std::make_unique<drivers::NavGenerator>(std::move(g));
    timer_ = clock_.make_timer(io);
    tick();
  }
  ~BuiltinInput() override { close(); }
  [[nodiscard]] const std::string& name() const noexcept override { return name_; }
  [[nodiscard]] InputCounters counters() const override {
    InputCounters ic;
    ic.accepted = samples_;
    return ic;
  }
  void close() noexcept override {
    closed_ = true;
    if (timer_) timer_->cancel();
  }

 private:
  void tick() {
    if (closed_) return;
    const model::UtcNs now = clock_.now_utc_ns();
    // Everything due (a late wake-up catches up; samples keep their grid times).
    while (next_utc_ns_ <= now) {
      model::PositionSample p = generator_->position_at(next_utc_ns_);
      p.t_received_utc_ns = next_utc_ns_;
      sink_.position(p);
      sink_.attitude(generator_->attitude_at(next_utc_ns_));
      ++samples_;
      next_utc_ns_ += period_ns_;
    }
    timer_->wait_until(next_utc_ns_, [this] { tick(); });
  }

  std::string name_;
  Clock& clock_;
  NavSink& sink_;
  std::int64_t period_ns_;
  model::UtcNs next_utc_ns_ = 0;
  std::unique_ptr<drivers::NavGenerator> generator_;
  std::unique_ptr<Timer> timer_;
  std::uint64_t samples_ = 0;
  bool closed_ = false;
};

}  // namespace

PpsWatch::PpsWatch(std::unique_ptr<drivers::PpsEdgeSource> source, NavSink& sink,
                   std::string input_name)
    : source_(std::move(source)), sink_(sink), input_name_(std::move(input_name)) {}

bool PpsWatch::start() {
  drivers::PpsEdgeSource::Handlers h;
  h.edge = [this](std::int64_t t_ns) { sink_.pps_edge(t_ns, input_name_); };
  h.note = [this](const std::string& text) {
    MBEMU_LOG(LogLevel::info, "input " << input_name_ << ": 1PPS: " << text);
  };
  std::string why;
  available_ = source_->start(std::move(h), why);
  if (!available_)
    MBEMU_LOG(LogLevel::warning, "input " << input_name_ << ": 1PPS unavailable (" << why
                                          << "): ZDA alone sets the sonar clock");
  return available_;
}

void PpsWatch::close() noexcept {
  if (source_) source_->stop();
  available_ = false;
}

std::unique_ptr<NavInput> make_input(boost::asio::io_context& io, SonarClock& clock,
                                     const InputConfig& c, NavSink& sink,
                                     const std::string& config_file, std::size_t index) {
  const std::string key = "navigation.inputs[" + std::to_string(index) + "]";
  try {
    if (c.type == InputType::builtin) return std::make_unique<BuiltinInput>(io, clock, c, sink);
    auto in = std::make_unique<DecoderInput>(clock, clock.base(), c, sink);
    switch (c.type) {
      case InputType::serial: in->start_serial(io, c); break;
      case InputType::udp: in->start_udp(io, c); break;
      case InputType::tcp: in->start_tcp(io, c); break;
      case InputType::file: in->start_file(io, c); break;
      case InputType::builtin: break;
    }
    return in;
  } catch (const ConfigError& e) {
    throw ConfigError(config_file, c.line, key, e.what());
  } catch (const std::exception& e) {
    throw ConfigError(config_file, c.line, key, e.what());
  }
}

std::uint16_t udp_input_port(const NavInput& input) noexcept {
  const auto* d = dynamic_cast<const DecoderInput*>(&input);
  return d != nullptr ? d->udp_port() : 0;
}

}  // namespace mbemu::daemon
