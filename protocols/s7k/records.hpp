#pragma once
// 7k record types (DFD v3.12 section 10) and their mapping to the format-neutral model.
//
// Conventions at this boundary (model on the left, 7k on the right):
//  - angles: degrees -> radians everywhere (7k headings too, although Table 2 says degrees).
//  - attitude: model roll is positive starboard down (port up) and 7k roll is positive port up, so
//    the sign is kept; pitch bow up and heave up are positive in both. Only units change.
//  - frames: model vessel frame x forward, y starboard, z down. 7030 offsets are in the 7k frame
//    X starboard, Y forward, Z up: X = y, Y = x, Z = -z. The 7027 optional data (Appendix A.4)
//    carries along-track (= x), across-track (= y) and depth re the waterline
//    (= z - z_water_level_re_ref) per beam.
//  - time: every DRF time is the model time (7KTIME, ~4 us resolution from its f32 seconds);
//    1016 samples are millisecond offsets from their record's time.
//  - 7027: detection point (fractional sample) = twtt * sampling rate; rx angle = beam angle re
//    the rx array (positive to starboard, DFD Figure 10-1). Quality type 1: bit 0 brightness,
//    bit 1 colinearity; a valid sounding has both (3), a detected but rejected one 1, no detection
//    0. Intensity is the linear amplitude of the reflectivity (10^(dB/20)). Uncertainty is the
//    vertical uncertainty relative to the slant range (the DFD's "normalised" error).
//  - device id: the model number when it is a 7k device identifier (Appendix B, e.g. 7125, 50),
//    else 103 "Generic MBES"; the 7001 XML carries the model number too. Decoding sets
//    Ping::model_number to the device id, or (for 103) to the 7001's model number when known.
// Encoders append whole records (DRF .. checksum) to a byte vector; decoders never throw and
// return a status. All functions are thread safe (no shared state).

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/s7k/frame.hpp"
#include "src/model/installation.hpp"
#include "src/model/nav.hpp"
#include "src/model/ping.hpp"
#include "src/model/svp.hpp"

