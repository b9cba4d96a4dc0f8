#include "protocols/s7k/records.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string_view>

#include "protocols/byte_io.hpp"

namespace mbemu::protocols::s7k {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kKelvinOffset = 273.15;

float rad_f(double deg) noexcept { return static_cast<float>(deg * kDegToRad); }
float deg_f(double rad) noexcept { return static_cast<float>(rad * kRadToDeg); }

// Sizes of the fixed parts (bytes), from the DFD tables.
constexpr std::size_t kSettingsRth = 156;        // Table 40
constexpr std::size_t kRawDetectionRth = 99;     // Table 72
constexpr std::size_t kRawDetectionOdHead = 45;  // Table 233, per-ping part
constexpr std::size_t kRawDetectionOdBeam = 20;  // Table 233, per-beam part
constexpr std::size_t kVersionText = 128;        // 7030 version strings
constexpr std::size_t kInstallationRth = 4 + 4 * (2 + kVersionText) + 24 + 24 + 24 + 2 + 12 + 2 + 4;
constexpr std::size_t kFileHeaderRth = 16 + 2 + 2 + 16 + 4 + 4 + 64 + 16 + 64 + 128;  // Table 104
constexpr std::size_t kCatalogRth = 14;          // Table 107
constexpr std::size_t kCatalogEntry = 48;        // Table 108
constexpr std::size_t kConfigDescription = 60;


void put_time(ByteWriter& w, model::UtcNs t) {
  const Time7k k = to_time7k(t);
  w.put(k.year);
  w.put(k.day);
  w.put(k.seconds);
  w.put(k.hours);
  w.put(k.minutes);
}

model::UtcNs get_time(ByteReader& r) noexcept {
  Time7k k;
  k.year = r.get<std::uint16_t>();
  k.day = r.get<std::uint16_t>();
  k.seconds = r.get<float>();
  k.hours = r.get<std::uint8_t>();
  k.minutes = r.get<std::uint8_t>();
  return from_time7k(k);
}

std::uint16_t latency_ms(double latency_s) noexcept {
  if (!std::isfinite(latency_s)) return 0;
  const double ms = std::round(latency_s * 1000.0);
  return static_cast<std::uint16_t>(std::clamp(ms, 0.0, 65535.0));
}

// Model gga quality <-> 1003 quality flag and positioning method.
std::uint8_t method_for_gga(std::uint8_t gga) noexcept {
  switch (gga) {
    case 2: return 1;   // DGPS
    case 4: return 15;  // RTK fixed
    case 5: return 16;  // RTK float
    case 8: return 14;  // simulator: user defined
    default: return 0;  // GPS
  }
}
std::uint8_t gga_for_method(std::uint8_t quality_flag, std::uint8_t method) noexcept {
  if (quality_flag == 1) return 6;  // dead reckoning
  switch (method) {
    case 1: return 2;
    case 15: return 4;
    case 16: return 5;
    case 14: return 8;
    default: return 1;
  }
}

constexpr std::uint32_t k7kDevices[] = {20,   22,   30,   50,   52,   7012, 7100, 7101, 7102,
                                        7111, 7112, 7123, 7125, 7128, 7130, 7150, 7160, 8100,
                                        8101, 8102, 8111, 8123, 8124, 8125, 8128, 8150, 8160,
                                        13003, 13004, 13005, 13007, 13008, 14000, 14001, 14002};

const model::TxSector* sector_of(const model::Ping& ping, std::uint8_t index) noexcept {
  for (const model::TxSector& s : ping.tx_sectors) {
    if (s.sector_index == index) return &s;
  }
  return ping.tx_sectors.empty() ? nullptr : &ping.tx_sectors.front();
}

std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c; break;
    }
  }
  return out;
}

}  // namespace

RecordFrame frame_for(std::uint32_t type, model::UtcNs t_utc_ns, const Source& src) {
  RecordFrame f;
  f.record_type = type;
  f.t_utc_ns = t_utc_ns;
  f.device_id = src.device_id;
  f.enumerator = src.enumerator;
  f.flags = static_cast<std::uint16_t>(kFlagChecksumValid | (src.recorded ? kFlagRecorded : 0));
  return f;
}

std::uint32_t device_id_for_model(std::uint32_t model_number) noexcept {
  for (const std::uint32_t id : k7kDevices) {
    if (id == model_number) return id;
  }
  return kGenericMbesDevice;
}

// ---- 7000 Sonar Settings ------------------------------------------------------------------------

void encode_sonar_settings(std::vector<std::uint8_t>& out, const model::Ping& ping, const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(kSonarSettings, ping.t_utc_ns, src));
  ByteWriter w(out);
  const model::TxSector tx = ping.tx_sectors.empty() ? model::TxSector{} : ping.tx_sectors.front();
  w.put(static_cast<std::uint64_t>(ping.serial_number));
  w.put(ping.ping_counter);
  w.put(static_cast<std::uint16_t>(ping.swaths_per_ping > 1 ? ping.swath_along_position + 1 : 0));
  w.put(tx.centre_frequency_hz);
  w.put(ping.sample_rate_hz);
  w.put(tx.bandwidth_hz);                                     // receiver bandwidth
  w.put(tx.signal_length_s);                                  // tx pulse width
  w.put(static_cast<std::uint32_t>(tx.waveform == 0 ? 0 : 1));  // CW / linear chirp
  w.put(std::uint32_t{0});                                    // envelope: tapered rectangular
  w.put(0.0F);                                                // envelope parameter
  w.put(std::uint16_t{1});                                    // single ping
  w.put(std::uint16_t{0});
  w.put(ping.ping_rate_hz);                                   // max ping rate
  w.put(ping.ping_rate_hz > 0.0F ? 1.0F / ping.ping_rate_hz : 0.0F);  // ping period
  w.put(ping.max_depth_m);                                    // range selection
  w.put(tx.source_level_db);                                  // power selection
  w.put(0.0F);                                                // gain selection
  // Control flags: bit 15 active, bits 27-28 timestamp state 3 (ok).
  w.put(static_cast<std::uint32_t>((1U << 15U) | (3U << 27U)));
  w.put(std::uint32_t{0});                                    // projector id
  w.put(rad_f(tx.tilt_deg));                                  // projector steering vertical
  w.put(0.0F);                                                // projector steering horizontal
  w.put(rad_f(ping.tx_beamwidth_deg));                        // -3 dB along track
  w.put(rad_f(static_cast<double>(ping.max_coverage_port_deg + ping.max_coverage_stbd_deg)));
  w.put(tx.focus_range_m);
  w.put(std::uint32_t{0});                                    // projector weighting
  w.put(0.0F);
  w.put(std::uint32_t{0});                                    // transmit flags
  w.put(std::uint32_t{0});                                    // hydrophone id
  w.put(std::uint32_t{0});                                    // receive weighting
  w.put(0.0F);
  w.put(std::uint32_t{1});                                    // receive flags: roll compensated
  w.put(rad_f(ping.rx_beamwidth_deg));
  w.put(0.0F);                                                // bottom detect min range
  w.put(0.0F);                                                // max range
  w.put(ping.min_depth_m);
  w.put(ping.max_depth_m);
  w.put(ping.absorption_db_per_km);
  w.put(ping.sound_speed_at_tx_m_s);
  w.put(static_cast<float>(kSpreadingLossDb));
  w.put(std::uint16_t{0});
  b.end();
}

