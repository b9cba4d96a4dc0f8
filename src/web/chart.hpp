#pragma once
// The chart and swath pages' geometry, from the loaded terrain: the hillshade (computed once, an
// RGBA PNG of the grid tinted by depth), the ping placed on the grid (ship, swath ends) and the
// true seabed under each sounding (the terrain's depth where the sounding lies).
// Grid frame: x north, y east (m), as geo::Terrain. Image rows run from north (top) to south.
// Thread safety: pure functions over an immutable terrain (thread safe to share).

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "src/geo/terrain.hpp"
#include "src/web/feed.hpp"

namespace mbemu::web {

/// The hillshade and where it lies.
struct Hillshade {
  std::vector<std::uint8_t> png;  ///< RGBA PNG (empty: no terrain)
  std::uint32_t width_px = 0;
  std::uint32_t height_px = 0;
  double north_min_m = 0.0, north_max_m = 0.0;  ///< grid extent the image covers
  double east_min_m = 0.0, east_max_m = 0.0;
  double depth_min_m = 0.0, depth_max_m = 0.0;
};

/// Computes the hillshade of `field`, decimated to at most max_side_px on its longer side
/// (light from the north-west, 45 degrees up; holes transparent).
[[nodiscard]] Hillshade make_hillshade(const core::HeightField& field, std::uint32_t max_side_px);
/// RGBA pixels (width*height*4) to a PNG file's bytes (zlib).
[[nodiscard]] std::vector<std::uint8_t> encode_png_rgba(const std::vector<std::uint8_t>& rgba,
                                                        std::uint32_t width_px,
                                                        std::uint32_t height_px);
/// The hillshade's extent and range (GET /api/chart).
[[nodiscard]] nlohmann::json chart_json(const Hillshade& h);

/// A ping on the chart: the ship and the outermost valid soundings (grid frame, m).
struct TrackPoint {
  double north_m = 0.0, east_m = 0.0;
  double port_north_m = 0.0, port_east_m = 0.0;
  double stbd_north_m = 0.0, stbd_east_m = 0.0;
  bool has_swath = false;
};

/// The ping's JSON (across_m, depth_m, true_depth_m, quality, class per beam) and, when a
/// terrain is given, its track point. true_depth_m is null where the terrain has no depth.
[[nodiscard]] nlohmann::json ping_json(const PingSample& p, const geo::Terrain* terrain,
                                       TrackPoint* track);
[[nodiscard]] nlohmann::json track_point_json(const TrackPoint& t);

}  // namespace mbemu::web
