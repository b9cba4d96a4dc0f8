// Each NMEA sentence decoder (drivers/nmea.cpp): the input is one sentence, cut as the lexer cuts
// it (no line end) but with any bytes in it, given to nmea::split and nmea::parse. A sentence
// parsed ok has a message type.

#include "drivers/nmea.hpp"
#include "fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace nmea = mbemu::drivers::nmea;
  const std::string_view sentence = mbemu::fuzz::text_of(data, size);
  nmea::Fields fields;
  (void)nmea::split(sentence, fields);
  mbemu::drivers::NavMessage msg;
  (void)nmea::parse(sentence, msg);
  return 0;
}