DecodeStatus decode_sonar_settings(const RecordView& v, model::Ping& ping) noexcept {
  if (v.body.size() < kSettingsRth) return DecodeStatus::bad_length;
  ByteReader r(v.body);
  ping.serial_number = static_cast<std::uint32_t>(r.get<std::uint64_t>());
  ping.ping_counter = r.get<std::uint32_t>();
  const auto multi = r.get<std::uint16_t>();
  ping.swaths_per_ping = multi > 0 ? std::max<std::uint8_t>(ping.swaths_per_ping, 2) : 1;
  ping.swath_along_position = static_cast<std::uint8_t>(multi > 0 ? multi - 1 : 0);
  model::TxSector tx;
  tx.centre_frequency_hz = r.get<float>();
  ping.sample_rate_hz = r.get<float>();
  tx.bandwidth_hz = r.get<float>();
  tx.signal_length_s = r.get<float>();
  tx.effective_signal_length_s = tx.signal_length_s;
  tx.waveform = r.get<std::uint32_t>() == 0 ? 0 : 1;
  r.skip(4 + 4 + 2 + 2);
  ping.ping_rate_hz = r.get<float>();
  r.skip(4);
  ping.max_depth_m = r.get<float>();
  tx.source_level_db = r.get<float>();
  r.skip(4 + 4 + 4);
  tx.tilt_deg = deg_f(r.get<float>());
  r.skip(4);
  ping.tx_beamwidth_deg = deg_f(r.get<float>());
  const float coverage_deg = deg_f(r.get<float>());
  ping.max_coverage_port_deg = coverage_deg / 2.0F;
  ping.max_coverage_stbd_deg = coverage_deg / 2.0F;
  tx.focus_range_m = r.get<float>();
  r.skip(4 + 4 + 4 + 4 + 4 + 4 + 4);
  ping.rx_beamwidth_deg = deg_f(r.get<float>());
  r.skip(8);
  ping.min_depth_m = r.get<float>();
  const float max_depth_m = r.get<float>();
  if (max_depth_m > 0.0F) ping.max_depth_m = max_depth_m;
  ping.absorption_db_per_km = r.get<float>();
  tx.absorption_db_per_km = ping.absorption_db_per_km;
  ping.sound_speed_at_tx_m_s = r.get<float>();
  if (!r.ok()) return DecodeStatus::bad_length;
  ping.t_utc_ns = v.frame.t_utc_ns;
  ping.model_number = static_cast<std::uint16_t>(v.frame.device_id);
  ping.tx_sectors.assign(1, tx);
  return DecodeStatus::ok;
}

// ---- 7004 Beam Geometry -------------------------------------------------------------------------

void encode_beam_geometry(std::vector<std::uint8_t>& out, const model::Ping& ping, const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(kBeamGeometry, ping.t_utc_ns, src));
  ByteWriter w(out);
  w.put(static_cast<std::uint64_t>(ping.serial_number));
  w.put(static_cast<std::uint32_t>(ping.soundings.size()));
  for (const model::Sounding& s : ping.soundings) w.put(rad_f(s.along_angle_deg));
  for (const model::Sounding& s : ping.soundings) w.put(rad_f(s.beam_angle_re_rx_deg));
  for (std::size_t i = 0; i < ping.soundings.size(); ++i) w.put(rad_f(ping.tx_beamwidth_deg));
  for (std::size_t i = 0; i < ping.soundings.size(); ++i) w.put(rad_f(ping.rx_beamwidth_deg));
  // Tx delay per beam in fractional samples (the sector's transmit delay).
  for (const model::Sounding& s : ping.soundings) {
    const model::TxSector* tx = sector_of(ping, s.tx_sector);
    w.put(tx != nullptr ? tx->transmit_delay_s * ping.sample_rate_hz : 0.0F);
  }
  b.end();
}

