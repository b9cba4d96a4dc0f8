#pragma once
// Helpers of the configuration tests (tests only).

#include <catch2/catch.hpp>

#include <string>

#include "src/daemon/config.hpp"
#include "src/model/config_error.hpp"

namespace mbemu::test {

/// The ConfigError that parse_config raises for `text` read as `file_name`; the test fails
/// when the configuration is accepted.
inline model::ConfigError config_rejection(const std::string& text, const std::string& file_name) {
  try {
    (void)daemon::parse_config(text, file_name, "/etc/mbemu");
  } catch (const model::ConfigError& e) {
    return e;
  }
  FAIL("the configuration was accepted:\n" << text);
  return model::ConfigError("", 0, "", "");
}

}  // namespace mbemu::test
