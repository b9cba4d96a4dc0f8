#include "protocols/kmall/decoder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "protocols/byte_io.hpp"
#include "protocols/kmall/m_body.hpp"
#include "protocols/kmall/partition.hpp"
#include "protocols/kmall/water_column.hpp"
#include "protocols/text_number.hpp"

namespace mbemu::protocols::kmall {
namespace {

using model::UtcNs;

// Model angles are positive to starboard; Kongsberg's are positive to port.
constexpr float from_km_angle(float port_positive_deg) noexcept { return -port_positive_deg; }

Decoded make_info(std::size_t offset, std::string type, UtcNs t, std::size_t size,
                  DecodeStatus status, std::string detail = {}) {
  Decoded d;
  d.info.offset = offset;
  d.info.format = Format::kmall;
  d.info.type = std::move(type);
  d.info.t_utc_ns = t;
  d.info.size = size;
  d.info.status = status;
  d.info.detail = std::move(detail);
  return d;
}

// Text of a span with trailing NULs removed (raw sensor strings are NUL padded to 4 bytes).
std::string trimmed_text(std::span<const std::uint8_t> b) {
  std::string s(b.begin(), b.end());
  if (auto z = s.find('\0'); z != std::string::npos) s.resize(z);
  while (!s.empty() && (s.back() == '\r' || s.back() == '\n')) s.pop_back();
  return s;
}

// ---- #MRZ ----------------------------------------------------------------------------------

DecodeStatus decode_mrz(std::span<const std::uint8_t> d, const Header& h, model::Ping& p,
                        std::string& why) {
  ByteReader r(d);
  const std::size_t end = d.size() - kTrailerBytes;
  MBody mb;
  std::size_t pi = 0;  // pingInfo follows the common part
  if (const DecodeStatus s = read_m_body(d, mb, pi, why); s != DecodeStatus::ok) return s;
  set_fan_identity(mb, p);
  p.t_utc_ns = h.t_utc_ns;
  p.model_number = h.echo_sounder_id;
  p.system_id = h.system_id;

  // pingInfo: 144 bytes in version 0, 152 from version 1; the fields used are in both.
  const std::size_t pi_bytes = r.peek_at<std::uint16_t>(pi);
  if (pi_bytes < 144 || pi + pi_bytes > end) {
    why = "pingInfo size " + std::to_string(pi_bytes);
    return DecodeStatus::bad_field;
  }
  p.ping_rate_hz = r.peek_at<float>(pi + 4);
  p.depth_mode = r.peek_at<std::uint8_t>(pi + 9);
  p.absorption_db_per_km = r.peek_at<float>(pi + 40);
  p.max_coverage_port_deg = r.peek_at<float>(pi + 44);                 // port positive
  p.max_coverage_stbd_deg = from_km_angle(r.peek_at<float>(pi + 48));
  p.tx_beamwidth_deg = r.peek_at<float>(pi + 72);
  p.rx_beamwidth_deg = r.peek_at<float>(pi + 76);
  const std::size_t n_tx = r.peek_at<std::uint16_t>(pi + 92);
  const std::size_t tx_bytes = r.peek_at<std::uint16_t>(pi + 94);
  p.heading_deg = r.peek_at<float>(pi + 96);
  p.sound_speed_at_tx_m_s = r.peek_at<float>(pi + 100);
  p.tx_transducer_depth_m = r.peek_at<float>(pi + 104);
  p.z_water_level_re_ref_m = r.peek_at<float>(pi + 108);
  p.position_status = r.peek_at<std::uint8_t>(pi + 121);
  p.attitude_status = r.peek_at<std::uint8_t>(pi + 122);
  p.lat_deg = r.peek_at<double>(pi + 124);
  p.lon_deg = r.peek_at<double>(pi + 132);
  p.ellipsoid_height_m = r.peek_at<float>(pi + 140);

  // Tx sectors: 36 bytes in version 0 (no effective signal length), 48 later.
  const std::size_t tx_at = pi + pi_bytes;
  if (tx_bytes < 36 || n_tx > 64 || tx_at + n_tx * tx_bytes > end) {
    why = std::to_string(n_tx) + " tx sectors of " + std::to_string(tx_bytes) + " bytes";
    return DecodeStatus::bad_field;
  }
  p.tx_sectors.resize(n_tx);
  for (std::size_t i = 0; i < n_tx; ++i) {
    const std::size_t o = tx_at + i * tx_bytes;
    model::TxSector& t = p.tx_sectors[i];
    t.sector_index = r.peek_at<std::uint8_t>(o);
    t.transmit_delay_s = r.peek_at<float>(o + 4);
    t.tilt_deg = r.peek_at<float>(o + 8);
    t.source_level_db = r.peek_at<float>(o + 12);
    t.focus_range_m = r.peek_at<float>(o + 16);
    t.centre_frequency_hz = r.peek_at<float>(o + 20);
    t.bandwidth_hz = r.peek_at<float>(o + 24);
    t.signal_length_s = r.peek_at<float>(o + 28);
    t.waveform = r.peek_at<std::uint8_t>(o + 33);
    t.effective_signal_length_s = tx_bytes >= 48 ? r.peek_at<float>(o + 44) : t.signal_length_s;
    t.absorption_db_per_km = p.absorption_db_per_km;
  }

  // rxInfo, extra-detection classes.
  const std::size_t rx = tx_at + n_tx * tx_bytes;
  const std::size_t rx_bytes = r.peek_at<std::uint16_t>(rx);
  const std::size_t n_main = r.peek_at<std::uint16_t>(rx + 2);
  const std::size_t s_bytes = r.peek_at<std::uint16_t>(rx + 6);
  p.sample_rate_hz = r.peek_at<float>(rx + 8);
  p.si_sample_rate_hz = r.peek_at<float>(rx + 12);
  p.bs_normal_db = r.peek_at<float>(rx + 16);
  p.bs_oblique_db = r.peek_at<float>(rx + 20);
  const std::size_t n_extra = r.peek_at<std::uint16_t>(rx + 26);
  const std::size_t n_class = r.peek_at<std::uint16_t>(rx + 28);
  const std::size_t class_bytes = r.peek_at<std::uint16_t>(rx + 30);
  if (!r.ok() || rx_bytes < kRxInfoBytes || s_bytes < kSoundingBytes || n_class > 11 ||
      rx + rx_bytes + n_class * class_bytes > end) {
    why = "rxInfo size " + std::to_string(rx_bytes) + ", sounding size " + std::to_string(s_bytes);
    return DecodeStatus::bad_field;
  }
  const std::size_t s_at = rx + rx_bytes + n_class * class_bytes;
  const std::size_t n = n_main + n_extra;
  if (s_at + n * s_bytes > end) {
    why = std::to_string(n) + " soundings exceed the datagram";
    return DecodeStatus::bad_field;
  }

  // Soundings.
  p.soundings.resize(n);
  std::uint32_t si_total = 0;
  std::vector<bool> sector_seen(n_tx, false);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t o = s_at + i * s_bytes;
    model::Sounding& s = p.soundings[i];
    s.beam_index = r.peek_at<std::uint16_t>(o);
    s.tx_sector = r.peek_at<std::uint8_t>(o + 2);
    const auto type = r.peek_at<std::uint8_t>(o + 3);
    const auto method = r.peek_at<std::uint8_t>(o + 4);
    const auto rejection = r.peek_at<std::uint8_t>(o + 5);
    s.detection_type = type <= 2 ? static_cast<model::DetectionType>(type) : model::DetectionType::rejected;
    s.detection_method = method == 0   ? model::DetectionMethod::none
                         : method == 2 ? model::DetectionMethod::phase
                                       : model::DetectionMethod::amplitude;
    const bool invalid = s.detection_type == model::DetectionType::rejected || method == 0;
    s.invalid_reason = !invalid ? model::InvalidReason::none
                       : rejection >= 1 && rejection <= 7 ? static_cast<model::InvalidReason>(rejection)
                                                          : model::InvalidReason::no_bottom;
    s.vendor.from_sonar = true;
    s.vendor.rejection_info1 = rejection;
    s.vendor.rejection_info2 = r.peek_at<std::uint8_t>(o + 6);
    s.vendor.post_processing_info = r.peek_at<std::uint8_t>(o + 7);
    s.vendor.detection_class = r.peek_at<std::uint8_t>(o + 8);
    s.vendor.confidence_level = r.peek_at<std::uint8_t>(o + 9);
    s.vendor.spare = r.peek_at<std::uint16_t>(o + 10);
    s.vendor.range_factor = r.peek_at<float>(o + 12);
    s.vendor.real_time_clean_info = r.peek_at<std::uint16_t>(o + 112);
    s.quality_factor = r.peek_at<float>(o + 16);
    s.uncertainty_vertical_m = r.peek_at<float>(o + 20);
    s.uncertainty_horizontal_m = r.peek_at<float>(o + 24);
    s.detection_window_s = r.peek_at<float>(o + 28);
    s.echo_length_s = r.peek_at<float>(o + 32);
    s.beam_angle_re_vertical_deg = from_km_angle(r.peek_at<float>(o + 40));
    const float abs_db_per_km = r.peek_at<float>(o + 44);
    s.reflectivity_db = r.peek_at<float>(o + 48);
    s.beam_angle_re_rx_deg = from_km_angle(r.peek_at<float>(o + 72));
    s.twtt_s = r.peek_at<float>(o + 80);
    s.delta_lat_deg = r.peek_at<float>(o + 88);
    s.delta_lon_deg = r.peek_at<float>(o + 92);
    s.z_m = r.peek_at<float>(o + 96);
    s.y_m = r.peek_at<float>(o + 100);
    s.x_m = r.peek_at<float>(o + 104);
    s.si_centre_sample = r.peek_at<std::uint16_t>(o + 116);
    s.si_num_samples = r.peek_at<std::uint16_t>(o + 118);
    s.si_first_sample = si_total;
    si_total += s.si_num_samples;
    for (std::size_t k = 0; k < n_tx; ++k) {
      model::TxSector& t = p.tx_sectors[k];
      if (t.sector_index != s.tx_sector) continue;
      s.along_angle_deg = t.tilt_deg;
      if (!sector_seen[k]) t.absorption_db_per_km = abs_db_per_km;
      sector_seen[k] = true;
    }
  }

