#include "protocols/kmall/water_column.hpp"

#include <algorithm>
#include <cmath>

#include "protocols/byte_io.hpp"
#include "protocols/kmall/m_body.hpp"
#include "protocols/water_column_levels.hpp"

namespace mbemu::protocols::kmall {
namespace {

namespace lv = wc_levels;

// Kongsberg angles are positive to port; the model's to starboard.
constexpr float flip(float deg) noexcept { return -deg; }

std::uint16_t u16_clamped(std::uint64_t v) noexcept {
  return static_cast<std::uint16_t>(std::min<std::uint64_t>(v, 65535U));
}

}  // namespace

void encode_mwc(const model::WaterColumn& wc, std::vector<std::uint8_t>& out, Revision revision) {
  ByteWriter w(out);
  const std::uint8_t version = mwc_version(revision);
  const std::size_t start =
      begin_datagram(w, "#MWC", version, wc.system_id, wc.model_number, wc.t_utc_ns);
  // EMdgmMpartition (whole datagram) and EMdgmMbody.
  put_m_body(w, {wc.ping_counter, wc.rx_fans_per_ping, wc.rx_fan_index, wc.swaths_per_ping,
                 wc.swath_along_position});
  // EMdgmMWCtxInfo.
  const std::size_t n_tx = std::min<std::size_t>(wc.tx_sectors.size(), 65535);
  w.put<std::uint16_t>(kMwcTxInfoBytes);
  w.put<std::uint16_t>(static_cast<std::uint16_t>(n_tx));
  w.put<std::uint16_t>(kMwcTxSectorBytes);
  w.put<std::int16_t>(0);
  w.put<float>(-wc.heave_up_m);  // heave_m: Kongsberg heave is positive down
  for (std::size_t i = 0; i < n_tx; ++i) {
    const model::TxSector& t = wc.tx_sectors[i];
    w.put<float>(t.tilt_deg);
    w.put<float>(t.centre_frequency_hz);
    w.put<float>(wc.tx_beamwidth_along_deg);
    w.put<std::uint16_t>(t.sector_index);
    w.put<std::int16_t>(0);
  }
  // EMdgmMWCrxInfo.
  const std::size_t n_beams = std::min<std::size_t>(wc.beams.size(), 65535);
  const auto phase_flag = static_cast<std::uint8_t>(wc.phase);
  w.put<std::uint16_t>(kMwcRxInfoBytes);
  w.put<std::uint16_t>(static_cast<std::uint16_t>(n_beams));
  w.put<std::uint8_t>(version == 0 ? kMwcBeamBytesV0 : kMwcBeamBytes);
  w.put<std::uint8_t>(phase_flag);
  w.put<std::uint8_t>(wc.tvg_function_x);
  w.put<std::int8_t>(static_cast<std::int8_t>(lv::round_clamp(static_cast<double>(wc.tvg_offset_db), -128, 127)));
  w.put<float>(wc.sample_rate_hz);
  w.put<float>(wc.sound_speed_at_tx_m_s);
  // EMdgmMWCrxBeamData, each followed by its amplitudes and phases.
  const bool with_phase = wc.phase != model::WaterColumnPhase::off;
  for (std::size_t i = 0; i < n_beams; ++i) {
    const model::WaterColumnBeam& b = wc.beams[i];
    const std::size_t first = std::min<std::size_t>(b.first_sample, wc.amplitude_cdb.size());
    const std::size_t ns =
        std::min<std::size_t>({b.num_samples, wc.amplitude_cdb.size() - first, 65535});
    w.put<float>(flip(b.beam_angle_re_vertical_deg));
    w.put<std::uint16_t>(u16_clamped(b.start_range_samples));
    w.put<std::uint16_t>(u16_clamped(b.detected_range_samples));
    w.put<std::uint16_t>(b.tx_sector);
    w.put<std::uint16_t>(static_cast<std::uint16_t>(ns));
    if (version >= 1) w.put<float>(static_cast<float>(b.detected_range_samples));
    for (std::size_t k = 0; k < ns; ++k) w.put<std::int8_t>(lv::cdb_to_half_db(wc.amplitude_cdb[first + k]));
    if (!with_phase) continue;
    for (std::size_t k = 0; k < ns; ++k) {
      const std::size_t at = first + k;
      const std::int16_t cdeg = at < wc.phase_cdeg.size() ? wc.phase_cdeg[at] : std::int16_t{0};
      if (wc.phase == model::WaterColumnPhase::bits8) {
        w.put<std::int8_t>(lv::cdeg_to_phase8(cdeg));
      } else {
        w.put<std::int16_t>(static_cast<std::int16_t>(
            lv::round_clamp(lv::wrapped_phase_deg(cdeg) * 100.0, -18000, 17999)));
      }
    }
  }
  end_datagram(w, start);
}

DecodeStatus decode_mwc(std::span<const std::uint8_t> d, const Header& h, model::WaterColumn& wc,
                        std::string& why) {
  wc.clear();
  ByteReader r(d);
  if (d.size() < kMBodyOffset + kMBodyBytes + kTrailerBytes) {
    why = "too short for the common part";
    return DecodeStatus::bad_length;
  }
  const std::size_t end = d.size() - kTrailerBytes;
  MBody mb;
  std::size_t tx = 0;  // txInfo follows the common part
  if (const DecodeStatus s = read_m_body(d, mb, tx, why); s != DecodeStatus::ok) return s;
  set_fan_identity(mb, wc);
  wc.t_utc_ns = h.t_utc_ns;
  wc.model_number = h.echo_sounder_id;
  wc.system_id = h.system_id;
  // txInfo and sectors.
  const std::size_t tx_bytes = r.peek_at<std::uint16_t>(tx);
  const std::size_t n_tx = r.peek_at<std::uint16_t>(tx + 2);
  const std::size_t sector_bytes = r.peek_at<std::uint16_t>(tx + 4);
  if (tx_bytes < kMwcTxInfoBytes || sector_bytes < kMwcTxSectorBytes ||
      tx + tx_bytes + n_tx * sector_bytes > end) {
    why = "txInfo or sector sizes exceed the datagram";
    return DecodeStatus::bad_field;
  }
  wc.heave_up_m = -r.peek_at<float>(tx + 8);
  std::size_t at = tx + tx_bytes;
  wc.tx_sectors.resize(n_tx);
  for (std::size_t i = 0; i < n_tx; ++i, at += sector_bytes) {
    model::TxSector& t = wc.tx_sectors[i];
    t.tilt_deg = r.peek_at<float>(at);
    t.centre_frequency_hz = r.peek_at<float>(at + 4);
    wc.tx_beamwidth_along_deg = r.peek_at<float>(at + 8);
    t.sector_index = static_cast<std::uint8_t>(r.peek_at<std::uint16_t>(at + 12));
  }
  // rxInfo.
  const std::size_t rx_bytes = r.peek_at<std::uint16_t>(at);
  const std::size_t n_beams = r.peek_at<std::uint16_t>(at + 2);
  const std::size_t beam_bytes = r.peek_at<std::uint8_t>(at + 4);
  const std::uint8_t phase_flag = r.peek_at<std::uint8_t>(at + 5);
  wc.tvg_function_x = r.peek_at<std::uint8_t>(at + 6);
  wc.tvg_offset_db = r.peek_at<std::int8_t>(at + 7);
  wc.sample_rate_hz = r.peek_at<float>(at + 8);
  wc.sound_speed_at_tx_m_s = r.peek_at<float>(at + 12);
  if (rx_bytes < kMwcRxInfoBytes || at + rx_bytes > end || beam_bytes < kMwcBeamBytesV0 ||
      phase_flag > 2) {
    why = "rxInfo size " + std::to_string(rx_bytes) + ", beam entry " + std::to_string(beam_bytes) +
          ", phaseFlag " + std::to_string(phase_flag);
    return DecodeStatus::bad_field;
  }
  wc.phase = static_cast<model::WaterColumnPhase>(phase_flag);
  const std::size_t phase_bytes = phase_flag == 0 ? 0 : (phase_flag == 1 ? 1 : 2);
  const bool high_res = h.version >= 1 && beam_bytes >= kMwcBeamBytes;
  at += rx_bytes;
  wc.beams.resize(n_beams);
  for (std::size_t i = 0; i < n_beams; ++i) {
    if (at + beam_bytes > end) {
      why = "beam " + std::to_string(i) + " runs past the datagram";
      return DecodeStatus::bad_field;
    }
    model::WaterColumnBeam& b = wc.beams[i];
    b.beam_angle_re_vertical_deg = flip(r.peek_at<float>(at));
    b.start_range_samples = r.peek_at<std::uint16_t>(at + 4);
    b.detected_range_samples = r.peek_at<std::uint16_t>(at + 6);
    b.tx_sector = static_cast<std::uint8_t>(r.peek_at<std::uint16_t>(at + 8));
    const std::size_t ns = r.peek_at<std::uint16_t>(at + 10);
    if (high_res) {
      const float dr = r.peek_at<float>(at + 12);
      if (std::isfinite(dr) && dr >= 0.0F && dr < 4.0e9F)
        b.detected_range_samples = static_cast<std::uint32_t>(std::lround(dr));
    }
    at += beam_bytes;
    if (ns * (1 + phase_bytes) > end - at) {
      why = "beam " + std::to_string(i) + ": " + std::to_string(ns) + " samples exceed the datagram";
      return DecodeStatus::bad_field;
    }
    b.first_sample = static_cast<std::uint32_t>(wc.amplitude_cdb.size());
    b.num_samples = static_cast<std::uint32_t>(ns);
    for (std::size_t k = 0; k < ns; ++k)
      wc.amplitude_cdb.push_back(lv::half_db_to_cdb(static_cast<std::int8_t>(d[at + k])));
    at += ns;
    for (std::size_t k = 0; k < ns && phase_bytes == 1; ++k)
      wc.phase_cdeg.push_back(lv::phase8_to_cdeg(static_cast<std::int8_t>(d[at + k])));
    for (std::size_t k = 0; k < ns && phase_bytes == 2; ++k)
      wc.phase_cdeg.push_back(r.peek_at<std::int16_t>(at + 2 * k));
    at += ns * phase_bytes;
  }
  return DecodeStatus::ok;
}

}  // namespace mbemu::protocols::kmall
