#include "src/daemon/status.hpp"

#include <iomanip>
#include <sstream>

#include "src/daemon/clock_discipline.hpp"
#include "src/daemon/control_model.hpp"
#include "src/daemon/kcontroller.hpp"
#include "src/daemon/modbus_server.hpp"

namespace mbemu::daemon {

double RateMeter::update(model::UtcNs now_utc_ns, std::uint64_t count) noexcept {
  const double dt_s = model::seconds_between(last_utc_ns_, now_utc_ns);
  if (dt_s > 0.0) rate_hz_ = static_cast<double>(count - last_count_) / dt_s;
  reset(now_utc_ns, count);
  return rate_hz_;
}

bool any_fault(const FaultConfig& f) noexcept {
  return f.nav_dropout || f.svp_bias_m_s != 0.0 || f.roll_bias_deg != 0.0 ||
         f.pitch_bias_deg != 0.0 || f.datagram_loss_percent > 0.0;
}

void add_io_totals(StatusSnapshot& s, std::span<const std::unique_ptr<NavInput>> inputs,
                   std::span<const std::unique_ptr<Output>> outputs, const ModbusServer* modbus) {
  for (const auto& in : inputs) s.input_rejected += in->counters().rejected;
  for (const auto& o : outputs) {
    const OutputCounters oc = o->counters();
    s.output_dropped += oc.dropped;
    s.s7k_clients += oc.clients;
  }
  if (modbus != nullptr) {
    const auto& m = modbus->counters();
    s.control_rejected = m.writes_refused + m.reads_refused + m.bad_frames;
  }
}

std::string format_status_line(const StatusView& v) {
  const StatusSnapshot& s = v.snapshot;
  const DaemonCounters& c = *v.counters;
  std::ostringstream os;
  os << std::fixed << std::setprecision(1);
  os << (s.pinging ? "pinging" : "stopped") << " | pings " << s.ping_count << " ("
     << s.ping_rate_hz << " Hz) | nav ";
  if (!s.nav_seen)
    os << "none";
  else
    os << std::setprecision(2) << s.nav_age_s << " s" << (s.nav_stale ? " STALE" : "")
       << std::setprecision(1);
  os << " | depth " << s.last_depth_m << " m";
  if (v.clock == nullptr)
    os << " | clock system";
  else if (!v.clock->clock_set())
    os << " | clock zda (none yet)";
  else
    os << " | clock " << (v.clock->pps_in_use() ? "zda+pps " : "zda ") << std::showpos
       << std::setprecision(3) << v.clock_offset_s << " s" << std::noshowpos
       << std::setprecision(1);
  if (s.missed_pings || c.overruns || c.skipped_stale)
    os << " | missed " << s.missed_pings << " overrun " << c.overruns << " stale "
       << c.skipped_stale;
  for (const auto& o : v.outputs) {
    const OutputCounters oc = o->counters();
    os << " | " << o->name() << ' ' << oc.sent;
    if (oc.dropped) os << " (-" << oc.dropped << ")";
    if (oc.clients) os << " [" << oc.clients << " cl]";
  }
  if (s.fault_active) os << " | FAULT";
  return os.str();
}

std::string format_status_log(const StatusView& v) {
  const DaemonCounters& c = *v.counters;
  std::ostringstream os;
  os << "status: " << format_status_line(v) << " | submitted " << c.pings_submitted
     << " nav_invalid " << c.nav_invalid << " flagged " << c.flagged_stale << " | nav in "
     << c.positions << " pos, " << c.attitudes << " att, " << c.headings << " hdg, "
     << c.nav_out_of_order << " out_of_order, " << c.nav_dropped_fault << " fault_dropped, "
     << c.positions_coalesced << " pos coalesced, " << c.attitudes_coalesced << " att coalesced"
     << " | zda " << (v.clock ? v.clock->counters().zda_used : 0) << " used, " << c.zda_ignored
     << " ignored";
  if (v.clock != nullptr) {
    const ClockDiscipline::Counters& k = v.clock->counters();
    os << ", " << k.outliers << " outliers, " << k.steps << " steps, " << k.slews << " slews";
    if (v.pps_configured)
      os << ", pps " << k.pps_edges << " edges (" << k.pps_off_grid << " off grid), "
         << k.pps_used << " used, " << k.zda_unpaired << " zda unpaired";
  }
  for (const auto& in : v.inputs) {
    const InputCounters ic = in->counters();
    os << " | in " << in->name() << (ic.connected ? "" : " (disconnected)") << ": "
       << ic.accepted << " ok, " << ic.rejected << " rejected";
    for (const NamedCount& r : ic.rejected_by_reason) os << ' ' << r.name << '=' << r.count;
    os << ", " << ic.ignored << " ignored";
    for (const NamedCount& r : ic.ignored_by_reason) os << ' ' << r.name << '=' << r.count;
    if (ic.time_jumps) os << ", " << ic.time_jumps << " time jumps";
  }
  for (const auto& o : v.outputs) {
    const OutputCounters oc = o->counters();
    os << " | out " << o->name() << ": " << oc.sent << " sent, " << oc.dropped << " dropped, "
       << oc.bytes << " B";
    if (oc.clients) os << ", " << oc.clients << " clients";
    if (!oc.detail.empty()) os << ", " << oc.detail;
  }
  if (v.modbus != nullptr) {
    const auto& m = v.modbus->counters();
    os << " | modbus: " << v.modbus->clients() << " clients, " << m.requests << " requests, "
       << m.writes_refused << " writes refused, " << m.reads_refused << " reads refused (function "
       << m.refused_function << ", address " << m.refused_address << ", quantity "
       << m.refused_quantity << ", value " << m.refused_value << ", malformed "
       << m.refused_malformed << "), " << m.bad_frames << " bad frames, " << m.accept_errors
       << " accept errors";
  }
  if (v.kongsberg != nullptr) {
    const InputCounters k = v.kongsberg->counters();
    os << " | k-controller: " << v.kongsberg->commands() << " commands, "
       << v.kongsberg->profiles() << " profiles, " << v.kongsberg->requests() << " requests, "
       << k.rejected << " rejected";
    for (const NamedCount& r : k.rejected_by_reason) os << ' ' << r.name << '=' << r.count;
  }
  if (v.control != nullptr) {
    const char* sep = " | profiles:";  // the sources that pushed one
    for (std::size_t i = 0; i < kControlSources; ++i) {
      const auto src = static_cast<ControlSource>(i);
      if (v.control->profiles_from(src) == 0) continue;
      os << sep << ' ' << control_source_name(src) << '=' << v.control->profiles_from(src);
      sep = "";
    }
  }
  if (c.svp_rejected) os << " | profiles rejected " << c.svp_rejected;
  if (c.water_column_out != 0 || c.water_column_late != 0)
    os << " | water column " << c.water_column_out << " fans, " << c.water_column_late
       << " late (dropped)";
  return os.str();
}

}  // namespace mbemu::daemon
