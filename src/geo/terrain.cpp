#include "src/geo/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <vector>

#include <GeographicLib/TransverseMercator.hpp>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include "src/model/config_error.hpp"

namespace mbemu::geo {

// The mapping between WGS 84 and a terrain's grid frame (x north, y east, metres).
// Two kinds: the raster's own projected CRS (through OGR, serialised by a mutex because OGR
// transformations are not thread safe), or a transverse Mercator centred on a point (GeographicLib,
// thread safe), used for geographic rasters and synthetic terrains.
class Projection {
 public:
  virtual ~Projection() = default;
  [[nodiscard]] virtual Eigen::Vector2d to_grid(double lat_deg, double lon_deg) const noexcept = 0;
  [[nodiscard]] virtual Eigen::Vector2d to_geo(double x_north_m, double y_east_m) const noexcept = 0;
};

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Transverse Mercator (scale 1 on the central meridian) with its origin at (lat0, lon0).
class LocalTransverseMercator final : public Projection {
 public:
  LocalTransverseMercator(double lat0_deg, double lon0_deg)
      : tm_(GeographicLib::Constants::WGS84_a(), GeographicLib::Constants::WGS84_f(), 1.0),
        lon0_deg_(lon0_deg) {
    double e = 0.0;
    tm_.Forward(lon0_deg_, lat0_deg, lon0_deg_, e, y0_north_m_);
  }
  Eigen::Vector2d to_grid(double lat_deg, double lon_deg) const noexcept override {
    double e = 0.0;
    double n = 0.0;
    tm_.Forward(lon0_deg_, lat_deg, lon_deg, e, n);
    return {n - y0_north_m_, e};
  }
  Eigen::Vector2d to_geo(double x_north_m, double y_east_m) const noexcept override {
    double lat = 0.0;
    double lon = 0.0;
    tm_.Reverse(lon0_deg_, y_east_m, x_north_m + y0_north_m_, lat, lon);
    return {lat, lon};
  }

 private:
  GeographicLib::TransverseMercator tm_;
  double lon0_deg_;
  double y0_north_m_ = 0.0;
};

// A projected CRS in metres, through OGR (PROJ).
class OgrProjection final : public Projection {
 public:
  explicit OgrProjection(const OGRSpatialReference& crs) {
    OGRSpatialReference wgs84;
    wgs84.SetWellKnownGeogCS("WGS84");
    wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);  // lon, lat
    OGRSpatialReference grid(crs);
    grid.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);  // easting, northing
    forward_.reset(OGRCreateCoordinateTransformation(&wgs84, &grid));
    reverse_.reset(OGRCreateCoordinateTransformation(&grid, &wgs84));
  }
  [[nodiscard]] bool ok() const noexcept { return forward_ && reverse_; }
  Eigen::Vector2d to_grid(double lat_deg, double lon_deg) const noexcept override {
    double x = lon_deg;
    double y = lat_deg;
    std::lock_guard lock(mutex_);
    if (!forward_->Transform(1, &x, &y)) return {kNaN, kNaN};
    return {y, x};
  }
  Eigen::Vector2d to_geo(double x_north_m, double y_east_m) const noexcept override {
    double x = y_east_m;
    double y = x_north_m;
    std::lock_guard lock(mutex_);
    if (!reverse_->Transform(1, &x, &y)) return {kNaN, kNaN};
    return {y, x};
  }

 private:
  struct Deleter {
    void operator()(OGRCoordinateTransformation* t) const { OGRCoordinateTransformation::DestroyCT(t); }
  };
  std::unique_ptr<OGRCoordinateTransformation, Deleter> forward_;
  std::unique_ptr<OGRCoordinateTransformation, Deleter> reverse_;
  mutable std::mutex mutex_;
};

// Bilinear sample of a raster (row 0 at the top) at fractional pixel-centre coordinates
// (col_f, row_f); NaN where any of the four nodes is no-data or the point is outside.
double sample_raster(const std::vector<float>& values, std::size_t width, std::size_t height,
                     double col_f, double row_f) noexcept {
  if (!(col_f >= 0.0) || !(row_f >= 0.0)) return kNaN;
  const double wmax = static_cast<double>(width - 1);
  const double hmax = static_cast<double>(height - 1);
  if (col_f > wmax || row_f > hmax) return kNaN;
  std::size_t c = static_cast<std::size_t>(col_f);
  std::size_t r = static_cast<std::size_t>(row_f);
  if (c >= width - 1 && width > 1) c = width - 2;
  if (r >= height - 1 && height > 1) r = height - 2;
  const double u = col_f - static_cast<double>(c);
  const double v = row_f - static_cast<double>(r);
  const std::size_t c1 = std::min(c + 1, width - 1);
  const std::size_t r1 = std::min(r + 1, height - 1);
  const double a = values[r * width + c];
  const double b = values[r * width + c1];
  const double d = values[r1 * width + c];
  const double e = values[r1 * width + c1];
  return (1 - v) * ((1 - u) * a + u * b) + v * ((1 - u) * d + u * e);
}