DecodeStatus decode_beam_geometry(const RecordView& v, BeamGeometry& out) {
  ByteReader r(v.body);
  out.sonar_id = r.get<std::uint64_t>();
  const auto n = r.get<std::uint32_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  // Four arrays, or five with the tx delays (DFD: check the record length).
  if (static_cast<std::uint64_t>(n) * 16U > r.remaining()) return DecodeStatus::bad_field;
  auto read_array = [&](std::vector<float>& a) {
    a.resize(n);
    for (float& x : a) x = r.get<float>();
  };
  read_array(out.along_rad);
  read_array(out.across_rad);
  read_array(out.width_along_rad);
  read_array(out.width_across_rad);
  out.tx_delay_samples.clear();
  if (r.ok() && r.remaining() >= static_cast<std::size_t>(n) * 4U) read_array(out.tx_delay_samples);
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

void restore_tx_sectors(const BeamGeometry& g, model::Ping& ping) {
  if (g.tx_delay_samples.empty() || ping.soundings.empty() || ping.sample_rate_hz <= 0.0F) return;
  for (const model::Sounding& s : ping.soundings)
    if (s.beam_index >= g.tx_delay_samples.size() || s.beam_index >= g.along_rad.size()) return;
  // At most 16 runs (Kongsberg's largest layouts are 9 per swath); more means per-beam angles
  // that are no sector layout: the ping keeps its one sector.
  constexpr std::size_t kMaxRuns = 16;
  std::size_t runs = 0;
  for (std::size_t i = 0; i < ping.soundings.size(); ++i) {
    const std::uint16_t b = ping.soundings[i].beam_index;
    const std::uint16_t p = i == 0 ? b : ping.soundings[i - 1].beam_index;
    if (i == 0 || g.tx_delay_samples[b] != g.tx_delay_samples[p] || g.along_rad[b] != g.along_rad[p])
      ++runs;
  }
  if (runs > kMaxRuns) return;
  const model::TxSector like = ping.tx_sectors.empty() ? model::TxSector{} : ping.tx_sectors.front();
  ping.tx_sectors.clear();
  float delay = 0.0F, along = 0.0F;
  for (model::Sounding& s : ping.soundings) {
    const float d = g.tx_delay_samples[s.beam_index];
    const float a = g.along_rad[s.beam_index];
    if (s.detection_type == model::DetectionType::extra) {
      s.tx_sector = ping.tx_sectors.empty() ? 0 : ping.tx_sectors.back().sector_index;
      continue;
    }
    if (ping.tx_sectors.empty() || d != delay || a != along) {
      model::TxSector t = like;
      t.sector_index = static_cast<std::uint8_t>(std::min<std::size_t>(ping.tx_sectors.size(), 255));
      t.transmit_delay_s = d / ping.sample_rate_hz;
      t.tilt_deg = deg_f(a);
      ping.tx_sectors.push_back(t);
      delay = d;
      along = a;
    }
    s.tx_sector = ping.tx_sectors.back().sector_index;
  }
}

// ---- 7027 Raw Detection -------------------------------------------------------------------------

void encode_raw_detection(std::vector<std::uint8_t>& out, const model::Ping& ping, const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(kRawDetection, ping.t_utc_ns, src));
  ByteWriter w(out);
  const double fs = ping.sample_rate_hz;
  const double c =
      ping.sound_speed_at_tx_m_s > 0.0F ? static_cast<double>(ping.sound_speed_at_tx_m_s) : 1500.0;
  const model::TxSector tx = ping.tx_sectors.empty() ? model::TxSector{} : ping.tx_sectors.front();
  // RTH (Table 72).
  w.put(static_cast<std::uint64_t>(ping.serial_number));
  w.put(ping.ping_counter);
  w.put(static_cast<std::uint16_t>(ping.swaths_per_ping > 1 ? ping.swath_along_position + 1 : 0));
  w.put(static_cast<std::uint32_t>(ping.soundings.size()));
  w.put(kDetectionBytes);
  w.put(std::uint8_t{2});        // detection algorithm: G2
  w.put(std::uint32_t{2});       // uncertainty method: Ifremer
  w.put(ping.sample_rate_hz);
  w.put(rad_f(tx.tilt_deg));     // tx angle (pitch steering)
  w.put(0.0F);                   // applied roll: zero, the beams are roll stabilised
  w.zeros(15 * 4);
  // RD (Table 73), one entry per sounding.
  for (const model::Sounding& s : ping.soundings) {
    const double point = static_cast<double>(s.twtt_s) * fs;
    std::uint32_t flags = 1U << 2U;  // quality type 1 (brightness and colinearity bits)
    if (s.detection_method == model::DetectionMethod::amplitude) flags |= 1U;
    if (s.detection_method == model::DetectionMethod::phase) flags |= 2U;
    if (s.detection_type == model::DetectionType::extra) flags |= 1U << 9U;  // priority 1
    std::uint32_t quality = 0;
    if (s.invalid_reason == model::InvalidReason::none) {
      quality = s.detection_type == model::DetectionType::rejected ? 1U : 3U;
    }
    // Bits 24-31 (reserved in the DFD) carry the beam flag in MB-System's convention, which its
    // format 89 reader takes from there: 0x01 null (no detection), 0x81 flagged by the sonar.
    // Readers that follow the DFD ignore them; the decoder reads only bits 0-1.
    if (s.invalid_reason != model::InvalidReason::none) {
      quality |= 0x01U << 24U;
    } else if (s.detection_type == model::DetectionType::rejected) {
      quality |= 0x81U << 24U;
    }
    const double range_m = 0.5 * static_cast<double>(s.twtt_s) * c;
    const double half_window = 0.5 * static_cast<double>(s.detection_window_s) * fs;
    w.put(s.beam_index);
    w.put(static_cast<float>(point));
    w.put(rad_f(s.beam_angle_re_rx_deg));
    w.put(flags);
    w.put(quality);
    w.put(range_m > 0.0 ? static_cast<float>(static_cast<double>(s.uncertainty_vertical_m) / range_m) : 0.0F);
    w.put(static_cast<float>(std::pow(10.0, static_cast<double>(s.reflectivity_db) / 20.0)));
    w.put(static_cast<float>(point - half_window));
    w.put(static_cast<float>(point + half_window));
  }
  // OD (Appendix A.4): per-ping navigation and attitude, per-beam position.
  b.mark_optional_data(kRawDetection);
  w.put(tx.centre_frequency_hz);
  w.put(ping.lat_deg * kDegToRad);
  w.put(ping.lon_deg * kDegToRad);
  w.put(rad_f(ping.heading_deg));
  w.put(std::uint8_t{0});  // height source: none (depths re the waterline)
  w.put(0.0F);             // tide
  w.put(rad_f(ping.roll_deg));
  w.put(rad_f(ping.pitch_deg));
  w.put(ping.heave_up_m);
  w.put(ping.tx_transducer_depth_m);  // vehicle depth
  for (const model::Sounding& s : ping.soundings) {
    const double angle_rad = static_cast<double>(s.beam_angle_re_vertical_deg) * kDegToRad;
    const double along_rad = static_cast<double>(s.along_angle_deg) * kDegToRad;
    w.put(s.z_m - ping.z_water_level_re_ref_m);  // depth re the waterline (down)
    w.put(s.x_m);                                // along track
    w.put(s.y_m);                                // across track
    w.put(static_cast<float>(std::fabs(angle_rad)));  // pointing angle from vertical
    // Azimuth of the beam's horizontal direction, from starboard towards forward.
    w.put(static_cast<float>(std::atan2(std::sin(along_rad), std::sin(angle_rad))));
  }
  b.end();
}

