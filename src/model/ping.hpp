#pragma once
// One ping of a multibeam, format-neutral: what the sonar simulation produces and what every
// codec (KMALL #MRZ, .all X/N, 7k 7027/7004/7000) translates to and from bytes.
// Frames: soundings are re the vessel reference point in the vessel frame (SCS): x forward,
// y starboard, z down (m). Beam angles re the receive array, positive to starboard (degrees).
// A Ping is reused between pings (clear() keeps capacity) so steady state does not allocate.

#include <cstdint>
#include <vector>

#include "src/model/time.hpp"

namespace mbemu::model {

enum class DetectionType : std::uint8_t { normal = 0, extra = 1, rejected = 2 };
enum class DetectionMethod : std::uint8_t { none = 0, amplitude = 1, phase = 2 };

/// Why a beam has no valid sounding (none = valid).
enum class InvalidReason : std::uint8_t {
  none = 0,
  no_bottom,        ///< the rays reached no seabed within range
  hole,             ///< the rays reached a no-data cell of the terrain
  refracted,        ///< the rays turned upward (total refraction)
  out_of_grid,      ///< the rays left the terrain grid
  out_of_range,     ///< beyond the sonar's maximum range / depth gate
  low_snr,          ///< echo below detection threshold
  nav_invalid,      ///< no valid navigation/attitude at transmit
};

struct TxSector {
  std::uint8_t sector_index = 0;
  float tilt_deg = 0.0F;                  ///< along-track tilt re the tx array (positive forward)
  float centre_frequency_hz = 300'000.0F;
  float bandwidth_hz = 10'000.0F;
  float signal_length_s = 1e-4F;          ///< total transmit signal length
  float effective_signal_length_s = 1e-4F;
  float transmit_delay_s = 0.0F;          ///< re the first sector
  float focus_range_m = 0.0F;             ///< 0 = no focusing
  float source_level_db = 210.0F;         ///< re 1 uPa at 1 m
  float absorption_db_per_km = 60.0F;     ///< mean absorption used for TVG
  std::uint8_t waveform = 0;              ///< 0 CW, 1 FM up, 2 FM down
};

/// A detection's detail as a Kongsberg sonar wrote it in a KMALL #MRZ sounding, kept so that a
/// conversion changes nothing a reader sees (MB-System, for one, keeps its beam edits in `spare`).
/// from_sonar false (simulated pings): the encoder derives every field from the Sounding.
struct VendorDetection {
  bool from_sonar = false;
  std::uint8_t rejection_info1 = 0;    ///< rejectionInfo1 bits
  std::uint8_t rejection_info2 = 0;    ///< rejectionInfo2 bits
  std::uint8_t post_processing_info = 0;
  std::uint8_t detection_class = 0;
  std::uint8_t confidence_level = 0;   ///< detectionConfidenceLevel
  std::uint16_t spare = 0;             ///< the sounding's spare u16: MB-System writes its beam flag
                                       ///< here (low byte 1 = flag set, high byte = the flag)
  float range_factor = 100.0F;         ///< rangeFactor (100 = main detection)
  std::uint16_t real_time_clean_info = 0;
};

struct Sounding {
  std::uint16_t beam_index = 0;
  std::uint8_t tx_sector = 0;
  DetectionType detection_type = DetectionType::normal;
  DetectionMethod detection_method = DetectionMethod::amplitude;
  InvalidReason invalid_reason = InvalidReason::none;
  float twtt_s = 0.0F;                  ///< two-way travel time, re the sector's transmit (s)
  float beam_angle_re_rx_deg = 0.0F;    ///< across-track receive angle re the rx array (stbd +)
  float beam_angle_re_vertical_deg = 0.0F; ///< pointing angle re vertical after roll (stbd +)
  float along_angle_deg = 0.0F;         ///< along-track steering angle (forward +)
  float x_m = 0.0F;                     ///< forward re the reference point (SCS)
  float y_m = 0.0F;                     ///< starboard re the reference point
  float z_m = 0.0F;                     ///< down re the reference point
  float delta_lat_deg = 0.0F;           ///< sounding latitude minus ping latitude
  float delta_lon_deg = 0.0F;
  float reflectivity_db = -30.0F;       ///< backscatter (dB)
  float quality_factor = 0.0F;          ///< Ifremer quality factor (lower is better), 0..
  float uncertainty_vertical_m = 0.0F;
  float uncertainty_horizontal_m = 0.0F;
  float detection_window_s = 0.0F;
  float echo_length_s = 0.0F;
  float incidence_angle_deg = 0.0F;     ///< angle of incidence on the seabed (from its normal)
  std::uint32_t si_first_sample = 0;    ///< index of its first seabed-image sample in Ping::si_samples_cdb
  std::uint16_t si_num_samples = 0;
  std::uint16_t si_centre_sample = 0;   ///< centre sample within its own slice
  VendorDetection vendor;               ///< as read from a KMALL file (see VendorDetection)