std::string depth_range_text(const std::vector<float>& depth_m) {
  float lo = std::numeric_limits<float>::infinity();
  float hi = -lo;
  std::size_t valid = 0;
  for (float d : depth_m) {
    if (std::isnan(d)) continue;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    ++valid;
  }
  std::ostringstream os;
  if (valid == 0) {
    os << "no valid nodes";
  } else {
    os << "depth " << lo << " to " << hi << " m, " << (100.0 * static_cast<double>(valid) /
                                                       static_cast<double>(depth_m.size()))
       << " % valid";
  }
  return os.str();
}

}  // namespace

Terrain::Terrain(std::shared_ptr<const core::HeightField> field,
                 std::shared_ptr<const Projection> proj, std::string description)
    : field_(std::move(field)), proj_(std::move(proj)), description_(std::move(description)) {}

Eigen::Vector2d Terrain::to_grid(double lat_deg, double lon_deg) const noexcept {
  return proj_->to_grid(lat_deg, lon_deg);
}

Eigen::Vector2d Terrain::to_geo(double x_north_m, double y_east_m) const noexcept {
  return proj_->to_geo(x_north_m, y_east_m);
}

// Convergence from two nearby points: the grid direction of true north.
double Terrain::convergence_deg(double x_north_m, double y_east_m) const noexcept {
  const Eigen::Vector2d g = proj_->to_geo(x_north_m, y_east_m);
  const Eigen::Vector2d north = proj_->to_grid(g.x() + 1e-4, g.y());
  const Eigen::Vector2d here = proj_->to_grid(g.x(), g.y());
  const double grid_azimuth_of_true_north_deg =
      std::atan2(north.y() - here.y(), north.x() - here.x()) * 180.0 / M_PI;
  return -grid_azimuth_of_true_north_deg;
}