  // Seabed image.
  const std::size_t si_at = s_at + n * s_bytes;
  if (si_at + static_cast<std::size_t>(si_total) * 2 > end) {
    why = std::to_string(si_total) + " seabed-image samples exceed the datagram";
    return DecodeStatus::bad_field;
  }
  p.si_samples_cdb.resize(si_total);
  for (std::size_t k = 0; k < si_total; ++k)
    p.si_samples_cdb[k] = r.peek_at<std::int16_t>(si_at + 2 * k);
  if (!r.ok()) {
    why = "read past the end";
    return DecodeStatus::bad_field;
  }
  why = "v" + std::to_string(h.version);
  return DecodeStatus::ok;
}

// ---- sensor datagrams ----------------------------------------------------------------------

// Fix quality and satellites of a raw GGA sentence (fields 6 and 7); unchanged otherwise.
void parse_gga(const std::string& s, model::PositionSample& fix) {
  if (s.size() < 6 || s[0] != '$' || s.compare(3, 3, "GGA") != 0) return;
  std::size_t field = 0, from = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i < s.size() && s[i] != ',' && s[i] != '*') continue;
    const std::string v = s.substr(from, i - from);
    if (field == 6 && !v.empty()) fix.gga_quality = static_cast<std::uint8_t>(std::atoi(v.c_str()));
    if (field == 7 && !v.empty()) fix.satellites = static_cast<std::uint8_t>(std::atoi(v.c_str()));
    ++field;
    from = i + 1;
  }
}

