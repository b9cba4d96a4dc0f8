#pragma once
// KMALL encoders: each appends one complete, unpartitioned datagram to a byte vector (reuse the
// vector between calls: clear() keeps its capacity, so steady state does not allocate).
// Model -> datagram mapping, field by field, is documented at each encoder and in docs/formats.md.
// Pure functions; thread safe on distinct output vectors.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "src/model/installation.hpp"
#include "src/model/nav.hpp"
#include "src/model/ping.hpp"
#include "src/model/svp.hpp"

namespace mbemu::protocols::kmall {

/// Who sends: the header's systemID and echoSounderID (model number, e.g. 2040).
struct Identity {
  std::uint8_t system_id = 1;
  std::uint16_t echo_sounder_id = 2040;
};
[[nodiscard]] Identity identity_of(const model::Installation& installation) noexcept;

/// #MRZ version 3: pingInfo (152 B), tx sectors (48 B each), rxInfo, one extra-detection class
/// when the ping has extra detections, soundings (120 B each; main soundings first, then extra
/// detections), seabed-image samples in sounding order. Header time = ping time (midpoint of the
/// first transmit pulse); partition 1 of 1. Invalid soundings are written as rejected with
/// detection method 0 and the model's InvalidReason in rejectionInfo1.
void encode_mrz(const model::Ping& ping, std::vector<std::uint8_t>& out);

/// Re-references `swath`, a later swath of a multi-swath ping, to `first`, the ping's first swath
/// (rx fan 0), as the format defines an #MRZ: header time, heading, position, sound speed and
/// depths at transmit are those of the FIRST transmit pulse of the PING, and every sounding's
/// x, y, z and delta latitude/longitude are re the reference point at that time (Kongsberg
/// EMdgmFormat.h, "Reference points and offsets" and EMdgmMRZ_sounding_def). In place:
///  - ping scalars (t_utc_ns, lat/lon, ellipsoid height, heading, roll, pitch, heave, SOG, COG,
///    sound speed at tx, tx transducer depth, waterline z, statuses) := first's;
///  - each tx sector's transmit_delay_s += swath time - first time (s), so that the sector's
///    own transmit time is kept (TWTTs stay re their sector's transmit);
///  - delta lat/lon += swath position - first position (exact: the sounding's own position);
///  - x, y: the sounding's north/east re the first position (WGS 84 radii of curvature at the
///    first latitude), rotated into the first heading's surface frame;
///  - z += first waterline z - swath waterline z (the depth below the waterline is kept).
/// Does nothing when the ping counters differ, the times are equal, or either position status is
/// not valid (0). noexcept, allocates nothing.
void refer_to_first_swath(const model::Ping& first, model::Ping& swath) noexcept;

/// Encodes a stream of pings into #MRZ datagrams as a PU writes them: remembers the first swath
/// (rx fan 0) of each ping counter and writes the later swaths of that ping re it
/// (refer_to_first_swath). Single-swath pings are written as encode_mrz writes them.
/// One instance per output stream; not thread safe. Steady state does not allocate.
class MrzEncoder {
 public:
  void encode(const model::Ping& ping, std::vector<std::uint8_t>& out);

 private:
  model::Ping first_;   ///< scalars of the last rx-fan-0 swath (no soundings kept)
  bool have_first_ = false;
  model::Ping later_;   ///< scratch: the re-referenced later swath
};

/// #SPO: header time = time received (t_received_utc_ns, or the fix time when 0), sensor time =
/// fix time; corrected lat/lon = the fix; raw sentence (no CRLF) as posDataFromSensor.
void encode_spo(const model::PositionSample& fix, Identity id, std::vector<std::uint8_t>& out);

/// #SKM version 1 with up to 148 KM binary samples (more are ignored: split the block first).
/// Header time = time of the last sample (the PU groups samples and sends them late).
/// Signs: KM binary roll positive port up (= model roll, starboard down), pitch positive bow up
/// (= model), heave positive DOWN (= -model heave_up_m); position fields unavailable (status bit 0).
void encode_skm(std::span<const model::AttitudeSample> samples, Identity id,
                std::vector<std::uint8_t>& out);

/// #SVP version 1, format "S00" (sound velocity profile), one point per model point.
void encode_svp(const model::SoundVelocityProfile& svp, Identity id, std::vector<std::uint8_t>& out);

/// #SVT with one sample (sound velocity, temperature, pressure, salinity all available).
void encode_svt(const model::SurfaceSoundSpeed& sv, Identity id, std::vector<std::uint8_t>& out);

/// #SCL: header time = the sonar's time when the clock message arrived, offset 0,
/// clockDevPU_nanosec = received - stated, raw sentence (e.g. "$GPZDA,...").
void encode_scl(const model::ClockSample& clock, Identity id, std::vector<std::uint8_t>& out);

/// #IIP: the installation as the comma/newline separated text SIS writes (keys in
/// installation_text()). Header time as given.
void encode_iip(const model::Installation& installation, model::UtcNs t_utc_ns,
                std::vector<std::uint8_t>& out);

/// #IOP: the operator runtime parameters as text, derived from a ping's sonar settings.
void encode_iop(const model::Ping& settings, model::UtcNs t_utc_ns, std::vector<std::uint8_t>& out);

/// The #IIP install_txt of an installation: "OSCV:", "EMXV:EM2040", "PU_<id>", "SN=", "SYSTEM:",
/// "EMXI:SWLZ=<waterline z>", VERSIONS/SERIALno sections, then one line per sensor with
/// ';'-separated KEY=value fields: TRAI_TX1, TRAI_RX1 (N serial, X/Y/Z m, R/P/H deg),
/// ATTI_1 (X/Y/Z, R/P/H, D latency s, F format, U ACTIVE), POSI_1 (X/Y/Z, D, G datum, F, U), CLCK.
[[nodiscard]] std::string installation_text(const model::Installation& installation);

/// The runtime text of encode_iop.
[[nodiscard]] std::string runtime_text(const model::Ping& settings);

}  // namespace mbemu::protocols::kmall
