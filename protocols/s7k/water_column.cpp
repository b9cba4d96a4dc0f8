#include "protocols/s7k/water_column.hpp"

#include <algorithm>
#include <cmath>

#include "protocols/byte_io.hpp"
#include "protocols/water_column_levels.hpp"

namespace mbemu::protocols::s7k {
namespace {

namespace lv = wc_levels;

/// Samples from range 0 to the end of the longest beam: the 7018 grid.
std::size_t grid_samples(const model::WaterColumn& wc) noexcept {
  std::size_t n = 0;
  for (const model::WaterColumnBeam& b : wc.beams)
    n = std::max<std::size_t>(n, static_cast<std::size_t>(b.start_range_samples) + b.num_samples);
  return n;
}

/// Magnitude and 7k phase of beam `b` at grid sample `s` (0 outside the beam's samples).
struct Sample7k {
  std::uint16_t magnitude = 0;
  std::int16_t phase = 0;
};
Sample7k sample_at(const model::WaterColumn& wc, const model::WaterColumnBeam& b, std::size_t s) noexcept {
  if (s < b.start_range_samples || s - b.start_range_samples >= b.num_samples) return {};
  const std::size_t at = b.first_sample + (s - b.start_range_samples);
  if (at >= wc.amplitude_cdb.size()) return {};
  Sample7k out;
  out.magnitude = lv::cdb_to_magnitude(wc.amplitude_cdb[at]);
  if (at < wc.phase_cdeg.size()) out.phase = lv::cdeg_to_phase7k(wc.phase_cdeg[at]);
  return out;
}

/// The head both records' RTH start with: sonar id, ping number, multi-ping sequence, beams.
std::size_t read_rth_head(ByteReader& r, model::WaterColumn& wc) noexcept {
  wc.serial_number = static_cast<std::uint32_t>(r.get<std::uint64_t>());
  wc.ping_counter = r.get<std::uint32_t>();
  r.skip(2);  // multi-ping sequence
  return r.get<std::uint16_t>();
}

std::uint16_t beams_of(const model::WaterColumn& wc) noexcept {
  return static_cast<std::uint16_t>(std::min<std::size_t>(wc.beams.size(), 65535));
}

}  // namespace

std::uint32_t CompressedWaterColumnOptions::flags() const noexcept {
  std::uint32_t f = 0;
  if (truncate_after_bottom) f |= k7042TruncateAfterBottom;
  if (magnitude_only) f |= k7042MagnitudeOnly;
  if (eight_bit) f |= k7042EightBit;
  if (downsampling != Downsampling::none && downsampling_divisor >= 2) {
    f |= static_cast<std::uint32_t>(std::min<std::uint8_t>(downsampling_divisor, 15)) << 4U;
    f |= static_cast<std::uint32_t>(downsampling) << 8U;
  }
  return f;
}

// ---- 7018 ---------------------------------------------------------------------------------------

void encode_beamformed(std::vector<std::uint8_t>& out, const model::WaterColumn& wc, const Source& src) {
  RecordBuilder rb(out);
  rb.begin(frame_for(kBeamformed, wc.t_utc_ns, src));
  ByteWriter w(out);
  const std::uint16_t n_beams = beams_of(wc);
  const std::size_t n_samples = grid_samples(wc);
  w.put<std::uint64_t>(wc.serial_number);
  w.put<std::uint32_t>(wc.ping_counter);
  w.put<std::uint16_t>(0);  // multi-ping sequence: not multi-ping
  w.put<std::uint16_t>(n_beams);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(n_samples));
  w.zeros(8 * sizeof(std::uint32_t));
  // Sample-major: all beams of sample 0, then of sample 1, ...
  for (std::size_t s = 0; s < n_samples; ++s) {
    for (std::size_t i = 0; i < n_beams; ++i) {
      const Sample7k v = sample_at(wc, wc.beams[i], s);
      w.put<std::uint16_t>(v.magnitude);
      w.put<std::int16_t>(v.phase);
    }
  }
  rb.end();
}

