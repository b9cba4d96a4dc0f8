#pragma once
// One receive fan's water column, format-neutral: what the sonar simulation produces for a ping
// (beside its model::Ping, from the same rays) and what the water-column codecs (KMALL #MWC,
// .all 'k', 7k 7018 / 7042) translate to and from bytes.
// It carries the identity of its ping (counter, time, swath and fan) so that a decoder can pair it
// with the bathymetry of the same ping, and the transmit sectors it was received with.
// Samples are per beam, sample 0 at the beam's start range; every beam's samples are contiguous in
// `amplitude_cdb` (and `phase`, when present) starting at its `first_sample`.
// A WaterColumn is reused between pings (clear() keeps capacity) so steady state does not allocate.

#include <cstdint>
#include <vector>

#include "src/model/ping.hpp"
#include "src/model/time.hpp"

namespace mbemu::model {

/// What the phase vector holds. KMALL #MWC: phaseFlag 0 / 1 (8-bit, 180/128 deg) / 2 (16-bit,
/// 0.01 deg); 7018 always carries phase; 7042 may leave it out.
enum class WaterColumnPhase : std::uint8_t { off = 0, bits8 = 1, bits16 = 2 };

struct WaterColumnBeam {
  float beam_angle_re_vertical_deg = 0.0F;  ///< pointing angle re vertical (stbd +), as #MRZ
  std::uint8_t tx_sector = 0;
  std::uint32_t start_range_samples = 0;    ///< range of this beam's sample 0, in samples re transmit
  std::uint32_t detected_range_samples = 0; ///< bottom detection, in samples re transmit; 0 = none
  std::uint32_t first_sample = 0;           ///< index of its sample 0 in WaterColumn::amplitude_cdb
  std::uint32_t num_samples = 0;
};

struct WaterColumn {
  // Identity of the ping (as model::Ping).
  std::uint32_t ping_counter = 0;
  UtcNs t_utc_ns = 0;                    ///< time of the midpoint of the first transmit pulse
  std::uint16_t model_number = 2040;
  std::uint8_t system_id = 1;
  std::uint32_t serial_number = 100;
  std::uint8_t swaths_per_ping = 1;
  std::uint8_t swath_along_position = 0;
  std::uint8_t rx_fans_per_ping = 1;
  std::uint8_t rx_fan_index = 0;
  // Receiver state.
  float sample_rate_hz = 0.0F;           ///< water-column sampling rate (may differ from the range rate)
  float sound_speed_at_tx_m_s = 1500.0F;
  float heave_up_m = 0.0F;               ///< heave at transmit (up +)
  float tx_transducer_depth_m = 0.0F;
  float tx_beamwidth_along_deg = 1.0F;   ///< along-track transmit beam width (#MWC, 7004)
  // Gain as the datagram states it: amplitude_cdb is the received level with this TVG applied,
  // TVG(r) = tvg_function_x * log10(r) + 2 * alpha * r + tvg_offset_db (Kongsberg convention,
  // alpha from Ping::absorption_db_per_km); 7k records carry it in their gain fields.
  std::uint8_t tvg_function_x = 30;      ///< the X in "X log R"
  float tvg_offset_db = 0.0F;
  float absorption_db_per_km = 60.0F;
  WaterColumnPhase phase = WaterColumnPhase::off;
  std::vector<TxSector> tx_sectors;
  std::vector<WaterColumnBeam> beams;     ///< in beam order, port to starboard
  std::vector<std::int16_t> amplitude_cdb; ///< 0.01 dB (centi-dB), every beam's samples in turn
  std::vector<std::int16_t> phase_cdeg;    ///< 0.01 deg, same indexing; empty when phase is off

  void clear() noexcept {
    tx_sectors.clear();
    beams.clear();
    amplitude_cdb.clear();
    phase_cdeg.clear();
  }
  [[nodiscard]] std::size_t total_samples() const noexcept { return amplitude_cdb.size(); }
};

}  // namespace mbemu::model
