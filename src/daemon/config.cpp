#include "src/daemon/config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "src/model/config_error.hpp"
#include "src/sim/scene_objects.hpp"
#include "src/sim/water_column_yaml.hpp"

namespace mbemu::daemon {
namespace {

using model::ConfigError;

int line_of(const YAML::Node& n) noexcept {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

/// What child() gives for an absent key. Made once: each YAML::Node(Undefined) allocates a
/// memory holder and a node. Only ever copied (copies share it; nothing assigns through them).
const YAML::Node& undefined_node() {
  static const YAML::Node undefined(YAML::NodeType::Undefined);
  return undefined;
}

/// One mapping being read: remembers the keys it consumed so that finish() rejects the rest.
class MapReader {
 public:
  MapReader(const YAML::Node& node, const std::string& file, std::string path, int parent_line)
      : node_(node), file_(file), path_(std::move(path)) {
    if (node_ && !node_.IsNull() && !node_.IsMap())
      throw ConfigError(file_, line_of(node_), path_, "expected a mapping of keys");
    line_ = node_ && !node_.IsNull() ? line_of(node_) : parent_line;
    // The mapping's scalar keys, read once: yaml-cpp's lookup by key converts every key of the
    // mapping to a string on each call, and most lookups are of absent keys (defaults).
    if (node_ && node_.IsMap()) {
      entries_.reserve(node_.size());
      for (const auto& kv : node_)
        if (kv.first.IsScalar()) entries_.push_back({kv.first.Scalar(), kv.second});
    }
  }

  [[nodiscard]] std::string key_path(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  [[nodiscard]] bool has(std::string_view key) const { return find(key) != nullptr; }
  /// `key` must outlive the reader (every caller passes a string literal): seen_ keeps the view.
  [[nodiscard]] YAML::Node child(std::string_view key) {
    if (std::find(seen_.begin(), seen_.end(), key) == seen_.end()) seen_.push_back(key);
    const YAML::Node* n = find(key);
    return n != nullptr ? *n : undefined_node();
  }
  [[nodiscard]] int line() const noexcept { return line_; }
  [[nodiscard]] const std::string& file() const noexcept { return file_; }

  [[noreturn]] void fail(std::string_view key, const YAML::Node& at, const std::string& msg) const {
    const int at_line = at ? line_of(at) : 0;
    throw ConfigError(file_, at_line > 0 ? at_line : line_, key_path(key), msg);
  }

  template <typename T>
  T scalar(std::string_view key, T fallback) {
    return scalar_of<T>(child(key), key, std::move(fallback));
  }
  /// The value of `n`, the child at `key` (looked up once by the caller).
  template <typename T>
  T scalar_of(const YAML::Node& n, std::string_view key, T fallback) const {
    if (!n) return fallback;
    if (!n.IsScalar()) fail(key, n, "expected a single value");
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      fail(key, n, std::string("expected ") + type_word<T>() + ", got '" + n.Scalar() + "'");
    }
  }

  double number(std::string_view key, double fallback, double lo, double hi) {
    const YAML::Node n = child(key);
    const double v = scalar_of<double>(n, key, fallback);
    if (!std::isfinite(v) || v < lo || v > hi) {
      std::ostringstream os;
      os << "value " << v << " is out of range [" << lo << ", " << hi << "]";
      fail(key, n, os.str());
    }
    return v;
  }

  long long integer(std::string_view key, long long fallback, long long lo, long long hi) {
    const YAML::Node n = child(key);
    const long long v = scalar_of<long long>(n, key, fallback);
    if (v < lo || v > hi) {
      std::ostringstream os;
      os << "value " << v << " is out of range [" << lo << ", " << hi << "]";
      fail(key, n, os.str());
    }
    return v;
  }

  std::string text(std::string_view key, std::string fallback) {
    return scalar<std::string>(key, std::move(fallback));
  }

  /// One of `choices` (the first is the default).
  std::string choice(std::string_view key, std::initializer_list<std::string_view> choices) {
    const YAML::Node n = child(key);
    const std::string v = scalar_of<std::string>(n, key, std::string(*choices.begin()));
    for (std::string_view c : choices)
      if (v == c) return v;
    std::string list;
    for (std::string_view c : choices) list += (list.empty() ? "" : ", ") + std::string(c);
    fail(key, n, "'" + v + "' is not one of: " + list);
  }

  /// A nested mapping (empty when absent).
  MapReader map(std::string_view key) {
    return MapReader(child(key), file_, key_path(key), line_);
  }

  void finish() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (std::find(seen_.begin(), seen_.end(), k) == seen_.end()) throw ConfigError(file_, line_of(kv.first), key_path(k), "unknown key");
    }
  }