Terrain load_terrain(const std::string& path, const TerrainOptions& options) {
  using model::ConfigError;
  GDALAllRegister();
  CPLPushErrorHandler(CPLQuietErrorHandler);
  GDALDatasetUniquePtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  CPLPopErrorHandler();
  if (!ds) throw ConfigError(path, 0, "", "cannot open as a raster: " + std::string(CPLGetLastErrorMsg()));
  if (options.band < 1 || options.band > ds->GetRasterCount())
    throw ConfigError(path, 0, "band", "the raster has " + std::to_string(ds->GetRasterCount()) +
                                           " band(s), band " + std::to_string(options.band) + " asked");
  double gt[6];
  if (ds->GetGeoTransform(gt) != CE_None)
    throw ConfigError(path, 0, "", "the raster has no geotransform (not geo-referenced)");
  if (gt[2] != 0.0 || gt[4] != 0.0)
    throw ConfigError(path, 0, "", "rotated rasters are not supported (geotransform has rotation terms)");
  const OGRSpatialReference* crs = ds->GetSpatialRef();
  if (crs == nullptr || crs->IsEmpty())
    throw ConfigError(path, 0, "", "the raster has no coordinate reference system");
  const std::size_t width = static_cast<std::size_t>(ds->GetRasterXSize());
  const std::size_t height = static_cast<std::size_t>(ds->GetRasterYSize());
  if (width < 2 || height < 2) throw ConfigError(path, 0, "", "the raster needs at least 2 x 2 cells");

  // Read the band as float, no-data and non-finite values become NaN, elevation becomes depth.
  GDALRasterBand* band = ds->GetRasterBand(options.band);
  std::vector<float> raw(width * height);
  if (band->RasterIO(GF_Read, 0, 0, static_cast<int>(width), static_cast<int>(height), raw.data(),
                     static_cast<int>(width), static_cast<int>(height), GDT_Float32, 0, 0) != CE_None)
    throw ConfigError(path, 0, "", "reading the raster failed: " + std::string(CPLGetLastErrorMsg()));
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  const float sign = options.depth_positive ? 1.0F : -1.0F;
  for (float& v : raw) {
    const bool missing = !std::isfinite(v) ||
                         (has_nodata != 0 && (static_cast<double>(v) == nodata ||
                                              std::fabs(static_cast<double>(v) - nodata) <=
                                                  1e-6 * std::fabs(nodata)));
    v = missing ? std::numeric_limits<float>::quiet_NaN() : sign * v;
  }

  std::ostringstream desc;
  desc << path << " (" << ds->GetDriver()->GetDescription() << ", " << width << " x " << height;

  if (crs->IsProjected()) {
    const double unit_m = crs->GetLinearUnits();
    auto proj = std::make_shared<OgrProjection>(*crs);
    if (!proj->ok()) throw ConfigError(path, 0, "", "cannot transform its CRS to WGS 84");
    const double dx_m = gt[1] * unit_m;
    const double dy_m = -gt[5] * unit_m;  // north-up rasters have gt[5] < 0
    if (dy_m <= 0.0 || dx_m <= 0.0)
      throw ConfigError(path, 0, "", "only north-up rasters with positive cell sizes are supported");
    if (std::fabs(dx_m - dy_m) > 1e-6 * dx_m || unit_m != 1.0)
      throw ConfigError(path, 0, "", "projected rasters need square cells in metres");
    // Node (i, j) of the height field: i counts rows northward from the southern-most row.
    const std::size_t rows = height;
    const std::size_t cols = width;
    std::vector<float> depth(rows * cols);
    for (std::size_t r = 0; r < height; ++r)
      std::copy_n(raw.begin() + static_cast<std::ptrdiff_t>(r * width), width,
                  depth.begin() + static_cast<std::ptrdiff_t>((rows - 1 - r) * cols));
    const double x0 = gt[3] + (static_cast<double>(height) - 0.5) * gt[5];  // southern node centre
    const double y0 = gt[0] + 0.5 * gt[1];
    desc << " cells of " << dx_m << " m, " << (crs->GetName() ? crs->GetName() : "projected") << ", "
         << depth_range_text(depth) << ")";
    auto field = std::make_shared<core::HeightField>(rows, cols, x0, y0, dx_m, std::move(depth));
    return Terrain(std::move(field), std::move(proj), desc.str());
  }

  if (!crs->IsGeographic()) throw ConfigError(path, 0, "", "the CRS is neither projected nor geographic");
  // Geographic grid: resample once onto a metric grid. Method: a transverse Mercator (scale 1 on
  // the central meridian) centred on the raster's centre; target nodes every cell_m metres
  // (default: the smaller of the source cell's north and east extents at the centre latitude);
  // each node's depth is the bilinear interpolation of the four surrounding source nodes in
  // longitude/latitude; a node whose four source nodes are not all valid is a hole.
  OGRSpatialReference wgs84;
  wgs84.SetWellKnownGeogCS("WGS84");
  if (!crs->IsSameGeogCS(&wgs84))
    desc << ", datum treated as WGS 84";
  const double lon_c = gt[0] + 0.5 * static_cast<double>(width) * gt[1];
  const double lat_c = gt[3] + 0.5 * static_cast<double>(height) * gt[5];
  auto proj = std::make_shared<LocalTransverseMercator>(lat_c, lon_c);
  const double m_per_deg_lat = 111'132.0;
  const double cell_m = options.cell_m > 0.0
                            ? options.cell_m
                            : std::min(std::fabs(gt[5]) * m_per_deg_lat,
                                       std::fabs(gt[1]) * m_per_deg_lat * std::cos(lat_c * M_PI / 180.0));
  // Extent in the local frame from the raster's corner and edge-midpoint node centres.
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  const double lon_w = gt[0] + 0.5 * gt[1];
  const double lon_e = gt[0] + (static_cast<double>(width) - 0.5) * gt[1];
  const double lat_n = gt[3] + 0.5 * gt[5];
  const double lat_s = gt[3] + (static_cast<double>(height) - 0.5) * gt[5];
  for (int k = 0; k <= 8; ++k) {
    const double f = k / 8.0;
    for (const auto& [la, lo] : {std::pair{lat_n, lon_w + f * (lon_e - lon_w)},
                                 std::pair{lat_s, lon_w + f * (lon_e - lon_w)},
                                 std::pair{lat_s + f * (lat_n - lat_s), lon_w},
                                 std::pair{lat_s + f * (lat_n - lat_s), lon_e}}) {
      const Eigen::Vector2d g = proj->to_grid(la, lo);
      xmin = std::min(xmin, g.x());
      xmax = std::max(xmax, g.x());
      ymin = std::min(ymin, g.y());
      ymax = std::max(ymax, g.y());
    }
  }
  const std::size_t rows = static_cast<std::size_t>(std::floor((xmax - xmin) / cell_m)) + 1;
  const std::size_t cols = static_cast<std::size_t>(std::floor((ymax - ymin) / cell_m)) + 1;
  if (rows * cols > 400'000'000ULL)
    throw ConfigError(path, 0, "cell_m", "the resampled grid would exceed 4e8 nodes; choose a larger cell");
  std::vector<float> depth(rows * cols);
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::size_t j = 0; j < cols; ++j) {
      const Eigen::Vector2d g = proj->to_geo(xmin + static_cast<double>(i) * cell_m,
                                             ymin + static_cast<double>(j) * cell_m);
      const double col_f = (g.y() - gt[0]) / gt[1] - 0.5;
      const double row_f = (g.x() - gt[3]) / gt[5] - 0.5;
      depth[i * cols + j] = static_cast<float>(sample_raster(raw, width, height, col_f, row_f));
    }
  }
  desc << " geographic cells resampled to " << cell_m << " m transverse Mercator about ("
       << lat_c << ", " << lon_c << "), " << depth_range_text(depth) << ")";
  auto field = std::make_shared<core::HeightField>(rows, cols, xmin, ymin, cell_m, std::move(depth));
  return Terrain(std::move(field), std::move(proj), desc.str());
}

Terrain place_terrain(std::shared_ptr<const core::HeightField> field, double lat0_deg,
                      double lon0_deg, std::string description) {
  return Terrain(std::move(field), std::make_shared<LocalTransverseMercator>(lat0_deg, lon0_deg),
                 std::move(description));
}

}  // namespace mbemu::geo
