#include "src/daemon/control.hpp"

#include <algorithm>
#include <cmath>

namespace mbemu::daemon {
namespace {

std::uint16_t be16(std::span<const std::uint8_t> b, std::size_t at) noexcept {
  return static_cast<std::uint16_t>((b[at] << 8) | b[at + 1]);
}

std::uint16_t scaled_u16(double v, double scale) noexcept {
  const double x = std::round(v * scale);
  return static_cast<std::uint16_t>(std::clamp(x, 0.0, 65535.0));
}
std::uint16_t scaled_i16(double v, double scale) noexcept {
  const double x = std::clamp(std::round(v * scale), -32768.0, 32767.0);
  return static_cast<std::uint16_t>(static_cast<std::int16_t>(x));
}
double as_i16(std::uint16_t v) noexcept { return static_cast<double>(static_cast<std::int16_t>(v)); }

void put_u32(std::span<std::uint16_t> r, int at, std::uint64_t v) noexcept {
  const auto x = static_cast<std::uint32_t>(std::min<std::uint64_t>(v, 0xFFFF'FFFFU));
  r[static_cast<std::size_t>(at)] = static_cast<std::uint16_t>(x >> 16);
  r[static_cast<std::size_t>(at) + 1] = static_cast<std::uint16_t>(x & 0xFFFFU);
}

// Quantity limits of the Modbus application protocol (V1.1b3), per function.
constexpr int kMaxReadBits = 2000;        // FC 1, 2
constexpr int kMaxReadRegisters = 125;    // FC 3, 4; the read half of FC 23
constexpr int kMaxWriteBits = 1968;       // FC 15
constexpr int kMaxWriteRegisters = 123;   // FC 16
constexpr int kMaxRwWriteRegisters = 121; // the write half of FC 23

/// A read of `qty` items from `first`, in a table of `size` items with at most `max_qty` per read.
RequestCheck check_span(int first, int qty, int size, int max_qty) noexcept {
  if (qty < 1 || qty > max_qty) return RequestCheck::bad_quantity;
  return first + qty <= size ? RequestCheck::read : RequestCheck::bad_address;
}

/// A block of holding register values (big-endian, `count` of them) written from `first`.
RequestCheck check_registers(int first, std::span<const std::uint8_t> values, int count) noexcept {
  if (first + count > reg::kHoldCount) return RequestCheck::bad_address;
  for (int i = 0; i < count; ++i)
    if (!holding_in_range(first + i, be16(values, static_cast<std::size_t>(2 * i))))
      return RequestCheck::bad_value;
  return RequestCheck::write;
}

/// FC 15/16/23: the byte count at `count_at` is `nbytes` and exactly that many bytes follow it.
bool counts_fit(std::span<const std::uint8_t> pdu, std::size_t count_at, std::size_t nbytes) noexcept {
  return pdu[count_at] == nbytes && pdu.size() == count_at + 1 + nbytes;
}

/// The selected object's registers (all zero past the configured objects).
void encode_object(const ControlState& s, std::span<std::uint16_t> holding) noexcept {
  holding[reg::kHoldObjectSelect] = s.object_select;
  const bool known = s.object_select < s.object_count;
  const ObjectControl o = known ? s.objects[s.object_select] : ObjectControl{false, 0.0, 0.0};
  holding[reg::kHoldObjectVisible] = o.visible ? 1 : 0;
  holding[reg::kHoldObjectNorthOffsetM] = scaled_i16(o.north_offset_m, 1.0);
  holding[reg::kHoldObjectEastOffsetM] = scaled_i16(o.east_offset_m, 1.0);
}

}  // namespace

bool holding_in_range(int address, std::uint16_t value) noexcept {
  const auto s = static_cast<std::int16_t>(value);
  switch (address) {
    case reg::kHoldMaxRateCentiHz: return value <= 10000;
    case reg::kHoldFixedIntervalMs: return value <= 60000;
    case reg::kHoldMaxAnglePortDeciDeg:
    case reg::kHoldMaxAngleStbdDeciDeg: return value <= 900;
    case reg::kHoldSvpBiasDeciMs:
    case reg::kHoldRollBiasCentiDeg:
    case reg::kHoldPitchBiasCentiDeg: return s >= -1000 && s <= 1000;
    case reg::kHoldDatagramLossDeciPct: return value <= 1000;
    case reg::kHoldObjectSelect: return value < kMaxObjects;
    case reg::kHoldObjectVisible: return value <= 1;
    case reg::kHoldObjectNorthOffsetM:
    case reg::kHoldObjectEastOffsetM: return s >= -10000 && s <= 10000;
    default: return false;
  }
}

RequestCheck check_request(std::span<const std::uint8_t> pdu) noexcept {
  if (pdu.empty()) return RequestCheck::malformed;
  const std::uint8_t fc = pdu[0];
  switch (fc) {
    case 0x01:    // read coils: address, quantity
    case 0x02:    // read discrete inputs (the map has none)
    case 0x03:    // read holding registers
    case 0x04: {  // read input registers
      if (pdu.size() != 5) return RequestCheck::malformed;
      const int size = fc == 0x01 ? reg::kCoilCount
                       : fc == 0x02 ? 0
                       : fc == 0x03 ? reg::kHoldCount
                                    : reg::kInCount;
      const int max_qty = fc <= 0x02 ? kMaxReadBits : kMaxReadRegisters;
      return check_span(be16(pdu, 1), be16(pdu, 3), size, max_qty);
    }
    case 0x05: {  // write single coil: address, 0xFF00 or 0x0000
      if (pdu.size() != 5) return RequestCheck::malformed;
      const std::uint16_t v = be16(pdu, 3);
      if (v != 0xFF00 && v != 0x0000) return RequestCheck::bad_value;
      return be16(pdu, 1) < reg::kCoilCount ? RequestCheck::write : RequestCheck::bad_address;
    }
    case 0x06:  // write single register: address, value
      if (pdu.size() != 5) return RequestCheck::malformed;
      return check_registers(be16(pdu, 1), pdu.subspan(3, 2), 1);
    case 0x0F: {  // write multiple coils: address, quantity, byte count, packed bits
      if (pdu.size() < 6) return RequestCheck::malformed;
      const int qty = be16(pdu, 3);
      if (qty < 1 || qty > kMaxWriteBits) return RequestCheck::bad_quantity;
      if (!counts_fit(pdu, 5, static_cast<std::size_t>((qty + 7) / 8))) return RequestCheck::malformed;
      return be16(pdu, 1) + qty <= reg::kCoilCount ? RequestCheck::write : RequestCheck::bad_address;
    }
    case 0x10: {  // write multiple registers: address, quantity, byte count, values
      if (pdu.size() < 6) return RequestCheck::malformed;
      const int qty = be16(pdu, 3);
      if (qty < 1 || qty > kMaxWriteRegisters) return RequestCheck::bad_quantity;
      if (!counts_fit(pdu, 5, static_cast<std::size_t>(2 * qty))) return RequestCheck::malformed;
      return check_registers(be16(pdu, 1), pdu.subspan(6), qty);
    }
    case 0x17: {  // read/write registers: read addr, qty, write addr, qty, byte count, values
      if (pdu.size() < 10) return RequestCheck::malformed;
      const int read_qty = be16(pdu, 3);
      const int write_qty = be16(pdu, 7);
      if (read_qty < 1 || read_qty > kMaxReadRegisters || write_qty < 1 ||
          write_qty > kMaxRwWriteRegisters)
        return RequestCheck::bad_quantity;
      if (!counts_fit(pdu, 9, static_cast<std::size_t>(2 * write_qty))) return RequestCheck::malformed;
      // Refused whole when either half is illegal: nothing is written for a bad read.
      const RequestCheck read = check_span(be16(pdu, 1), read_qty, reg::kHoldCount, kMaxReadRegisters);
      if (read != RequestCheck::read) return read;
      return check_registers(be16(pdu, 5), pdu.subspan(10), write_qty);
    }
    default:
      return RequestCheck::unknown_function;
  }
}

std::uint8_t exception_code(RequestCheck check) noexcept {
  switch (check) {
    case RequestCheck::read:
    case RequestCheck::write: return 0;
    case RequestCheck::unknown_function: return 1;
    case RequestCheck::bad_address: return 2;
    case RequestCheck::bad_quantity:
    case RequestCheck::bad_value:
    case RequestCheck::malformed: return 3;
  }
  return 3;
}

bool is_write_function(std::uint8_t function_code) noexcept {
  return function_code == 0x05 || function_code == 0x06 || function_code == 0x0F ||
         function_code == 0x10 || function_code == 0x17;
}

void apply_write(std::span<const std::uint8_t> pdu, std::span<std::uint8_t> coils,
                 std::span<std::uint16_t> holding) noexcept {
  if (check_request(pdu) != RequestCheck::write) return;
  const auto put_registers = [&](std::size_t addr, std::size_t qty, std::size_t at) {
    for (std::size_t i = 0; i < qty; ++i) holding[addr + i] = be16(pdu, at + 2 * i);
  };
  switch (pdu[0]) {
    case 0x05: coils[be16(pdu, 1)] = be16(pdu, 3) == 0xFF00 ? 1 : 0; break;
    case 0x06: holding[be16(pdu, 1)] = be16(pdu, 3); break;
    case 0x0F: {
      const std::size_t addr = be16(pdu, 1);
      const std::size_t qty = be16(pdu, 3);
      for (std::size_t i = 0; i < qty; ++i)
        coils[addr + i] = static_cast<std::uint8_t>((pdu[6 + i / 8] >> (i % 8)) & 1U);
      break;
    }
    case 0x10: put_registers(be16(pdu, 1), be16(pdu, 3), 6); break;
    case 0x17: put_registers(be16(pdu, 5), be16(pdu, 7), 10); break;
    default: break;
  }
}

void encode_controls(const ControlState& s, std::span<std::uint8_t> coils,
                     std::span<std::uint16_t> holding) noexcept {
  coils[reg::kCoilPinging] = s.pinging ? 1 : 0;
  coils[reg::kCoilNavDropout] = s.faults.nav_dropout ? 1 : 0;
  coils[reg::kCoilResetCounters] = 0;
  coils[reg::kCoilRecording] = s.recording ? 1 : 0;
  coils[reg::kCoilWaterColumn] = s.water_column ? 1 : 0;
  holding[reg::kHoldMaxRateCentiHz] = scaled_u16(s.max_rate_hz, 100.0);
  holding[reg::kHoldFixedIntervalMs] = scaled_u16(s.fixed_interval_s, 1000.0);
  holding[reg::kHoldMaxAnglePortDeciDeg] = scaled_u16(s.max_angle_port_deg, 10.0);
  holding[reg::kHoldMaxAngleStbdDeciDeg] = scaled_u16(s.max_angle_stbd_deg, 10.0);
  holding[reg::kHoldSvpBiasDeciMs] = scaled_i16(s.faults.svp_bias_m_s, 10.0);
  holding[reg::kHoldRollBiasCentiDeg] = scaled_i16(s.faults.roll_bias_deg, 100.0);
  holding[reg::kHoldPitchBiasCentiDeg] = scaled_i16(s.faults.pitch_bias_deg, 100.0);
  holding[reg::kHoldDatagramLossDeciPct] = scaled_u16(s.faults.datagram_loss_percent, 10.0);
  encode_object(s, holding);
}

void decode_controls(std::span<const std::uint8_t> coils, std::span<const std::uint16_t> holding,
                     ControlState& s) noexcept {
  s.pinging = coils[reg::kCoilPinging] != 0;
  s.faults.nav_dropout = coils[reg::kCoilNavDropout] != 0;
  s.recording = coils[reg::kCoilRecording] != 0;
  s.water_column = coils[reg::kCoilWaterColumn] != 0;
  s.max_rate_hz = holding[reg::kHoldMaxRateCentiHz] / 100.0;
  s.fixed_interval_s = holding[reg::kHoldFixedIntervalMs] / 1000.0;
  s.max_angle_port_deg = holding[reg::kHoldMaxAnglePortDeciDeg] / 10.0;
  s.max_angle_stbd_deg = holding[reg::kHoldMaxAngleStbdDeciDeg] / 10.0;
  s.faults.svp_bias_m_s = as_i16(holding[reg::kHoldSvpBiasDeciMs]) / 10.0;
  s.faults.roll_bias_deg = as_i16(holding[reg::kHoldRollBiasCentiDeg]) / 100.0;
  s.faults.pitch_bias_deg = as_i16(holding[reg::kHoldPitchBiasCentiDeg]) / 100.0;
  s.faults.datagram_loss_percent = holding[reg::kHoldDatagramLossDeciPct] / 10.0;
  // Objects: a new selection whose object registers still read as the old object's is only a
  // selection; otherwise the registers set the selected object.
  std::array<std::uint16_t, reg::kHoldCount> old{};
  encode_object(s, old);
  const std::uint16_t select = holding[reg::kHoldObjectSelect];
  const bool values_written = !std::equal(holding.begin() + reg::kHoldObjectVisible,
                                          holding.begin() + reg::kHoldObjectEastOffsetM + 1,
                                          old.begin() + reg::kHoldObjectVisible);
  s.object_select = select;
  if ((select == old[reg::kHoldObjectSelect] || values_written) && select < s.object_count) {
    ObjectControl& o = s.objects[select];
    o.visible = holding[reg::kHoldObjectVisible] != 0;
    o.north_offset_m = as_i16(holding[reg::kHoldObjectNorthOffsetM]);
    o.east_offset_m = as_i16(holding[reg::kHoldObjectEastOffsetM]);
  }
}

void encode_status(const StatusSnapshot& s, std::span<std::uint16_t> in) noexcept {
  put_u32(in, reg::kInPingCount, s.ping_count);
  in[reg::kInPingRateCentiHz] = scaled_u16(s.ping_rate_hz, 100.0);
  in[reg::kInNavAgeCentiS] = s.nav_age_s < 0.0 ? 0xFFFF : scaled_u16(s.nav_age_s, 100.0);
  put_u32(in, reg::kInLastDepthCm,
          static_cast<std::uint64_t>(std::max(0.0, std::round(s.last_depth_m * 100.0))));
  in[reg::kInStatusBits] = static_cast<std::uint16_t>((s.pinging ? 1U : 0U) | (s.nav_stale ? 2U : 0U) |
                                                      (s.nav_seen ? 4U : 0U) |
                                                      (s.fault_active ? 8U : 0U));
  put_u32(in, reg::kInErrorsTotal,
          s.missed_pings + s.input_rejected + s.output_dropped + s.control_rejected);
  put_u32(in, reg::kInMissedPings, s.missed_pings);
  put_u32(in, reg::kInInputRejected, s.input_rejected);
  put_u32(in, reg::kInOutputDropped, s.output_dropped);
  put_u32(in, reg::kInControlRejected, s.control_rejected);
  in[reg::kInS7kClients] = static_cast<std::uint16_t>(std::min<std::uint32_t>(s.s7k_clients, 65535));
  in[reg::kInSvpLoads] = static_cast<std::uint16_t>(s.svp_loads & 0xFFFFU);
}

}  // namespace mbemu::daemon
