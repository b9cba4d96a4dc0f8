#include "protocols/all/record_encoder.hpp"

#include "protocols/all/water_column.hpp"

#include "protocols/synthesis.hpp"

#include <cmath>
#include <type_traits>
#include <utility>

namespace mbemu::protocols::all {

RecordEncoder::RecordEncoder(Framing framing, model::Installation installation)
    : framing_(framing), installation_(std::move(installation)) {
  buf_.reserve(64 * 1024);
}

SystemIds RecordEncoder::ids() const noexcept {
  return {installation_.model_number, static_cast<std::uint16_t>(installation_.serial_number)};
}

void RecordEncoder::out(const Emit& emit) {
  ++datagrams_;
  if (holding_) {
    pending_.insert(pending_.end(), buf_.begin(), buf_.end());
    pending_ends_.push_back(pending_.size());
    buf_.clear();
    if (pending_.size() > kMaxPendingBytes) release(emit);
    return;
  }
  emit(std::span<const std::uint8_t>(buf_.data(), buf_.size()));
  buf_.clear();
}

void RecordEncoder::start(model::UtcNs t_utc_ns, const Emit& emit) {
  if (t_utc_ns > last_t_utc_ns_) last_t_utc_ns_ = t_utc_ns;
  if (started_) return;
  started_ = true;
  first_t_utc_ns_ = t_utc_ns;
  if (framing_ == Framing::file) {
    holding_ = true;  // the 'I' waits for the first ping's waterline (see the header)
    return;
  }
  write_installation(emit);
}

void RecordEncoder::write_installation(const Emit& emit) {
  // WLZ goes out as text with 3 decimals: the 'X' depths use exactly that value.
  installation_.waterline_z_m = std::round(installation_.waterline_z_m * 1e3) / 1e3;
  DatagramBuilder b(buf_, framing_);
  encode_installation(b, installation_, first_t_utc_ns_, false);
  out(emit);
}

void RecordEncoder::release(const Emit& emit) {
  if (!holding_) return;
  holding_ = false;
  std::vector<std::uint8_t> held = std::move(buf_);  // the datagram being built, if any
  buf_.clear();
  buf_.reserve(64 * 1024);
  write_installation(emit);
  std::size_t begin = 0;
  for (const std::size_t end : pending_ends_) {
    emit(std::span<const std::uint8_t>(pending_.data() + begin, end - begin));
    begin = end;
  }
  pending_.clear();
  pending_.shrink_to_fit();
  pending_ends_.clear();
  pending_ends_.shrink_to_fit();
  buf_ = std::move(held);
}

void RecordEncoder::encode(const Record& record, const Emit& emit) {
  if (finished_) return;
  std::visit(
      [&](const auto& r) {
        using T = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<T, std::monostate>) {
          return;
        } else if constexpr (std::is_same_v<T, model::Installation>) {
          installation_ = r;  // written as 'I' if nothing was written yet, and in 'i'
        } else if constexpr (std::is_same_v<T, model::Ping>) {
          encode_ping(swaths_.refer(r), emit);
        } else if constexpr (std::is_same_v<T, model::PositionSample>) {
          start(r.t_utc_ns, emit);
          have_position_ = true;
          DatagramBuilder b(buf_, framing_);
          // Heading: the last one seen; before any, the course over ground stands in for it.
          const double heading_deg =
              std::isfinite(last_heading_deg_) ? last_heading_deg_ : static_cast<double>(r.cog_deg);
          encode_position(b, r, heading_deg, ids(), position_counter_++);
          out(emit);
        } else if constexpr (std::is_same_v<T, AttitudeBlock>) {
          if (r.empty()) return;
          start(r.front().t_utc_ns, emit);
          have_attitude_ = true;
          last_heading_deg_ = r.back().heading_deg;
          std::span<const model::AttitudeSample> rest(r);
          while (!rest.empty()) {
            DatagramBuilder b(buf_, framing_);
            const std::size_t n = encode_attitude(b, rest, ids(), attitude_counter_++);
            out(emit);
            rest = rest.subspan(n);
          }
        } else if constexpr (std::is_same_v<T, model::SoundVelocityProfile>) {
          start(r.t_utc_ns, emit);
          DatagramBuilder b(buf_, framing_);
          // The PU logs a profile when it takes it into use: at the latest time seen.
          const model::UtcNs t = last_t_utc_ns_ > r.t_utc_ns ? last_t_utc_ns_ : r.t_utc_ns;
          encode_svp(b, r, ids(), t, svp_counter_++);
          out(emit);
        } else if constexpr (std::is_same_v<T, model::SurfaceSoundSpeed>) {
          start(r.t_utc_ns, emit);
          DatagramBuilder b(buf_, framing_);
          encode_surface_sound_speed(b, r, ids(), ss_counter_++);
          out(emit);
        } else if constexpr (std::is_same_v<T, model::ClockSample>) {
          start(r.t_received_utc_ns != 0 ? r.t_received_utc_ns : r.t_utc_ns, emit);
          have_clock_ = true;
          DatagramBuilder b(buf_, framing_);
          encode_clock(b, r, ids(), clock_counter_++);
          out(emit);
        } else if constexpr (std::is_same_v<T, model::WaterColumn>) {
          // As many 'k' as the ping's water column needs, each within a UDP payload.
          start(r.t_utc_ns, emit);
          const SystemIds sys{r.model_number, static_cast<std::uint16_t>(r.serial_number)};
          const std::uint16_t n = water_column_datagrams(r);
          std::size_t beam = 0;
          for (std::uint16_t k = 1; k <= n; ++k) {
            DatagramBuilder b(buf_, framing_);
            beam = encode_water_column(b, r, sys, beam, k, n);
            out(emit);
          }
        }
      },
      record);
}

