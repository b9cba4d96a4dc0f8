#include "drivers/nav_decoder.hpp"

#include <cmath>
#include <limits>

#include "drivers/attitude_binary.hpp"
#include "drivers/nmea.hpp"

namespace mbemu::drivers {
namespace {

constexpr std::int64_t kHalfDayNs = model::kNsPerDay / 2;

bool is_broken(ParseStatus s) noexcept { return !frame_intact(s); }

std::int64_t abs_diff(model::UtcNs a, model::UtcNs b) noexcept { return a > b ? a - b : b - a; }

}  // namespace

std::uint64_t NavCounters::intact() const noexcept {
  std::uint64_t n = 0;
  for (std::size_t s = 0; s < kParseStatusCount; ++s)
    if (frame_intact(static_cast<ParseStatus>(s))) n += by_status[s];
  return n;
}

std::uint64_t NavCounters::intact(MessageType t) const noexcept {
  std::uint64_t n = 0;
  for (std::size_t s = 0; s < kParseStatusCount; ++s)
    if (frame_intact(static_cast<ParseStatus>(s))) n += by_type[static_cast<std::size_t>(t)][s];
  return n;
}

std::uint64_t NavCounters::rejected() const noexcept {
  std::uint64_t n = 0;
  for (std::size_t s = 0; s < kParseStatusCount; ++s)
    if (is_broken(static_cast<ParseStatus>(s))) n += by_status[s];
  return n;
}

void append_summary(std::string& out, const NavCounters& c, const LexerCounters& lx) {
  bool first_type = true;
  for (std::size_t t = 0; t < kMessageTypeCount; ++t) {
    bool any = false;
    for (std::size_t s = 0; s < kParseStatusCount; ++s) {
      const std::uint64_t n = c.by_type[t][s];
      if (n == 0) continue;
      if (!any) {
        if (!first_type) out += "; ";
        out += to_string(static_cast<MessageType>(t));
        any = true;
        first_type = false;
      }
      out += ' ';
      out += to_string(static_cast<ParseStatus>(s));
      out += '=';
      out += std::to_string(n);
    }
  }
  const std::pair<const char*, std::uint64_t> lexer_counts[] = {
      {"garbage_bytes", lx.garbage_bytes},     {"interrupted", lx.interrupted},
      {"bad_chars", lx.bad_chars},             {"oversize_lines", lx.oversize_lines},
      {"rejected_binary", lx.rejected_binary}, {"truncated_binary", lx.truncated_binary}};
  bool lexer_any = false;
  for (const auto& [name, n] : lexer_counts) {
    if (n == 0) continue;
    if (!lexer_any) {
      if (!first_type) out += "; ";
      out += "lexer";
      lexer_any = true;
    }
    out += ' ';
    out += name;
    out += '=';
    out += std::to_string(n);
  }
}

NavDecoder::NavDecoder(NavDecoderOptions options, NavHandlers handlers)
    : options_(options), handlers_(std::move(handlers)), lexer_(options.lexer),
      time_gate_(options.time_gate), rate_limit_(options.max_frames_per_s) {
  position_.raw_sentence.reserve(options_.lexer.max_line_bytes);
  clock_.raw_sentence.reserve(options_.lexer.max_line_bytes);
}

void NavDecoder::feed(std::span<const std::uint8_t> bytes, ArrivalStamp t) {
  lexer_.feed(bytes, t, [this](const Frame& f) { (void)decode(f); });
}

void NavDecoder::feed_datagram(std::span<const std::uint8_t> bytes, ArrivalStamp t) {
  feed(bytes, t);
  flush();
}

void NavDecoder::flush() {
  lexer_.flush([this](const Frame& f) { (void)decode(f); });
}

ParseStatus NavDecoder::parse_frame(const Frame& frame) noexcept {
  switch (frame.kind) {
    case FrameKind::nmea: return nmea::parse(frame.text(), msg_);
    case FrameKind::tss1: return binary::parse_tss1(frame.text(), msg_);
    case FrameKind::em3000: return binary::parse_em3000(frame.bytes, msg_);
    case FrameKind::kmb: return binary::parse_kmb(frame.bytes, msg_);
    case FrameKind::count_: break;
  }
  msg_ = NavMessage{};
  return ParseStatus::bad_frame;
}

std::optional<model::UtcNs> NavDecoder::resolve_time_of_day(std::int64_t tod_ns,
                                                            ArrivalStamp t) noexcept {
  std::optional<model::UtcNs> ref = reference_utc_ns_;
  if (!ref && options_.date_from_arrival && t.utc_ns != 0) ref = t.utc_ns;
  if (!ref) return std::nullopt;
  const model::UtcNs midnight = *ref - model::ns_since_midnight(*ref);
  model::UtcNs out = midnight + tod_ns;
  if (out - *ref > kHalfDayNs) out -= model::kNsPerDay;
  else if (*ref - out > kHalfDayNs) out += model::kNsPerDay;
  return out;
}

std::optional<model::UtcNs> NavDecoder::untimed(ArrivalStamp t) const noexcept {
  if (t.utc_ns != 0) return t.utc_ns;
  return reference_utc_ns_;
}

DecodeResult NavDecoder::decode(const Frame& frame) {
  if (!rate_limit_.allow(frame.arrival.steady_ns)) {
    DecodeResult r{ParseStatus::rate_limited, MessageType::other, 0, nullptr};
    ++counters_.by_type[static_cast<std::size_t>(r.type)][static_cast<std::size_t>(r.status)];
    ++counters_.by_status[static_cast<std::size_t>(r.status)];
    if (handlers_.frame) handlers_.frame(frame, r);
    return r;
  }
  ParseStatus s = parse_frame(frame);
  DecodeResult r{s, msg_.type, 0, &msg_};
  if (s == ParseStatus::ok) {
    std::optional<model::UtcNs> t;
    const bool stated = msg_.has(field::kUtc) || msg_.has(field::kTimeOfDay);
    if (msg_.has(field::kUtc)) t = msg_.t_utc_ns;
    else if (msg_.has(field::kTimeOfDay)) t = resolve_time_of_day(msg_.time_of_day_ns, frame.arrival);
    else t = untimed(frame.arrival);
    TimeVerdict verdict = TimeVerdict::plausible;
    if (t && stated) {
      // A stated time becomes the stream's reference only when it is plausible.
      verdict = time_gate_.check(*t, frame.arrival.utc_ns);
      if (verdict != TimeVerdict::implausible) reference_utc_ns_ = t;
      if (verdict == TimeVerdict::jumped && handlers_.time_jump)
        handlers_.time_jump(*t, time_gate_.accepted_offset_ns());
    }
    if (!t) {
      s = ParseStatus::no_time;
    } else if (verdict == TimeVerdict::implausible) {
      r.t_utc_ns = *t;
      s = ParseStatus::implausible_time;
    } else {
      r.t_utc_ns = *t;
      s = emit(frame, *t);
    }
  }
  r.status = s;
  ++counters_.by_type[static_cast<std::size_t>(r.type)][static_cast<std::size_t>(s)];
  ++counters_.by_status[static_cast<std::size_t>(s)];
  if (handlers_.frame) handlers_.frame(frame, r);
  return r;
}

ParseStatus NavDecoder::emit(const Frame& frame, model::UtcNs t) {
  const NavMessage& m = msg_;
  const double merge_ns = options_.merge_max_age_s * 1e9;
  const auto recent = [&](model::UtcNs then) {
    return static_cast<double>(abs_diff(then, t)) <= merge_ns;
  };

  const auto emit_position = [&]() {
    model::PositionSample& p = position_;
    p.t_utc_ns = t;
    p.t_received_utc_ns = frame.arrival.utc_ns;
    p.lat_deg = m.lat_deg;
    p.lon_deg = m.lon_deg;
    p.ellipsoid_height_m = m.has(field::kHeight) ? m.ellipsoid_height_m : 0.0;
    if (m.has(field::kVelocity)) {
      p.sog_m_s = static_cast<float>(m.sog_m_s);
      p.cog_deg = static_cast<float>(m.cog_deg);
    } else if (have_velocity_ && recent(last_velocity_.t_utc_ns)) {
      p.sog_m_s = static_cast<float>(last_velocity_.sog_m_s);
      p.cog_deg = static_cast<float>(last_velocity_.cog_deg);
    } else {
      p.sog_m_s = -1.0F;
      p.cog_deg = 0.0F;
    }
    if (m.has(field::kPositionSigma)) {
      p.fix_quality_m = static_cast<float>(std::hypot(m.lat_sigma_m, m.lon_sigma_m));
    } else if (have_error_ && recent(last_error_.t_utc_ns)) {
      p.fix_quality_m =
          static_cast<float>(std::hypot(last_error_.lat_sigma_m, last_error_.lon_sigma_m));
    } else {
      p.fix_quality_m = model::PositionSample{}.fix_quality_m;
    }
    p.gga_quality = m.has(field::kFixQuality) ? m.gga_quality : std::uint8_t{1};
    if (m.type == MessageType::kmb && m.status_invalid) p.gga_quality = 0;
    p.satellites = m.has(field::kFixQuality) ? m.satellites : std::uint8_t{0};
    if (frame.kind == FrameKind::nmea) p.raw_sentence.assign(frame.text());
    else p.raw_sentence.clear();
    if (handlers_.position) handlers_.position(p);
  };

  const auto emit_attitude = [&](std::uint32_t status) {
    model::AttitudeSample a;
    a.t_utc_ns = t;
    a.roll_deg = m.roll_deg;
    a.pitch_deg = m.pitch_deg;
    a.heading_deg = m.has(field::kHeading) ? m.heading_deg : std::numeric_limits<double>::quiet_NaN();
    a.heave_up_m = m.has(field::kHeave) ? m.heave_up_m : std::numeric_limits<double>::quiet_NaN();
    if (m.has(field::kRates)) {
      a.roll_rate_deg_s = m.roll_rate_deg_s;
      a.pitch_rate_deg_s = m.pitch_rate_deg_s;
      a.yaw_rate_deg_s = m.yaw_rate_deg_s;
    }
    if (m.status_invalid) status |= attitude_status::kInvalid;
    if (m.status_reduced) status |= attitude_status::kReduced;
    a.status = status;
    // KM binary is an INS's output: its position comes with the attitude (status bit 0 clear).
    if (m.type == MessageType::kmb && m.has(field::kPosition) && (m.sensor_status & 1U) == 0) {
      a.lat_deg = m.lat_deg;
      a.lon_deg = m.lon_deg;
      a.ellipsoid_height_m = m.has(field::kHeight) ? m.ellipsoid_height_m : 0.0;
    }
    if (handlers_.attitude) handlers_.attitude(a);
  };

  const auto emit_heading = [&]() {
    if (handlers_.heading) handlers_.heading(HeadingSample{t, frame.arrival.utc_ns, m.heading_deg});
  };

  switch (m.type) {
    case MessageType::gga:
      have_gga_ = true;
      last_gga_utc_ns_ = t;
      emit_position();
      break;
    case MessageType::rmc: {
      if (m.has(field::kVelocity)) {
        last_velocity_ = VelocitySample{t, m.sog_m_s, m.cog_deg};
        have_velocity_ = true;
      }
      const double gga_age_ns = options_.rmc_position_after_gga_s * 1e9;
      if (!have_gga_ || static_cast<double>(abs_diff(last_gga_utc_ns_, t)) > gga_age_ns)
        emit_position();
      break;
    }
    case MessageType::vtg:
      last_velocity_ = VelocitySample{t, m.sog_m_s, m.cog_deg};
      have_velocity_ = true;
      if (handlers_.velocity) handlers_.velocity(last_velocity_);
      break;
    case MessageType::hdt:
    case MessageType::hdg:
    case MessageType::ths:
      emit_heading();
      break;
    case MessageType::zda:
      clock_.t_utc_ns = t;
      clock_.t_received_utc_ns = frame.arrival.utc_ns;
      clock_.pps_in_use = false;
      clock_.raw_sentence.assign(frame.text());
      if (handlers_.clock) handlers_.clock(clock_);
      break;
    case MessageType::gst:
      last_error_ = PositionErrorSample{t, m.lat_sigma_m, m.lon_sigma_m, m.height_sigma_m};
      have_error_ = true;
      if (handlers_.position_error) handlers_.position_error(last_error_);
      break;
    case MessageType::psxn20:
      psxn_quality_ = m.quality;
      break;
    case MessageType::psxn22:
      break;
    case MessageType::psxn23: {
      // Quality from the latest $PSXN,20: roll/pitch (index 3) and heading (index 2).
      std::uint32_t status = 0;
      const std::uint8_t q = std::max(psxn_quality_[3], psxn_quality_[2]);
      if (q == 1) status |= attitude_status::kReduced;
      if (q >= 2) status |= attitude_status::kInvalid;
      emit_attitude(status);
      break;
    }
    case MessageType::pashr:
    case MessageType::tss1:
    case MessageType::em3000:
      emit_attitude(0);
      break;
    case MessageType::kmb:
      emit_attitude(0);
      emit_position();
      break;
    case MessageType::other:
    case MessageType::count_:
      return ParseStatus::unsupported;
  }
  return ParseStatus::ok;
}

}  // namespace mbemu::drivers
