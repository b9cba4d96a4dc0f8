#pragma once
// Encoders and decoders of the Kongsberg EM .all datagrams mbemu translates, one function per
// datagram type, after the EM datagram formats manual 850-160692/R (layouts checked against the
// real EM 120 sample in data/vendor/). Conventions at this boundary (model <-> .all):
//   - time: header date yyyymmdd + ms since midnight (ms resolution); 'U' profile time in
//     seconds since midnight (rev S; values above one day are read as ms, the older convention).
//   - attitude 'A': roll positive port up (= model starboard down, same sign), pitch positive bow
//     up (same sign), heave positive DOWN (model heave_up_m changes sign), 0.01 deg and 1 cm.
//   - beam pointing angles in 'N' and 'f' are positive to PORT (model: starboard positive).
//   - 'X'/'D' soundings: z from the transmit transducer, x/y from the reference point; the model
//     holds z from the reference point: z_ref = z_tx + z_waterline_re_ref + tx_transducer_depth.
//   - quality factor: the model holds the estimated standard deviation as % of the range (KMALL's
//     qualityFactor); 'X' stores 250 sd/dr (0.4 % steps), 'N' 2500 sd/dr (0.04 % steps).
// Encoders append one datagram (or several for long attitude blocks) to a DatagramBuilder; they
// do not allocate once the builder's vector has grown. Decoders take one datagram from STX to the
// end of its checksum, already checked with check_datagram(); they never throw on any byte
// content and return a status. Thread safe (no shared state).

#include <cstdint>
#include <span>
#include <string>

#include "protocols/all/frame.hpp"
#include "protocols/codec.hpp"
#include "src/model/installation.hpp"
#include "src/model/nav.hpp"
#include "src/model/ping.hpp"
#include "src/model/svp.hpp"

