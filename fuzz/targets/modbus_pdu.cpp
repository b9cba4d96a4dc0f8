// Modbus request PDUs (src/daemon/control.cpp): check_request on any PDU; a refusal must map to
// an exception code, and a write it accepts is applied to register arrays of the map's size and
// read back as controls, which must then be in range (holding_in_range).

#include <array>

#include "fuzz/fuzz_input.hpp"
#include "src/daemon/control.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace ctl = mbemu::daemon;
  const auto pdu = mbemu::fuzz::bytes_of(data, size);
  const ctl::RequestCheck check = ctl::check_request(pdu);
  const bool accepted = check == ctl::RequestCheck::read || check == ctl::RequestCheck::write;
  MBEMU_FUZZ_REQUIRE(accepted == (ctl::exception_code(check) == 0));
  if (check != ctl::RequestCheck::write) return 0;
  std::array<std::uint8_t, ctl::reg::kCoilCount> coils{};
  std::array<std::uint16_t, ctl::reg::kHoldCount> holding{};
  ctl::ControlState state;
  ctl::encode_controls(state, coils, holding);
  ctl::apply_write(pdu, coils, holding);
  for (int a = 0; a < ctl::reg::kHoldCount; ++a)
    MBEMU_FUZZ_REQUIRE(ctl::holding_in_range(a, holding[static_cast<std::size_t>(a)]));
  ctl::decode_controls(coils, holding, state);
  return 0;
}