DecodeStatus decode_beamformed(const RecordView& v, model::WaterColumn& wc) {
  const float rate = wc.sample_rate_hz;
  const float speed = wc.sound_speed_at_tx_m_s;
  wc.clear();
  wc.sample_rate_hz = rate;
  wc.sound_speed_at_tx_m_s = speed;
  ByteReader r(v.body);
  const std::size_t n_beams = read_rth_head(r, wc);
  const std::size_t n_samples = r.get<std::uint32_t>();
  r.skip(32);
  if (!r.ok()) return DecodeStatus::bad_length;
  if (n_beams != 0 && n_samples > r.remaining() / (4 * n_beams)) return DecodeStatus::bad_field;
  wc.t_utc_ns = v.frame.t_utc_ns;
  wc.phase = model::WaterColumnPhase::bits16;
  wc.beams.resize(n_beams);
  for (std::size_t i = 0; i < n_beams; ++i) {
    wc.beams[i].first_sample = static_cast<std::uint32_t>(i * n_samples);
    wc.beams[i].num_samples = static_cast<std::uint32_t>(n_samples);
  }
  wc.amplitude_cdb.resize(n_beams * n_samples);
  wc.phase_cdeg.resize(n_beams * n_samples);
  for (std::size_t s = 0; s < n_samples; ++s) {
    for (std::size_t i = 0; i < n_beams; ++i) {
      const std::size_t at = i * n_samples + s;  // the model is beam-major
      wc.amplitude_cdb[at] = lv::magnitude_to_cdb(r.get<std::uint16_t>());
      wc.phase_cdeg[at] = lv::phase7k_to_cdeg(r.get<std::int16_t>());
    }
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

// ---- 7042 ---------------------------------------------------------------------------------------

void encode_compressed_water_column(std::vector<std::uint8_t>& out, const model::WaterColumn& wc,
                                    const CompressedWaterColumnOptions& options, const Source& src) {
  const std::uint32_t flags = options.flags();
  const std::size_t divisor = (flags & 0xF00U) != 0 ? ((flags >> 4U) & 0xFU) : 1;
  const auto mode = static_cast<Downsampling>((flags >> 8U) & 0xFU);
  const bool with_phase = !options.magnitude_only;
  const std::uint16_t n_beams = beams_of(wc);
  const std::size_t nominal = grid_samples(wc);
  // Per beam: samples kept on the grid (from range 0), before down-sampling.
  auto kept = [&](const model::WaterColumnBeam& b) -> std::size_t {
    if (!options.truncate_after_bottom || b.detected_range_samples == 0) return nominal;
    const auto limit = static_cast<std::size_t>(std::ceil(b.detected_range_samples * 1.1));
    return std::min(nominal, limit + 1);
  };
  auto out_count = [&](std::size_t n) { return (n + divisor - 1) / divisor; };
  std::size_t max_out = 0;
  for (std::size_t i = 0; i < n_beams; ++i) max_out = std::max(max_out, out_count(kept(wc.beams[i])));

  RecordBuilder rb(out);
  rb.begin(frame_for(kCompressedWaterColumn, wc.t_utc_ns, src));
  ByteWriter w(out);
  w.put<std::uint64_t>(wc.serial_number);
  w.put<std::uint32_t>(wc.ping_counter);
  w.put<std::uint16_t>(0);
  w.put<std::uint16_t>(n_beams);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(out_count(nominal)));  // nominal samples
  w.put<std::uint32_t>(static_cast<std::uint32_t>(max_out));            // compressed samples
  w.put<std::uint32_t>(flags);
  w.put<std::uint32_t>(0);  // first sample: no range blanking
  w.put<float>(wc.sample_rate_hz / static_cast<float>(divisor));
  w.put<float>(static_cast<float>(lv::kCompressionFactor7042));  // bit 13 clear: 40 applies
  w.put<std::uint32_t>(0);
  for (std::size_t i = 0; i < n_beams; ++i) {
    const model::WaterColumnBeam& b = wc.beams[i];
    const std::size_t n = kept(b);
    const std::size_t n_out = out_count(n);
    w.put<std::uint16_t>(static_cast<std::uint16_t>(i));
    w.put<std::uint32_t>(static_cast<std::uint32_t>(n_out));
    for (std::size_t k = 0; k < n_out; ++k) {
      // The window of `divisor` samples this output sample stands for.
      const std::size_t lo = k * divisor;
      const std::size_t hi = std::min(n, lo + divisor);
      Sample7k v = sample_at(wc, b, std::min(lo + divisor / 2, hi - 1));
      if (mode == Downsampling::peak || mode == Downsampling::average) {
        double sum = 0.0;
        Sample7k peak = sample_at(wc, b, lo);
        for (std::size_t s = lo; s < hi; ++s) {
          const Sample7k x = sample_at(wc, b, s);
          sum += x.magnitude;
          if (x.magnitude > peak.magnitude) peak = x;
        }
        if (mode == Downsampling::peak) v = peak;
        else v.magnitude = static_cast<std::uint16_t>(std::lround(sum / static_cast<double>(hi - lo)));
      }
      if (options.eight_bit) {
        w.put<std::uint8_t>(lv::magnitude_to_db8(v.magnitude));
        if (with_phase) w.put<std::int8_t>(static_cast<std::int8_t>(v.phase >> 8));
      } else {
        w.put<std::uint16_t>(v.magnitude);
        if (with_phase) w.put<std::int16_t>(v.phase);
      }
    }
  }
  rb.end();
}

DecodeStatus decode_compressed_water_column(const RecordView& v, model::WaterColumn& wc) {
  const float speed = wc.sound_speed_at_tx_m_s;
  wc.clear();
  wc.sound_speed_at_tx_m_s = speed;
  ByteReader r(v.body);
  const std::size_t n_beams = read_rth_head(r, wc);
  r.skip(8);  // nominal and compressed sample counts (each beam states its own)
  const std::uint32_t flags = r.get<std::uint32_t>();
  const std::uint32_t first = r.get<std::uint32_t>();
  wc.sample_rate_hz = r.get<float>();
  r.skip(8);
  if (!r.ok()) return DecodeStatus::bad_length;
  const bool eight_bit = (flags & k7042EightBit) != 0;
  const bool bits32 = (flags & k7042Bits32) != 0;
  if (eight_bit && bits32) return DecodeStatus::bad_field;
  const bool with_phase = (flags & k7042MagnitudeOnly) == 0;
  const std::size_t mag_bytes = eight_bit ? 1 : (bits32 ? 4 : 2);
  const std::size_t phase_bytes = !with_phase ? 0 : ((eight_bit || bits32) ? 1 : 2);
  const std::size_t per_sample = mag_bytes + phase_bytes;
  wc.t_utc_ns = v.frame.t_utc_ns;
  wc.phase = !with_phase ? model::WaterColumnPhase::off
                         : (phase_bytes == 1 ? model::WaterColumnPhase::bits8 : model::WaterColumnPhase::bits16);
  wc.beams.resize(n_beams);
  for (model::WaterColumnBeam& b : wc.beams) {
    r.skip(2);  // beam number
    if ((flags & k7042SegmentNumbers) != 0) r.skip(1);
    const std::size_t n = r.get<std::uint32_t>();
    if (!r.ok()) return DecodeStatus::bad_length;
    if (n > r.remaining() / per_sample) return DecodeStatus::bad_field;
    b.start_range_samples = first;
    b.first_sample = static_cast<std::uint32_t>(wc.amplitude_cdb.size());
    b.num_samples = static_cast<std::uint32_t>(n);
    for (std::size_t k = 0; k < n; ++k) {
      double magnitude = 0.0;
      if (eight_bit) magnitude = lv::db8_to_magnitude(r.get<std::uint8_t>());
      else if (bits32) magnitude = r.get<std::uint32_t>();
      else magnitude = r.get<std::uint16_t>();
      wc.amplitude_cdb.push_back(lv::magnitude_to_cdb(magnitude));
      if (phase_bytes == 1) {
        wc.phase_cdeg.push_back(lv::phase7k_to_cdeg(static_cast<std::int16_t>(r.get<std::int8_t>() * 256)));
      } else if (phase_bytes == 2) {
        wc.phase_cdeg.push_back(lv::phase7k_to_cdeg(r.get<std::int16_t>()));
      }
    }
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

}  // namespace mbemu::protocols::s7k