 private:
  struct Entry {
    std::string key;
    YAML::Node value;
  };
  /// The value of the first entry with this key (as yaml-cpp's lookup), nullptr when absent.
  [[nodiscard]] const YAML::Node* find(std::string_view key) const noexcept {
    for (const Entry& e : entries_)
      if (e.key == key) return &e.value;
    return nullptr;
  }

  template <typename T>
  static const char* type_word() {
    if constexpr (std::is_same_v<T, bool>) return "true or false";
    else if constexpr (std::is_integral_v<T>) return "a whole number";
    else if constexpr (std::is_floating_point_v<T>) return "a number";
    else return "text";
  }

  YAML::Node node_;
  const std::string& file_;
  std::string path_;
  int line_ = 0;
  std::vector<Entry> entries_;           ///< the mapping's scalar keys and their values
  std::vector<std::string_view> seen_;  ///< keys consumed (a few dozen: a linear search)
};

std::string resolve(const std::string& base_dir, const std::string& p) {
  if (p.empty()) return p;
  const std::filesystem::path path(p);
  if (path.is_absolute() || base_dir.empty()) return p;
  return (std::filesystem::path(base_dir) / path).lexically_normal().string();
}

Endpoint read_endpoint(MapReader& m, std::string_view address_key, std::string_view port_key,
                       Endpoint fallback) {
  Endpoint e;
  e.address = m.text(address_key, fallback.address);
  if (e.address.empty()) m.fail(address_key, m.child(address_key), "address is empty");
  e.port = static_cast<std::uint16_t>(m.integer(port_key, fallback.port, 1, 65535));
  return e;
}

std::pair<double, double> read_lat_lon(MapReader& parent, const YAML::Node& n,
                                       const std::string& key) {
  if (!n.IsSequence() || n.size() != 2)
    throw ConfigError(parent.file(), line_of(n), key, "expected [lat_deg, lon_deg]");
  double lat = 0.0;
  double lon = 0.0;
  try {
    lat = n[0].as<double>();
    lon = n[1].as<double>();
  } catch (const YAML::Exception&) {
    throw ConfigError(parent.file(), line_of(n), key, "expected two numbers [lat_deg, lon_deg]");
  }
  if (!(std::abs(lat) <= 90.0) || !(std::abs(lon) <= 180.0))
    throw ConfigError(parent.file(), line_of(n), key, "latitude or longitude out of range");
  return {lat, lon};
}

void read_builtin(MapReader m, BuiltinNavConfig& b) {
  const YAML::Node wps = m.child("waypoints_deg");
  if (!wps || !wps.IsSequence() || wps.size() < 2)
    m.fail("waypoints_deg", wps, "expected a list of at least two [lat_deg, lon_deg] points");
  b.waypoints_deg.clear();
  for (std::size_t i = 0; i < wps.size(); ++i)
    b.waypoints_deg.push_back(
        read_lat_lon(m, wps[i], m.key_path("waypoints_deg") + "[" + std::to_string(i) + "]"));
  b.speed_m_s = m.number("speed_m_s", b.speed_m_s, 0.01, 50.0);
  b.output_rate_hz = m.number("output_rate_hz", b.output_rate_hz, 0.1, 1000.0);
  b.roll_amplitude_deg = m.number("roll_amplitude_deg", b.roll_amplitude_deg, 0.0, 45.0);
  b.roll_period_s = m.number("roll_period_s", b.roll_period_s, 0.1, 600.0);
  b.pitch_amplitude_deg = m.number("pitch_amplitude_deg", b.pitch_amplitude_deg, 0.0, 30.0);
  b.pitch_period_s = m.number("pitch_period_s", b.pitch_period_s, 0.1, 600.0);
  b.heave_amplitude_m = m.number("heave_amplitude_m", b.heave_amplitude_m, 0.0, 20.0);
  b.heave_period_s = m.number("heave_period_s", b.heave_period_s, 0.1, 600.0);
  b.yaw_amplitude_deg = m.number("yaw_amplitude_deg", b.yaw_amplitude_deg, 0.0, 45.0);
  b.yaw_period_s = m.number("yaw_period_s", b.yaw_period_s, 0.1, 3600.0);
  b.seed = static_cast<std::uint64_t>(m.integer("seed", 1, 0, std::numeric_limits<long long>::max()));
  m.finish();
}

InputConfig read_input(MapReader m, const std::string& base_dir) {
  InputConfig in;
  in.line = m.line();
  in.name = m.text("name", "");
  if (in.name.empty()) m.fail("name", m.child("name"), "every input needs a name");
  const std::string type = m.choice("type", {"builtin", "udp", "tcp", "serial", "file"});
  in.max_line_bytes =
      static_cast<std::uint32_t>(m.integer("max_line_bytes", in.max_line_bytes, 16, 1 << 20));
  in.max_frames_per_s = m.number("max_frames_per_s", in.max_frames_per_s, 0.0, 1e6);
  if (const YAML::Node formats = m.child("formats")) {
    if (!formats.IsSequence() || formats.size() == 0)
      m.fail("formats", formats, "expected a list of nmea, tss1, em3000, kmb");
    in.nmea = in.tss1 = in.em3000 = in.kmb = false;
    for (const auto& f : formats) {
      const std::string v = f.IsScalar() ? f.Scalar() : std::string();
      if (v == "nmea") in.nmea = true;
      else if (v == "tss1") in.tss1 = true;
      else if (v == "em3000") in.em3000 = true;
      else if (v == "kmb") in.kmb = true;
      else m.fail("formats", f, "'" + v + "' is not one of: nmea, tss1, em3000, kmb");
    }
  }
  if (type != "serial" && m.has("pps"))
    m.fail("pps", m.child("pps"), "1PPS is read from a serial line's DCD: only serial inputs have pps");
  if (type == "builtin") {
    in.type = InputType::builtin;
    if (!m.has("builtin")) m.fail("builtin", {}, "a builtin input needs its 'builtin' section");
    read_builtin(m.map("builtin"), in.builtin);
  } else if (type == "udp") {
    in.type = InputType::udp;
    in.listen = read_endpoint(m, "listen_address", "listen_port", {"127.0.0.1", 0});
    in.multicast_group = m.text("multicast_group", "");
    in.multicast_interface_address = m.text("multicast_interface_address", "");
    if (!in.multicast_interface_address.empty() && in.multicast_group.empty())
      m.fail("multicast_interface_address", m.child("multicast_interface_address"),
             "an interface is for joining a multicast_group");
  } else if (type == "tcp") {
    in.type = InputType::tcp;
    in.connect = read_endpoint(m, "connect_address", "connect_port", {"127.0.0.1", 0});
    in.reconnect_interval_s = m.number("reconnect_interval_s", 2.0, 0.05, 3600.0);
  } else if (type == "serial") {
    in.type = InputType::serial;
    in.device = m.text("device", "");
    if (in.device.empty()) m.fail("device", m.child("device"), "a serial input needs a device");
    in.baud_rate_bd = static_cast<std::uint32_t>(m.integer("baud_rate_bd", 9600, 50, 4'000'000));
    const std::string parity = m.choice("parity", {"none", "even", "odd"});
    in.parity = parity == "none" ? Parity::none : parity == "even" ? Parity::even : Parity::odd;
    in.data_bits = static_cast<std::uint8_t>(m.integer("data_bits", 8, 5, 8));
    in.stop_bits = static_cast<std::uint8_t>(m.integer("stop_bits", 1, 1, 2));
    in.pps = m.choice("pps", {"none", "dcd"}) == "dcd" ? PpsLine::dcd : PpsLine::none;
    const YAML::Node pps = m.child("pps");
    in.pps_line = pps && line_of(pps) > 0 ? line_of(pps) : in.line;
  } else {
    in.type = InputType::file;
    in.file = resolve(base_dir, m.text("file", ""));
    if (in.file.empty()) m.fail("file", m.child("file"), "a file input needs a file");
    in.speed_factor = m.number("speed_factor", 1.0, 0.0, 1000.0);
    in.loop = m.scalar<bool>("loop", false);
    if (m.has("translate_to_deg"))
      in.translate_to_deg = read_lat_lon(m, m.child("translate_to_deg"), m.key_path("translate_to_deg"));
  }
  m.finish();
  return in;
}

// `kmall_revision: F|G|H|I` (default I, the newest MB-System and kmall.py read).
// The 7k water-column record and its 7042 flags, from the map `key` of `m`.
S7kWaterColumnConfig read_s7k_water_column(MapReader& m, std::string_view key) {
  S7kWaterColumnConfig w;
  if (!m.has(key)) return w;
  MapReader r = m.map(key);
  namespace s7 = protocols::s7k;
  if (r.choice("record", {"7018", "7042"}) == "7042") w.record = s7::WaterColumnRecord::compressed_7042;
  w.compressed.magnitude_only = r.scalar<bool>("magnitude_only", false);
  w.compressed.eight_bit = r.scalar<bool>("eight_bit", false);
  w.compressed.truncate_after_bottom = r.scalar<bool>("truncate_after_bottom", false);
  const std::string ds = r.choice("downsampling", {"none", "middle", "peak", "average"});
  w.compressed.downsampling = ds == "middle"    ? s7::Downsampling::middle
                              : ds == "peak"    ? s7::Downsampling::peak
                              : ds == "average" ? s7::Downsampling::average
                                                : s7::Downsampling::none;
  w.compressed.downsampling_divisor =
      static_cast<std::uint8_t>(r.integer("downsampling_divisor", 2, 2, 15));
  r.finish();
  return w;
}

protocols::kmall::Revision read_kmall_revision(MapReader& m) {
  protocols::kmall::Revision r = protocols::kmall::kDefaultRevision;
  (void)protocols::kmall::parse_revision(m.choice("kmall_revision", {"I", "F", "G", "H"}), r);
  return r;
}

UdpOutputConfig read_udp_output(MapReader m, UdpOutputConfig d, bool kmall) {
  d.enabled = m.scalar<bool>("enabled", d.enabled);
  d.line = m.line();
  d.destination = read_endpoint(m, "destination_address", "destination_port", d.destination);
  d.multicast_ttl = static_cast<int>(m.integer("multicast_ttl", d.multicast_ttl, 0, 255));
  d.multicast_interface_address = m.text("multicast_interface_address", "");
  if (kmall)
    d.installation_interval_s =
        m.number("installation_interval_s", d.installation_interval_s, 0.0, 86'400.0);
  if (kmall) d.kmall_revision = read_kmall_revision(m);
  m.finish();
  return d;
}

DaemonConfig read_root(const YAML::Node& root, const std::string& name, const std::string& base) {
  DaemonConfig c;
  c.file = name;
  MapReader top(root, name, "", 1);

  {
    MapReader m = top.map("sonar");
    c.sonar.preset = m.text("preset", c.sonar.preset);
    c.sonar.preset_file = resolve(base, m.text("preset_file", ""));
    c.sonar.simulation_file = resolve(base, m.text("simulation_file", ""));
    c.sonar.seed = static_cast<std::uint64_t>(
        m.integer("seed", 1, 0, std::numeric_limits<long long>::max()));
    c.sonar.ship_name = m.text("ship_name", c.sonar.ship_name);
    if (c.sonar.ship_name.empty() || c.sonar.ship_name.find_first_of("/\\ ") != std::string::npos)
      m.fail("ship_name", m.child("ship_name"), "must be non-empty, without spaces or slashes");
    c.sonar.max_angle_port_deg = m.number("max_angle_port_deg", 0.0, 0.0, 90.0);
    c.sonar.max_angle_stbd_deg = m.number("max_angle_stbd_deg", 0.0, 0.0, 90.0);
    m.finish();
  }
  {
    if (!top.has("terrain")) top.fail("terrain", {}, "a terrain section is required");
    MapReader m = top.map("terrain");
    c.terrain.file = resolve(base, m.text("file", ""));
    if (c.terrain.file.empty()) m.fail("file", m.child("file"), "the terrain needs a file");
    c.terrain.depth_positive = m.scalar<bool>("depth_positive", false);
    c.terrain.cell_m = m.number("cell_m", 0.0, 0.0, 100'000.0);
    c.terrain.band = static_cast<int>(m.integer("band", 1, 1, 64));
    m.finish();
  }
  {
    MapReader m = top.map("sound_velocity");
    auto& s = c.sound_velocity;
    s.profile_file = resolve(base, m.text("profile_file", ""));
    s.constant_speed_m_s = m.number("constant_speed_m_s", 1500.0, 1300.0, 1800.0);
    s.watch_file = resolve(base, m.text("watch_file", ""));
    s.watch_interval_s = m.number("watch_interval_s", 1.0, 0.05, 3600.0);
    if (m.has("udp_listen_port"))
      s.udp_listen = read_endpoint(m, "udp_listen_address", "udp_listen_port", {"127.0.0.1", 0});
    else
      (void)m.child("udp_listen_address");
    m.finish();
  }
  {
    MapReader m = top.map("ping");
    c.ping.interval_s = m.number("interval_s", 0.0, 0.0, 600.0);
    c.ping.max_rate_hz = m.number("max_rate_hz", 0.0, 0.0, 1000.0);
    c.ping.start_pinging = m.scalar<bool>("start_pinging", true);
    c.ping.job_slots = static_cast<int>(m.integer("job_slots", 4, 2, 64));
    c.ping.realtime_priority = static_cast<int>(m.integer("realtime_priority", 0, 0, 99));
    m.finish();
  }
  {
    MapReader m = top.map("navigation");
    c.navigation.stale_after_s = m.number("stale_after_s", 1.0, 0.01, 3600.0);
    c.navigation.on_stale = m.choice("on_stale", {"stop", "flag"}) == "stop" ? OnStale::stop
                                                                             : OnStale::flag;
    c.navigation.max_time_offset_s = m.number("max_time_offset_s", 5.0, 0.0, 86400.0);
    const YAML::Node inputs = m.child("inputs");
    if (!inputs || !inputs.IsSequence() || inputs.size() == 0)
      m.fail("inputs", inputs, "expected a list of at least one input");
    std::set<std::string> names;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      const std::string path = m.key_path("inputs") + "[" + std::to_string(i) + "]";
      InputConfig in = read_input(MapReader(inputs[i], name, path, line_of(inputs)), base);
      in.max_time_offset_s = c.navigation.max_time_offset_s;
      if (!names.insert(in.name).second)
        throw ConfigError(name, in.line, path + ".name", "duplicate input name '" + in.name + "'");
      c.navigation.inputs.push_back(std::move(in));
    }
    m.finish();
  }
  {
    MapReader m = top.map("outputs");
    c.outputs.kmall_udp = read_udp_output(m.map("kmall_udp"), c.outputs.kmall_udp, true);
    c.outputs.all_udp = read_udp_output(m.map("all_udp"), c.outputs.all_udp, false);
    {
      MapReader s = m.map("s7k_server");
      c.outputs.s7k_server.enabled = s.scalar<bool>("enabled", false);
      c.outputs.s7k_server.bind = read_endpoint(s, "bind_address", "port", c.outputs.s7k_server.bind);
      c.outputs.s7k_server.max_clients = static_cast<int>(s.integer("max_clients", 8, 1, 64));
      c.outputs.s7k_server.idle_timeout_s = s.number("idle_timeout_s", 30.0, 0.0, 86'400.0);
      c.outputs.s7k_server.altitude = s.scalar<bool>("altitude", false);
      c.outputs.s7k_server.water_column = read_s7k_water_column(s, "water_column");
      s.finish();
    }
    {
      MapReader r = m.map("recording");
      auto& rec = c.outputs.recording;
      rec.enabled = r.scalar<bool>("enabled", false);
      rec.line = r.line();
      rec.directory = resolve(base, r.text("directory", rec.directory));
      const YAML::Node formats = r.child("formats");
      if (formats) {
        if (!formats.IsSequence() || formats.size() == 0)
          r.fail("formats", formats, "expected a list of kmall, all, s7k");
        rec.kmall = rec.all = rec.s7k = false;
        for (const auto& f : formats) {
          const std::string v = f.IsScalar() ? f.Scalar() : std::string();
          if (v == "kmall") rec.kmall = true;
          else if (v == "all") rec.all = true;
          else if (v == "s7k") rec.s7k = true;
          else r.fail("formats", f, "'" + v + "' is not one of: kmall, all, s7k");
        }
      }
      rec.rotate_after_s = r.number("rotate_after_s", rec.rotate_after_s, 0.0, 1e7);
      rec.rotate_after_mb = r.number("rotate_after_mb", rec.rotate_after_mb, 0.0, 1e6);
      rec.kmall_revision = read_kmall_revision(r);
      rec.s7k_water_column = read_s7k_water_column(r, "s7k_water_column");
      r.finish();
    }
    c.outputs.position_rate_hz = m.number("position_rate_hz", c.outputs.position_rate_hz, 0.1, 1000.0);
    c.outputs.attitude_rate_hz = m.number("attitude_rate_hz", c.outputs.attitude_rate_hz, 0.1, 1000.0);
    m.finish();
  }
  {
    MapReader m = top.map("modbus");
    c.modbus.enabled = m.scalar<bool>("enabled", false);
    c.modbus.bind = read_endpoint(m, "bind_address", "port", c.modbus.bind);
    c.modbus.max_clients = static_cast<int>(m.integer("max_clients", 4, 1, 64));
    m.finish();
  }
  {
    MapReader m = top.map("kcontroller");
    auto& k = c.kcontroller;
    k.enabled = m.scalar<bool>("enabled", k.enabled);
    k.bind.address = m.text("bind_address", k.bind.address);
    if (k.bind.address.empty()) m.fail("bind_address", m.child("bind_address"), "address is empty");
    k.bind.port = static_cast<std::uint16_t>(m.integer("port", k.bind.port, 0, 65535));
    k.reply_port = static_cast<std::uint16_t>(m.integer("reply_port", 0, 0, 65535));
    k.sounder_name = m.text("sounder_name", "");
    if (k.sounder_name.find_first_of(",*$\r\n") != std::string::npos)
      m.fail("sounder_name", m.child("sounder_name"), "no ',', '*', '$' or line breaks");
    m.finish();
  }
  c.water_column = sim::read_water_column(top.child("water_column"), name);
  {
    MapReader m = top.map("web");
    auto& w = c.web;
    w.line = m.line();
    w.enabled = m.scalar<bool>("enabled", w.enabled);
    w.bind.address = m.text("bind_address", w.bind.address);
    if (w.bind.address.empty()) m.fail("bind_address", m.child("bind_address"), "address is empty");
    w.bind.port = static_cast<std::uint16_t>(m.integer("port", w.bind.port, 0, 65535));
    w.token = m.text("token", "");
    const bool token_chars_ok =
        w.token.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                  "0123456789._~-") == std::string::npos;
    if (m.has("token") && (w.token.size() < 16 || w.token.size() > 128 || !token_chars_ok))
      m.fail("token", m.child("token"), "16 to 128 characters of A-Z a-z 0-9 . _ ~ -");
    m.finish();
  }
  {
    MapReader m = top.map("faults");
    auto& f = c.faults;
    f.nav_dropout = m.scalar<bool>("nav_dropout", false);
    f.svp_bias_m_s = m.number("svp_bias_m_s", 0.0, -100.0, 100.0);
    f.roll_bias_deg = m.number("roll_bias_deg", 0.0, -10.0, 10.0);
    f.pitch_bias_deg = m.number("pitch_bias_deg", 0.0, -10.0, 10.0);
    f.datagram_loss_percent = m.number("datagram_loss_percent", 0.0, 0.0, 100.0);
    m.finish();
  }
  {
    MapReader m = top.map("status");
    c.status.log_interval_s = m.number("log_interval_s", 1.0, 0.1, 3600.0);
    c.status.console_status = m.scalar<bool>("console_status", false);
    c.status.log_level = m.choice("log_level", {"info", "debug", "warning", "error", "off"});
    m.finish();
  }
  {
    MapReader m = top.map("clock");
    auto& k = c.clock;
    k.line = m.line();
    k.source = m.choice("source", {"system", "zda"}) == "zda" ? ClockSource::zda : ClockSource::system;
    k.zda_input = m.text("zda_input", "");
    if (!k.zda_input.empty()) {
      bool found = false;
      for (const InputConfig& in : c.navigation.inputs) found = found || in.name == k.zda_input;
      if (!found)
        m.fail("zda_input", m.child("zda_input"),
               "'" + k.zda_input + "' is not the name of a navigation input");
    }
    // 1PPS pairs each edge with the ZDA of the same line: at most one input, the ZDA input.
    const InputConfig* pps_input = nullptr;
    for (const InputConfig& in : c.navigation.inputs) {
      if (in.pps == PpsLine::none) continue;
      const std::string at = "navigation.inputs[" +
                             std::to_string(&in - c.navigation.inputs.data()) + "].pps";
      if (pps_input != nullptr)
        throw ConfigError(name, in.pps_line, at,
                          "only one input may have pps (already on '" + pps_input->name + "')");
      if (k.source != ClockSource::zda)
        throw ConfigError(name, in.pps_line, at, "pps: dcd needs clock.source: zda");
      if (k.zda_input != in.name)
        throw ConfigError(name, in.pps_line, at,
                          "pps: dcd needs clock.zda_input: " + in.name +
                              " (each edge is paired with the ZDA of the same line)");
      pps_input = &in;
    }
    k.window = static_cast<int>(m.integer("window", k.window, 1, 256));
    k.max_step_s = m.number("max_step_s", k.max_step_s, 0.001, 86'400.0);
    k.slew_rate_ppm = m.number("slew_rate_ppm", k.slew_rate_ppm, 1.0, 100'000.0);
    m.finish();
  }
  (void)top.child("scene");  // objects on the seabed: read by sim::parse_scene_config
  top.finish();
  return c;
}

}  // namespace

const char* input_type_name(InputType t) noexcept {
  switch (t) {
    case InputType::builtin: return "builtin";
    case InputType::udp: return "udp";
    case InputType::tcp: return "tcp";
    case InputType::serial: return "serial";
    case InputType::file: return "file";
  }
  return "?";
}

DaemonConfig parse_config(const std::string& text, const std::string& name,
                          const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "YAML syntax: " + e.msg);
  }
  if (!root || root.IsNull()) throw ConfigError(name, 0, "", "the configuration is empty");
  if (!root.IsMap()) throw ConfigError(name, line_of(root), "", "expected a mapping of sections");
  try {
    DaemonConfig c = read_root(root, name, base_dir);
    c.scene = sim::parse_scene_config(text, name, base_dir);
    return c;
  } catch (const ConfigError&) {
    throw;
  } catch (const YAML::Exception& e) {
    throw ConfigError(name, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", e.msg);
  }
}

DaemonConfig load_config(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, "", "cannot open the configuration file");
  std::ostringstream os;
  os << in.rdbuf();
  const std::string base = std::filesystem::path(path).parent_path().string();
  return parse_config(os.str(), path, base);
}

}  // namespace mbemu::daemon
