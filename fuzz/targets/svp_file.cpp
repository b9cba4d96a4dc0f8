// Sound velocity profile files (src/geo/svp_file.cpp): parse_svp on any text, as CSV, Kongsberg
// .asvp or CARIS .svp (byte 0 mod 3 picks the file name's extension; content can also select the
// format), then validate_svp and the ray engine's layers of a profile that passed. Bad text
// throws model::ConfigError; any other exception escaping is a finding.

#include <array>

#include "fuzz/fuzz_input.hpp"
#include "src/geo/svp_file.hpp"
#include "src/model/config_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const std::array<std::string, 3> kNames = {"fuzz.csv", "fuzz.asvp", "fuzz.svp"};
  const std::string& name = kNames[data[0] % kNames.size()];
  const std::string text(mbemu::fuzz::text_of(data + 1, size - 1));
  try {
    const mbemu::model::SoundVelocityProfile svp = mbemu::geo::parse_svp(text, name);
    mbemu::geo::validate_svp(svp, name);
    (void)mbemu::geo::to_layers(svp);
  } catch (const mbemu::model::ConfigError&) {
    // the documented outcome of a bad profile file
  }
  return 0;
}