DecodeStatus decode_raw_detection(const RecordView& v, model::Ping& ping, double waterline_z_m) {
  ByteReader r(v.body);
  ping.serial_number = static_cast<std::uint32_t>(r.get<std::uint64_t>());
  ping.ping_counter = r.get<std::uint32_t>();
  const auto multi = r.get<std::uint16_t>();
  const auto n = r.get<std::uint32_t>();
  const auto entry = r.get<std::uint32_t>();
  r.skip(1);
  r.skip(4);
  const float fs = r.get<float>();
  r.skip(4 + 4 + 60);
  if (!r.ok()) return DecodeStatus::bad_length;
  if (entry < kDetectionBytes || static_cast<std::uint64_t>(n) * entry > r.remaining()) {
    return DecodeStatus::bad_field;
  }
  ping.t_utc_ns = v.frame.t_utc_ns;
  ping.model_number = static_cast<std::uint16_t>(v.frame.device_id);
  if (multi > 0) {
    ping.swaths_per_ping = std::max<std::uint8_t>(ping.swaths_per_ping, 2);
    ping.swath_along_position = static_cast<std::uint8_t>(multi - 1);
  }
  if (fs > 0.0F) ping.sample_rate_hz = fs;
  const double c =
      ping.sound_speed_at_tx_m_s > 0.0F ? static_cast<double>(ping.sound_speed_at_tx_m_s) : 1500.0;
  ping.soundings.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    ByteReader e(v.body, kRawDetectionRth + static_cast<std::size_t>(i) * entry);
    model::Sounding& s = ping.soundings[i];
    s = model::Sounding{};
    s.beam_index = e.get<std::uint16_t>();
    const float point = e.get<float>();
    s.beam_angle_re_rx_deg = deg_f(e.get<float>());
    s.beam_angle_re_vertical_deg = s.beam_angle_re_rx_deg;  // refined by the optional data
    const auto flags = e.get<std::uint32_t>();
    const auto quality = e.get<std::uint32_t>();
    const float uncertainty = e.get<float>();
    const float intensity = e.get<float>();
    const float min_limit = e.get<float>();
    const float max_limit = e.get<float>();
    s.twtt_s = fs > 0.0F ? point / fs : 0.0F;
    s.detection_method = (flags & 2U) != 0   ? model::DetectionMethod::phase
                         : (flags & 1U) != 0 ? model::DetectionMethod::amplitude
                                             : model::DetectionMethod::none;
    const std::uint32_t quality_type = (flags >> 2U) & 0x7FU;
    const std::uint32_t priority = (flags >> 9U) & 0xFU;
    s.detection_type = priority > 0 ? model::DetectionType::extra : model::DetectionType::normal;
    if (quality_type == 1) {
      if ((quality & 3U) == 0) {
        s.invalid_reason = model::InvalidReason::no_bottom;
      } else if ((quality & 3U) != 3U) {
        s.detection_type = model::DetectionType::rejected;
      }
    }
    const double range_m = 0.5 * static_cast<double>(s.twtt_s) * c;
    s.uncertainty_vertical_m = static_cast<float>(static_cast<double>(uncertainty) * range_m);
    s.reflectivity_db =
        intensity > 0.0F ? static_cast<float>(20.0 * std::log10(static_cast<double>(intensity))) : -100.0F;
    s.detection_window_s = fs > 0.0F ? (max_limit - min_limit) / fs : 0.0F;
    if (!e.ok()) return DecodeStatus::bad_length;
  }
  // Optional data (Appendix A.4), when present and complete.
  if (v.frame.optional_data_id == kRawDetection &&
      v.optional_data.size() >= kRawDetectionOdHead + static_cast<std::size_t>(n) * kRawDetectionOdBeam) {
    ByteReader o(v.optional_data);
    const float frequency_hz = o.get<float>();
    ping.lat_deg = o.get<double>() * kRadToDeg;
    ping.lon_deg = o.get<double>() * kRadToDeg;
    ping.heading_deg = deg_f(o.get<float>());
    o.skip(1 + 4);
    ping.roll_deg = deg_f(o.get<float>());
    ping.pitch_deg = deg_f(o.get<float>());
    ping.heave_up_m = o.get<float>();
    ping.tx_transducer_depth_m = o.get<float>();
    ping.z_water_level_re_ref_m = static_cast<float>(waterline_z_m);
    if (ping.tx_sectors.empty()) ping.tx_sectors.emplace_back();
    if (frequency_hz > 0.0F) ping.tx_sectors.front().centre_frequency_hz = frequency_hz;
    for (model::Sounding& s : ping.soundings) {
      const float depth_m = o.get<float>();
      s.x_m = o.get<float>();
      s.y_m = o.get<float>();
      const float pointing = o.get<float>();
      const float azimuth = o.get<float>();
      s.z_m = static_cast<float>(static_cast<double>(depth_m) + waterline_z_m);
      const bool port = std::cos(static_cast<double>(azimuth)) < 0.0;
      s.beam_angle_re_vertical_deg = deg_f(port ? -pointing : pointing);
    }
    if (!o.ok()) return DecodeStatus::bad_length;
  }
  return DecodeStatus::ok;
}

// ---- 7030 Installation, 7001 Configuration -------------------------------------------------------

namespace {
void put_version_text(ByteWriter& w, const std::string& s) {
  const std::size_t n = std::min(s.size(), kVersionText - 1);
  w.put(static_cast<std::uint16_t>(n));
  w.fixed_text(s.substr(0, n), kVersionText);
}
std::string get_version_text(ByteReader& r) {
  const auto n = r.get<std::uint16_t>();
  std::string s = r.text(kVersionText);
  if (s.size() > n) s.resize(n);
  return s;
}
void put_offsets(ByteWriter& w, const model::Offsets& o, bool angles) {
  w.put(static_cast<float>(o.y_m));   // X starboard
  w.put(static_cast<float>(o.x_m));   // Y forward
  w.put(static_cast<float>(-o.z_m));  // Z up
  if (angles) {
    w.put(rad_f(o.roll_deg));
    w.put(rad_f(o.pitch_deg));
    w.put(rad_f(o.heading_deg));
  }
}
void get_offsets(ByteReader& r, model::Offsets& o, bool angles) {
  o.y_m = r.get<float>();
  o.x_m = r.get<float>();
  o.z_m = -static_cast<double>(r.get<float>());
  if (angles) {
    o.roll_deg = static_cast<double>(r.get<float>()) * kRadToDeg;
    o.pitch_deg = static_cast<double>(r.get<float>()) * kRadToDeg;
    o.heading_deg = static_cast<double>(r.get<float>()) * kRadToDeg;
  }
}
}  // namespace

void encode_installation(std::vector<std::uint8_t>& out, const model::Installation& inst,
                         float frequency_hz, model::UtcNs t_utc_ns, const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(kInstallation, t_utc_ns, src));
  ByteWriter w(out);
  w.put(frequency_hz);
  put_version_text(w, inst.model_name);        // firmware version info
  put_version_text(w, inst.software_version);  // software version info
  put_version_text(w, "mbemu 7k 1.0");         // 7k software version info
  put_version_text(w, "5");                    // record protocol version info
  put_offsets(w, inst.tx, true);
  put_offsets(w, inst.rx, true);
  put_offsets(w, inst.motion_sensor, true);
  w.put(latency_ms(inst.motion_sensor.latency_s));
  put_offsets(w, inst.position_antenna, false);
  w.put(latency_ms(inst.position_antenna.latency_s));
  w.put(static_cast<float>(-inst.waterline_z_m));  // reference point to waterline, Z up
  b.end();
}

DecodeStatus decode_installation(const RecordView& v, model::Installation& out, float& frequency_hz) {
  if (v.body.size() < kInstallationRth) return DecodeStatus::bad_length;
  ByteReader r(v.body);
  frequency_hz = r.get<float>();
  out.model_name = get_version_text(r);
  out.software_version = get_version_text(r);
  (void)get_version_text(r);
  (void)get_version_text(r);
  get_offsets(r, out.tx, true);
  get_offsets(r, out.rx, true);
  get_offsets(r, out.motion_sensor, true);
  out.motion_sensor.latency_s = r.get<std::uint16_t>() * 1e-3;
  get_offsets(r, out.position_antenna, false);
  out.position_antenna.latency_s = r.get<std::uint16_t>() * 1e-3;
  out.waterline_z_m = -static_cast<double>(r.get<float>());
  out.model_number = static_cast<std::uint16_t>(v.frame.device_id);
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

void encode_configuration(std::vector<std::uint8_t>& out, const model::Installation& inst,
                          model::UtcNs t_utc_ns, const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(kConfiguration, t_utc_ns, src));
  ByteWriter w(out);
  w.put(static_cast<std::uint64_t>(inst.serial_number));
  w.put(std::uint32_t{1});
  w.put(src.device_id);
  w.fixed_text(inst.model_name, kConfigDescription);
  w.put(std::uint32_t{0});  // AlphaData card: none
  w.put(static_cast<std::uint64_t>(inst.serial_number));
  // The model number rides along as an attribute so that a Kongsberg model (device id 103,
  // "Generic MBES") comes back as itself when the file is decoded.
  const std::string xml = "<Configuration><SystemInfo IDH=\"no\" name=\"" + xml_escape(inst.model_name) +
                          "\" model_number=\"" + std::to_string(inst.model_number) + "\">" +
                          xml_escape(inst.model_name) + " (" + xml_escape(inst.software_version) +
                          ")</SystemInfo></Configuration>";
  w.put(static_cast<std::uint32_t>(xml.size() + 1));
  w.text(xml);
  w.put(std::uint8_t{0});
  b.end();
}

