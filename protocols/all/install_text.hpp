#pragma once
// The ASCII part of the .all installation datagrams ('I', 'i', 'r'): comma separated
// `KEY=value,` fields (manual 850-160692/R, table 43). Keys mbemu writes and reads:
//   WLZ waterline z (m, down); SMH head serial; STC transducer configuration (0 single TX/RX);
//   S1X/S1Y/S1Z/S1R/S1P/S1H  TX transducer (m forward/starboard/down, deg roll/pitch/heading);
//   S2X..S2H                 RX transducer (for EM 2040 and the deep-water models);
//   P1X/P1Y/P1Z (m), P1D (s) position system 1; P1T=1 input time stamp used; P1G geodetic datum;
//   MSX/MSY/MSZ (m), MSD (ms), MSR/MSP/MSG (deg) motion sensor 1 location, delay, alignment;
//   APS active position system (0 = system 1); MRP=RP roll re the pitch-tilted plane;
//   OSV operator station and PSV processing unit software versions; SID survey id (ship name).
// Thread safe; parse never throws on any text (unknown keys are skipped, bad numbers ignored).

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "src/model/installation.hpp"

namespace mbemu::protocols::all {

/// Appends the installation text (without terminator) to `out`.
void append_installation_text(const model::Installation& inst, std::vector<std::uint8_t>& out);

/// Fills the fields of `inst` present in the text; returns the number of fields recognised.
std::size_t parse_installation_text(std::string_view text, model::Installation& inst);

}  // namespace mbemu::protocols::all
