#pragma once
// Sound velocity profile files: CSV "depth_m,speed_m_s" (a header line, '#' comments),
// Kongsberg .asvp, CARIS .svp (first section). Validation with file and line in every message:
// strictly increasing depth, speed 1300-1800 m/s, at least two points, no NaN.

#include <string>

#include "src/core/svp_layers.hpp"
#include "src/model/svp.hpp"

namespace mbemu::geo {

/// Reads a profile; the format is chosen by extension (.asvp, .svp, else CSV) and content.
/// Throws model::ConfigError (file, line, field) on bad input.
[[nodiscard]] model::SoundVelocityProfile load_svp(const std::string& path);
/// Parses profile text as load_svp does; `name` is used in messages.
[[nodiscard]] model::SoundVelocityProfile parse_svp(const std::string& text, const std::string& name);
/// Checks a profile; throws model::ConfigError naming `name` and the 1-based point index.
void validate_svp(const model::SoundVelocityProfile& svp, const std::string& name);
/// The ray engine's layer model of a profile.
[[nodiscard]] core::SvpLayers to_layers(const model::SoundVelocityProfile& svp);

}  // namespace mbemu::geo
