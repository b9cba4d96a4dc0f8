#include "protocols/kmall/encoder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "protocols/byte_io.hpp"
#include "protocols/kmall/format.hpp"
#include "protocols/kmall/m_body.hpp"

namespace mbemu::protocols::kmall {
namespace {

// Kongsberg's receive angles and sector edges are positive to PORT (a right-handed rotation about
// x forward takes z down towards -y); the model's are positive to starboard.
constexpr float to_km_angle(float stbd_positive_deg) noexcept { return -stbd_positive_deg; }

std::uint16_t clamp_u16(double v) noexcept {
  if (!(v > 0.0)) return 0;
  if (v > 65535.0) return 65535;
  return static_cast<std::uint16_t>(std::lround(v));
}

std::int16_t clamp_i16(double v) noexcept {
  if (std::isnan(v)) return 0;
  if (v > 32767.0) return 32767;
  if (v < -32768.0) return -32768;
  return static_cast<std::int16_t>(std::lround(v));
}

// Text of a float with a fixed number of decimals (the #IIP/#IOP values).
std::string fmt(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void put_text_block(ByteWriter& w, const std::string& text) {
  // u16 numBytesCmnPart (= 6 + text bytes), u16 info, u16 status, then the text.
  const std::size_t n = std::min<std::size_t>(text.size(), 60'000);
  w.put<std::uint16_t>(static_cast<std::uint16_t>(6 + n));
  w.put<std::uint16_t>(0);
  w.put<std::uint16_t>(0);
  w.text(std::string_view(text).substr(0, n));
}

void put_sensor_common(ByteWriter& w, std::uint16_t system, std::uint16_t status) {
  w.put<std::uint16_t>(kSensorCommonBytes);
  w.put<std::uint16_t>(system);
  w.put<std::uint16_t>(status);
  w.put<std::uint16_t>(0);
}

// Sensor status bits common to all S datagrams: bit 0 active, bit 2 reduced, bit 4 invalid.
constexpr std::uint16_t kStatusActive = 1U << 0U;
constexpr std::uint16_t kStatusInvalid = 1U << 4U;

}  // namespace

Identity identity_of(const model::Installation& installation) noexcept {
  return {installation.system_id, installation.model_number};
}

void encode_mrz(const model::Ping& ping, std::vector<std::uint8_t>& out, Revision revision) {
  ByteWriter w(out);
  const std::uint8_t version = mrz_version(revision);
  const bool v0 = version == 0;  // rev F: the shorter pingInfo and tx sectors
  const std::size_t start = begin_datagram(w, "#MRZ", version, ping.system_id,
                                           ping.model_number, ping.t_utc_ns);
  // Per-ping summaries the pingInfo reports.
  std::size_t n_main = 0;
  std::size_t n_extra = 0;
  std::size_t n_valid_main = 0;
  float port_cov_deg = 0.0F;  // model convention: starboard positive, so port is negative
  float stbd_cov_deg = 0.0F;
  float port_cov_m = 0.0F;
  float stbd_cov_m = 0.0F;
  for (const model::Sounding& s : ping.soundings) {
    if (s.detection_type == model::DetectionType::extra) {
      ++n_extra;
      continue;
    }
    ++n_main;
    if (!s.valid()) continue;
    ++n_valid_main;
    port_cov_deg = std::min(port_cov_deg, s.beam_angle_re_vertical_deg);
    stbd_cov_deg = std::max(stbd_cov_deg, s.beam_angle_re_vertical_deg);
    port_cov_m = std::min(port_cov_m, s.y_m);
    stbd_cov_m = std::max(stbd_cov_m, s.y_m);
  }
  float f_lo = 0.0F, f_hi = 0.0F, len_max = 0.0F, eff_max = 0.0F, bw_max = 0.0F;
  bool any_cw = false, any_fm = false;
  for (std::size_t i = 0; i < ping.tx_sectors.size(); ++i) {
    const model::TxSector& t = ping.tx_sectors[i];
    f_lo = i == 0 ? t.centre_frequency_hz : std::min(f_lo, t.centre_frequency_hz);
    f_hi = i == 0 ? t.centre_frequency_hz : std::max(f_hi, t.centre_frequency_hz);
    len_max = std::max(len_max, t.signal_length_s);
    eff_max = std::max(eff_max, t.effective_signal_length_s);
    bw_max = std::max(bw_max, t.bandwidth_hz);
    (t.waveform == 0 ? any_cw : any_fm) = true;
  }

  // EMdgmMpartition (files and unsplit datagrams are part 1 of 1) and EMdgmMbody.
  put_m_body(w, {ping.ping_counter, ping.rx_fans_per_ping, ping.rx_fan_index, ping.swaths_per_ping,
                 ping.swath_along_position});

  // pingInfo (152 bytes; 144 in rev F).
  w.put<std::uint16_t>(v0 ? kPingInfoBytesV0 : kPingInfoBytes);
  w.put<std::uint16_t>(0);
  w.put<float>(ping.ping_rate_hz);
  w.put<std::uint8_t>(1);  // beamSpacing: equiangle
  w.put<std::uint8_t>(ping.depth_mode);
  w.put<std::uint8_t>(0);  // subDepthMode
  w.put<std::uint8_t>(0);  // distanceBtwSwath: not used
  w.put<std::uint8_t>(0);  // detectionMode: normal
  w.put<std::uint8_t>(static_cast<std::uint8_t>(any_fm ? (any_cw ? 1 : 2) : 0));  // pulseForm
  w.put<std::uint16_t>(0);
  w.put<float>(ping.tx_sectors.empty() ? -1.0F : std::round((f_lo + f_hi) * 0.5F));  // frequencyMode_Hz
  w.put<float>(f_lo);
  w.put<float>(f_hi);
  w.put<float>(len_max);
  w.put<float>(eff_max);
  w.put<float>(bw_max);
  w.put<float>(ping.absorption_db_per_km);
  w.put<float>(to_km_angle(-ping.max_coverage_port_deg));  // portSectorEdge_deg (port positive)
  w.put<float>(to_km_angle(ping.max_coverage_stbd_deg));   // starbSectorEdge_deg
  w.put<float>(to_km_angle(port_cov_deg));                 // portMeanCov_deg
  w.put<float>(to_km_angle(stbd_cov_deg));
  w.put<std::int16_t>(clamp_i16(port_cov_m));               // portMeanCov_m (y, port negative)
  w.put<std::int16_t>(clamp_i16(stbd_cov_m));
  w.put<std::uint8_t>(0);   // modeAndStabilisation
  w.put<std::uint8_t>(0);   // runtimeFilter1
  w.put<std::uint16_t>(0);  // runtimeFilter2
  w.put<std::uint32_t>(0);  // pipeTrackingStatus
  w.put<float>(ping.tx_beamwidth_deg);  // transmitArraySizeUsed_deg
  w.put<float>(ping.rx_beamwidth_deg);  // receiveArraySizeUsed_deg
  w.put<float>(0.0F);                   // transmitPower_dB re maximum
  w.put<std::uint16_t>(0);              // SLrampUpTimeRemaining
  w.put<std::uint16_t>(0);
  w.put<float>(0.0F);                   // yawAngle_deg
  w.put<std::uint16_t>(static_cast<std::uint16_t>(ping.tx_sectors.size()));
  w.put<std::uint16_t>(v0 ? kTxSectorBytesV0 : kTxSectorBytes);
  w.put<float>(ping.heading_deg);
  w.put<float>(ping.sound_speed_at_tx_m_s);
  w.put<float>(ping.tx_transducer_depth_m);
  w.put<float>(ping.z_water_level_re_ref_m);
  w.put<float>(0.0F);  // x_kmallToall_m
  w.put<float>(0.0F);  // y_kmallToall_m
  w.put<std::uint8_t>(1);  // latLongInfo: interpolated
  w.put<std::uint8_t>(ping.position_status);
  w.put<std::uint8_t>(ping.attitude_status);
  w.put<std::uint8_t>(0);
  w.put<double>(ping.lat_deg);
  w.put<double>(ping.lon_deg);
  w.put<float>(ping.ellipsoid_height_m);
  if (!v0) {
    w.put<float>(0.0F);       // bsCorrectionOffset_dB
    w.put<std::uint8_t>(0);   // lambertsLawApplied
    w.put<std::uint8_t>(0);   // iceWindow
    w.put<std::uint16_t>(0);  // activeModes (rev H; padding in rev G)
  }

  // txSectorInfo.
  for (const model::TxSector& t : ping.tx_sectors) {
    w.put<std::uint8_t>(t.sector_index);
    w.put<std::uint8_t>(0);  // txArrNumber
    w.put<std::uint8_t>(0);  // txSubArray
    w.put<std::uint8_t>(0);
    w.put<float>(t.transmit_delay_s);
    w.put<float>(t.tilt_deg);
    w.put<float>(t.source_level_db);
    w.put<float>(t.focus_range_m);
    w.put<float>(t.centre_frequency_hz);
    w.put<float>(t.bandwidth_hz);
    w.put<float>(t.signal_length_s);
    w.put<std::uint8_t>(0);  // pulseShading (%)
    w.put<std::uint8_t>(t.waveform);
    w.put<std::uint16_t>(0);
    if (v0) continue;
    w.put<float>(0.0F);  // highVoltageLevel_dB
    w.put<float>(0.0F);  // sectorTrackingCorr_dB
    w.put<float>(t.effective_signal_length_s);
  }

  // rxInfo and the extra-detection class.
  w.put<std::uint16_t>(kRxInfoBytes);
  w.put<std::uint16_t>(static_cast<std::uint16_t>(n_main));
  w.put<std::uint16_t>(static_cast<std::uint16_t>(n_valid_main));
  w.put<std::uint16_t>(kSoundingBytes);
  w.put<float>(ping.sample_rate_hz);
  w.put<float>(ping.si_sample_rate_hz);
  w.put<float>(ping.bs_normal_db);
  w.put<float>(ping.bs_oblique_db);
  w.put<std::uint16_t>(0);  // extraDetectionAlarmFlag
  w.put<std::uint16_t>(static_cast<std::uint16_t>(n_extra));
  w.put<std::uint16_t>(static_cast<std::uint16_t>(n_extra > 0 ? 1 : 0));
  w.put<std::uint16_t>(kExtraDetClassBytes);
  if (n_extra > 0) {
    w.put<std::uint16_t>(static_cast<std::uint16_t>(n_extra));
    w.put<std::int8_t>(0);
    w.put<std::uint8_t>(0);  // alarmFlag
  }

  // Soundings: main first, then extra detections (the format's order).
  auto put_sounding = [&](const model::Sounding& s, std::uint16_t index) {
    const bool valid = s.valid();
    const model::TxSector* sector = nullptr;
    for (const model::TxSector& t : ping.tx_sectors)
      if (t.sector_index == s.tx_sector) sector = &t;
    w.put<std::uint16_t>(index);
    w.put<std::uint8_t>(s.tx_sector);
    w.put<std::uint8_t>(valid || s.detection_type == model::DetectionType::extra
                            ? static_cast<std::uint8_t>(s.detection_type)
                            : static_cast<std::uint8_t>(model::DetectionType::rejected));
    w.put<std::uint8_t>(valid ? static_cast<std::uint8_t>(s.detection_method) : 0);
    // The sonar's own detection detail when the sounding was read from one (so a conversion
    // keeps what readers see, MB-System's beam edits in the spare u16 included); else derived.
    const model::VendorDetection& v = s.vendor;
    w.put<std::uint8_t>(v.from_sonar ? v.rejection_info1
                                     : static_cast<std::uint8_t>(s.invalid_reason));  // rejectionInfo1
    w.put<std::uint8_t>(v.rejection_info2);
    w.put<std::uint8_t>(v.post_processing_info);
    w.put<std::uint8_t>(v.detection_class);
    w.put<std::uint8_t>(v.from_sonar ? v.confidence_level : (valid ? 100 : 0));
    w.put<std::uint16_t>(v.spare);
    w.put<float>(v.range_factor);
    w.put<float>(s.quality_factor);
    w.put<float>(s.uncertainty_vertical_m);
    w.put<float>(s.uncertainty_horizontal_m);
    w.put<float>(s.detection_window_s);
    w.put<float>(s.echo_length_s);
    w.put<std::uint16_t>(s.beam_index);  // WCBeamNumb
    w.put<std::uint16_t>(clamp_u16(static_cast<double>(s.twtt_s) *
                                   static_cast<double>(ping.sample_rate_hz)));  // WCrange_samples
    w.put<float>(to_km_angle(s.beam_angle_re_vertical_deg));  // WCNomBeamAngleAcross_deg
    w.put<float>(sector != nullptr ? sector->absorption_db_per_km : ping.absorption_db_per_km);
    w.put<float>(s.reflectivity_db);  // reflectivity1_dB
    w.put<float>(s.reflectivity_db);  // reflectivity2_dB
    w.put<float>(0.0F);               // receiverSensitivityApplied_dB
    w.put<float>(sector != nullptr ? sector->source_level_db : 0.0F);  // sourceLevelApplied_dB
    w.put<float>(0.0F);               // BScalibration_dB
    w.put<float>(0.0F);               // TVG_dB
    w.put<float>(to_km_angle(s.beam_angle_re_rx_deg));
    w.put<float>(0.0F);  // beamAngleCorrection_deg
    w.put<float>(s.twtt_s);
    w.put<float>(0.0F);  // twoWayTravelTimeCorrection_sec
    w.put<float>(s.delta_lat_deg);
    w.put<float>(s.delta_lon_deg);
    w.put<float>(s.z_m);
    w.put<float>(s.y_m);
    w.put<float>(s.x_m);
    w.put<float>(0.0F);  // beamIncAngleAdj_deg
    w.put<std::uint16_t>(v.real_time_clean_info);
    w.put<std::uint16_t>(clamp_u16(static_cast<double>(s.twtt_s) *
                                   static_cast<double>(ping.si_sample_rate_hz) -
                                   static_cast<double>(s.si_centre_sample)));  // SIstartRange_samples
    w.put<std::uint16_t>(s.si_centre_sample);
    w.put<std::uint16_t>(s.si_num_samples);
  };
  std::uint16_t index = 0;
  for (const model::Sounding& s : ping.soundings)
    if (s.detection_type != model::DetectionType::extra) put_sounding(s, index++);
  for (const model::Sounding& s : ping.soundings)
    if (s.detection_type == model::DetectionType::extra) put_sounding(s, index++);

  // Seabed image, in the order of the soundings above.
  auto put_si = [&](const model::Sounding& s) {
    for (std::uint32_t k = 0; k < s.si_num_samples; ++k) {
      const std::size_t at = static_cast<std::size_t>(s.si_first_sample) + k;
      w.put<std::int16_t>(at < ping.si_samples_cdb.size() ? ping.si_samples_cdb[at] : std::int16_t{0});
    }
  };
  for (const model::Sounding& s : ping.soundings)
    if (s.detection_type != model::DetectionType::extra) put_si(s);
  for (const model::Sounding& s : ping.soundings)
    if (s.detection_type == model::DetectionType::extra) put_si(s);
  end_datagram(w, start);
}

void encode_spo(const model::PositionSample& fix, Identity id, std::vector<std::uint8_t>& out) {
  ByteWriter w(out);
  const model::UtcNs t_header = fix.t_received_utc_ns != 0 ? fix.t_received_utc_ns : fix.t_utc_ns;
  const std::size_t start =
      begin_datagram(w, "#SPO", kSpoVersion, id.system_id, id.echo_sounder_id, t_header);
  put_sensor_common(w, 0, fix.gga_quality == 0 ? kStatusInvalid : kStatusActive);
  std::uint32_t sec = 0, nanosec = 0;
  split_time(fix.t_utc_ns, sec, nanosec);
  w.put<std::uint32_t>(sec);
  w.put<std::uint32_t>(nanosec);
  w.put<float>(fix.fix_quality_m);
  w.put<double>(fix.lat_deg);
  w.put<double>(fix.lon_deg);
  w.put<float>(fix.sog_m_s < 0.0F ? kUnavailableSpeed_m_s : fix.sog_m_s);
  w.put<float>(fix.cog_deg);
  w.put<float>(static_cast<float>(fix.ellipsoid_height_m));
  w.text(std::string_view(fix.raw_sentence).substr(0, kMaxSpoRawBytes));
  end_datagram(w, start);
}

void encode_skm(std::span<const model::AttitudeSample> samples, Identity id,
                std::vector<std::uint8_t>& out) {
  if (samples.size() > kMaxSkmSamples) samples = samples.first(kMaxSkmSamples);
  ByteWriter w(out);
  // Header time: the first sample's, as a PU stamps a batch. Readers that order datagrams by
  // header time (MB-System) then have a batch's samples before every ping within its span.
  const model::UtcNs t_header = samples.empty() ? 0 : samples.front().t_utc_ns;
  const std::size_t start =
      begin_datagram(w, "#SKM", kSkmVersion, id.system_id, id.echo_sounder_id, t_header);
  // KM binary status bits: 0 position invalid, 1 roll/pitch invalid, 2 heading invalid,
  // 3 heave invalid, 4 acceleration invalid, 5 delayed heave invalid (rev I).
  constexpr std::uint32_t kPositionInvalid = 1U << 0U;
  constexpr std::uint32_t kAttitudeInvalid = (1U << 1U) | (1U << 2U) | (1U << 3U);
  constexpr std::uint32_t kAccelerationInvalid = 1U << 4U;
  bool any_invalid = false;
  bool any_position = false;
  for (const model::AttitudeSample& a : samples) {
    any_invalid = any_invalid || a.status != 0;
    any_position = any_position || a.has_position();
  }
  w.put<std::uint16_t>(kSkmInfoBytes);
  w.put<std::uint8_t>(0);  // sensorSystem: ATTI_1
  w.put<std::uint8_t>(static_cast<std::uint8_t>(any_invalid ? (kStatusActive | kStatusInvalid)
                                                            : kStatusActive));
  w.put<std::uint16_t>(1);  // sensorInputFormat: KM binary
  w.put<std::uint16_t>(static_cast<std::uint16_t>(samples.size()));
  w.put<std::uint16_t>(kSkmSampleBytes);
  // sensorDataContents: bit 0 position, 1 roll and pitch, 2 heading, 3 heave, 6 delayed heave.
  w.put<std::uint16_t>(
      static_cast<std::uint16_t>((any_position ? 1U : 0U) | (1U << 1U) | (1U << 2U) | (1U << 3U)));
  for (const model::AttitudeSample& a : samples) {
    std::uint32_t sec = 0, nanosec = 0;
    split_time(a.t_utc_ns, sec, nanosec);
    w.text("#KMB");
    w.put<std::uint16_t>(kSkmSampleBytes);
    w.put<std::uint16_t>(1);  // KM binary version
    w.put<std::uint32_t>(sec);
    w.put<std::uint32_t>(nanosec);
    const bool position = a.has_position();
    w.put<std::uint32_t>((position ? 0U : kPositionInvalid) | kAccelerationInvalid | (1U << 5U) |
                         (a.status != 0 ? kAttitudeInvalid : 0U));
    w.put<double>(position ? a.lat_deg : kUnavailableLatLon_deg);
    w.put<double>(position ? a.lon_deg : kUnavailableLatLon_deg);
    w.put<float>(position && std::isfinite(a.ellipsoid_height_m)
                     ? static_cast<float>(a.ellipsoid_height_m)
                     : kUnavailableHeight_m);
    w.put<float>(static_cast<float>(a.roll_deg));      // positive port up = model convention
    w.put<float>(static_cast<float>(a.pitch_deg));     // positive bow up = model convention
    w.put<float>(static_cast<float>(a.heading_deg));
    w.put<float>(static_cast<float>(-a.heave_up_m));   // KM binary heave is positive down
    w.put<float>(static_cast<float>(a.roll_rate_deg_s));
    w.put<float>(static_cast<float>(a.pitch_rate_deg_s));
    w.put<float>(static_cast<float>(a.yaw_rate_deg_s));
    for (int k = 0; k < 3; ++k) w.put<float>(0.0F);   // velocities N/E/D: not available
    // Error estimates (lat/lon/height/velocity/roll/pitch/heading): the model carries none, so
    // each standard deviation is written as -1, an impossible value that no reader can take for
    // a real estimate.
    for (int k = 0; k < 7; ++k) w.put<float>(-1.0F);
    for (int k = 0; k < 3; ++k) w.put<float>(0.0F);   // accelerations: flagged invalid
    // KMdelayedHeave: not available (status bit 5); the real-time heave is repeated.
    w.put<std::uint32_t>(sec);
    w.put<std::uint32_t>(nanosec);
    w.put<float>(static_cast<float>(-a.heave_up_m));
  }
  end_datagram(w, start);
}

void encode_svp(const model::SoundVelocityProfile& svp, Identity id, std::vector<std::uint8_t>& out) {
  ByteWriter w(out);
  const std::size_t start =
      begin_datagram(w, "#SVP", kSvpVersion, id.system_id, id.echo_sounder_id, svp.t_utc_ns);
  std::uint32_t sec = 0, nanosec = 0;
  split_time(svp.t_utc_ns, sec, nanosec);
  const std::size_t n = std::min<std::size_t>(svp.points.size(), 65535);
  w.put<std::uint16_t>(kSvpCommonBytes);
  w.put<std::uint16_t>(static_cast<std::uint16_t>(n));
  w.fixed_text("S00", 4);
  w.put<std::uint32_t>(sec);
  w.put<double>(svp.lat_deg);
  w.put<double>(svp.lon_deg);
  for (std::size_t i = 0; i < n; ++i) {
    const model::SvpPoint& p = svp.points[i];
    w.put<float>(static_cast<float>(p.depth_m));
    w.put<float>(static_cast<float>(p.speed_m_s));
    w.put<std::uint32_t>(0);
    w.put<float>(static_cast<float>(p.temperature_c));
    w.put<float>(static_cast<float>(p.salinity_psu));
  }
  end_datagram(w, start);
}

void encode_svt(const model::SurfaceSoundSpeed& sv, Identity id, std::vector<std::uint8_t>& out) {
  ByteWriter w(out);
  const std::size_t start =
      begin_datagram(w, "#SVT", kSvtVersion, id.system_id, id.echo_sounder_id, sv.t_utc_ns);
  std::uint32_t sec = 0, nanosec = 0;
  split_time(sv.t_utc_ns, sec, nanosec);
  w.put<std::uint16_t>(kSvtInfoBytes);
  w.put<std::uint16_t>(kStatusActive);
  w.put<std::uint16_t>(3);  // sensorInputFormat: AML SVT
  w.put<std::uint16_t>(1);  // numSamplesArray
  w.put<std::uint16_t>(kSvtSampleBytes);
  w.put<std::uint16_t>(0x0F);  // sensorDataContents: SV, temperature, pressure, salinity
  w.put<float>(1.0F);   // filterTime_sec
  w.put<float>(0.0F);   // soundVelocity_mPerSec_offset
  w.put<std::uint32_t>(sec);
  w.put<std::uint32_t>(nanosec);
  w.put<float>(static_cast<float>(sv.speed_m_s));
  w.put<float>(static_cast<float>(sv.temperature_c));
  w.put<float>(static_cast<float>(sv.pressure_pa));
  w.put<float>(static_cast<float>(sv.salinity_psu));
  end_datagram(w, start);
}

void encode_scl(const model::ClockSample& clock, Identity id, std::vector<std::uint8_t>& out) {
  ByteWriter w(out);
  const model::UtcNs t_header = clock.t_received_utc_ns != 0 ? clock.t_received_utc_ns : clock.t_utc_ns;
  const std::size_t start =
      begin_datagram(w, "#SCL", kSclVersion, id.system_id, id.echo_sounder_id, t_header);
  put_sensor_common(w, 0, static_cast<std::uint16_t>(clock.pps_in_use ? kStatusActive : 0));
  const model::UtcNs dev_ns = clock.t_received_utc_ns != 0 ? t_header - clock.t_utc_ns : 0;
  w.put<float>(0.0F);  // offset_sec from the operator
  w.put<std::int32_t>(static_cast<std::int32_t>(std::clamp<model::UtcNs>(dev_ns, INT32_MIN, INT32_MAX)));
  w.text(std::string_view(clock.raw_sentence).substr(0, kMaxSclRawBytes));
  end_datagram(w, start);
}

std::string installation_text(const model::Installation& in, Revision revision) {
  auto offsets = [](const model::Offsets& o) {
    return "X=" + fmt(o.x_m, 3) + ";Y=" + fmt(o.y_m, 3) + ";Z=" + fmt(o.z_m, 3) +
           ";R=" + fmt(o.roll_deg, 3) + ";P=" + fmt(o.pitch_deg, 3) + ";H=" + fmt(o.heading_deg, 3);
  };
  const std::string serial = std::to_string(in.serial_number);
  const std::string serial2 = std::to_string(in.secondary_serial != 0 ? in.secondary_serial
                                                                      : in.serial_number);
  std::string t;
  t += "OSCV:" + in.software_version + ",\n";
  t += "EMXV:" + in.model_name + ",\n";
  t += "PU_" + std::to_string(in.system_id) + ",\n";
  t += "SN=" + serial + ",\n";
  t += "IP=127.0.0.1:0xffffff00,\n";
  t += "UDP=1997,\n";
  t += "TYPE=mbemu,\n";
  t += "DCL:" + in.software_version + ",\n";
  t += std::string("KMALL:Rev ") + revision_letter(revision) + ",\n";
  t += "SYSTEM:" + in.model_name + "_" + std::to_string(in.system_id) + ",\n";
  t += "EMXI:SWLZ=" + fmt(in.waterline_z_m, 3) + ",\n";
  t += "VERSIONS:,\n";
  t += "CPU:" + in.software_version + ",\n";
  t += "TX:" + in.software_version + ",\n";
  t += "RX:" + in.software_version + ",\n";
  t += "VERSIONS-END,\n";
  t += "SERIALno:,\n";
  t += "TX:" + serial + ",\n";
  t += "RX:" + serial2 + ",\n";
  t += "SERIALno-END,\n";
  t += "TRAI_TX1:N=" + serial + ";" + offsets(in.tx) + ",\n";
  t += "TRAI_RX1:N=" + serial2 + ";" + offsets(in.rx) + ",\n";
  t += "ATTI_1:" + offsets(in.motion_sensor) + ";D=" + fmt(in.motion_sensor.latency_s, 3) +
       ";F=KMB;U=ACTIVE,\n";
  const model::Offsets& p = in.position_antenna;
  t += "POSI_1:X=" + fmt(p.x_m, 3) + ";Y=" + fmt(p.y_m, 3) + ";Z=" + fmt(p.z_m, 3) +
       ";D=" + fmt(p.latency_s, 3) + ";G=WGS84;F=GGA;U=ACTIVE,\n";
  t += "CLCK:F=ZDA;A=ON,\n";
  return t;
}

void encode_iip(const model::Installation& installation, model::UtcNs t_utc_ns,
                std::vector<std::uint8_t>& out, Revision revision) {
  ByteWriter w(out);
  const std::size_t start = begin_datagram(w, "#IIP", kIipVersion, installation.system_id,
                                           installation.model_number, t_utc_ns);
  put_text_block(w, installation_text(installation, revision));
  end_datagram(w, start);
}

std::string runtime_text(const model::Ping& p) {
  const double f_khz = p.tx_sectors.empty()
                           ? 0.0
                           : static_cast<double>(p.tx_sectors.front().centre_frequency_hz) * 1e-3;
  std::string t;
  t += "Sounder Main\n";
  t += "Max angle Port: " + fmt(static_cast<double>(p.max_coverage_port_deg), 1) + "\n";
  t += "Max angle Starboard: " + fmt(static_cast<double>(p.max_coverage_stbd_deg), 1) + "\n";
  t += "Min depth: " + fmt(static_cast<double>(p.min_depth_m), 1) + "\n";
  t += "Max depth: " + fmt(static_cast<double>(p.max_depth_m), 1) + "\n";
  t += "Depth mode: " + std::to_string(p.depth_mode) + "\n";
  t += "Frequency: " + fmt(f_khz, 0) + " kHz\n";
  t += "Ping rate: " + fmt(static_cast<double>(p.ping_rate_hz), 2) + " Hz\n";
  t += "Beam spacing: Equiangle\n";
  t += "Absorption coefficient: " + fmt(static_cast<double>(p.absorption_db_per_km), 1) + " dB/km\n";
  t += "Sound speed at transducer: " + fmt(static_cast<double>(p.sound_speed_at_tx_m_s), 1) + " m/s\n";
  return t;
}

void encode_iop(const model::Ping& settings, model::UtcNs t_utc_ns, std::vector<std::uint8_t>& out) {
  ByteWriter w(out);
  const std::size_t start = begin_datagram(w, "#IOP", kIopVersion, settings.system_id,
                                           settings.model_number, t_utc_ns);
  put_text_block(w, runtime_text(settings));
  end_datagram(w, start);
}

}  // namespace mbemu::protocols::kmall