DecodeStatus decode_configuration(const RecordView& v, std::uint64_t& serial, std::string& description) {
  std::uint32_t model_number = 0;
  return decode_configuration(v, serial, description, model_number);
}

DecodeStatus decode_configuration(const RecordView& v, std::uint64_t& serial, std::string& description,
                                  std::uint32_t& model_number) {
  ByteReader r(v.body);
  serial = r.get<std::uint64_t>();
  const auto n = r.get<std::uint32_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  description.clear();
  model_number = 0;
  if (n > 0) {
    r.skip(4);
    description = r.text(kConfigDescription);
    r.skip(4 + 8);
    const auto info_bytes = r.get<std::uint32_t>();
    if (!r.ok()) return DecodeStatus::bad_length;
    // The first device's XML: look for our model_number attribute (absent in other sonars' XML).
    const std::string info = r.text(std::min<std::size_t>(info_bytes, r.remaining()));
    constexpr std::string_view kKey = "model_number=\"";
    if (const auto k = info.find(kKey); k != std::string::npos) {
      std::uint32_t value = 0;
      for (std::size_t i = k + kKey.size(); i < info.size() && info[i] >= '0' && info[i] <= '9'; ++i) {
        value = value * 10U + static_cast<std::uint32_t>(info[i] - '0');
        if (value > 65535U) break;
      }
      model_number = value <= 65535U ? value : 0U;
    }
  }
  return DecodeStatus::ok;
}

// ---- Sensor records -----------------------------------------------------------------------------

void encode_position(std::vector<std::uint8_t>& out, const model::PositionSample& p, const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(kPosition, p.t_utc_ns, src));
  ByteWriter w(out);
  w.put(std::uint32_t{0});  // WGS 84
  w.put(0.0F);              // latency: the record time is the fix time
  w.put(p.lat_deg * kDegToRad);
  w.put(p.lon_deg * kDegToRad);
  w.put(p.ellipsoid_height_m);
  w.put(std::uint8_t{0});   // geographical coordinates
  w.put(std::uint8_t{0});   // UTM zone
  w.put(static_cast<std::uint8_t>(p.gga_quality == 6 ? 1 : 0));
  w.put(method_for_gga(p.gga_quality));
  w.put(p.satellites);
  b.end();
}

DecodeStatus decode_position(const RecordView& v, model::PositionSample& out) noexcept {
  ByteReader r(v.body);
  const auto datum = r.get<std::uint32_t>();
  const float latency_s = r.get<float>();
  const double lat = r.get<double>();
  const double lon = r.get<double>();
  out.ellipsoid_height_m = r.get<double>();
  const auto type = r.get<std::uint8_t>();
  r.skip(1);
  const auto quality = r.get<std::uint8_t>();
  const auto method = r.get<std::uint8_t>();
  const auto sats = r.get<std::uint8_t>();  // optional: absent in short records
  if (!r.ok() && r.pos() < 36) return DecodeStatus::bad_length;
  if (datum != 0 || type != 0) return DecodeStatus::unsupported;  // grid coordinates
  // The latency moves the time of validity back; implausible values (garbage) are ignored.
  const bool latency_ok = std::isfinite(latency_s) && std::fabs(latency_s) < 1000.0F;
  out.t_utc_ns = v.frame.t_utc_ns - (latency_ok ? model::seconds_to_ns(static_cast<double>(latency_s)) : 0);
  out.t_received_utc_ns = 0;
  out.lat_deg = lat * kRadToDeg;
  out.lon_deg = lon * kRadToDeg;
  out.gga_quality = gga_for_method(quality, method);
  out.satellites = sats;
  out.sog_m_s = -1.0F;
  out.cog_deg = 0.0F;
  return DecodeStatus::ok;
}

void encode_navigation(std::vector<std::uint8_t>& out, const model::PositionSample& p,
                       double heading_deg, const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(kNavigation, p.t_utc_ns, src));
  ByteWriter w(out);
  w.put(std::uint8_t{1});  // vertical reference: ellipsoid
  w.put(p.lat_deg * kDegToRad);
  w.put(p.lon_deg * kDegToRad);
  w.put(p.fix_quality_m);
  w.put(static_cast<float>(p.ellipsoid_height_m));
  w.put(p.fix_quality_m * 2.0F);  // height accuracy: twice the horizontal, as GNSS typically is
  w.put(p.sog_m_s);
  w.put(rad_f(p.cog_deg));
  w.put(std::isnan(heading_deg) ? 0.0F : rad_f(heading_deg));
  b.end();
}

DecodeStatus decode_navigation(const RecordView& v, model::PositionSample& out,
                               double& heading_deg) noexcept {
  ByteReader r(v.body);
  r.skip(1);
  out.lat_deg = r.get<double>() * kRadToDeg;
  out.lon_deg = r.get<double>() * kRadToDeg;
  out.fix_quality_m = r.get<float>();
  out.ellipsoid_height_m = r.get<float>();
  r.skip(4);
  out.sog_m_s = r.get<float>();
  out.cog_deg = deg_f(r.get<float>());
  heading_deg = static_cast<double>(r.get<float>()) * kRadToDeg;
  if (!r.ok()) return DecodeStatus::bad_length;
  out.t_utc_ns = v.frame.t_utc_ns;
  return DecodeStatus::ok;
}

void encode_roll_pitch_heave(std::vector<std::uint8_t>& out, const model::AttitudeSample& a,
                             const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(kRollPitchHeave, a.t_utc_ns, src));
  ByteWriter w(out);
  w.put(rad_f(a.roll_deg));  // 7k roll is port up positive: same sign as the model
  w.put(rad_f(a.pitch_deg));
  w.put(static_cast<float>(a.heave_up_m));
  b.end();
}

DecodeStatus decode_roll_pitch_heave(const RecordView& v, model::AttitudeSample& out) noexcept {
  ByteReader r(v.body);
  out.roll_deg = static_cast<double>(r.get<float>()) * kRadToDeg;
  out.pitch_deg = static_cast<double>(r.get<float>()) * kRadToDeg;
  out.heave_up_m = r.get<float>();
  out.t_utc_ns = v.frame.t_utc_ns;
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

void encode_heading(std::vector<std::uint8_t>& out, const model::AttitudeSample& a, const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(kHeading, a.t_utc_ns, src));
  ByteWriter w(out);
  w.put(rad_f(a.heading_deg));
  b.end();
}

