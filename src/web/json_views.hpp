#pragma once
// The JSON of the web console's API (docs/web.md): the controls (one table of keys: the
// extension point where a new ControlState field — water column on/off, objects shown/hidden —
// becomes a control of the page and of POST /api/control by one row), the status and the ping.
// Parsing a request body never throws: it returns a status and names what was wrong.
// Thread safety: pure functions.

#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "src/daemon/control_model.hpp"
#include "src/web/feed.hpp"

namespace mbemu::web {

/// Why a control body was refused (counted per reason); ok = parsed.
enum class ControlParse : std::uint8_t { ok, bad_json, not_object, unknown_key, bad_type, out_of_range, count_ };
inline constexpr std::size_t kControlParses = static_cast<std::size_t>(ControlParse::count_);
[[nodiscard]] const char* control_parse_name(ControlParse p) noexcept;

/// A body such as {"pinging": false, "max_rate_hz": 5} to the change it asks for; `why` names
/// the key at fault. Keys and ranges: controls_json's, as the Modbus registers allow.
[[nodiscard]] ControlParse parse_control(std::string_view body, daemon::ControlChange& out,
                                         std::string& why) noexcept;
/// The controls in force, keyed as parse_control reads them.
[[nodiscard]] nlohmann::json controls_json(const daemon::ControlState& s);
/// The control keys with their kind and range (the Controls page builds its form from this).
[[nodiscard]] nlohmann::json control_schema_json();

/// The status page's figures (GET /api/status): pings, pinging, and the rest (docs/web.md).
[[nodiscard]] nlohmann::json status_json(const StatusSample& s);

/// Values rounded to a centimetre (or a hundredth) so the frames stay small.
[[nodiscard]] double round2(double v) noexcept;

}  // namespace mbemu::web