/// Where a sensor datagram's (#SPO, #SCL) data begins, after its common part (u16
/// numBytesCmnPart, u16 sensorSystem, u16 sensorStatus, u16 padding), with the sensor status;
/// 0 (and `why`) when the common part or `data_bytes` of data after it do not fit.
std::size_t sensor_data_at(std::span<const std::uint8_t> d, std::size_t data_bytes,
                           std::uint16_t& status, std::string& why) {
  ByteReader r(d);
  const std::size_t cmn = r.peek_at<std::uint16_t>(kHeaderBytes);
  status = r.peek_at<std::uint16_t>(kHeaderBytes + 4);
  const std::size_t o = kHeaderBytes + cmn;
  if (cmn < kSensorCommonBytes || o + data_bytes > d.size() - kTrailerBytes) {
    why = "common part " + std::to_string(cmn) + " bytes";
    return 0;
  }
  return o;
}

DecodeStatus decode_spo(std::span<const std::uint8_t> d, const Header& h,
                        model::PositionSample& fix, std::string& why) {
  ByteReader r(d);
  const std::size_t end = d.size() - kTrailerBytes;
  std::uint16_t status = 0;
  const std::size_t o = sensor_data_at(d, 40, status, why);
  if (o == 0) return DecodeStatus::bad_field;
  fix.t_received_utc_ns = h.t_utc_ns;
  fix.t_utc_ns = join_time(r.peek_at<std::uint32_t>(o), r.peek_at<std::uint32_t>(o + 4));
  fix.fix_quality_m = r.peek_at<float>(o + 8);
  fix.lat_deg = r.peek_at<double>(o + 12);
  fix.lon_deg = r.peek_at<double>(o + 20);
  fix.sog_m_s = r.peek_at<float>(o + 28);
  fix.cog_deg = r.peek_at<float>(o + 32);
  fix.ellipsoid_height_m = r.peek_at<float>(o + 36);
  fix.raw_sentence = trimmed_text(d.subspan(o + 40, end - (o + 40)));
  fix.gga_quality = (status & 0x10U) != 0 ? 0 : 1;
  parse_gga(fix.raw_sentence, fix);
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_field;
}