DecodeStatus decode_heading(const RecordView& v, double& heading_deg) noexcept {
  ByteReader r(v.body);
  heading_deg = static_cast<double>(r.get<float>()) * kRadToDeg;
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

std::size_t max_attitude_samples(std::span<const model::AttitudeSample> samples) noexcept {
  std::size_t n = 0;
  while (n < samples.size() && n < 255 &&
         samples[n].t_utc_ns - samples.front().t_utc_ns <= 65'535 * 1'000'000LL &&
         samples[n].t_utc_ns >= samples.front().t_utc_ns) {
    ++n;
  }
  return std::max<std::size_t>(n, samples.empty() ? 0 : 1);
}

void encode_attitude(std::vector<std::uint8_t>& out, std::span<const model::AttitudeSample> samples,
                     const Source& src) {
  const std::size_t n = max_attitude_samples(samples);
  const model::UtcNs t0 = n > 0 ? samples.front().t_utc_ns : 0;
  RecordBuilder b(out);
  b.begin(frame_for(kAttitude, t0, src));
  ByteWriter w(out);
  w.put(static_cast<std::uint8_t>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const model::AttitudeSample& a = samples[i];
    const double dt_ms = std::round(static_cast<double>(a.t_utc_ns - t0) * 1e-6);
    w.put(static_cast<std::uint16_t>(std::clamp(dt_ms, 0.0, 65535.0)));
    w.put(rad_f(a.roll_deg));
    w.put(rad_f(a.pitch_deg));
    w.put(static_cast<float>(a.heave_up_m));
    w.put(rad_f(a.heading_deg));
  }
  b.end();
}

DecodeStatus decode_attitude(const RecordView& v, AttitudeBlock& out) {
  ByteReader r(v.body);
  const auto n = r.get<std::uint8_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  if (static_cast<std::size_t>(n) * 18U > r.remaining()) return DecodeStatus::bad_field;
  out.resize(n);
  for (model::AttitudeSample& a : out) {
    a = model::AttitudeSample{};
    a.t_utc_ns = v.frame.t_utc_ns + static_cast<model::UtcNs>(r.get<std::uint16_t>()) * 1'000'000;
    a.roll_deg = static_cast<double>(r.get<float>()) * kRadToDeg;
    a.pitch_deg = static_cast<double>(r.get<float>()) * kRadToDeg;
    a.heave_up_m = r.get<float>();
    a.heading_deg = static_cast<double>(r.get<float>()) * kRadToDeg;
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

void encode_sound_velocity_profile(std::vector<std::uint8_t>& out,
                                   const model::SoundVelocityProfile& svp, const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(kSoundVelocityProfile, svp.t_utc_ns, src));
  ByteWriter w(out);
  const bool has_position = svp.lat_deg != 0.0 || svp.lon_deg != 0.0;
  w.put(static_cast<std::uint8_t>(has_position ? 1 : 0));
  w.put(std::uint8_t{0});
  w.put(std::uint16_t{0});
  w.put(svp.lat_deg * kDegToRad);
  w.put(svp.lon_deg * kDegToRad);
  w.put(static_cast<std::uint32_t>(svp.points.size()));
  for (const model::SvpPoint& p : svp.points) {
    w.put(static_cast<float>(p.depth_m));
    w.put(static_cast<float>(p.speed_m_s));
  }
  b.end();
}

namespace {
/// What 1009 and 1010 share after their headers: the record time, the cast position (radians in
/// the record; zero when not valid) and `n` fresh points to fill.
void begin_profile(const RecordView& v, bool position_valid, double lat_rad, double lon_rad,
                   std::uint32_t n, model::SoundVelocityProfile& out) {
  out.t_utc_ns = v.frame.t_utc_ns;
  out.lat_deg = position_valid ? lat_rad * kRadToDeg : 0.0;
  out.lon_deg = position_valid ? lon_rad * kRadToDeg : 0.0;
  out.points.assign(n, model::SvpPoint{});
}
}  // namespace

DecodeStatus decode_sound_velocity_profile(const RecordView& v, model::SoundVelocityProfile& out) {
  ByteReader r(v.body);
  const auto position_valid = r.get<std::uint8_t>();
  r.skip(3);
  const double lat = r.get<double>();
  const double lon = r.get<double>();
  const auto n = r.get<std::uint32_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  if (static_cast<std::uint64_t>(n) * 8U > r.remaining()) return DecodeStatus::bad_field;
  begin_profile(v, position_valid != 0, lat, lon, n, out);
  for (model::SvpPoint& p : out.points) {
    p.depth_m = r.get<float>();
    p.speed_m_s = r.get<float>();
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

namespace {
/// Appends one record of `type`: its DRF, what `write_body` puts (RTH and RD), the checksum.
template <typename WriteBody>
void append_record(std::vector<std::uint8_t>& out, std::uint32_t type, model::UtcNs t_utc_ns,
                   const Source& src, WriteBody&& write_body) {
  RecordBuilder b(out);
  b.begin(frame_for(type, t_utc_ns, src));
  ByteWriter w(out);
  write_body(w);
  b.end();
}
}  // namespace

void encode_surface_sound_speed(std::vector<std::uint8_t>& out, const model::SurfaceSoundSpeed& s,
                                const Source& src) {
  append_record(out, kSurfaceSoundVelocity, s.t_utc_ns, src, [&](ByteWriter& w) {
    w.put(static_cast<float>(s.speed_m_s));
    w.put(std::isfinite(s.temperature_c) ? static_cast<float>(s.temperature_c + kKelvinOffset) : 0.0F);
    w.put(static_cast<float>(s.pressure_pa));
  });
}

DecodeStatus decode_surface_sound_speed(const RecordView& v, model::SurfaceSoundSpeed& out) noexcept {
  ByteReader r(v.body);
  out.speed_m_s = r.get<float>();
  if (!r.ok()) return DecodeStatus::bad_length;
  // Temperature and pressure are optional (absent before IO module 4.0.0.8; zero = not valid).
  const float kelvin = r.get<float>();
  const float pressure = r.get<float>();
  out.t_utc_ns = v.frame.t_utc_ns;
  if (r.ok()) {
    if (kelvin > 0.0F) out.temperature_c = static_cast<double>(kelvin) - kKelvinOffset;
    out.pressure_pa = pressure;
  }
  return DecodeStatus::ok;
}

// ---- 1006 Altitude, 1008 Depth, 1010 CTD -------------------------------------------------------

void encode_altitude(std::vector<std::uint8_t>& out, const Altitude& a, const Source& src) {
  append_record(out, kAltitude, a.t_utc_ns, src,
                [&](ByteWriter& w) { w.put(static_cast<float>(a.altitude_m)); });
}

DecodeStatus decode_altitude(const RecordView& v, Altitude& out) noexcept {
  ByteReader r(v.body);
  const float altitude_m = r.get<float>();
  if (!r.ok()) return DecodeStatus::bad_length;
  out.t_utc_ns = v.frame.t_utc_ns;
  out.altitude_m = altitude_m;
  return DecodeStatus::ok;
}

void encode_depth(std::vector<std::uint8_t>& out, const Depth& d, const Source& src) {
  append_record(out, kDepth, d.t_utc_ns, src, [&](ByteWriter& w) {
    w.put(static_cast<std::uint8_t>(d.water_depth ? 1 : 0));
    w.put(static_cast<std::uint8_t>(d.corrected ? 1 : 0));
    w.put(std::uint16_t{0});
    w.put(static_cast<float>(d.depth_m));
  });
}

DecodeStatus decode_depth(const RecordView& v, Depth& out) noexcept {
  ByteReader r(v.body);
  const auto descriptor = r.get<std::uint8_t>();
  const auto correction = r.get<std::uint8_t>();
  r.skip(2);
  const float depth_m = r.get<float>();
  if (!r.ok()) return DecodeStatus::bad_length;
  if (descriptor > 1 || correction > 1) return DecodeStatus::bad_field;
  out.t_utc_ns = v.frame.t_utc_ns;
  out.water_depth = descriptor == 1;
  out.corrected = correction == 1;
  out.depth_m = depth_m;
  return DecodeStatus::ok;
}

namespace {
// 1010 sample content validity bits (Table 25).
constexpr std::uint8_t kCtdSalinityValid = 0x01;
constexpr std::uint8_t kCtdTemperatureValid = 0x02;
constexpr std::uint8_t kCtdDepthValid = 0x04;
constexpr std::uint8_t kCtdSoundVelocityValid = 0x08;
constexpr std::size_t kCtdSampleBytes = 5 * 4;

void put_ctd(ByteWriter& w, const model::SoundVelocityProfile& svp) {
  const bool has_position = svp.lat_deg != 0.0 || svp.lon_deg != 0.0;
  const bool all_temperature = !svp.points.empty() &&
      std::all_of(svp.points.begin(), svp.points.end(),
                  [](const model::SvpPoint& p) { return p.temperature_c != 0.0; });
  const bool all_salinity = !svp.points.empty() &&
      std::all_of(svp.points.begin(), svp.points.end(),
                  [](const model::SvpPoint& p) { return p.salinity_psu != 0.0; });
  std::uint8_t validity = kCtdDepthValid | kCtdSoundVelocityValid;
  if (all_temperature) validity |= kCtdTemperatureValid;
  if (all_salinity) validity |= kCtdSalinityValid;
  w.put(0.0F);                 // frequency: not a measured series
  w.put(std::uint8_t{0});      // sound velocity source: not computed (used as given)
  w.put(std::uint8_t{0});      // sound velocity algorithm: not computed
  w.put(std::uint8_t{1});      // conductivity flag: salinity
  w.put(std::uint8_t{1});      // pressure flag: depth
  w.put(static_cast<std::uint8_t>(has_position ? 1 : 0));
  w.put(validity);
  w.put(std::uint16_t{0});
  w.put(svp.lat_deg * kDegToRad);
  w.put(svp.lon_deg * kDegToRad);
  w.put(0.0F);                 // sample rate: a profile, not a time series
  w.put(static_cast<std::uint32_t>(svp.points.size()));
  for (const model::SvpPoint& p : svp.points) {
    w.put(all_salinity ? static_cast<float>(p.salinity_psu) : 0.0F);
    w.put(all_temperature ? static_cast<float>(p.temperature_c) : 0.0F);
    w.put(static_cast<float>(p.depth_m));
    w.put(static_cast<float>(p.speed_m_s));
    w.put(0.0F);               // absorption: not given (validity bit 4 clear)
  }
}
}  // namespace

void encode_ctd(std::vector<std::uint8_t>& out, const model::SoundVelocityProfile& svp,
                model::UtcNs t_utc_ns, const Source& src) {
  append_record(out, kCtd, t_utc_ns, src, [&](ByteWriter& w) { put_ctd(w, svp); });
}

DecodeStatus decode_ctd(const RecordView& v, model::SoundVelocityProfile& out) {
  ByteReader r(v.body);
  r.skip(4 + 2);  // frequency, sound velocity source and algorithm
  const auto conductivity_flag = r.get<std::uint8_t>();
  const auto pressure_flag = r.get<std::uint8_t>();
  const auto position_valid = r.get<std::uint8_t>();
  const auto validity = r.get<std::uint8_t>();
  r.skip(2);
  const double lat = r.get<double>();
  const double lon = r.get<double>();
  r.skip(4);  // sample rate
  const auto n = r.get<std::uint32_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  if (static_cast<std::uint64_t>(n) * kCtdSampleBytes > r.remaining()) return DecodeStatus::bad_field;
  if ((validity & kCtdDepthValid) != 0 && pressure_flag != 1) return DecodeStatus::bad_field;
  if ((validity & kCtdSalinityValid) != 0 && conductivity_flag != 1) return DecodeStatus::bad_field;
  begin_profile(v, position_valid != 0, lat, lon, n, out);
  for (model::SvpPoint& p : out.points) {
    const float salinity = r.get<float>();
    const float temperature = r.get<float>();
    p.depth_m = r.get<float>();
    p.speed_m_s = r.get<float>();
    r.skip(4);  // absorption
    p.salinity_psu = (validity & kCtdSalinityValid) != 0 ? static_cast<double>(salinity) : 0.0;
    p.temperature_c = (validity & kCtdTemperatureValid) != 0 ? static_cast<double>(temperature) : 0.0;
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

// ---- 7200 File Header, 7300 File Catalog --------------------------------------------------------

void encode_file_header(std::vector<std::uint8_t>& out, const FileHeaderInfo& info,
                        model::UtcNs t_utc_ns, const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(kFileHeader, t_utc_ns, src));
  ByteWriter w(out);
  w.put(info.file_id[0]);
  w.put(info.file_id[1]);
  w.put(std::uint16_t{1});  // file format version
  w.put(std::uint16_t{0});
  w.put(info.session_id[0]);
  w.put(info.session_id[1]);
  w.put(static_cast<std::uint32_t>(info.devices.size() * 6));  // record data size
  w.put(static_cast<std::uint32_t>(info.devices.size()));
  // Text fields are NUL terminated: at most n-1 characters.
  w.fixed_text(info.recording_name.substr(0, 63), 64);
  w.fixed_text(info.program_version.substr(0, 15), 16);
  w.fixed_text(info.user_name.substr(0, 63), 64);
  w.fixed_text(info.notes.substr(0, 127), 128);
  for (const auto& [device, enumerator] : info.devices) {
    w.put(device);
    w.put(enumerator);
  }
  b.mark_optional_data(kFileCatalog);
  w.put(std::uint32_t{0});  // catalogue size (patched when known)
  w.put(std::uint64_t{0});  // catalogue offset
  b.end();
}

bool patch_file_header(std::span<std::uint8_t> file, std::uint32_t catalog_size,
                       std::uint64_t catalog_offset) noexcept {
  RecordView v;
  if (parse_record(file, 0, v) != DecodeStatus::ok || v.frame.record_type != kFileHeader ||
      v.frame.optional_data_id != kFileCatalog || v.optional_data.size() < kFileHeaderOdBytes) {
    return false;
  }
  const std::size_t od = v.frame.optional_data_offset;
  std::memcpy(file.data() + od, &catalog_size, 4);
  std::memcpy(file.data() + od + 4, &catalog_offset, 8);
  const std::size_t data_end = v.frame.size - kChecksumSize;
  const std::uint32_t sum = byte_sum(file.first(data_end));
  std::memcpy(file.data() + data_end, &sum, 4);
  return true;
}

DecodeStatus decode_file_header(const RecordView& v, FileHeaderInfo& out, std::uint32_t& catalog_size,
                                std::uint64_t& catalog_offset) {
  if (v.body.size() < kFileHeaderRth) return DecodeStatus::bad_length;
  ByteReader r(v.body);
  out.file_id[0] = r.get<std::uint64_t>();
  out.file_id[1] = r.get<std::uint64_t>();
  r.skip(4);
  out.session_id[0] = r.get<std::uint64_t>();
  out.session_id[1] = r.get<std::uint64_t>();
  r.skip(4);
  const auto n = r.get<std::uint32_t>();
  out.recording_name = r.text(64);
  out.program_version = r.text(16);
  out.user_name = r.text(64);
  out.notes = r.text(128);
  if (!r.ok()) return DecodeStatus::bad_length;
  if (static_cast<std::uint64_t>(n) * 6U > r.remaining()) return DecodeStatus::bad_field;
  out.devices.resize(n);
  for (auto& [device, enumerator] : out.devices) {
    device = r.get<std::uint32_t>();
    enumerator = r.get<std::uint16_t>();
  }
  catalog_size = 0;
  catalog_offset = 0;
  if (v.optional_data.size() >= kFileHeaderOdBytes) {
    ByteReader o(v.optional_data);
    catalog_size = o.get<std::uint32_t>();
    catalog_offset = o.get<std::uint64_t>();
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

void encode_file_catalog(std::vector<std::uint8_t>& out, std::span<const CatalogEntry> entries,
                         model::UtcNs t_utc_ns, const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(kFileCatalog, t_utc_ns, src));
  ByteWriter w(out);
  w.put(static_cast<std::uint32_t>(kCatalogRth));
  w.put(std::uint16_t{1});
  w.put(static_cast<std::uint32_t>(entries.size()));
  w.put(std::uint32_t{0});
  for (const CatalogEntry& e : entries) {
    w.put(e.size);
    w.put(e.offset);
    w.put(e.record_type);
    w.put(e.device_id);
    w.put(e.enumerator);
    put_time(w, e.t_utc_ns);
    w.put(e.record_count);
    w.zeros(16);
  }
  b.end();
}

DecodeStatus decode_file_catalog(const RecordView& v, std::vector<CatalogEntry>& out) {
  ByteReader r(v.body);
  const auto rth_size = r.get<std::uint32_t>();
  r.skip(2);
  const auto n = r.get<std::uint32_t>();
  if (!r.ok() || rth_size < kCatalogRth || rth_size > v.body.size()) return DecodeStatus::bad_length;
  r.seek(rth_size);
  if (static_cast<std::uint64_t>(n) * kCatalogEntry > r.remaining()) return DecodeStatus::bad_field;
  out.resize(n);
  for (CatalogEntry& e : out) {
    e.size = r.get<std::uint32_t>();
    e.offset = r.get<std::uint64_t>();
    e.record_type = r.get<std::uint16_t>();
    e.device_id = r.get<std::uint16_t>();
    e.enumerator = r.get<std::uint16_t>();
    e.t_utc_ns = get_time(r);
    e.record_count = r.get<std::uint32_t>();
    r.skip(16);
  }
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

// ---- 7500 / 7501 / 7502 -------------------------------------------------------------------------

void encode_remote_control(std::vector<std::uint8_t>& out, const RemoteControl& rc, const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(kRemoteControl, 0, src));
  ByteWriter w(out);
  w.put(rc.command_id);
  w.put(rc.ticket);
  w.put(rc.tracking[0]);
  w.put(rc.tracking[1]);
  if (rc.command_id == kRcSingleRecord) {
    w.put(rc.record_types.empty() ? std::uint32_t{0} : rc.record_types.front());
  } else if (rc.command_id == kRcSubscribe) {
    w.put(static_cast<std::uint32_t>(rc.record_types.size()));
    for (const std::uint32_t t : rc.record_types) w.put(t);
  } else if (!rc.raw_data.empty()) {
    w.bytes(rc.raw_data);
  } else {
    w.put(std::uint8_t{0});  // a command without arguments still carries one byte
  }
  b.end();
}

DecodeStatus decode_remote_control(const RecordView& v, RemoteControl& out) {
  ByteReader r(v.body);
  out.command_id = r.get<std::uint32_t>();
  out.ticket = r.get<std::uint32_t>();
  out.tracking[0] = r.get<std::uint64_t>();
  out.tracking[1] = r.get<std::uint64_t>();
  if (!r.ok()) return DecodeStatus::bad_length;
  const auto data = r.bytes(r.remaining());
  out.raw_data.assign(data.begin(), data.end());
  out.record_types.clear();
  ByteReader d(data);
  if (out.command_id == kRcSingleRecord) {
    const auto type = d.get<std::uint32_t>();
    if (!d.ok()) return DecodeStatus::bad_field;
    out.record_types.push_back(type);
  } else if (out.command_id == kRcSubscribe) {
    const auto n = d.get<std::uint32_t>();
    if (!d.ok() || static_cast<std::uint64_t>(n) * 4U > d.remaining()) return DecodeStatus::bad_field;
    out.record_types.resize(n);
    for (std::uint32_t& t : out.record_types) t = d.get<std::uint32_t>();
  }
  return DecodeStatus::ok;
}

void encode_remote_reply(std::vector<std::uint8_t>& out, const RemoteReply& reply,
                         model::UtcNs t_utc_ns, const Source& src) {
  RecordBuilder b(out);
  b.begin(frame_for(reply.ack ? kRemoteAck : kRemoteNak, t_utc_ns, src));
  ByteWriter w(out);
  w.put(reply.ticket);
  w.put(reply.tracking[0]);
  w.put(reply.tracking[1]);
  if (!reply.ack) w.put(reply.error_code);
  b.end();
}

DecodeStatus decode_remote_reply(const RecordView& v, RemoteReply& out) noexcept {
  if (v.frame.record_type != kRemoteAck && v.frame.record_type != kRemoteNak) {
    return DecodeStatus::unsupported;
  }
  ByteReader r(v.body);
  out.ack = v.frame.record_type == kRemoteAck;
  out.ticket = r.get<std::uint32_t>();
  out.tracking[0] = r.get<std::uint64_t>();
  out.tracking[1] = r.get<std::uint64_t>();
  out.error_code = out.ack ? 0 : r.get<std::uint32_t>();
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_length;
}

}  // namespace mbemu::protocols::s7k
