#include "src/web/json_views.hpp"

#include <array>
#include <cmath>
#include <optional>

namespace mbemu::web {
namespace {

using daemon::ControlChange;
using daemon::ControlState;

// One control: its key, kind and range, where it goes in a change and where it is read back.
struct ControlField {
  const char* key;
  bool is_flag;
  double min;
  double max;
  std::optional<bool> ControlChange::*flag;
  std::optional<double> ControlChange::*number;
  double (*get)(const ControlState&);
};

// The table (ranges as the Modbus holding registers, docs/modbus.md). New ControlState fields
// (water column, objects) are one row here.
const std::array<ControlField, 11> kFields{{
    {"pinging", true, 0, 1, &ControlChange::pinging, nullptr,
     [](const ControlState& s) { return s.pinging ? 1.0 : 0.0; }},
    {"recording", true, 0, 1, &ControlChange::recording, nullptr,
     [](const ControlState& s) { return s.recording ? 1.0 : 0.0; }},
    {"max_rate_hz", false, 0, 100, nullptr, &ControlChange::max_rate_hz,
     [](const ControlState& s) { return s.max_rate_hz; }},
    {"fixed_interval_s", false, 0, 60, nullptr, &ControlChange::fixed_interval_s,
     [](const ControlState& s) { return s.fixed_interval_s; }},
    {"max_angle_port_deg", false, 0, 90, nullptr, &ControlChange::max_angle_port_deg,
     [](const ControlState& s) { return s.max_angle_port_deg; }},
    {"max_angle_stbd_deg", false, 0, 90, nullptr, &ControlChange::max_angle_stbd_deg,
     [](const ControlState& s) { return s.max_angle_stbd_deg; }},
    {"nav_dropout", true, 0, 1, &ControlChange::nav_dropout, nullptr,
     [](const ControlState& s) { return s.faults.nav_dropout ? 1.0 : 0.0; }},
    {"svp_bias_m_s", false, -100, 100, nullptr, &ControlChange::svp_bias_m_s,
     [](const ControlState& s) { return s.faults.svp_bias_m_s; }},
    {"roll_bias_deg", false, -10, 10, nullptr, &ControlChange::roll_bias_deg,
     [](const ControlState& s) { return s.faults.roll_bias_deg; }},
    {"pitch_bias_deg", false, -10, 10, nullptr, &ControlChange::pitch_bias_deg,
     [](const ControlState& s) { return s.faults.pitch_bias_deg; }},
    {"datagram_loss_percent", false, 0, 100, nullptr, &ControlChange::datagram_loss_percent,
     [](const ControlState& s) { return s.faults.datagram_loss_percent; }},
}};

nlohmann::json counted(const std::vector<daemon::NamedCount>& v) {
  nlohmann::json o = nlohmann::json::object();
  for (const auto& n : v) o[std::string(n.name)] = n.count;
  return o;
}

}  // namespace

const char* control_parse_name(ControlParse p) noexcept {
  switch (p) {
    case ControlParse::ok: return "ok";
    case ControlParse::bad_json: return "bad_json";
    case ControlParse::not_object: return "not_object";
    case ControlParse::unknown_key: return "unknown_key";
    case ControlParse::bad_type: return "bad_type";
    case ControlParse::out_of_range: return "out_of_range";
    case ControlParse::count_: break;
  }
  return "?";
}

double round2(double v) noexcept { return std::isfinite(v) ? std::round(v * 100.0) / 100.0 : v; }

ControlParse parse_control(std::string_view body, ControlChange& out, std::string& why) noexcept {
  out = ControlChange{};
  const nlohmann::json j = nlohmann::json::parse(body.begin(), body.end(), nullptr, false);
  if (j.is_discarded()) {
    why = "the body is not JSON";
    return ControlParse::bad_json;
  }
  if (!j.is_object()) {
    why = "the body is not a JSON object";
    return ControlParse::not_object;
  }
  try {
    for (const auto& [key, value] : j.items()) {
      const ControlField* f = nullptr;
      for (const ControlField& c : kFields) f = (key == c.key) ? &c : f;
      if (f == nullptr) {
        why = "unknown control '" + key + "'";
        return ControlParse::unknown_key;
      }
      if (f->is_flag) {
        if (!value.is_boolean()) {
          why = "'" + key + "' takes true or false";
          return ControlParse::bad_type;
        }
        out.*(f->flag) = value.get<bool>();
        continue;
      }
      if (!value.is_number()) {
        why = "'" + key + "' takes a number";
        return ControlParse::bad_type;
      }
      const double v = value.get<double>();
      if (!(v >= f->min && v <= f->max)) {
        why = "'" + key + "' is outside its range";
        return ControlParse::out_of_range;
      }
      out.*(f->number) = v;
    }
  } catch (const std::exception&) {  // allocation of `why` only
    return ControlParse::bad_json;
  }
  return ControlParse::ok;
}

nlohmann::json controls_json(const ControlState& s) {
  nlohmann::json o = nlohmann::json::object();
  for (const ControlField& f : kFields) {
    const double v = f.get(s);
    if (f.is_flag)
      o[f.key] = v != 0.0;
    else
      o[f.key] = v;
  }
  return o;
}

nlohmann::json control_schema_json() {
  nlohmann::json a = nlohmann::json::array();
  for (const ControlField& f : kFields)
    a.push_back({{"key", f.key}, {"kind", f.is_flag ? "flag" : "number"}, {"min", f.min},
                 {"max", f.max}});
  return a;
}

nlohmann::json status_json(const StatusSample& s) {
  const daemon::StatusSnapshot& n = s.snapshot;
  const daemon::DaemonCounters& c = s.counters;
  nlohmann::json j;
  j["pings"] = n.ping_count;
  j["pinging"] = n.pinging;
  j["ping_rate_hz"] = round2(n.ping_rate_hz);
  j["missed_pings"] = n.missed_pings;
  j["overruns"] = c.overruns;
  j["nav_age_s"] = round2(n.nav_age_s);
  j["nav_seen"] = n.nav_seen;
  j["nav_stale"] = n.nav_stale;
  j["last_depth_m"] = round2(n.last_depth_m);
  j["fault_active"] = n.fault_active;
  j["worker_cpu_share"] = std::round(s.worker_cpu_share * 1000.0) / 1000.0;
  j["errors"] = {{"input_rejected", n.input_rejected},
                 {"output_dropped", n.output_dropped},
                 {"control_rejected", n.control_rejected}};
  j["counters"] = {{"deadlines", c.deadlines},
                   {"skipped_stale", c.skipped_stale},
                   {"flagged_stale", c.flagged_stale},
                   {"nav_invalid", c.nav_invalid},
                   {"nav_dropped_fault", c.nav_dropped_fault},
                   {"nav_out_of_order", c.nav_out_of_order},
                   {"positions", c.positions},
                   {"attitudes", c.attitudes},
                   {"headings", c.headings},
                   {"svp_loads", c.svp_loads},
                   {"svp_rejected", c.svp_rejected},
                   {"injected_losses", c.injected_losses},
                   {"reloads", c.reloads}};
  j["clock"] = {{"source", s.clock_source},
                {"set", s.clock_set},
                {"offset_s", s.clock_offset_s},
                {"pps_configured", s.pps_configured},
                {"pps_edges", s.pps_edges},
                {"pps_used", s.pps_used}};
  nlohmann::json inputs = nlohmann::json::array();
  for (const InputSample& in : s.inputs)
    inputs.push_back({{"name", in.name},
                      {"accepted", in.counters.accepted},
                      {"rejected", in.counters.rejected},
                      {"rejected_by_reason", counted(in.counters.rejected_by_reason)},
                      {"ignored", in.counters.ignored},
                      {"time_jumps", in.counters.time_jumps},
                      {"connected", in.counters.connected}});
  j["inputs"] = std::move(inputs);
  nlohmann::json outputs = nlohmann::json::array();
  for (const OutputSample& o : s.outputs)
    outputs.push_back({{"name", o.name},
                       {"sent", o.counters.sent},
                       {"dropped", o.counters.dropped},
                       {"bytes", o.counters.bytes},
                       {"clients", o.counters.clients},
                       {"detail", o.counters.detail}});
  j["outputs"] = std::move(outputs);
  j["controls"] = controls_json(s.controls);
  return j;
}

}  // namespace mbemu::web