namespace mbemu::protocols::all {

/// Identity written into every header.
struct SystemIds {
  std::uint16_t model = 2040;
  std::uint16_t serial = 100;
};

// ---------------------------------------------------------------- encoders
/// 'I' (start, stop = false) or 'i' (stop = true): installation parameters as KEY=value text.
void encode_installation(DatagramBuilder& b, const model::Installation& inst,
                         model::UtcNs t_utc_ns, bool stop);
/// 'R' runtime parameters of a ping.
void encode_runtime(DatagramBuilder& b, const model::Ping& ping, std::uint16_t counter);
/// 'U' sound speed profile; header time = t_header_utc_ns (when it was taken into use).
void encode_svp(DatagramBuilder& b, const model::SoundVelocityProfile& svp, SystemIds ids,
                model::UtcNs t_header_utc_ns, std::uint16_t counter);
/// 'P' position with the raw input sentence (leading '$' dropped, CRLF and NUL appended, counted
/// in the input-datagram length, as the EM 120 sample logs it).
void encode_position(DatagramBuilder& b, const model::PositionSample& pos, double heading_deg,
                     SystemIds ids, std::uint16_t counter);
/// 'A' attitude: as many samples as fit into one datagram (at most 65.534 s after the first);
/// returns the number of samples written (>= 1 when samples is not empty).
std::size_t encode_attitude(DatagramBuilder& b, std::span<const model::AttitudeSample> samples,
                            SystemIds ids, std::uint16_t counter);
/// 'C' clock: header time = when the clock message arrived, body = the time it states.
void encode_clock(DatagramBuilder& b, const model::ClockSample& clock, SystemIds ids,
                  std::uint16_t counter);
/// 'G' surface sound speed, one entry.
void encode_surface_sound_speed(DatagramBuilder& b, const model::SurfaceSoundSpeed& ss,
                                SystemIds ids, std::uint16_t counter);
/// 'X' XYZ 88 of a ping (all beams, in beam order). z is written re the transmit transducer at
/// waterline_z_m + ping.tx_transducer_depth_m below the reference point; pass the WLZ the
/// recording's 'I' states so that a decoder recovers z re the reference point exactly.
void encode_xyz88(DatagramBuilder& b, const model::Ping& ping, double waterline_z_m);
/// 'N' raw range and angle 78 of a ping.
void encode_raw_range_angle78(DatagramBuilder& b, const model::Ping& ping);
/// 'Y' seabed image 89 of a ping: one entry per beam (all beams, as 'X', so that readers can
/// pair them by index) with its sample count and centre sample, then every beam's samples of
/// ping.si_samples_cdb (0.1 dB) in beam order. Header: si_sample_rate_hz, range to normal
/// incidence (samples at that rate: the shortest valid twtt_s times the rate), bs_normal_db,
/// bs_oblique_db (0.1 dB), tx_beamwidth_deg (0.1 deg), TVG crossover 6 deg (as 'R' states).
/// Sorting direction is -1 for port beams (y_m < 0: samples run towards the nadir) and +1 else.
/// Samples outside si_samples_cdb are written as 0. The datagram stays within max_bytes (from STX
/// to the checksum): past that, the later beams' sample counts are cut (to 0 at worst).
constexpr std::size_t kMaxUdpPayloadBytes = 65'507;  ///< largest IPv4 UDP payload
void encode_seabed_image89(DatagramBuilder& b, const model::Ping& ping,
                           std::size_t max_bytes = kMaxDatagramBytes);

/// A GGA sentence ("$GPGGA,...*hh", no CRLF) for a position without its own raw sentence,
/// written into `out` (NUL terminated); returns its length. kGgaCapacity bytes always suffice.
constexpr std::size_t kGgaCapacity = 192;
std::size_t format_gga(const model::PositionSample& pos, char* out, std::size_t capacity) noexcept;
[[nodiscard]] std::string make_gga(const model::PositionSample& pos);

// ---------------------------------------------------------------- decoders
/// State carried between datagrams of one recording: the installation's waterline.
struct DecodeContext {
  double waterline_z_m = 0.0;  ///< WLZ of the last 'I'/'i' (m, down)
  double rx_roll_deg = 0.0;    ///< S2R of the last 'I'/'i'
};

/// The datagram bytes (STX .. checksum) and its parsed header.
struct DatagramView {
  std::span<const std::uint8_t> bytes;
  Header header;
};

[[nodiscard]] DecodeStatus decode_installation(const DatagramView& d, model::Installation& out,
                                               std::string& detail);
[[nodiscard]] DecodeStatus decode_runtime(const DatagramView& d, std::string& detail);
[[nodiscard]] DecodeStatus decode_svp(const DatagramView& d, model::SoundVelocityProfile& out);
/// heading_deg: the vessel heading the 'P' carries; course (cog_deg) and heading are NaN where the
/// datagram flags them unavailable (0xFFFF), speed is -1.
[[nodiscard]] DecodeStatus decode_position(const DatagramView& d, model::PositionSample& out,
                                           double& heading_deg);
[[nodiscard]] DecodeStatus decode_attitude(const DatagramView& d, AttitudeBlock& out);
/// 'H' heading: attitude samples carrying heading only (roll, pitch, heave are NaN).
[[nodiscard]] DecodeStatus decode_heading(const DatagramView& d, AttitudeBlock& out);
[[nodiscard]] DecodeStatus decode_clock(const DatagramView& d, model::ClockSample& out);
/// 'G': the last entry of the datagram.
[[nodiscard]] DecodeStatus decode_surface_sound_speed(const DatagramView& d,
                                                      model::SurfaceSoundSpeed& out);
/// 'X': soundings with x/y/z, detection, quality, reflectivity; no travel times or angles.
[[nodiscard]] DecodeStatus decode_xyz88(const DatagramView& d, const DecodeContext& ctx,
                                        model::Ping& out);
/// 'N': soundings with travel times, angles, tx sectors; no x/y/z.
[[nodiscard]] DecodeStatus decode_raw_range_angle78(const DatagramView& d, model::Ping& out);
/// 'Y': completes `ping` with the seabed image: si_sample_rate_hz, bs_normal_db, bs_oblique_db,
/// each sounding's si_first_sample / si_num_samples / si_centre_sample and si_samples_cdb
/// (replaced). When ping.soundings is empty, one default sounding per entry is created; otherwise
/// the entry count must equal the sounding count (bad_field, ping unchanged).
[[nodiscard]] DecodeStatus decode_seabed_image89(const DatagramView& d, model::Ping& ping);
/// 'D' depth (EM 120/300/1002/2000/3000/3002): x/y/z and beam angles re vertical.
[[nodiscard]] DecodeStatus decode_depth(const DatagramView& d, const DecodeContext& ctx,
                                        model::Ping& out);
/// 'f' raw range and beam angle (old): travel times, angles re rx, tx sectors.
[[nodiscard]] DecodeStatus decode_raw_range_angle_f(const DatagramView& d, model::Ping& out);

/// Completes the ping decoded from 'X' (or 'D') with what the 'N' (or 'f') of the same ping
/// carries: travel times, angles re rx, sector indices, tx sectors, finer quality factors.
/// False (nothing changed) when the beam counts differ.
bool merge_range_angle(model::Ping& xyz, const model::Ping& range_angle, const DecodeContext& ctx);

}  // namespace mbemu::protocols::all
