#include "protocols/all/install_text.hpp"

#include <charconv>
#include <cstdio>
#include <string>

#include "protocols/text_number.hpp"

namespace mbemu::protocols::all {
namespace {

void put_field(std::vector<std::uint8_t>& out, std::string_view key, std::string_view value) {
  out.insert(out.end(), key.begin(), key.end());
  out.push_back('=');
  // Commas delimit fields: a value cannot carry one.
  for (const char c : value) out.push_back(static_cast<std::uint8_t>(c == ',' ? ' ' : c));
  out.push_back(',');
}

void put_number(std::vector<std::uint8_t>& out, std::string_view key, double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  put_field(out, key, buf);
}

void put_offsets(std::vector<std::uint8_t>& out, char prefix0, char prefix1,
                 const model::Offsets& o, bool angles) {
  const char k[4] = {prefix0, prefix1, 'X', '\0'};
  std::string key(k, 3);
  key[2] = 'Z';
  put_number(out, key, o.z_m, 3);
  key[2] = 'X';
  put_number(out, key, o.x_m, 3);
  key[2] = 'Y';
  put_number(out, key, o.y_m, 3);
  if (!angles) return;
  key[2] = 'H';
  put_number(out, key, o.heading_deg, 3);
  key[2] = 'R';
  put_number(out, key, o.roll_deg, 3);
  key[2] = 'P';
  put_number(out, key, o.pitch_deg, 3);
}

bool parse_double(std::string_view s, double& v) noexcept {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  double x = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), x);
  if (r.ec != std::errc{} || r.ptr != s.data() + s.size()) return false;
  v = x;
  return true;
}

}  // namespace

void append_installation_text(const model::Installation& inst, std::vector<std::uint8_t>& out) {
  put_number(out, "WLZ", inst.waterline_z_m, 3);
  put_field(out, "SMH", std::to_string(inst.serial_number));
  put_field(out, "STC", "0");
  put_offsets(out, 'S', '1', inst.tx, true);
  put_offsets(out, 'S', '2', inst.rx, true);
  put_field(out, "APS", "0");
  put_field(out, "P1M", "0");
  put_field(out, "P1T", "1");
  put_offsets(out, 'P', '1', inst.position_antenna, false);
  put_number(out, "P1D", inst.position_antenna.latency_s, 3);
  put_field(out, "P1G", "WGS84");
  put_offsets(out, 'M', 'S', inst.motion_sensor, false);
  put_field(out, "MRP", "RP");
  put_number(out, "MSD", inst.motion_sensor.latency_s * 1e3, 0);
  put_number(out, "MSR", inst.motion_sensor.roll_deg, 3);
  put_number(out, "MSP", inst.motion_sensor.pitch_deg, 3);
  put_number(out, "MSG", inst.motion_sensor.heading_deg, 3);
  put_field(out, "OSV", inst.software_version);
  put_field(out, "PSV", inst.software_version);
  put_field(out, "DSV", "850-160692/R");
  if (!inst.ship_name.empty()) put_field(out, "SID", inst.ship_name);
}

std::size_t parse_installation_text(std::string_view text, model::Installation& inst) {
  std::size_t recognised = 0;
  while (!text.empty()) {
    const std::size_t comma = text.find(',');
    std::string_view field = text.substr(0, comma);
    text = comma == std::string_view::npos ? std::string_view{} : text.substr(comma + 1);
    while (!field.empty() && (field.front() == '\0' || field.front() == ' ' ||
                              field.front() == '\r' || field.front() == '\n')) {
      field.remove_prefix(1);
    }
    const std::size_t eq = field.find('=');
    if (eq == std::string_view::npos) continue;
    const std::string_view key = field.substr(0, eq);
    const std::string_view value = field.substr(eq + 1);
    double v = 0.0;
    const bool num = parse_double(value, v);
    bool used = true;
    auto offsets = [&](model::Offsets& o, char axis) {
      switch (axis) {
        case 'X': o.x_m = v; break;
        case 'Y': o.y_m = v; break;
        case 'Z': o.z_m = v; break;
        case 'H': o.heading_deg = v; break;
        case 'R': o.roll_deg = v; break;
        case 'P': o.pitch_deg = v; break;
        default: used = false;
      }
    };
    if (key.size() != 3) {
      used = false;
    } else if (key == "WLZ" && num) {
      inst.waterline_z_m = v;
    } else if (key == "SMH" && num) {
      inst.serial_number = unsigned_in_range_or<std::uint32_t>(v, inst.serial_number);
    } else if (key == "OSV" || key == "PSV") {
      inst.software_version = std::string(value);
    } else if (key == "SID") {
      inst.ship_name = std::string(value);
    } else if (key == "P1D" && num) {
      inst.position_antenna.latency_s = v;
    } else if (key == "MSD" && num) {
      inst.motion_sensor.latency_s = v * 1e-3;
    } else if (key == "MSR" && num) {
      inst.motion_sensor.roll_deg = v;
    } else if (key == "MSP" && num) {
      inst.motion_sensor.pitch_deg = v;
    } else if (key == "MSG" && num) {
      inst.motion_sensor.heading_deg = v;
    } else if (num && key[0] == 'S' && key[1] == '1') {
      offsets(inst.tx, key[2]);
    } else if (num && key[0] == 'S' && key[1] == '2') {
      offsets(inst.rx, key[2]);
    } else if (num && key[0] == 'P' && key[1] == '1' && (key[2] == 'X' || key[2] == 'Y' || key[2] == 'Z')) {
      offsets(inst.position_antenna, key[2]);
    } else if (num && key[0] == 'M' && key[1] == 'S' && (key[2] == 'X' || key[2] == 'Y' || key[2] == 'Z')) {
      offsets(inst.motion_sensor, key[2]);
    } else {
      used = false;
    }
    recognised += used ? 1 : 0;
  }
  return recognised;
}

}  // namespace mbemu::protocols::all
