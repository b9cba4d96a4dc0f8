#pragma once
// The simulation configuration file (config/sim-example.yaml documents every key): which sonar
// preset, its installation, the water, the error models and the seed. Units in every key name.
// Loading throws model::ConfigError with file, line and key; unknown keys are errors.
// Plain value types; the functions are reentrant (no shared state).

#include <string>

#include "src/sim/scene_objects.hpp"
#include "src/sim/sonar.hpp"

namespace mbemu::sim {

struct SimulationConfig {
  std::string file;         ///< where it was read from
  std::string preset_file;  ///< the preset file used
  SonarConfig sonar;
  SceneConfig scene;        ///< objects on the seabed (`scene.objects`, scene_objects.hpp)
};

/// Reads a simulation config; the preset named by `sonar:` is looked up next to the file
/// (<dir>/sonars/<name>.yaml, <dir>/../config/sonars) and in the source tree's config/.
[[nodiscard]] SimulationConfig load_simulation_config(const std::string& path);
/// Parses config text; `name` stands for the file in messages, `base_dir` is where relative
/// preset paths and names are looked up first.
[[nodiscard]] SimulationConfig parse_simulation_config(const std::string& text,
                                                       const std::string& name,
                                                       const std::string& base_dir);
/// Parses just an `errors:` map given as YAML text (the daemon's configuration reuses it).
[[nodiscard]] ErrorConfig parse_error_config(const std::string& text, const std::string& name);
/// Parses just an `installation:` map given as YAML text, defaults from the preset.
[[nodiscard]] model::Installation parse_installation(const std::string& text,
                                                     const std::string& name,
                                                     const SonarPreset& preset);

}  // namespace mbemu::sim