DecodeStatus decode_skm(std::span<const std::uint8_t> d, AttitudeBlock& block, std::string& why) {
  ByteReader r(d);
  const std::size_t end = d.size() - kTrailerBytes;
  const std::size_t info = r.peek_at<std::uint16_t>(kHeaderBytes);
  const std::size_t n = r.peek_at<std::uint16_t>(kHeaderBytes + 6);
  const std::size_t per = r.peek_at<std::uint16_t>(kHeaderBytes + 8);
  const std::uint32_t contents = r.peek_at<std::uint16_t>(kHeaderBytes + 10);
  const std::size_t at = kHeaderBytes + info;
  if (info < 12 || per < kKmBinaryBytes || at + n * per > end) {
    why = std::to_string(n) + " samples of " + std::to_string(per) + " bytes";
    return DecodeStatus::bad_field;
  }
  // Status bits that concern attitude: 1 roll/pitch, 2 heading, 3 heave invalid; 17-19 reduced.
  constexpr std::uint32_t kAttitudeBits = 0x0EU | 0x0E0000U;
  block.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t o = at + i * per;
    if (!plausible_type(d.subspan(o, 4)) || d[o + 1] != 'K' || d[o + 2] != 'M' || d[o + 3] != 'B') {
      why = "sample " + std::to_string(i) + " lacks #KMB";
      return DecodeStatus::bad_field;
    }
    model::AttitudeSample& a = block[i];
    a = model::AttitudeSample{};
    a.t_utc_ns = join_time(r.peek_at<std::uint32_t>(o + 8), r.peek_at<std::uint32_t>(o + 12));
    a.status = r.peek_at<std::uint32_t>(o + 16) & kAttitudeBits;
    a.roll_deg = static_cast<double>(r.peek_at<float>(o + 40));
    a.pitch_deg = static_cast<double>(r.peek_at<float>(o + 44));
    a.heading_deg = static_cast<double>(r.peek_at<float>(o + 48));
    a.heave_up_m = -static_cast<double>(r.peek_at<float>(o + 52));  // KM binary heave is down
    a.roll_rate_deg_s = static_cast<double>(r.peek_at<float>(o + 56));
    a.pitch_rate_deg_s = static_cast<double>(r.peek_at<float>(o + 60));
    a.yaw_rate_deg_s = static_cast<double>(r.peek_at<float>(o + 64));
    // The INS position, where the sample states one (status bit 0 clear, contents bit 0).
    const bool position = (contents & 1U) != 0 && (r.peek_at<std::uint32_t>(o + 16) & 1U) == 0;
    if (position) {
      a.lat_deg = r.peek_at<double>(o + 20);
      a.lon_deg = r.peek_at<double>(o + 28);
      a.ellipsoid_height_m = static_cast<double>(r.peek_at<float>(o + 36));
    }
  }
  why = std::to_string(n) + " samples";
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_field;
}

