#pragma once
// mbemud's configuration: the YAML file (schema: config/schema.md) read into plain values.
// Every key carries its unit in its name (interval_s, max_rate_hz, stale_after_s ...). Unknown
// keys, wrong types and out-of-range values are errors: model::ConfigError naming the file, the
// line (yaml-cpp's mark, 1-based) and the dotted key ("outputs.kmall_udp.port").
// Relative paths are resolved against the configuration file's directory.
// Plain value types; not synchronised (the io thread owns the live copy).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "protocols/kmall/format.hpp"
#include "src/sim/scene_objects.hpp"
#include "protocols/s7k/water_column.hpp"
#include "src/sim/water_column.hpp"

namespace mbemu::daemon {

struct Endpoint {
  std::string address = "127.0.0.1";  ///< IPv4/IPv6 literal
  std::uint16_t port = 0;
  bool operator==(const Endpoint&) const = default;
};

enum class InputType : std::uint8_t { builtin, udp, tcp, serial, file };
enum class Parity : std::uint8_t { none, even, odd };
enum class OnStale : std::uint8_t { stop, flag };
/// Where a serial input's 1PPS comes from: none, or the rising edge of DCD (carrier detect).
enum class PpsLine : std::uint8_t { none, dcd };

/// The built-in navigation source: survey lines through waypoints with vessel motion.
struct BuiltinNavConfig {
  std::vector<std::pair<double, double>> waypoints_deg;  ///< (lat, lon), WGS 84, >= 2
  double speed_m_s = 2.5;          ///< along the lines, > 0
  double output_rate_hz = 10.0;    ///< position and attitude samples per second
  double roll_amplitude_deg = 2.0;
  double roll_period_s = 8.0;
  double pitch_amplitude_deg = 1.0;
  double pitch_period_s = 6.0;
  double heave_amplitude_m = 0.3;
  double heave_period_s = 7.0;
  double yaw_amplitude_deg = 0.5;
  double yaw_period_s = 20.0;
  std::uint64_t seed = 1;
  bool operator==(const BuiltinNavConfig&) const = default;
};

struct InputConfig {
  std::string name;              ///< unique; used in status counters
  InputType type = InputType::builtin;
  int line = 0;                  ///< line of the entry in the file (for later messages)
  // udp: the local socket it listens on (address may be a multicast group with `group`).
  Endpoint listen;
  std::string multicast_group;   ///< udp: join this IPv4 group on `listen.port` ("" = unicast)
  std::string multicast_interface_address;  ///< udp: join on this local interface ("" = any)
  // tcp: the server it connects to, reconnecting after a loss.
  Endpoint connect;
  double reconnect_interval_s = 2.0;
  // serial
  std::string device;            ///< e.g. /dev/ttyUSB0
  std::uint32_t baud_rate_bd = 9600;
  Parity parity = Parity::none;
  std::uint8_t data_bits = 8;
  std::uint8_t stop_bits = 1;
  PpsLine pps = PpsLine::none;   ///< serial: 1PPS on this modem line (needs clock.source zda)
  int pps_line = 0;              ///< line of the pps key (for the clock section's checks)
  // file replay
  std::string file;
  double speed_factor = 1.0;     ///< 1 = original timing, N = N times faster, 0 = as fast as possible
  bool loop = false;
  std::optional<std::pair<double, double>> translate_to_deg;  ///< move the track's start here
  // builtin
  BuiltinNavConfig builtin;
  // every type except builtin: which framings the byte lexer looks for
  bool nmea = true;              ///< NMEA 0183 sentences (and $PSXN, $PASHR)
  bool tss1 = true;              ///< TSS1 attitude
  bool em3000 = false;           ///< Kongsberg EM attitude 3000 binary
  bool kmb = false;              ///< Kongsberg KM binary #KMB
  std::uint32_t max_line_bytes = 512;  ///< longer text lines are dropped (counted)
  double max_frames_per_s = 2000.0;    ///< frames decoded per second at most (0 = no limit)
  /// From navigation.max_time_offset_s: samples stating a time farther than this (s) from their
  /// arrival are dropped (0 = no check).
  double max_time_offset_s = 5.0;
  bool operator==(const InputConfig&) const = default;
};

struct SonarConfig {
  std::string preset = "em2040";  ///< a file config/sonars/<preset>.yaml, or
  std::string preset_file;        ///< an explicit preset file (overrides preset)
  std::string simulation_file;    ///< a simulation config (preset, installation, water, errors,
                                  ///< seed: config/sim-example.yaml); overrides the three above
  std::uint64_t seed = 1;         ///< error models' random seed
  std::string ship_name = "MBEMU";
  double max_angle_port_deg = 0.0;  ///< swath limit (0 = the preset's)
  double max_angle_stbd_deg = 0.0;
  bool operator==(const SonarConfig&) const = default;
};

struct TerrainConfig {
  std::string file;              ///< any GDAL raster
  bool depth_positive = false;   ///< the raster holds depth instead of elevation
  double cell_m = 0.0;           ///< resampling of geographic grids (0 = automatic)
  int band = 1;
  bool operator==(const TerrainConfig&) const = default;
};

struct SoundVelocityConfig {
  std::string profile_file;        ///< the initial profile ("" = constant_speed_m_s)
  double constant_speed_m_s = 1500.0;
  std::string watch_file;          ///< re-read when it changes ("" = no watch)
  double watch_interval_s = 1.0;
  /// profiles received as datagrams: ASVP/CSV text or Kongsberg S00/S01/S10/S12 sentences (the
  /// SIS 4 profile input; SIS 4's own port is 4001), and SIS 4's $SMR20 profile request
  std::optional<Endpoint> udp_listen;
  bool operator==(const SoundVelocityConfig&) const = default;
};

struct PingConfig {
  double interval_s = 0.0;       ///< 0 = from the sonar's physics
  double max_rate_hz = 0.0;      ///< 0 = the model's maximum only
  bool start_pinging = true;
  int job_slots = 4;             ///< preallocated ping jobs (pings in flight), 2..64
  int realtime_priority = 0;     ///< SCHED_FIFO priority of the io and worker threads; 0 = off
  bool operator==(const PingConfig&) const = default;
};

struct NavigationConfig {
  double stale_after_s = 1.0;    ///< an input older than this is stale
  OnStale on_stale = OnStale::stop;
  /// A sample whose stated time is farther than this (s) from the sonar clock at its arrival is
  /// rejected (implausible_time), until the source's jump is confirmed; 0 = no check.
  double max_time_offset_s = 5.0;
  std::vector<InputConfig> inputs;
  bool operator==(const NavigationConfig&) const = default;
};

struct UdpOutputConfig {
  bool enabled = false;
  Endpoint destination;
  int multicast_ttl = 1;          ///< used when destination is a multicast group
  std::string multicast_interface_address;  ///< "" = the system's default
  /// KMALL only: #IIP and #IOP again every this many seconds (0 = only at start, on request
  /// and on a runtime change), so a listener that joins late learns the installation.
  double installation_interval_s = 10.0;
  /// KMALL format revision (kmall_udp only; `kmall_revision: F|G|H|I`).
  protocols::kmall::Revision kmall_revision = protocols::kmall::kDefaultRevision;
  int line = 0;                   ///< line of the section's first key (for later messages)
  bool operator==(const UdpOutputConfig&) const = default;
};

/// What a WaterColumn becomes for 7k clients and in .s7k files (`water_column:` under
/// `outputs.s7k_server` and `s7k_water_column:` under `outputs.recording`).
struct S7kWaterColumnConfig {
  protocols::s7k::WaterColumnRecord record = protocols::s7k::WaterColumnRecord::beamformed_7018;
  protocols::s7k::CompressedWaterColumnOptions compressed;  ///< 7042 flags
  bool operator==(const S7kWaterColumnConfig&) const = default;
};

struct S7kServerConfig {
  bool enabled = false;
  Endpoint bind{"127.0.0.1", 7000};
  int max_clients = 8;
  double idle_timeout_s = 30.0;  ///< close clients idle this long (see protocols/s7k/server.hpp); 0 = never
  bool altitude = false;         ///< serve 1006 (a vehicle-mounted sonar: the installation cannot say)
  S7kWaterColumnConfig water_column;  ///< 7018 (default) or 7042 to subscribers
  bool operator==(const S7kServerConfig&) const = default;
};

struct RecordingConfig {
  bool enabled = false;
  std::string directory = "out";
  bool kmall = true;
  bool all = false;
  bool s7k = false;
  double rotate_after_s = 3600.0;  ///< start a new file after this long (0 = never)
  double rotate_after_mb = 1024.0; ///< or after this size (MB = 10^6 bytes; 0 = never)
  /// KMALL format revision of .kmall files (`kmall_revision: F|G|H|I`).
  protocols::kmall::Revision kmall_revision = protocols::kmall::kDefaultRevision;
  S7kWaterColumnConfig s7k_water_column;  ///< 7018 (default) or 7042 in .s7k files
  int line = 0;                    ///< line of the section's first key (for later messages)
  bool operator==(const RecordingConfig&) const = default;
};

struct OutputsConfig {
  UdpOutputConfig kmall_udp{true, {"127.0.0.1", 6020}, 1, ""};
  UdpOutputConfig all_udp{false, {"127.0.0.1", 16103}, 1, ""};  // the SIS 4 distribution port
  S7kServerConfig s7k_server;
  RecordingConfig recording;
  /// Navigation to the outputs at most at these rates, however fast it comes in (nav_fanout.hpp).
  double position_rate_hz = 20.0;  ///< fixes per second (newest wins), 0.1..1000
  double attitude_rate_hz = 10.0;  ///< attitude batches per second (also before each ping)
  bool operator==(const OutputsConfig&) const = default;
};

struct ModbusConfig {
  bool enabled = false;
  Endpoint bind{"127.0.0.1", 1502};
  int max_clients = 4;
  bool operator==(const ModbusConfig&) const = default;
};

/// The K-Controller-style control port (docs/kcontroller.md): $KSSIS commands and Kongsberg
/// profile sentences over UDP, replies to the sender.
struct KControllerConfig {
  bool enabled = true;
  Endpoint bind{"127.0.0.1", 14002};  ///< port 0 = any free port (tests)
  std::uint16_t reply_port = 0;       ///< replies to the sender's port when 0, else to this port
  std::string sounder_name;           ///< "" = EM<model number>_<system id>, e.g. EM2040_1
  bool operator==(const KControllerConfig&) const = default;
};

/// The live web console (docs/web.md): HTTP and WebSocket on its own thread. Off unless asked;
/// loopback only by default. Controls need the token (a random one at start when "").
struct WebConfig {
  bool enabled = false;
  Endpoint bind{"127.0.0.1", 8080};  ///< port 0 = any free port (tests)
  std::string token;                 ///< "" = random at start; else 16..128 of [A-Za-z0-9._~-]
  int line = 0;                      ///< line of the section's first key (for later messages)
  bool operator==(const WebConfig&) const = default;
};

/// Faults that can also be switched at run time through Modbus.
struct FaultConfig {
  bool nav_dropout = false;          ///< the sonar stops seeing navigation input
  double svp_bias_m_s = 0.0;         ///< the sonar's profile is off by this (wrong SVP)
  double roll_bias_deg = 0.0;        ///< attitude bias added to the sonar's roll
  double pitch_bias_deg = 0.0;
  double datagram_loss_percent = 0.0;  ///< share of outgoing datagrams not sent, 0..100
  bool operator==(const FaultConfig&) const = default;
};

struct StatusConfig {
  double log_interval_s = 1.0;   ///< status counters to the log
  bool console_status = false;   ///< one refreshed status line on stdout (the demo)
  std::string log_level = "info";
  bool operator==(const StatusConfig&) const = default;
};

enum class ClockSource : std::uint8_t { system, zda };

/// Where the sonar's time comes from. system: the local clock. zda: the local clock plus an
/// offset filtered from ZDA messages (stated time minus arrival time) by the clock discipline
/// (clock_discipline.hpp: outliers rejected, the largest consistent offset of the last `window`,
/// several consistent samples before any decision). The first estimate is stepped to; later
/// differences above max_step_s are stepped (the ping grid is kept), smaller ones slewed at up to
/// slew_rate_ppm. With 1PPS on the ZDA input (InputConfig::pps), a ZDA that follows an edge
/// within 1 s gives the offset (the second it names) minus (the edge's local time) instead; 2 s
/// without edges falls back to ZDA alone.
struct ClockConfig {
  ClockSource source = ClockSource::system;
  std::string zda_input;          ///< only ZDA from this input ("" = any input)
  int window = 8;                 ///< ZDA messages in the estimate, 1..256
  double max_step_s = 0.5;        ///< larger differences are stepped, 0.001..86400
  double slew_rate_ppm = 500.0;   ///< smaller ones slewed at this rate, 1..100000
  int line = 0;                   ///< line of the section's first key (for later messages)
  bool operator==(const ClockConfig&) const = default;
};

struct DaemonConfig {
  std::string file;              ///< where it was read from
  SonarConfig sonar;
  TerrainConfig terrain;
  SoundVelocityConfig sound_velocity;
  PingConfig ping;
  NavigationConfig navigation;
  OutputsConfig outputs;
  ModbusConfig modbus;
  KControllerConfig kcontroller;
  WebConfig web;
  FaultConfig faults;
  StatusConfig status;
  ClockConfig clock;
  sim::SceneConfig scene;        ///< objects on the seabed (scene.objects; docs/objects.md)
  /// `water_column:` (sim/water_column.hpp, config/schema.md). In mbemud this section is the
  /// sonar's (a simulation_file's own water_column is not used); `enabled` is the start value of
  /// the run-time switch ControlState::water_column.
  sim::WaterColumnConfig water_column;
  bool operator==(const DaemonConfig&) const = default;
};

/// Reads and checks a configuration file. Throws model::ConfigError.
[[nodiscard]] DaemonConfig load_config(const std::string& path);
/// Parses configuration text; `name` stands for the file in messages and `base_dir` resolves
/// relative paths. Throws model::ConfigError.
[[nodiscard]] DaemonConfig parse_config(const std::string& text, const std::string& name,
                                        const std::string& base_dir);

[[nodiscard]] const char* input_type_name(InputType t) noexcept;

}  // namespace mbemu::daemon
