#pragma once
// KMALL encoders: each appends one complete, unpartitioned datagram to a byte vector (reuse the
// vector between calls: clear() keeps its capacity, so steady state does not allocate).
// Model -> datagram mapping, field by field, is documented at each encoder and in docs/formats.md.
// Pure functions; thread safe on distinct output vectors.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "protocols/kmall/format.hpp"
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

/// #MRZ of the revision's version (format.hpp Revision: I = version 3, the default; rev F =
/// version 0 with the 144-byte pingInfo and 36-byte tx sectors): pingInfo (152 B), tx sectors
/// (48 B each), rxInfo, one extra-detection class
/// when the ping has extra detections, soundings (120 B each; main soundings first, then extra
/// detections), seabed-image samples in sounding order. Header time = ping time (midpoint of the
/// first transmit pulse); partition 1 of 1. Invalid soundings are written as rejected with
/// detection method 0 and the model's InvalidReason in rejectionInfo1.
void encode_mrz(const model::Ping& ping, std::vector<std::uint8_t>& out,
                Revision revision = kDefaultRevision);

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
                std::vector<std::uint8_t>& out, Revision revision = kDefaultRevision);

/// #IOP: the operator runtime parameters as text, derived from a ping's sonar settings.
void encode_iop(const model::Ping& settings, model::UtcNs t_utc_ns, std::vector<std::uint8_t>& out);

/// The #IIP install_txt of an installation: "OSCV:", "EMXV:EM2040", "PU_<id>", "SN=", "SYSTEM:",
/// "EMXI:SWLZ=<waterline z>", VERSIONS/SERIALno sections, then one line per sensor with
/// ';'-separated KEY=value fields: TRAI_TX1, TRAI_RX1 (N serial, X/Y/Z m, R/P/H deg),
/// ATTI_1 (X/Y/Z, R/P/H, D latency s, F format, U ACTIVE), POSI_1 (X/Y/Z, D, G datum, F, U), CLCK.
/// "KMALL:Rev <letter>" names the revision written.
[[nodiscard]] std::string installation_text(const model::Installation& installation,
                                            Revision revision = kDefaultRevision);

/// The runtime text of encode_iop.
[[nodiscard]] std::string runtime_text(const model::Ping& settings);

}  // namespace mbemu::protocols::kmall