DecodeStatus decode_svp(std::span<const std::uint8_t> d, const Header& h,
                        model::SoundVelocityProfile& svp, std::string& why) {
  ByteReader r(d);
  const std::size_t end = d.size() - kTrailerBytes;
  const std::size_t cmn = r.peek_at<std::uint16_t>(kHeaderBytes);
  const std::size_t n = r.peek_at<std::uint16_t>(kHeaderBytes + 2);
  const auto sec = r.peek_at<std::uint32_t>(kHeaderBytes + 8);
  const std::size_t at = kHeaderBytes + cmn;
  if (cmn < kSvpCommonBytes || at + n * kSvpPointBytes > end) {
    why = std::to_string(n) + " points";
    return DecodeStatus::bad_field;
  }
  // The profile's own time has whole seconds only; keep the header's nanoseconds when they agree.
  const UtcNs t_cast = join_time(sec, 0);
  svp.t_utc_ns = sec == 0 || h.t_utc_ns / model::kNsPerSecond == static_cast<UtcNs>(sec) ? h.t_utc_ns : t_cast;
  svp.lat_deg = r.peek_at<double>(kHeaderBytes + 12);
  svp.lon_deg = r.peek_at<double>(kHeaderBytes + 20);
  svp.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t o = at + i * kSvpPointBytes;
    model::SvpPoint& pt = svp.points[i];
    pt.depth_m = static_cast<double>(r.peek_at<float>(o));
    pt.speed_m_s = static_cast<double>(r.peek_at<float>(o + 4));
    pt.temperature_c = static_cast<double>(r.peek_at<float>(o + 12));
    pt.salinity_psu = static_cast<double>(r.peek_at<float>(o + 16));
  }
  why = std::to_string(n) + " points";
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_field;
}

DecodeStatus decode_svt(std::span<const std::uint8_t> d, model::SurfaceSoundSpeed& sv,
                        std::string& why) {
  ByteReader r(d);
  const std::size_t end = d.size() - kTrailerBytes;
  const std::size_t info = r.peek_at<std::uint16_t>(kHeaderBytes);
  const std::size_t n = r.peek_at<std::uint16_t>(kHeaderBytes + 6);
  const std::size_t per = r.peek_at<std::uint16_t>(kHeaderBytes + 8);
  const std::size_t at = kHeaderBytes + info;
  if (info < kSvtInfoBytes || per < kSvtSampleBytes || n == 0 || at + n * per > end) {
    why = std::to_string(n) + " samples of " + std::to_string(per) + " bytes";
    return DecodeStatus::bad_field;
  }
  sv.t_utc_ns = join_time(r.peek_at<std::uint32_t>(at), r.peek_at<std::uint32_t>(at + 4));
  sv.speed_m_s = static_cast<double>(r.peek_at<float>(at + 8));
  sv.temperature_c = static_cast<double>(r.peek_at<float>(at + 12));
  sv.pressure_pa = static_cast<double>(r.peek_at<float>(at + 16));
  sv.salinity_psu = static_cast<double>(r.peek_at<float>(at + 20));
  why = std::to_string(n) + " samples";
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_field;
}

DecodeStatus decode_scl(std::span<const std::uint8_t> d, const Header& h, model::ClockSample& c,
                        std::string& why) {
  ByteReader r(d);
  const std::size_t end = d.size() - kTrailerBytes;
  std::uint16_t status = 0;
  const std::size_t o = sensor_data_at(d, 8, status, why);
  if (o == 0) return DecodeStatus::bad_field;
  const auto offset_s = r.peek_at<float>(o);
  const auto dev_ns = r.peek_at<std::int32_t>(o + 4);
  // An operator's clock offset beyond a year is garbage (and one beyond ~292 years, or NaN, would
  // make the conversion to ns undefined behaviour).
  constexpr double kMaxClockOffset_s = 366.0 * 86'400.0;
  if (!(std::fabs(static_cast<double>(offset_s)) <= kMaxClockOffset_s)) {
    why = "clock offset out of range";
    return DecodeStatus::bad_field;
  }
  c.t_received_utc_ns = h.t_utc_ns;
  c.t_utc_ns = h.t_utc_ns - dev_ns - model::seconds_to_ns(static_cast<double>(offset_s));
  c.pps_in_use = (status & 0x01U) != 0;
  c.raw_sentence = trimmed_text(d.subspan(o + 8, end - (o + 8)));
  return r.ok() ? DecodeStatus::ok : DecodeStatus::bad_field;
}

