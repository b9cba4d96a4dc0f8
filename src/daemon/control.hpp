#pragma once
// What an operator or a hardware-in-the-loop rig controls at run time, what the daemon reports
// back, and the Modbus register map between the two (docs/modbus.md). The map is pure data
// translation over register arrays, separate from the TCP transport (modbus_server.hpp), so it
// is tested without sockets. Not thread safe: the io thread owns the state.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "src/daemon/config.hpp"

namespace mbemu::daemon {

/// One scene object's run-time state (scene.objects, in configuration order).
struct ObjectControl {
  bool visible = true;
  double north_offset_m = 0.0;  ///< moved this far from its configured position (grid north, m)
  double east_offset_m = 0.0;   ///< and east (m)
  bool operator==(const ObjectControl&) const = default;
};
inline constexpr std::size_t kMaxObjects = sim::kMaxSceneObjects;

/// Settings that change while running (Modbus writes, SIGHUP).
struct ControlState {
  bool pinging = true;
  double max_rate_hz = 0.0;       ///< 0 = the model's maximum only
  double fixed_interval_s = 0.0;  ///< 0 = from the sonar's physics
  double max_angle_port_deg = 0.0;  ///< 0 = the preset's swath
  double max_angle_stbd_deg = 0.0;
  FaultConfig faults;
  bool recording = true;  ///< the recording outputs write (off: each file closed complete)
  /// Objects on the seabed: the first object_count entries are the configured objects (fixed
  /// size: a ping's copy of the controls allocates nothing).
  std::uint16_t object_count = 0;
  std::array<ObjectControl, kMaxObjects> objects{};
  std::uint16_t object_select = 0;  ///< Modbus: the object the object registers address
  bool water_column = false;  ///< pings compute and send their water column (from the next ping)
};

/// What the daemon reports (input registers, the status line).
struct StatusSnapshot {
  std::uint64_t ping_count = 0;
  double ping_rate_hz = 0.0;         ///< measured over the last status interval
  double nav_age_s = -1.0;           ///< age of the newest navigation sample; < 0 = none yet
  double last_depth_m = 0.0;         ///< nadir sounding of the last ping, below the waterline (m)
  bool nav_stale = false;
  bool nav_seen = false;
  bool pinging = false;
  bool fault_active = false;
  std::uint64_t missed_pings = 0;
  std::uint64_t input_rejected = 0;
  std::uint64_t output_dropped = 0;
  std::uint64_t control_rejected = 0;  ///< Modbus requests refused (reads, writes) and bad frames
  std::uint32_t s7k_clients = 0;
  std::uint32_t svp_loads = 0;
};

/// The register map (zero-based addresses, as on the wire). See docs/modbus.md.
namespace reg {
// Coils (function codes 1, 5, 15).
constexpr int kCoilPinging = 0;
constexpr int kCoilNavDropout = 1;
constexpr int kCoilResetCounters = 2;  ///< write 1: clear the error counters; reads 0
constexpr int kCoilRecording = 3;      ///< 1: the recording outputs write; 0: paused
constexpr int kCoilWaterColumn = 4;    ///< 1: pings carry water column (from the next ping)
constexpr int kCoilCount = 5;
// Holding registers (3, 6, 16, 23). Scaled integers; ranges are checked, a value outside is
// refused with exception 3 (illegal data value) and counted.
constexpr int kHoldMaxRateCentiHz = 0;     ///< 0..10000: 0.01 Hz; 0 = no limit
constexpr int kHoldFixedIntervalMs = 1;    ///< 0..60000 ms; 0 = from physics
constexpr int kHoldMaxAnglePortDeciDeg = 2;  ///< 0..900: 0.1 deg; 0 = preset
constexpr int kHoldMaxAngleStbdDeciDeg = 3;  ///< 0..900
constexpr int kHoldSvpBiasDeciMs = 4;      ///< int16 -1000..1000: 0.1 m/s
constexpr int kHoldRollBiasCentiDeg = 5;   ///< int16 -1000..1000: 0.01 deg
constexpr int kHoldPitchBiasCentiDeg = 6;  ///< int16 -1000..1000: 0.01 deg
constexpr int kHoldDatagramLossDeciPct = 7;  ///< 0..1000: 0.1 %
// Objects on the seabed (docs/objects.md): 8 selects an object (its index in scene.objects);
// 9..11 read back and set that object. A write that changes the selection and leaves 9..11 as
// they read applies only the selection.
constexpr int kHoldObjectSelect = 8;         ///< 0..63: object index
constexpr int kHoldObjectVisible = 9;        ///< 0 hidden, 1 shown
constexpr int kHoldObjectNorthOffsetM = 10;  ///< int16 -10000..10000 m from its configured place
constexpr int kHoldObjectEastOffsetM = 11;   ///< int16 -10000..10000 m
constexpr int kHoldCount = 12;
// Input registers (4). 32-bit values: high word at the lower address.
constexpr int kInPingCount = 0;        ///< u32
constexpr int kInPingRateCentiHz = 2;  ///< u16, 0.01 Hz
constexpr int kInNavAgeCentiS = 3;     ///< u16, 0.01 s; 65535 = none yet or older than 655 s
constexpr int kInLastDepthCm = 4;      ///< u32, cm
constexpr int kInStatusBits = 6;       ///< bit 0 pinging, 1 nav stale, 2 nav seen, 3 fault active
constexpr int kInErrorsTotal = 7;      ///< u32: missed + input rejected + output dropped + refused
constexpr int kInMissedPings = 9;      ///< u32
constexpr int kInInputRejected = 11;   ///< u32
constexpr int kInOutputDropped = 13;   ///< u32
constexpr int kInControlRejected = 15; ///< u32
constexpr int kInS7kClients = 17;      ///< u16
constexpr int kInSvpLoads = 18;        ///< u16 (wraps)
constexpr int kInCount = 19;
}  // namespace reg

/// Result of checking a Modbus request PDU against the map before anything of it is applied or
/// answered. Every result but `read` and `write` is refused with exception_code(result).
enum class RequestCheck : std::uint8_t {
  read,              ///< a read (FC 1, 2, 3, 4) within the map
  write,             ///< a write (FC 5, 6, 15, 16; FC 23 with both halves legal), all values in range
  unknown_function,  ///< a function this server does not serve (exception 1)
  bad_quantity,      ///< a count outside 1..the function's limit (exception 3)
  bad_address,       ///< an address range outside the map (exception 2)
  bad_value,         ///< a value out of its register's range, a coil value not 0/0xFF00 (exception 3)
  malformed,         ///< a PDU length or byte count that does not fit its function (exception 3)
};

/// Checks a Modbus PDU (function code first, no MBAP header) against the map, in the order of
/// the Modbus application protocol (function, length, quantity, address, values). Never throws.
[[nodiscard]] RequestCheck check_request(std::span<const std::uint8_t> pdu) noexcept;
/// The Modbus exception code a refused request is answered with (1, 2 or 3); 0 for read/write.
[[nodiscard]] std::uint8_t exception_code(RequestCheck check) noexcept;
/// True for the write functions (5, 6, 15, 16, 23), whatever the rest of the PDU holds.
[[nodiscard]] bool is_write_function(std::uint8_t function_code) noexcept;
/// Writes the values of a checked write request (check_request == write) into the register
/// arrays, as the Modbus server would, so that the daemon applies them before the reply goes out.
void apply_write(std::span<const std::uint8_t> pdu, std::span<std::uint8_t> coils,
                 std::span<std::uint16_t> holding) noexcept;
/// True when a holding register value is within its range.
[[nodiscard]] bool holding_in_range(int address, std::uint16_t value) noexcept;

/// State to registers (the control registers read back what is in force).
void encode_controls(const ControlState& s, std::span<std::uint8_t> coils,
                     std::span<std::uint16_t> holding) noexcept;
/// Registers (after a checked write) to state. Values are in range by check_write.
void decode_controls(std::span<const std::uint8_t> coils, std::span<const std::uint16_t> holding,
                     ControlState& s) noexcept;
void encode_status(const StatusSnapshot& s, std::span<std::uint16_t> input) noexcept;

}  // namespace mbemu::daemon
