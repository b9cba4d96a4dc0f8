#pragma once
// Geo-referenced seafloor terrain: a core::HeightField (depth, positive down, in a local metric
// grid frame x north / y east) plus the mapping between that frame and WGS 84.
// Projected rasters (metres) keep their CRS: grid x/y are northing/easting. Geographic rasters
// are resampled once onto a metric grid in a transverse Mercator projection centred on the
// raster's centre, so x/y are metres north/east of the centre (see terrain.cpp for the method).
// Immutable after loading: thread safe to share.

#include <memory>
#include <string>

#include <Eigen/Core>

#include "src/core/height_field.hpp"

namespace mbemu::geo {

struct TerrainOptions {
  bool depth_positive = false;  ///< the raster holds depth (positive down) instead of elevation
  double cell_m = 0.0;          ///< target cell of a resampled geographic grid; 0 = automatic
  int band = 1;                 ///< raster band (BAG: 1 = elevation)
};

class Projection;  // WGS 84 <-> grid frame, defined in terrain.cpp

class Terrain {
 public:
  Terrain(std::shared_ptr<const core::HeightField> field, std::shared_ptr<const Projection> proj,
          std::string description);
  [[nodiscard]] const core::HeightField& height_field() const noexcept { return *field_; }
  [[nodiscard]] std::shared_ptr<const core::HeightField> shared_height_field() const noexcept {
    return field_;
  }
  /// WGS 84 latitude/longitude (degrees) to the grid frame (x north, y east, m).
  [[nodiscard]] Eigen::Vector2d to_grid(double lat_deg, double lon_deg) const noexcept;
  /// Grid frame to WGS 84 (degrees): returns (lat_deg, lon_deg).
  [[nodiscard]] Eigen::Vector2d to_geo(double x_north_m, double y_east_m) const noexcept;
  /// Grid-north convergence at a grid point: true heading = grid heading + convergence (deg).
  [[nodiscard]] double convergence_deg(double x_north_m, double y_east_m) const noexcept;
  /// Path, format, CRS, size, depth range: one line for logs.
  [[nodiscard]] const std::string& description() const noexcept { return description_; }

 private:
  std::shared_ptr<const core::HeightField> field_;
  std::shared_ptr<const Projection> proj_;
  std::string description_;
};

/// Loads any GDAL raster (GeoTIFF, BAG, ESRI ASCII grid, netCDF/GMT grid). No-data becomes NaN
/// (holes). Throws model::ConfigError naming the file on an unreadable file or unusable CRS.
[[nodiscard]] Terrain load_terrain(const std::string& path, const TerrainOptions& options = {});

/// Places a synthetic height field on the Earth: its grid origin (x0, y0) refers to a transverse
/// Mercator frame whose (0, 0) is at (lat0_deg, lon0_deg).
[[nodiscard]] Terrain place_terrain(std::shared_ptr<const core::HeightField> field,
                                    double lat0_deg, double lon0_deg, std::string description);

}  // namespace mbemu::geo