// #IIP / #IOP: u16 numBytesCmnPart (6 + text), u16 info, u16 status, text.
DecodeStatus text_block(std::span<const std::uint8_t> d, std::string& text, std::string& why) {
  ByteReader r(d);
  const std::size_t end = d.size() - kTrailerBytes;
  const std::size_t cmn = r.peek_at<std::uint16_t>(kHeaderBytes);
  if (cmn < 6 || kHeaderBytes + cmn > end) {
    why = "text part " + std::to_string(cmn) + " bytes";
    return DecodeStatus::bad_field;
  }
  text = trimmed_text(d.subspan(kHeaderBytes + 6, cmn - 6));
  why = std::to_string(text.size()) + " characters";
  return DecodeStatus::ok;
}

// ---- #IIP text -----------------------------------------------------------------------------

double number(std::string_view v) {
  const std::string s(v);
  return std::strtod(s.c_str(), nullptr);
}

// Applies "X=..;Y=..;..." fields to offsets (and the serial number N= where given).
void apply_fields(std::string_view fields, model::Offsets& o, std::uint32_t* serial) {
  while (!fields.empty()) {
    const std::size_t semi = fields.find(';');
    const std::string_view kv = fields.substr(0, semi);
    fields = semi == std::string_view::npos ? std::string_view{} : fields.substr(semi + 1);
    const std::size_t eq = kv.find('=');
    if (eq == std::string_view::npos) continue;
    const std::string_view k = kv.substr(0, eq);
    const std::string_view v = kv.substr(eq + 1);
    if (k == "X") o.x_m = number(v);
    else if (k == "Y") o.y_m = number(v);
    else if (k == "Z") o.z_m = number(v);
    else if (k == "R") o.roll_deg = number(v);
    else if (k == "P") o.pitch_deg = number(v);
    else if (k == "H") o.heading_deg = number(v);
    else if (k == "D") o.latency_s = number(v);
    else if (k == "N" && serial != nullptr) *serial = unsigned_in_range_or<std::uint32_t>(number(v), 0);
  }
}

}  // namespace

bool parse_installation_text(std::string_view text, model::Installation& out) {
  bool any = false;
  std::string section;
  while (!text.empty()) {
    std::size_t cut = text.find_first_of(",\n");
    std::string_view rec = text.substr(0, cut);
    text = cut == std::string_view::npos ? std::string_view{} : text.substr(cut + 1);
    while (!rec.empty() && (rec.front() == ' ' || rec.front() == '\r')) rec.remove_prefix(1);
    if (rec.empty()) continue;
    auto starts = [&](std::string_view p) { return rec.substr(0, p.size()) == p; };
    auto after = [&](std::string_view p) { return rec.substr(p.size()); };
    if (rec == "VERSIONS:" || rec == "SERIALno:") { section = rec; continue; }
    if (rec == "VERSIONS-END" || rec == "SERIALno-END") { section.clear(); continue; }
    if (section == "VERSIONS:") continue;
    if (section == "SERIALno:") {
      if (starts("TX:")) out.serial_number = unsigned_in_range_or<std::uint32_t>(number(after("TX:")), 0);
      if (starts("RX:")) out.secondary_serial = unsigned_in_range_or<std::uint32_t>(number(after("RX:")), 0);
      any = true;
      continue;
    }
    if (starts("OSCV:")) { out.software_version = std::string(after("OSCV:")); any = true; }
    else if (starts("EMXV:")) {
      out.model_name = std::string(after("EMXV:"));
      // The model number is the first run of digits in the name ("EM2040P" -> 2040).
      const std::size_t d0 = out.model_name.find_first_of("0123456789");
      if (d0 != std::string::npos) out.model_number = unsigned_in_range_or<std::uint16_t>(number(out.model_name.substr(d0)), 0);
      any = true;
    } else if (starts("SN=")) { out.serial_number = unsigned_in_range_or<std::uint32_t>(number(after("SN=")), 0); any = true; }
    else if (starts("EMXI:SWLZ=")) { out.waterline_z_m = number(after("EMXI:SWLZ=")); any = true; }
    else if (starts("TRAI_TX1:")) { apply_fields(after("TRAI_TX1:"), out.tx, nullptr); any = true; }
    else if (starts("TRAI_HD1:")) {
      // A single-head system: its receiver is where its transmitter is.
      apply_fields(after("TRAI_HD1:"), out.tx, nullptr);
      out.rx = out.tx;
      any = true;
    }
    else if (starts("TRAI_RX1:")) { apply_fields(after("TRAI_RX1:"), out.rx, nullptr); any = true; }
    else if (starts("ATTI_1:")) { apply_fields(after("ATTI_1:"), out.motion_sensor, nullptr); any = true; }
    else if (starts("POSI_1:")) { apply_fields(after("POSI_1:"), out.position_antenna, nullptr); any = true; }
  }
  return any;
}

