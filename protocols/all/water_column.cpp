#include "protocols/all/water_column.hpp"

#include <algorithm>
#include <cmath>

#include "protocols/water_column_levels.hpp"

namespace mbemu::protocols::all {
namespace {

namespace lv = wc_levels;

// Common header (16) + ETX + checksum + a possible spare byte.
constexpr std::size_t kFixedBytes = kHeaderBytes + 4;

std::size_t samples_of(const model::WaterColumn& wc, const model::WaterColumnBeam& b) noexcept {
  const std::size_t first = std::min<std::size_t>(b.first_sample, wc.amplitude_cdb.size());
  return std::min<std::size_t>({b.num_samples, wc.amplitude_cdb.size() - first, 65535});
}

/// The beams from `first` that fit one datagram of at most max_bytes, and their sample counts
/// (a lone beam that does not fit is cut). Returns the end beam index.
std::size_t fit(const model::WaterColumn& wc, std::size_t first, std::size_t max_bytes,
                std::size_t* last_samples) noexcept {
  const std::size_t n_tx = std::min<std::size_t>(wc.tx_sectors.size(), 65535);
  std::size_t used = kFixedBytes + kWcHeaderBytes + n_tx * kWcTxBytes;
  std::size_t i = first;
  const std::size_t n_beams = std::min<std::size_t>(wc.beams.size(), 65535);
  while (i < n_beams) {
    std::size_t ns = samples_of(wc, wc.beams[i]);
    if (used + kWcBeamBytes + ns > max_bytes) {
      if (i > first) break;
      ns = max_bytes > used + kWcBeamBytes ? max_bytes - used - kWcBeamBytes : 0;  // cut a lone beam
    }
    used += kWcBeamBytes + ns;
    if (last_samples != nullptr) *last_samples = ns;
    ++i;
  }
  return i;
}

}  // namespace

std::uint16_t water_column_datagrams(const model::WaterColumn& wc, std::size_t max_bytes) noexcept {
  const std::size_t n_beams = std::min<std::size_t>(wc.beams.size(), 65535);
  std::size_t first = 0;
  std::uint16_t n = 0;
  do {
    const std::size_t next = fit(wc, first, max_bytes, nullptr);
    ++n;
    if (next == first) break;  // nothing fits: one datagram without beams
    first = next;
  } while (first < n_beams && n < 65535);
  return n;
}

std::size_t encode_water_column(DatagramBuilder& b, const model::WaterColumn& wc, SystemIds ids,
                                std::size_t first_beam, std::uint16_t datagram_number,
                                std::uint16_t datagrams, std::size_t max_bytes) {
  std::size_t last_ns = 0;
  const std::size_t end = fit(wc, first_beam, max_bytes, &last_ns);
  b.begin('k', ids.model, wc.t_utc_ns, static_cast<std::uint16_t>(wc.ping_counter & 0xFFFFU), ids.serial);
  ByteWriter& w = b.writer();
  const std::size_t n_tx = std::min<std::size_t>(wc.tx_sectors.size(), 65535);
  w.put<std::uint16_t>(datagrams);
  w.put<std::uint16_t>(datagram_number);
  w.put<std::uint16_t>(static_cast<std::uint16_t>(n_tx));
  w.put<std::uint16_t>(static_cast<std::uint16_t>(std::min<std::size_t>(wc.beams.size(), 65535)));
  w.put<std::uint16_t>(static_cast<std::uint16_t>(end - first_beam));
  w.put<std::uint16_t>(static_cast<std::uint16_t>(lv::round_clamp(static_cast<double>(wc.sound_speed_at_tx_m_s) * 10.0, 0, 65535)));
  w.put<std::uint32_t>(static_cast<std::uint32_t>(lv::round_clamp(static_cast<double>(wc.sample_rate_hz) * 100.0, 0, 0x7FFFFFFF)));
  w.put<std::int16_t>(static_cast<std::int16_t>(lv::round_clamp(-static_cast<double>(wc.heave_up_m) * 100.0, -32768, 32767)));
  w.put<std::uint8_t>(wc.tvg_function_x);
  w.put<std::int8_t>(static_cast<std::int8_t>(lv::round_clamp(static_cast<double>(wc.tvg_offset_db), -128, 127)));
  w.put<std::uint8_t>(0);  // scanning info: no scanning
  w.zeros(3);              // spare
  for (std::size_t i = 0; i < n_tx; ++i) {
    const model::TxSector& t = wc.tx_sectors[i];
    w.put<std::int16_t>(static_cast<std::int16_t>(lv::round_clamp(static_cast<double>(t.tilt_deg) * 100.0, -32768, 32767)));
    w.put<std::uint16_t>(static_cast<std::uint16_t>(lv::round_clamp(static_cast<double>(t.centre_frequency_hz) / 10.0, 0, 65535)));
    w.put<std::uint8_t>(t.sector_index);
    w.put<std::uint8_t>(0);
  }
  for (std::size_t i = first_beam; i < end; ++i) {
    const model::WaterColumnBeam& beam = wc.beams[i];
    const std::size_t ns = i + 1 == end ? std::min(last_ns, samples_of(wc, beam)) : samples_of(wc, beam);
    w.put<std::int16_t>(static_cast<std::int16_t>(
        lv::round_clamp(-static_cast<double>(beam.beam_angle_re_vertical_deg) * 100.0, -32768, 32767)));  // port +
    w.put<std::uint16_t>(static_cast<std::uint16_t>(std::min<std::uint32_t>(beam.start_range_samples, 65535)));
    w.put<std::uint16_t>(static_cast<std::uint16_t>(ns));
    w.put<std::uint16_t>(static_cast<std::uint16_t>(std::min<std::uint32_t>(beam.detected_range_samples, 65535)));
    w.put<std::uint8_t>(beam.tx_sector);
    w.put<std::uint8_t>(static_cast<std::uint8_t>(i & 0xFFU));
    for (std::size_t k = 0; k < ns; ++k)
      w.put<std::int8_t>(lv::cdb_to_half_db(wc.amplitude_cdb[beam.first_sample + k]));
  }
  b.end();
  return end;
}

DecodeStatus decode_water_column(const DatagramView& d, model::WaterColumn& wc, WaterColumnPart& part) {
  wc.clear();
  ByteReader r(d.bytes, kHeaderBytes);
  // The body ends before ETX and the checksum (and a possible spare byte, ignored).
  const std::size_t end = d.bytes.size() >= 3 ? d.bytes.size() - 3 : 0;
  part.datagrams = r.get<std::uint16_t>();
  part.datagram_number = r.get<std::uint16_t>();
  const std::size_t n_tx = r.get<std::uint16_t>();
  part.total_beams = r.get<std::uint16_t>();
  const std::size_t n_beams = r.get<std::uint16_t>();
  const auto ssv = r.get<std::uint16_t>();
  const auto sfreq = r.get<std::uint32_t>();
  const auto heave = r.get<std::int16_t>();
  wc.tvg_function_x = r.get<std::uint8_t>();
  wc.tvg_offset_db = r.get<std::int8_t>();
  r.skip(4);  // scanning info, spare
  if (!r.ok() || r.pos() > end) return DecodeStatus::bad_length;
  if (part.datagrams == 0 || part.datagram_number == 0 || part.datagram_number > part.datagrams ||
      n_beams > part.total_beams || r.pos() + n_tx * kWcTxBytes > end)
    return DecodeStatus::bad_field;
  wc.ping_counter = d.header.counter;
  wc.t_utc_ns = d.header.t_utc_ns;
  wc.model_number = d.header.model;
  wc.serial_number = d.header.serial;
  wc.sound_speed_at_tx_m_s = static_cast<float>(ssv * 0.1);
  wc.sample_rate_hz = static_cast<float>(sfreq * 0.01);
  wc.heave_up_m = static_cast<float>(-heave * 0.01);
  wc.phase = model::WaterColumnPhase::off;
  wc.tx_sectors.resize(n_tx);
  for (model::TxSector& t : wc.tx_sectors) {
    t.tilt_deg = static_cast<float>(r.get<std::int16_t>() * 0.01);
    t.centre_frequency_hz = static_cast<float>(r.get<std::uint16_t>() * 10.0);
    t.sector_index = r.get<std::uint8_t>();
    r.skip(1);
  }
  wc.beams.resize(n_beams);
  for (model::WaterColumnBeam& b : wc.beams) {
    if (r.pos() + kWcBeamBytes > end) return DecodeStatus::bad_field;
    b.beam_angle_re_vertical_deg = static_cast<float>(-r.get<std::int16_t>() * 0.01);
    b.start_range_samples = r.get<std::uint16_t>();
    const std::size_t ns = r.get<std::uint16_t>();
    b.detected_range_samples = r.get<std::uint16_t>();
    b.tx_sector = r.get<std::uint8_t>();
    r.skip(1);  // beam number
    if (ns > end - r.pos()) return DecodeStatus::bad_field;
    b.first_sample = static_cast<std::uint32_t>(wc.amplitude_cdb.size());
    b.num_samples = static_cast<std::uint32_t>(ns);
    for (std::size_t k = 0; k < ns; ++k) wc.amplitude_cdb.push_back(lv::half_db_to_cdb(r.get<std::int8_t>()));
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

void append_water_column(model::WaterColumn& whole, const model::WaterColumn& part) {
  const auto offset = static_cast<std::uint32_t>(whole.amplitude_cdb.size());
  for (model::WaterColumnBeam b : part.beams) {
    b.first_sample += offset;
    whole.beams.push_back(b);
  }
  whole.amplitude_cdb.insert(whole.amplitude_cdb.end(), part.amplitude_cdb.begin(), part.amplitude_cdb.end());
}

}  // namespace mbemu::protocols::all
