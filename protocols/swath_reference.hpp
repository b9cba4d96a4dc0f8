#pragma once
// The swaths of a multi-swath ping as Kongsberg's formats carry them: every swath of one ping
// counter has the ping's time (the midpoint of its FIRST transmit pulse), the position and
// heading at that time, and soundings re the reference point at that time; a later swath's own
// transmit time is its sectors' transmit delay. KMALL (EMdgmFormat.h, "Reference points and
// offsets", EMdgmMRZ_sounding_def) and .all (third-generation EM: two pings with one ping time)
// alike; docs/interop.md. The simulator makes each swath at its own time and position; the
// Kongsberg writers pass pings through SwathReferencer. Thread safety as stated per item.

#include "src/model/ping.hpp"

namespace mbemu::protocols {

/// Re-references `swath`, a later swath of a multi-swath ping, to `first`, the ping's first swath
/// (rx fan 0): its time, heading, position, sound speed and depths at transmit become those of
/// the FIRST transmit pulse of the PING, and every sounding's x, y, z and delta
/// latitude/longitude are re the reference point at that time. In place:
///  - ping scalars (t_utc_ns, lat/lon, ellipsoid height, heading, roll, pitch, heave, SOG, COG,
///    sound speed at tx, tx transducer depth, waterline z, statuses) := first's;
///  - each tx sector's transmit_delay_s += swath time - first time (s), so that the sector's
///    own transmit time is kept (TWTTs stay re their sector's transmit);
///  - delta lat/lon += swath position - first position (exact: the sounding's own position);
///  - x, y: the sounding's north/east re the first position (WGS 84 radii of curvature at the
///    first latitude), rotated into the first heading's surface frame;
///  - z += first waterline z - swath waterline z (the depth below the waterline is kept).
/// Does nothing when the ping counters differ, the times are equal, or either latitude or
/// longitude is not finite; a degraded position status (nonzero, e.g. extrapolated navigation) is
/// still referred, and the later swath takes the first's status. noexcept, allocates nothing.
void refer_to_first_swath(const model::Ping& first, model::Ping& swath) noexcept;

/// A stream of pings as a Kongsberg PU writes them: remembers the first swath (rx fan 0) of each
/// ping counter and gives the later swaths of that ping re it (refer_to_first_swath); any other
/// ping is given as it is. One instance per output stream; not thread safe. Steady state does
/// not allocate.
class SwathReferencer {
 public:
  /// `ping`, or a re-referenced copy held until the next call.
  [[nodiscard]] const model::Ping& refer(const model::Ping& ping);

 private:
  model::Ping first_;   ///< scalars of the last rx-fan-0 swath (no soundings kept)
  bool have_first_ = false;
  model::Ping later_;   ///< scratch: the re-referenced later swath
};

/// The other convention, for formats that stamp every ping at its own transmit (Teledyne 7k), one
/// instance per output stream: a ping all of whose tx sectors transmit after its stated time (a
/// later swath as the Kongsberg formats carry it) is given at its first sector's transmit, time +
/// that delay, the sectors' delays less it, but not before `not_before_utc_ns` (the stream's
/// last record: a recording does not go back in time, and MB-System's 7k reader merges such a
/// ping into the one before; the source's own navigation, e.g. .all's whole milliseconds, is
/// what can lead); its position, heading and soundings are kept (re the stated reference
/// point). Any other ping is given as it is. Not thread safe.
class OwnTransmitTimes {
 public:
  /// `ping`, or a restated copy held until the next call.
  [[nodiscard]] const model::Ping& restate(const model::Ping& ping, model::UtcNs not_before_utc_ns);

 private:
  model::Ping scratch_;
};

}  // namespace mbemu::protocols