DecodeStatus check_frame(std::span<const std::uint8_t> bytes, std::size_t at,
                         Header& header) noexcept {
  if (at >= bytes.size() || bytes.size() - at < kHeaderBytes) {
    (void)read_header(bytes, at, header);
    return DecodeStatus::truncated;
  }
  (void)read_header(bytes, at, header);
  if (!plausible_type(bytes.subspan(at + 4, 4))) return DecodeStatus::bad_sync;
  if (header.num_bytes < kMinDatagramBytes || header.num_bytes > kMaxDatagramBytes)
    return DecodeStatus::bad_length;
  if (bytes.size() - at < header.num_bytes) return DecodeStatus::truncated;
  ByteReader r(bytes);
  if (r.peek_at<std::uint32_t>(at + header.num_bytes - kTrailerBytes) != header.num_bytes)
    return DecodeStatus::bad_trailer;
  return DecodeStatus::ok;
}

Decoded decode_datagram(std::span<const std::uint8_t> d, std::size_t offset) {
  Header h;
  const DecodeStatus frame = check_frame(d, 0, h);
  if (frame != DecodeStatus::ok || h.num_bytes != d.size())
    return make_info(offset, std::string(h.type_name()), h.t_utc_ns, d.size(),
                     frame != DecodeStatus::ok ? frame : DecodeStatus::bad_length);
  Decoded out = make_info(offset, std::string(h.type_name()), h.t_utc_ns, d.size(), DecodeStatus::ok);
  std::string why;
  DecodeStatus st = DecodeStatus::unsupported;
  const std::string_view type = h.type_name();
  if (type == "#MRZ") {
    model::Ping ping;
    st = decode_mrz(d, h, ping, why);
    if (st == DecodeStatus::ok) out.record = std::move(ping);
  } else if (type == "#SPO") {
    model::PositionSample fix;
    st = decode_spo(d, h, fix, why);
    if (st == DecodeStatus::ok) out.record = std::move(fix);
  } else if (type == "#SKM") {
    AttitudeBlock block;
    st = decode_skm(d, block, why);
    if (st == DecodeStatus::ok) out.record = std::move(block);
  } else if (type == "#SVP") {
    model::SoundVelocityProfile svp;
    st = decode_svp(d, h, svp, why);
    if (st == DecodeStatus::ok) out.record = std::move(svp);
  } else if (type == "#SVT") {
    model::SurfaceSoundSpeed sv;
    st = decode_svt(d, sv, why);
    if (st == DecodeStatus::ok) out.record = sv;
  } else if (type == "#SCL") {
    model::ClockSample c;
    st = decode_scl(d, h, c, why);
    if (st == DecodeStatus::ok) out.record = std::move(c);
  } else if (type == "#IIP") {
    std::string text;
    st = text_block(d, text, why);
    if (st == DecodeStatus::ok) {
      model::Installation inst;
      inst.model_number = h.echo_sounder_id;
      inst.system_id = h.system_id;
      (void)parse_installation_text(text, inst);
      inst.model_number = h.echo_sounder_id;  // the header is authoritative
      out.record = std::move(inst);
    }
  } else if (type == "#MWC") {
    model::WaterColumn wc;
    st = decode_mwc(d, h, wc, why);
    if (st == DecodeStatus::ok) {
      why = water_column_summary(wc) + ", version " + std::to_string(h.version);
      out.record = std::move(wc);
    }
  } else if (type == "#IOP") {
    std::string text;
    st = text_block(d, text, why);
  } else {
    why = "type not translated";
  }
  out.info.status = st;
  out.info.detail = std::move(why);
  return out;
}

