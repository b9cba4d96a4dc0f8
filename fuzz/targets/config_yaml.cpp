// The daemon's YAML configuration (src/daemon/config.cpp): parse_config on any text. Bad text
// throws model::ConfigError (file, line, key); any other exception escaping is a finding.

#include "fuzz/fuzz_input.hpp"
#include "src/daemon/config.hpp"
#include "src/model/config_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(mbemu::fuzz::text_of(data, size));
  try {
    (void)mbemu::daemon::parse_config(text, "fuzz.yaml", "");
  } catch (const mbemu::model::ConfigError&) {
    // the documented outcome of bad configuration text
  }
  return 0;
}
