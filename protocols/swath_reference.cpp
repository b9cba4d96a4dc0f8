#include "protocols/swath_reference.hpp"

#include <algorithm>
#include <cmath>

#include "src/model/geodesy.hpp"

namespace mbemu::protocols {

namespace {
/// The ping's state at its transmit pulse that refer_to_first_swath takes from the first swath:
/// time, navigation, attitude, sound speed and depths at transmit, sensor statuses.
void copy_transmit_state(const model::Ping& from, model::Ping& to) noexcept {
  to.t_utc_ns = from.t_utc_ns;
  to.lat_deg = from.lat_deg;
  to.lon_deg = from.lon_deg;
  to.ellipsoid_height_m = from.ellipsoid_height_m;
  to.heading_deg = from.heading_deg;
  to.roll_deg = from.roll_deg;
  to.pitch_deg = from.pitch_deg;
  to.heave_up_m = from.heave_up_m;
  to.sog_m_s = from.sog_m_s;
  to.cog_deg = from.cog_deg;
  to.sound_speed_at_tx_m_s = from.sound_speed_at_tx_m_s;
  to.tx_transducer_depth_m = from.tx_transducer_depth_m;
  to.z_water_level_re_ref_m = from.z_water_level_re_ref_m;
  to.position_status = from.position_status;
  to.attitude_status = from.attitude_status;
}
}  // namespace

void refer_to_first_swath(const model::Ping& first, model::Ping& swath) noexcept {
  if (first.ping_counter != swath.ping_counter || first.t_utc_ns == swath.t_utc_ns) return;
  // A degraded position (status nonzero: e.g. navigation extrapolated to a real-time ping, as in
  // every live mbemud ping) is still where the ping was; only one without numbers stays alone.
  if (!std::isfinite(first.lat_deg) || !std::isfinite(first.lon_deg) ||
      !std::isfinite(swath.lat_deg) || !std::isfinite(swath.lon_deg))
    return;
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  // Sector transmit delays re the first pulse of the ping.
  const auto dt_s = static_cast<float>(static_cast<double>(swath.t_utc_ns - first.t_utc_ns) * 1e-9);
  for (model::TxSector& t : swath.tx_sectors) t.transmit_delay_s += dt_s;
  // The swath's reference point re the first one: degrees, and metres north/east (WGS 84).
  const double dlat_deg = swath.lat_deg - first.lat_deg;
  const double dlon_deg = model::wrap_180_deg(swath.lon_deg - first.lon_deg);
  const model::EarthRadii r = model::wgs84_radii(first.lat_deg);
  const double d_north_m = dlat_deg * kDegToRad * r.meridian_m;
  const double d_east_m = dlon_deg * kDegToRad * r.prime_vertical_m * std::cos(first.lat_deg * kDegToRad);
  const double c_own = std::cos(static_cast<double>(swath.heading_deg) * kDegToRad);
  const double s_own = std::sin(static_cast<double>(swath.heading_deg) * kDegToRad);
  const double c_first = std::cos(static_cast<double>(first.heading_deg) * kDegToRad);
  const double s_first = std::sin(static_cast<double>(first.heading_deg) * kDegToRad);
  const double dz_m = static_cast<double>(first.z_water_level_re_ref_m) -
                      static_cast<double>(swath.z_water_level_re_ref_m);
  for (model::Sounding& s : swath.soundings) {
    // Invalid soundings carry zero coordinates: keep them so.
    if (s.x_m == 0.0F && s.y_m == 0.0F && s.z_m == 0.0F) continue;
    const double x = s.x_m;
    const double y = s.y_m;
    const double north_m = d_north_m + x * c_own - y * s_own;
    const double east_m = d_east_m + x * s_own + y * c_own;
    s.x_m = static_cast<float>(north_m * c_first + east_m * s_first);
    s.y_m = static_cast<float>(-north_m * s_first + east_m * c_first);
    s.z_m = static_cast<float>(static_cast<double>(s.z_m) + dz_m);
    s.delta_lat_deg = static_cast<float>(static_cast<double>(s.delta_lat_deg) + dlat_deg);
    s.delta_lon_deg = static_cast<float>(static_cast<double>(s.delta_lon_deg) + dlon_deg);
  }
  // Navigation, attitude and sonar state at the first transmit pulse of the ping.
  copy_transmit_state(first, swath);
}

const model::Ping& SwathReferencer::refer(const model::Ping& ping) {
  if (ping.rx_fans_per_ping <= 1 || ping.swaths_per_ping <= 1) return ping;
  if (ping.rx_fan_index == 0) {
    // Keep the scalars refer_to_first_swath reads (first_'s vectors stay empty).
    first_.ping_counter = ping.ping_counter;
    copy_transmit_state(ping, first_);
    have_first_ = true;
    return ping;
  }
  // Its first swath not seen: the swath stands on its own.
  if (!have_first_ || first_.ping_counter != ping.ping_counter) return ping;
  later_ = ping;  // copy-assignment keeps the scratch vectors' capacity
  refer_to_first_swath(first_, later_);
  return later_;
}

namespace {
/// How far a restated ping may be moved later to keep the stream's times in order (s): the 1 ms
/// resolution of .all times, with margin. A larger lead keeps the ping's own time.
constexpr model::UtcNs kMaxLeadNs = 2'000'000;
}  // namespace

const model::Ping& OwnTransmitTimes::restate(const model::Ping& ping, model::UtcNs not_before_utc_ns) {
  if (ping.tx_sectors.empty()) return ping;
  float first_s = ping.tx_sectors.front().transmit_delay_s;
  for (const model::TxSector& t : ping.tx_sectors) first_s = std::min(first_s, t.transmit_delay_s);
  if (!(first_s > 0.0F)) return ping;
  scratch_ = ping;  // copy-assignment keeps the scratch vectors' capacity
  const model::UtcNs own = ping.t_utc_ns + model::seconds_to_ns(static_cast<double>(first_s));
  const bool behind = not_before_utc_ns > own && not_before_utc_ns - own <= kMaxLeadNs;
  scratch_.t_utc_ns = behind ? not_before_utc_ns : own;
  const auto restated_s = static_cast<float>(static_cast<double>(scratch_.t_utc_ns - ping.t_utc_ns) * 1e-9);
  for (model::TxSector& t : scratch_.tx_sectors) t.transmit_delay_s -= restated_s;
  return scratch_;
}

}  // namespace mbemu::protocols
