#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <GeographicLib/UTMUPS.hpp>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include "src/geo/terrain.hpp"
#include "src/model/config_error.hpp"
#include "tests/test_data.hpp"

using mbemu::geo::load_terrain;
using mbemu::geo::TerrainOptions;

namespace {

std::filesystem::path temp_dir() {
  // Per process: test cases run in parallel, and so may two test runs on one machine.
  auto d = std::filesystem::temp_directory_path() / ("mbemu_test_geo-" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

// Writes a one-band Float32 raster with a geotransform and an EPSG CRS through GDAL.
void write_raster(const std::string& driver, const std::string& path, int width, int height,
                  const double gt[6], int epsg, const std::vector<float>& values, double nodata) {
  GDALAllRegister();
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  GDALDataset* ds = mem->Create("", width, height, 1, GDT_Float32, nullptr);
  ds->SetGeoTransform(const_cast<double*>(gt));
  OGRSpatialReference srs;
  srs.importFromEPSG(epsg);
  ds->SetSpatialRef(&srs);
  GDALRasterBand* b = ds->GetRasterBand(1);
  b->SetNoDataValue(nodata);
  REQUIRE(b->RasterIO(GF_Write, 0, 0, width, height, const_cast<float*>(values.data()), width,
                      height, GDT_Float32, 0, 0) == CE_None);
  GDALDriver* out = GetGDALDriverManager()->GetDriverByName(driver.c_str());
  REQUIRE(out != nullptr);
  GDALDataset* copy = out->CreateCopy(path.c_str(), ds, FALSE, nullptr, nullptr, nullptr);
  REQUIRE(copy != nullptr);
  GDALClose(copy);
  GDALClose(ds);
}

}  // namespace

TEST_CASE("A projected GeoTIFF keeps its CRS: rows flip to run north, elevation becomes depth", "[geo]") {
  // 4 columns x 3 rows, 10 m cells, UTM 31N, top-left corner (500000 E, 6000030 N).
  const double gt[6] = {500000.0, 10.0, 0.0, 6000030.0, 0.0, -10.0};
  std::vector<float> elev(12);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) elev[static_cast<std::size_t>(r * 4 + c)] = -100.0F - static_cast<float>(10 * r + c);
  elev[5] = -9999.0F;  // row 1, column 1: no-data
  const std::string path = (temp_dir() / "utm.tif").string();
  write_raster("GTiff", path, 4, 3, gt, 32631, elev, -9999.0);

  const auto t = load_terrain(path);
  const auto& f = t.height_field();
  REQUIRE(f.rows() == 3);
  REQUIRE(f.cols() == 4);
  CHECK(f.cell_m() == 10.0);
  // Node centres: southern row (raster row 2) at northing 6000005, first column at easting 500005.
  CHECK(f.x0_m() == Approx(6000005.0));
  CHECK(f.y0_m() == Approx(500005.0));
  CHECK(f.node(0, 0) == Approx(120.0F));  // raster row 2, column 0
  CHECK(f.node(2, 3) == Approx(103.0F));  // raster row 0, column 3
  CHECK(std::isnan(f.node(1, 1)));        // the no-data node is a hole
  // The projection is the raster's own: compare with GeographicLib's UTM.
  double lat = 0.0, lon = 0.0;
  GeographicLib::UTMUPS::Reverse(31, true, 500015.0, 6000015.0, lat, lon);
  const Eigen::Vector2d g = t.to_grid(lat, lon);
  CHECK(g.x() == Approx(6000015.0).margin(1e-3));
  CHECK(g.y() == Approx(500015.0).margin(1e-3));
  const Eigen::Vector2d back = t.to_geo(6000015.0, 500015.0);
  CHECK(back.x() == Approx(lat).margin(1e-9));
  CHECK(back.y() == Approx(lon).margin(1e-9));
  // On the central meridian of the zone (3 E) grid north is true north.
  CHECK(t.convergence_deg(6000015.0, 500015.0) == Approx(0.0).margin(1e-3));

  TerrainOptions depth_positive;
  depth_positive.depth_positive = true;
  CHECK(load_terrain(path, depth_positive).height_field().node(0, 0) == Approx(-120.0F));
}

TEST_CASE("An ESRI ASCII grid with a .prj loads, with its NODATA cells as holes", "[geo]") {
  const auto dir = temp_dir();
  const std::string path = (dir / "grid.asc").string();
  {
    std::ofstream asc(path);
    asc << "ncols 3\nnrows 2\nxllcorner 400000\nyllcorner 5000000\ncellsize 5\nNODATA_value -32767\n"
        << "-10 -11 -12\n-13 -32767 -15\n";
    OGRSpatialReference srs;
    srs.importFromEPSG(32633);
    char* wkt = nullptr;
    srs.exportToWkt(&wkt);
    std::ofstream prj((dir / "grid.prj").string());
    prj << wkt;
    CPLFree(wkt);
  }
  const auto t = load_terrain(path);
  const auto& f = t.height_field();
  REQUIRE(f.rows() == 2);
  REQUIRE(f.cols() == 3);
  CHECK(f.node(1, 0) == Approx(10.0F));  // the first text row is the northern one
  CHECK(f.node(0, 2) == Approx(15.0F));
  CHECK(std::isnan(f.node(0, 1)));
  CHECK(f.x0_m() == Approx(5000002.5));
  CHECK(f.y0_m() == Approx(400002.5));
}

TEST_CASE("A geographic grid is resampled to metres about its centre, preserving the surface", "[geo]") {
  // Elevation linear in latitude and longitude: bilinear interpolation of the source reproduces it
  // exactly, so the resampled grid must reproduce it wherever it is sampled (up to the mapping's
  // curvature within one target cell).
  const int w = 60, h = 40;
  const double lon_w = -10.0, lat_n = 50.0, d_deg = 1.0 / 60.0;  // 1' cells
  const double gt[6] = {lon_w, d_deg, 0.0, lat_n, 0.0, -d_deg};
  auto elevation = [&](double lat, double lon) { return -2000.0 - 300.0 * (lat - 49.6) - 100.0 * (lon + 9.5); };
  std::vector<float> v(static_cast<std::size_t>(w * h));
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
      v[static_cast<std::size_t>(r * w + c)] =
          static_cast<float>(elevation(lat_n - (r + 0.5) * d_deg, lon_w + (c + 0.5) * d_deg));
  const std::string path = (temp_dir() / "geo.tif").string();
  write_raster("GTiff", path, w, h, gt, 4326, v, -99999.0);

  const auto t = load_terrain(path);
  const auto& f = t.height_field();
  const double lat_c = lat_n - 0.5 * h * d_deg;
  const double lon_c = lon_w + 0.5 * w * d_deg;
  const Eigen::Vector2d centre = t.to_grid(lat_c, lon_c);
  CHECK(centre.x() == Approx(0.0).margin(1e-6));
  CHECK(centre.y() == Approx(0.0).margin(1e-6));
  // The default cell is the smaller extent of a source cell: 1' of longitude at ~49.7 N.
  CHECK(f.cell_m() == Approx(1852.0 * std::cos(lat_c * M_PI / 180.0)).epsilon(0.01));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ulat(lat_n - (h - 2) * d_deg, lat_n - 2 * d_deg);
  std::uniform_real_distribution<double> ulon(lon_w + 2 * d_deg, lon_w + (w - 2) * d_deg);
  int compared = 0;
  for (int k = 0; k < 200; ++k) {
    const double lat = ulat(rng), lon = ulon(rng);
    const Eigen::Vector2d g = t.to_grid(lat, lon);
    const double depth = f.depth_at(g.x(), g.y());
    if (std::isnan(depth)) continue;
    CHECK(depth == Approx(-elevation(lat, lon)).margin(0.05));
    ++compared;
  }
  CHECK(compared > 150);
  // Round trip of the mapping.
  const Eigen::Vector2d geo = t.to_geo(1234.5, -2345.6);
  const Eigen::Vector2d grid = t.to_grid(geo.x(), geo.y());
  CHECK(grid.x() == Approx(1234.5).margin(1e-6));
  CHECK(grid.y() == Approx(-2345.6).margin(1e-6));
}

TEST_CASE("A netCDF grid loads where GDAL has the netCDF driver", "[geo]") {
  GDALAllRegister();
  if (GetGDALDriverManager()->GetDriverByName("netCDF") == nullptr) {
    MBEMU_SKIP("this GDAL has no netCDF driver");
  }
  const double gt[6] = {300000.0, 20.0, 0.0, 4000060.0, 0.0, -20.0};
  std::vector<float> elev = {-50, -51, -52, -53, -54, -55};
  const std::string path = (temp_dir() / "grid.nc").string();
  write_raster("netCDF", path, 3, 2, gt, 32610, elev, -99999.0);
  const auto t = load_terrain(path);
  REQUIRE(t.height_field().rows() == 2);
  REQUIRE(t.height_field().cols() == 3);
  CHECK(t.height_field().cell_m() == Approx(20.0));
  // The northern raster row holds -50 .. -52: depth 50 .. 52 at row index 1.
  CHECK(t.height_field().node(1, 0) == Approx(50.0F));
  CHECK(t.height_field().node(0, 2) == Approx(55.0F));
}

TEST_CASE("The real NAVO BAG loads with its holes, extent and UTM zone 2N georeference", "[geo]") {
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  const auto t = load_terrain(bag.string());
  const auto& f = t.height_field();
  // gdalinfo: Size is 1707, 1478; pixel 2 m; elevation -52.957 .. -50.987; no-data 1e6.
  REQUIRE(f.cols() == 1707);
  REQUIRE(f.rows() == 1478);
  CHECK(f.cell_m() == 2.0);
  float lo = 1e9F, hi = -1e9F;
  std::size_t valid = 0;
  for (float d : f.nodes()) {
    if (std::isnan(d)) continue;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    ++valid;
  }
  CHECK(lo == Approx(50.987).margin(0.01));
  CHECK(hi == Approx(52.957).margin(0.01));
  const double valid_fraction = static_cast<double>(valid) / static_cast<double>(f.nodes().size());
  CHECK(valid_fraction == Approx(0.46).margin(0.03));  // SOURCE.md: only 46 % of cells valid
  // gdalinfo: Center (621859.873, 7245026.912) = 168d23'7.33"W, 65d18'19.72"N.
  const Eigen::Vector2d c = t.to_grid(65.0 + 18.0 / 60 + 19.72 / 3600, -(168.0 + 23.0 / 60 + 7.33 / 3600));
  CHECK(c.x() == Approx(7245026.912).margin(1.0));
  CHECK(c.y() == Approx(621859.873).margin(1.0));
}

TEST_CASE("The real Hawaii relief grid (geographic) resamples to a metric grid with land and deep sea", "[geo]") {
  MBEMU_REQUIRE_DATA(tif, "terrain/hawaii.tif");
  const auto t = load_terrain(tif.string());
  const auto& f = t.height_field();
  // 299 x 209 cells of 2' (about 3.4 km east at 20.5 N, 3.7 km north): a grid of ~1000 x 800 km.
  CHECK(f.cell_m() == Approx(3700.0 * std::cos(20.5 * M_PI / 180.0)).epsilon(0.02));
  CHECK(static_cast<double>(f.rows()) * f.cell_m() == Approx(209 * 3704.0).epsilon(0.03));
  float lo = 1e9F, hi = -1e9F;
  for (float d : f.nodes()) {
    if (std::isnan(d)) continue;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  CHECK(hi > 5500.0F);   // source minimum elevation -6134 m
  CHECK(hi <= 6134.5F);
  CHECK(lo < -1000.0F);  // Mauna Kea / Mauna Loa summits are land (negative depth)
  // Mauna Loa (19.475 N, 155.608 W) stands well above the sea in the grid.
  const Eigen::Vector2d ml = t.to_grid(19.475, -155.608);
  CHECK(f.depth_at(ml.x(), ml.y()) < -1000.0);
  // Deep water north-east of the islands (23 N, 154 W is beyond the grid; use 22.5 N 155 W).
  const Eigen::Vector2d deep = t.to_grid(22.5, -155.0);
  CHECK(f.depth_at(deep.x(), deep.y()) > 3000.0);
}

TEST_CASE("Unreadable terrain files stop with a message naming the file", "[geo]") {
  const std::string missing = "/nonexistent/terrain.tif";
  try {
    (void)load_terrain(missing);
    FAIL("no error");
  } catch (const mbemu::model::ConfigError& e) {
    CHECK(std::string(e.what()).find(missing) != std::string::npos);
  }
  const std::string text = (temp_dir() / "not_a_raster.tif").string();
  std::ofstream(text) << "hello";
  CHECK_THROWS_AS(load_terrain(text), mbemu::model::ConfigError);
}
