#pragma once
// Turns format-neutral records into the .all datagrams a SIS 4 processing unit would send, for
// the file writer (Framing::file) and the UDP output (Framing::udp):
//   Installation -> kept; 'I' goes out before the first timed record, 'i' at finish(). WLZ is
//                   the first ping's z_water_level_re_ref_m: the file writer holds the records
//                   before the first ping (up to 4 MiB) and writes them after that 'I'; the UDP
//                   output cannot wait, its 'I' has the WLZ known when the first record came;
//                   every 'X' is written re its own ping's waterline (z + transducer depth is
//                   the depth below the water line for every reader; z re the reference point
//                   decodes exactly where the ping's waterline equals the 'I' WLZ)
//   Ping         -> 'R' (first ping and whenever the runtime parameters change), 'X', 'N',
//                   'Y' (seabed image, every ping); a later swath of a multi-swath ping re its
//                   first swath, at the ping's time (protocols/swath_reference.hpp);
//                   and, while no records of that kind were given, a 'P' and an 'A' synthesised
//                   from the ping's own position and attitude (one per ping time: readers
//                   interpolate between samples and need their times to increase), and a 'C'
//                   once per second
//   PositionSample 'P', AttitudeBlock 'A' (split every 65.5 s), SoundVelocityProfile 'U',
//   SurfaceSoundSpeed 'G', ClockSample 'C', WaterColumn 'k' (as many as its beams need, each
//   within a UDP payload: protocols/all/water_column.hpp).
// One reused buffer; steady state does not allocate. Not thread safe.

#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <vector>

#include "protocols/all/datagrams.hpp"
#include "protocols/codec.hpp"
#include "protocols/swath_reference.hpp"

namespace mbemu::protocols::all {

class RecordEncoder {
 public:
  /// Receives each datagram's bytes (valid until the next call).
  using Emit = std::function<void(std::span<const std::uint8_t>)>;

  RecordEncoder(Framing framing, model::Installation installation);

  void encode(const Record& record, const Emit& emit);
  /// Writes the stop datagram 'i' (once; only when something was written).
  void finish(const Emit& emit);

  [[nodiscard]] std::uint64_t datagrams_written() const noexcept { return datagrams_; }

 private:
  struct RuntimeKey {
    std::uint8_t depth_mode = 0;
    float min_depth_m = 0, max_depth_m = 0, absorption_db_per_km = 0, pulse_s = 0;
    float tx_bw_deg = 0, rx_bw_deg = 0, port_deg = 0, stbd_deg = 0, bandwidth_hz = 0;
    bool operator==(const RuntimeKey&) const = default;
  };
  void start(model::UtcNs t_utc_ns, const Emit& emit);
  void write_installation(const Emit& emit);
  /// Writes the 'I' and the datagrams held before the first ping (file output).
  void release(const Emit& emit);
  void out(const Emit& emit);
  void encode_ping(const model::Ping& p, const Emit& emit);
  [[nodiscard]] SystemIds ids() const noexcept;

  Framing framing_;
  model::Installation installation_;
  std::vector<std::uint8_t> buf_;
  bool started_ = false;
  bool holding_ = false;          ///< file output: datagrams wait in pending_ for the first ping
  static constexpr std::size_t kMaxPendingBytes = 4u << 20;
  std::vector<std::uint8_t> pending_;
  std::vector<std::size_t> pending_ends_;
  model::UtcNs first_t_utc_ns_ = 0;
  bool finished_ = false;
  bool have_position_ = false;   ///< PositionSample records were given
  bool have_attitude_ = false;
  bool have_clock_ = false;
  bool have_runtime_ = false;
  RuntimeKey runtime_{};
  model::UtcNs last_t_utc_ns_ = 0;
  model::UtcNs last_clock_utc_ns_ = 0;
  model::UtcNs last_synthesised_utc_ns_ = 0;  ///< latest ping time a 'P' / 'A' was due for
  SwathReferencer swaths_;
  double last_heading_deg_ = std::numeric_limits<double>::quiet_NaN();  ///< NaN until known
  std::uint16_t position_counter_ = 0;
  std::uint16_t attitude_counter_ = 0;
  std::uint16_t clock_counter_ = 0;
  std::uint16_t svp_counter_ = 0;
  std::uint16_t ss_counter_ = 0;
  std::uint64_t datagrams_ = 0;
};

}  // namespace mbemu::protocols::all