  [[nodiscard]] bool valid() const noexcept {
    return invalid_reason == InvalidReason::none && detection_type != DetectionType::rejected;
  }
};

struct Ping {
  std::uint32_t ping_counter = 0;
  UtcNs t_utc_ns = 0;                  ///< time of the midpoint of the first transmit pulse
  std::uint16_t model_number = 2040;   ///< echo sounder model (see Installation)
  std::uint8_t system_id = 1;
  std::uint32_t serial_number = 100;
  std::uint8_t swaths_per_ping = 1;
  std::uint8_t swath_along_position = 0;  ///< 0 = first (aft) swath of a multi-swath ping
  std::uint8_t rx_fans_per_ping = 1;
  std::uint8_t rx_fan_index = 0;
  // Navigation and attitude at transmit, of the reference point.
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  float ellipsoid_height_m = 0.0F;
  float heading_deg = 0.0F;
  float roll_deg = 0.0F;
  float pitch_deg = 0.0F;
  float heave_up_m = 0.0F;
  float sog_m_s = 0.0F;
  float cog_deg = 0.0F;
  // Sonar state.
  float sound_speed_at_tx_m_s = 1500.0F;
  float tx_transducer_depth_m = 0.0F;    ///< depth of the tx transducer below the waterline (m)
  float z_water_level_re_ref_m = 0.0F;   ///< waterline z re the reference point (m, down)
  float ping_rate_hz = 1.0F;
  float sample_rate_hz = 30'000.0F;      ///< receiver (range) sampling rate
  float si_sample_rate_hz = 30'000.0F;   ///< seabed-image sampling rate
  float rx_beamwidth_deg = 1.0F;         ///< across-track
  float tx_beamwidth_deg = 1.0F;         ///< along-track
  float max_coverage_port_deg = 70.0F;
  float max_coverage_stbd_deg = 70.0F;
  float min_depth_m = 0.0F;
  float max_depth_m = 12'000.0F;
  float absorption_db_per_km = 60.0F;
  float bs_normal_db = -20.0F;           ///< backscatter at normal incidence used by the model
  float bs_oblique_db = -30.0F;
  std::uint8_t depth_mode = 0;           ///< vendor depth mode (0 very shallow .. )
  std::uint8_t position_status = 0;      ///< 0 valid, nonzero degraded/invalid
  std::uint8_t attitude_status = 0;
  std::vector<TxSector> tx_sectors;
  std::vector<Sounding> soundings;       ///< in beam order, port to starboard
  std::vector<std::int16_t> si_samples_cdb;  ///< seabed image, 0.1 dB (centi-bel is 0.1 dB)

  void clear() noexcept {
    tx_sectors.clear();
    soundings.clear();
    si_samples_cdb.clear();
  }
  [[nodiscard]] std::size_t valid_soundings() const noexcept {
    std::size_t n = 0;
    for (const Sounding& s : soundings) n += s.valid() ? 1 : 0;
    return n;
  }
};

}  // namespace mbemu::model