namespace mbemu::protocols::s7k {

// Record type identifiers we write or read.
inline constexpr std::uint32_t kPosition = 1003;
inline constexpr std::uint32_t kAltitude = 1006;
inline constexpr std::uint32_t kDepth = 1008;
inline constexpr std::uint32_t kSoundVelocityProfile = 1009;
inline constexpr std::uint32_t kCtd = 1010;
inline constexpr std::uint32_t kRollPitchHeave = 1012;
inline constexpr std::uint32_t kHeading = 1013;
inline constexpr std::uint32_t kNavigation = 1015;
inline constexpr std::uint32_t kAttitude = 1016;
inline constexpr std::uint32_t kSonarSettings = 7000;
inline constexpr std::uint32_t kConfiguration = 7001;
inline constexpr std::uint32_t kBeamGeometry = 7004;
inline constexpr std::uint32_t kRawDetection = 7027;
inline constexpr std::uint32_t kInstallation = 7030;
inline constexpr std::uint32_t kFileHeader = 7200;
inline constexpr std::uint32_t kFileCatalog = 7300;
inline constexpr std::uint32_t kRemoteControl = 7500;
inline constexpr std::uint32_t kRemoteAck = 7501;
inline constexpr std::uint32_t kRemoteNak = 7502;
inline constexpr std::uint32_t kSurfaceSoundVelocity = 7610;

inline constexpr std::uint32_t kGenericMbesDevice = 103;  ///< Appendix B "Generic MBES"
inline constexpr std::uint32_t kSonarSourceDevice = 7000; ///< "7k sonar source"
inline constexpr std::uint32_t kDetectionBytes = 34;      ///< 7027 RD bytes per detection
inline constexpr std::uint32_t kSpreadingLossDb = 30;     ///< written in 7000 (not in the model)

/// The 7k device identifier for a model number (see the file comment).
[[nodiscard]] std::uint32_t device_id_for_model(std::uint32_t model_number) noexcept;

/// Where records come from (DRF device id and enumerator), and whether they are recorded data.
struct Source {
  std::uint32_t device_id = kGenericMbesDevice;
  std::uint16_t enumerator = 0;
  bool recorded = false;  ///< DRF flags bit 15 (files: true; live network data: false)
};

/// The DRF of a record of `type` at `t_utc_ns` from `src` (checksum valid, recorded flag).
[[nodiscard]] RecordFrame frame_for(std::uint32_t type, model::UtcNs t_utc_ns, const Source& src);

// ---- Encoders (append one record each) ----------------------------------------------------------
void encode_sonar_settings(std::vector<std::uint8_t>& out, const model::Ping& ping, const Source& src);
void encode_beam_geometry(std::vector<std::uint8_t>& out, const model::Ping& ping, const Source& src);
/// 7027 with its Appendix A.4 optional data (per-ping position and attitude, per-beam x/y/z).
void encode_raw_detection(std::vector<std::uint8_t>& out, const model::Ping& ping, const Source& src);
void encode_installation(std::vector<std::uint8_t>& out, const model::Installation& inst,
                         float frequency_hz, model::UtcNs t_utc_ns, const Source& src);
void encode_configuration(std::vector<std::uint8_t>& out, const model::Installation& inst,
                          model::UtcNs t_utc_ns, const Source& src);
void encode_position(std::vector<std::uint8_t>& out, const model::PositionSample& p, const Source& src);
/// 1015; heading_deg is the vessel heading at the fix time (NaN writes 0).
void encode_navigation(std::vector<std::uint8_t>& out, const model::PositionSample& p,
                       double heading_deg, const Source& src);
void encode_roll_pitch_heave(std::vector<std::uint8_t>& out, const model::AttitudeSample& a,
                             const Source& src);
void encode_heading(std::vector<std::uint8_t>& out, const model::AttitudeSample& a, const Source& src);
/// 1016 with the samples (at most 255, spanning at most 65.535 s after the first; the caller
/// splits longer blocks: see max_attitude_samples()). The record time is the first sample's.
void encode_attitude(std::vector<std::uint8_t>& out, std::span<const model::AttitudeSample> samples,
                     const Source& src);
/// How many samples from the front of `samples` fit one 1016 record.
[[nodiscard]] std::size_t max_attitude_samples(std::span<const model::AttitudeSample> samples) noexcept;
void encode_sound_velocity_profile(std::vector<std::uint8_t>& out,
                                   const model::SoundVelocityProfile& svp, const Source& src);
/// 7610; a NaN temperature (unknown) is written as 0 K, the DFD's "not valid".
void encode_surface_sound_speed(std::vector<std::uint8_t>& out, const model::SurfaceSoundSpeed& s,
                                const Source& src);

/// 1006 Altitude: the sensor's height above the seafloor (m, positive up, 0 on the bottom).
struct Altitude {
  model::UtcNs t_utc_ns = 0;
  double altitude_m = 0.0;
};
void encode_altitude(std::vector<std::uint8_t>& out, const Altitude& a, const Source& src);
[[nodiscard]] DecodeStatus decode_altitude(const RecordView& v, Altitude& out) noexcept;

/// 1008 Depth: a depth below the water surface (m, positive down).
struct Depth {
  model::UtcNs t_utc_ns = 0;
  bool water_depth = false;  ///< descriptor: false 0 "depth to sensor", true 1 "water depth"
  bool corrected = false;    ///< correction flag: false 0 raw, true 1 re mean sea level
  double depth_m = 0.0;
};
void encode_depth(std::vector<std::uint8_t>& out, const Depth& d, const Source& src);
[[nodiscard]] DecodeStatus decode_depth(const RecordView& v, Depth& out) noexcept;

/// 1010 CTD from a sound velocity profile: per sample salinity (ppt), temperature (deg C),
/// depth (m) and sound velocity (m/s); no absorption. Depth and sound velocity are always marked
/// valid; temperature and salinity only when every point has one (the model's 0 = unset).
/// The sound velocity source is "not computed" (the profile's speeds are used as given).
void encode_ctd(std::vector<std::uint8_t>& out, const model::SoundVelocityProfile& svp,
                model::UtcNs t_utc_ns, const Source& src);
/// 1010 into a profile (invalid temperature/salinity read as 0). bad_field: pressure instead of
/// depth, conductivity instead of salinity with valid values, or a count exceeding the data.
[[nodiscard]] DecodeStatus decode_ctd(const RecordView& v, model::SoundVelocityProfile& out);

/// 7200 File Header. The optional data (catalogue size and offset) is written with zeros; a
/// writer that can seek patches it with patch_file_header() once the 7300 is written.
struct FileHeaderInfo {
  std::array<std::uint64_t, 2> file_id{};
  std::array<std::uint64_t, 2> session_id{};
  std::string recording_name;
  std::string program_version = "mbemu 0.1";
  std::string user_name;
  std::string notes;
  std::vector<std::pair<std::uint32_t, std::uint16_t>> devices;  ///< device id, enumerator
};
inline constexpr std::size_t kFileHeaderOdBytes = 12;  ///< u32 size + u64 offset
void encode_file_header(std::vector<std::uint8_t>& out, const FileHeaderInfo& info,
                        model::UtcNs t_utc_ns, const Source& src);
/// Sets the 7300 size and offset in the 7200 at the start of `file` and fixes its checksum.
/// False when `file` does not start with a 7200 that has the optional data.
bool patch_file_header(std::span<std::uint8_t> file, std::uint32_t catalog_size,
                       std::uint64_t catalog_offset) noexcept;

/// One 7300 entry (Table 108).
struct CatalogEntry {
  std::uint32_t size = 0;
  std::uint64_t offset = 0;
  std::uint16_t record_type = 0;
  std::uint16_t device_id = 0;
  std::uint16_t enumerator = 0;
  model::UtcNs t_utc_ns = 0;
  std::uint32_t record_count = 0;  ///< total records in fragmented set (0)
};
void encode_file_catalog(std::vector<std::uint8_t>& out, std::span<const CatalogEntry> entries,
                         model::UtcNs t_utc_ns, const Source& src);

// ---- Remote control (7500 / 7501 / 7502, section 11) --------------------------------------------
inline constexpr std::uint32_t kRcSingleRecord = 1050;
inline constexpr std::uint32_t kRcSubscribe = 1051;
inline constexpr std::uint32_t kRcUnsubscribeAll = 1052;

struct RemoteControl {
  std::uint32_t command_id = 0;                ///< 1050, 1051, 1052, ...
  std::uint32_t ticket = 0;
  std::array<std::uint64_t, 2> tracking{};
  std::vector<std::uint32_t> record_types;     ///< 1050: one; 1051: the list
  std::vector<std::uint8_t> raw_data;          ///< the command data as received
};
/// Encodes 1050/1051 from record_types; 1052 and other commands from raw_data (an empty command
/// still carries one zero byte, as the DFD asks).
void encode_remote_control(std::vector<std::uint8_t>& out, const RemoteControl& rc, const Source& src);
/// Decodes a 7500. bad_field: a 1050 without its record type, or a 1051 count exceeding the data.
[[nodiscard]] DecodeStatus decode_remote_control(const RecordView& v, RemoteControl& out);

struct RemoteReply {
  bool ack = true;            ///< 7501 or 7502
  std::uint32_t ticket = 0;
  std::array<std::uint64_t, 2> tracking{};
  std::uint32_t error_code = 0;  ///< 7502 only (Appendix D)
};
void encode_remote_reply(std::vector<std::uint8_t>& out, const RemoteReply& reply,
                         model::UtcNs t_utc_ns, const Source& src);
[[nodiscard]] DecodeStatus decode_remote_reply(const RecordView& v, RemoteReply& out) noexcept;

// ---- Decoders -----------------------------------------------------------------------------------
/// Ping-level fields from a 7000 (sonar settings); soundings untouched.
[[nodiscard]] DecodeStatus decode_sonar_settings(const RecordView& v, model::Ping& ping) noexcept;
/// Per-beam steering from a 7004: along angle, rx angle and beam widths by beam index.
struct BeamGeometry {
  std::uint64_t sonar_id = 0;
  std::vector<float> along_rad, across_rad, width_along_rad, width_across_rad;
  std::vector<float> tx_delay_samples;  ///< per beam, its sector's transmit delay in fractional
                                        ///< samples (empty: the record has four arrays)
};
/// The transmit sectors 7004 implies (7k has no sector record): consecutive beams of one tx
/// delay and along-track angle form a sector, numbered in beam order; each sector gets `like`'s
/// signal fields, its tilt and its delay (delay samples / sample_rate_hz). Sets each sounding's
/// tx_sector. Leaves `ping` alone when the geometry does not cover its beams.
void restore_tx_sectors(const BeamGeometry& geometry, model::Ping& ping);
[[nodiscard]] DecodeStatus decode_beam_geometry(const RecordView& v, BeamGeometry& out);
/// 7027 into `ping`: ping counter, time, soundings; with optional data also position, heading,
/// attitude and x/y/z. `waterline_z_m` converts the OD depths back to z re the reference point.
/// Sound speed for the uncertainty conversion comes from ping.sound_speed_at_tx_m_s.
[[nodiscard]] DecodeStatus decode_raw_detection(const RecordView& v, model::Ping& ping,
                                                double waterline_z_m);
[[nodiscard]] DecodeStatus decode_installation(const RecordView& v, model::Installation& out,
                                               float& frequency_hz);
/// 7001: serial number and the first device's description.
[[nodiscard]] DecodeStatus decode_configuration(const RecordView& v, std::uint64_t& serial,
                                                std::string& description);
/// The same, plus the model number mbemu writes into the device XML (0 when absent).
[[nodiscard]] DecodeStatus decode_configuration(const RecordView& v, std::uint64_t& serial,
                                                std::string& description, std::uint32_t& model_number);
[[nodiscard]] DecodeStatus decode_position(const RecordView& v, model::PositionSample& out) noexcept;
/// 1015 into a position (heading returned separately, degrees).
[[nodiscard]] DecodeStatus decode_navigation(const RecordView& v, model::PositionSample& out,
                                             double& heading_deg) noexcept;
[[nodiscard]] DecodeStatus decode_roll_pitch_heave(const RecordView& v,
                                                   model::AttitudeSample& out) noexcept;
[[nodiscard]] DecodeStatus decode_heading(const RecordView& v, double& heading_deg) noexcept;
[[nodiscard]] DecodeStatus decode_attitude(const RecordView& v, AttitudeBlock& out);
[[nodiscard]] DecodeStatus decode_sound_velocity_profile(const RecordView& v,
                                                         model::SoundVelocityProfile& out);
[[nodiscard]] DecodeStatus decode_surface_sound_speed(const RecordView& v,
                                                      model::SurfaceSoundSpeed& out) noexcept;
[[nodiscard]] DecodeStatus decode_file_header(const RecordView& v, FileHeaderInfo& out,
                                              std::uint32_t& catalog_size,
                                              std::uint64_t& catalog_offset);
[[nodiscard]] DecodeStatus decode_file_catalog(const RecordView& v, std::vector<CatalogEntry>& out);

}  // namespace mbemu::protocols::s7k