void RecordEncoder::encode_ping(const model::Ping& p, const Emit& emit) {
  // The ping states the waterline it was computed with: the 'I' carries it as WLZ.
  if (!started_ || holding_) installation_.waterline_z_m = static_cast<double>(p.z_water_level_re_ref_m);
  start(p.t_utc_ns, emit);
  release(emit);
  last_heading_deg_ = static_cast<double>(p.heading_deg);
  const SystemIds sys{p.model_number, static_cast<std::uint16_t>(p.serial_number)};
  const model::TxSector* s0 = p.tx_sectors.empty() ? nullptr : &p.tx_sectors.front();
  const RuntimeKey key{p.depth_mode, p.min_depth_m, p.max_depth_m, p.absorption_db_per_km,
                       s0 ? s0->signal_length_s : 0.0F, p.tx_beamwidth_deg, p.rx_beamwidth_deg,
                       p.max_coverage_port_deg, p.max_coverage_stbd_deg,
                       s0 ? s0->bandwidth_hz : 0.0F};
  if (!have_runtime_ || !(key == runtime_)) {
    have_runtime_ = true;
    runtime_ = key;
    DatagramBuilder b(buf_, framing_);
    encode_runtime(b, p, static_cast<std::uint16_t>(p.ping_counter & 0xFFFFu));
    out(emit);
  }
  if (!have_clock_ && (last_clock_utc_ns_ == 0 ||
                       p.t_utc_ns - last_clock_utc_ns_ >= model::kNsPerSecond)) {
    last_clock_utc_ns_ = p.t_utc_ns;
    model::ClockSample c;
    c.t_utc_ns = p.t_utc_ns;
    c.t_received_utc_ns = p.t_utc_ns;
    DatagramBuilder b(buf_, framing_);
    encode_clock(b, c, sys, clock_counter_++);
    out(emit);
  }
  // One synthesised 'P' and 'A' per ping time: the swaths of a ping share it.
  const bool new_time = p.t_utc_ns > last_synthesised_utc_ns_;
  if (new_time) last_synthesised_utc_ns_ = p.t_utc_ns;
  if (!have_position_ && new_time) {
    const model::PositionSample pos = position_of(p);
    DatagramBuilder b(buf_, framing_);
    encode_position(b, pos, static_cast<double>(p.heading_deg), sys, position_counter_++);
    out(emit);
  }
  if (!have_attitude_ && new_time) {
    const model::AttitudeSample a = attitude_of(p);
    DatagramBuilder b(buf_, framing_);
    (void)encode_attitude(b, std::span<const model::AttitudeSample>(&a, 1), sys, attitude_counter_++);
    out(emit);
  }
  {
    DatagramBuilder b(buf_, framing_);
    // Re the ping's own waterline: every reader takes z + transducer depth as the depth below
    // the water line (MB-System, pyall), so that must hold even where the 'I' went out with
    // another WLZ (e.g. convert writes a synthesised 'U' before the first ping). Where the two
    // agree to the 1 mm of the WLZ text, the WLZ as written keeps z re the reference point exact.
    const double ping_wlz_m = static_cast<double>(p.z_water_level_re_ref_m);
    const bool same = std::fabs(ping_wlz_m - installation_.waterline_z_m) <= 0.0005 + 1e-9;
    encode_xyz88(b, p, same ? installation_.waterline_z_m : ping_wlz_m);
    out(emit);
  }
  {
    DatagramBuilder b(buf_, framing_);
    encode_raw_range_angle78(b, p);
    out(emit);
  }
  {
    // Every ping gets one, even without samples: MB-System's format 58 reader completes a ping
    // only once the 'Y' of the same ping counter has been read.
    DatagramBuilder b(buf_, framing_);
    encode_seabed_image89(b, p, framing_ == Framing::udp ? kMaxUdpPayloadBytes : kMaxDatagramBytes);
    out(emit);
  }
}

void RecordEncoder::finish(const Emit& emit) {
  if (finished_) return;
  finished_ = true;
  if (!started_) return;
  release(emit);
  DatagramBuilder b(buf_, framing_);
  encode_installation(b, installation_, last_t_utc_ns_, true);
  out(emit);
}

}  // namespace mbemu::protocols::all