void decode_stream(std::span<const std::uint8_t> bytes,
                   const std::function<void(const Decoded&)>& on_datagram) {
  Reassembler joiner;
  std::size_t first_part_offset = 0;
  std::string pending_type;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    Header h;
    const DecodeStatus frame = check_frame(bytes, pos, h);
    if (frame != DecodeStatus::ok) {
      // Resynchronise: the next offset where a whole, valid frame starts.
      std::size_t next = pos + 1;
      Header probe;
      // A frame's type starts with '#' at +4: offsets without it are passed over without
      // reading a header (this scan touches every byte of garbage, so it must be cheap).
      while (next < bytes.size() &&
             ((bytes.size() - next > 4 && bytes[next + 4] != '#') ||
              check_frame(bytes, next, probe) != DecodeStatus::ok))
        ++next;
      const bool typed = bytes.size() - pos >= 8 && plausible_type(bytes.subspan(pos + 4, 4));
      const Decoded bad = make_info(pos, typed ? std::string(h.type_name()) : std::string("?"),
                                    typed ? h.t_utc_ns : 0, next - pos, frame,
                                    "skipped " + std::to_string(next - pos) + " bytes");
      on_datagram(bad);
      pos = next;
      continue;
    }
    const auto d = bytes.subspan(pos, h.num_bytes);
    const Reassembler::Result joined = joiner.add(d);
    switch (joined) {
      case Reassembler::Result::whole:
        on_datagram(decode_datagram(d, pos));
        break;
      case Reassembler::Result::part_stored: {
        ByteReader r(d);
        const auto k = r.peek_at<std::uint16_t>(kPartitionOffset + 2);
        if (k == 1) {
          first_part_offset = pos;
          pending_type = std::string(h.type_name());
        }
        on_datagram(make_info(pos, std::string(h.type_name()), h.t_utc_ns, d.size(), DecodeStatus::ok,
                              "part " + std::to_string(k) + "/" +
                                  std::to_string(r.peek_at<std::uint16_t>(kPartitionOffset))));
        break;
      }
      case Reassembler::Result::complete: {
        Decoded whole = decode_datagram(joiner.datagram(), first_part_offset);
        whole.info.detail += " (re-joined, last part at offset " + std::to_string(pos) + ")";
        on_datagram(whole);
        break;
      }
      case Reassembler::Result::rejected:
        on_datagram(make_info(pos, std::string(h.type_name()), h.t_utc_ns, d.size(),
                              DecodeStatus::bad_partition,
                              "partition out of sequence, missing part or time mismatch"));
        break;
    }
    pos += h.num_bytes;
  }
  if (joiner.pending())
    on_datagram(make_info(first_part_offset, pending_type, 0, 0, DecodeStatus::bad_partition,
                          "capture ends before the last part"));
}

bool sniff(std::span<const std::uint8_t> head) noexcept {
  Header h;
  const DecodeStatus s = check_frame(head, 0, h);
  if (s == DecodeStatus::ok) return true;
  // A head shorter than the first datagram: accept a plausible start.
  return s == DecodeStatus::truncated && head.size() >= kHeaderBytes &&
         plausible_type(head.subspan(4, 4)) && h.num_bytes >= kMinDatagramBytes &&
         h.num_bytes <= kMaxDatagramBytes;
}

}  // namespace mbemu::protocols::kmall
