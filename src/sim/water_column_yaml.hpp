#pragma once
// Reading the `water_column:` section (config/schema.md) from YAML, for the simulate
// configuration and the daemon's. yaml-cpp in the interface: include only from .cpp files.
// Throws model::ConfigError with file, line and key path (water_column.<key>); unknown keys are
// errors. Checks against the preset (decimation, ranges) follow in validate_water_column.

#include <string>

#include <yaml-cpp/yaml.h>

#include "src/sim/water_column.hpp"

namespace mbemu::sim {

/// `node` is the section's map (absent or null: the defaults, disabled).
[[nodiscard]] WaterColumnConfig read_water_column(const YAML::Node& node, const std::string& file);

}  // namespace mbemu::sim
