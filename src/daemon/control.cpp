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

WriteCheck check_registers(int first, std::span<const std::uint8_t> values, int count) noexcept {
  if (first < 0 || count < 1 || first + count > reg::kHoldCount) return WriteCheck::bad_address;
  for (int i = 0; i < count; ++i)
    if (!holding_in_range(first + i, be16(values, static_cast<std::size_t>(2 * i))))
      return WriteCheck::bad_value;
  return WriteCheck::ok;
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
    default: return false;
  }
}

WriteCheck check_write(std::span<const std::uint8_t> pdu) noexcept {
  if (pdu.empty()) return WriteCheck::malformed;
  const std::uint8_t fc = pdu[0];
  switch (fc) {
    case 0x05: {  // write single coil: address, 0xFF00 or 0x0000
      if (pdu.size() != 5) return WriteCheck::malformed;
      const int addr = be16(pdu, 1);
      const std::uint16_t v = be16(pdu, 3);
      if (addr >= reg::kCoilCount) return WriteCheck::bad_address;
      return v == 0xFF00 || v == 0x0000 ? WriteCheck::ok : WriteCheck::bad_value;
    }
    case 0x06: {  // write single register: address, value
      if (pdu.size() != 5) return WriteCheck::malformed;
      return check_registers(be16(pdu, 1), pdu.subspan(3, 2), 1);
    }
    case 0x0F: {  // write multiple coils: address, quantity, byte count, packed bits
      if (pdu.size() < 6) return WriteCheck::malformed;
      const int addr = be16(pdu, 1);
      const int qty = be16(pdu, 3);
      const std::size_t nbytes = pdu[5];
      if (qty < 1 || nbytes != static_cast<std::size_t>((qty + 7) / 8) || pdu.size() != 6 + nbytes)
        return WriteCheck::malformed;
      return addr + qty <= reg::kCoilCount ? WriteCheck::ok : WriteCheck::bad_address;
    }
    case 0x10: {  // write multiple registers: address, quantity, byte count, values
      if (pdu.size() < 6) return WriteCheck::malformed;
      const int addr = be16(pdu, 1);
      const int qty = be16(pdu, 3);
      const std::size_t nbytes = pdu[5];
      if (qty < 1 || nbytes != static_cast<std::size_t>(2 * qty) || pdu.size() != 6 + nbytes)
        return WriteCheck::malformed;
      return check_registers(addr, pdu.subspan(6), qty);
    }
    case 0x17: {  // read/write multiple registers: read addr, qty, write addr, qty, count, values
      if (pdu.size() < 10) return WriteCheck::malformed;
      const int addr = be16(pdu, 5);
      const int qty = be16(pdu, 7);
      const std::size_t nbytes = pdu[9];
      if (qty < 1 || nbytes != static_cast<std::size_t>(2 * qty) || pdu.size() != 10 + nbytes)
        return WriteCheck::malformed;
      return check_registers(addr, pdu.subspan(10), qty);
    }
    default:
      return WriteCheck::not_a_write;
  }
}

void apply_write(std::span<const std::uint8_t> pdu, std::span<std::uint8_t> coils,
                 std::span<std::uint16_t> holding) noexcept {
  if (check_write(pdu) != WriteCheck::ok) return;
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
  holding[reg::kHoldMaxRateCentiHz] = scaled_u16(s.max_rate_hz, 100.0);
  holding[reg::kHoldFixedIntervalMs] = scaled_u16(s.fixed_interval_s, 1000.0);
  holding[reg::kHoldMaxAnglePortDeciDeg] = scaled_u16(s.max_angle_port_deg, 10.0);
  holding[reg::kHoldMaxAngleStbdDeciDeg] = scaled_u16(s.max_angle_stbd_deg, 10.0);
  holding[reg::kHoldSvpBiasDeciMs] = scaled_i16(s.faults.svp_bias_m_s, 10.0);
  holding[reg::kHoldRollBiasCentiDeg] = scaled_i16(s.faults.roll_bias_deg, 100.0);
  holding[reg::kHoldPitchBiasCentiDeg] = scaled_i16(s.faults.pitch_bias_deg, 100.0);
  holding[reg::kHoldDatagramLossDeciPct] = scaled_u16(s.faults.datagram_loss_percent, 10.0);
}

void decode_controls(std::span<const std::uint8_t> coils, std::span<const std::uint16_t> holding,
                     ControlState& s) noexcept {
  s.pinging = coils[reg::kCoilPinging] != 0;
  s.faults.nav_dropout = coils[reg::kCoilNavDropout] != 0;
  s.max_rate_hz = holding[reg::kHoldMaxRateCentiHz] / 100.0;
  s.fixed_interval_s = holding[reg::kHoldFixedIntervalMs] / 1000.0;
  s.max_angle_port_deg = holding[reg::kHoldMaxAnglePortDeciDeg] / 10.0;
  s.max_angle_stbd_deg = holding[reg::kHoldMaxAngleStbdDeciDeg] / 10.0;
  s.faults.svp_bias_m_s = as_i16(holding[reg::kHoldSvpBiasDeciMs]) / 10.0;
  s.faults.roll_bias_deg = as_i16(holding[reg::kHoldRollBiasCentiDeg]) / 100.0;
  s.faults.pitch_bias_deg = as_i16(holding[reg::kHoldPitchBiasCentiDeg]) / 100.0;
  s.faults.datagram_loss_percent = holding[reg::kHoldDatagramLossDeciPct] / 10.0;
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
