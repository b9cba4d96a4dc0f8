// mbemu trace: traces rays from a CSV file against a terrain raster through an SVP.
// Rays: header id,x0,y0,z0,dx,dy,dz — x northing, y easting in the raster's projected CRS (for a
// geographic raster: metres north and east of its centre), z depth (m, down); (dx,dy,dz) a
// north-east-down direction, normalised here, dz > 0.
// Output: id,hit,x,y,z,t_oneway_s,path_m,theta_deg; empty fields where hit = 0. With
// --objects FILE.yaml (a file with a scene.objects section, docs/objects.md) the objects are
// placed on the terrain and traced with it (core::SceneTracer), and a column `object` names the
// object each ray struck (empty for the seabed).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "src/core/tracer.hpp"
#include "src/core/tracer_factory.hpp"
#include "src/geo/svp_file.hpp"
#include "src/geo/terrain.hpp"
#include "src/model/config_error.hpp"
#include "src/sim/scene_objects.hpp"
#include "tools/cli.hpp"

namespace mbemu::tools {
namespace {

struct RayRow {
  std::string id;
  core::RayLaunch launch;
};

std::vector<RayRow> read_rays(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw model::ConfigError(path, 0, "", "cannot open the rays file");
  std::vector<RayRow> rows;
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  static const char* const kColumns[] = {"id", "x0", "y0", "z0", "dx", "dy", "dz"};
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    if (!header_seen) {
      header_seen = true;
      if (f.size() != 7) throw model::ConfigError(path, line_no, "", "header must be id,x0,y0,z0,dx,dy,dz");
      for (std::size_t k = 0; k < 7; ++k)
        if (f[k] != kColumns[k])
          throw model::ConfigError(path, line_no, f[k], std::string("header column ") + std::to_string(k + 1) +
                                                            " must be '" + kColumns[k] + "'");
      continue;
    }
    if (f.size() != 7)
      throw model::ConfigError(path, line_no, "", "expected 7 fields, found " + std::to_string(f.size()));
    double v[6];
    for (std::size_t k = 0; k < 6; ++k) {
      char* end = nullptr;
      v[k] = std::strtod(f[k + 1].c_str(), &end);
      if (f[k + 1].empty() || end != f[k + 1].c_str() + f[k + 1].size() || !std::isfinite(v[k]))
        throw model::ConfigError(path, line_no, kColumns[k + 1], "'" + f[k + 1] + "' is not a finite number");
    }
    const Eigen::Vector3d dir(v[3], v[4], v[5]);
    if (!(v[5] > 0.0)) throw model::ConfigError(path, line_no, "dz", "the ray must point down (dz > 0)");
    rows.push_back({f[0], {Eigen::Vector3d(v[0], v[1], v[2]), dir.normalized()}});
  }
  if (!header_seen) throw model::ConfigError(path, 0, "", "the rays file is empty");
  return rows;
}

int run_trace(const Args& args) {
  const std::string method = args.get_or("method", "hasrm");
  if (std::find(core::kTracerMethods.begin(), core::kTracerMethods.end(), method) ==
      core::kTracerMethods.end())
    throw UsageError("--method must be one of " + core::tracer_method_list() + ", not '" +
                     method + "'");
  geo::TerrainOptions opts;
  opts.depth_positive = args.flag("depth-positive");
  const geo::Terrain terrain = geo::load_terrain(*args.get("terrain"), opts);
  const core::SvpLayers svp = geo::to_layers(geo::load_svp(*args.get("svp")));
  const std::vector<RayRow> rays = read_rays(*args.get("rays"));
  std::shared_ptr<const core::Tracer> tracer = core::make_tracer(method, terrain.shared_height_field());
  std::vector<sim::PlacedObject> objects;
  const auto objects_file = args.get("objects");
  if (objects_file) {
    objects = sim::place_all(sim::load_scene_config(*objects_file), terrain);
    tracer = sim::make_scene(tracer, objects);
  }
  std::vector<core::RayLaunch> launches;
  launches.reserve(rays.size());
  for (const RayRow& r : rays) launches.push_back(r.launch);
  std::vector<core::Hit> hits(rays.size());
  core::trace_batch(*tracer, svp, launches, hits,
                    static_cast<unsigned>(args.integer_or("threads", 0)));

  std::ofstream file;
  std::ostream* out = &std::cout;
  if (auto p = args.get("out")) {
    file.open(*p);
    if (!file) throw model::ConfigError(*p, 0, "", "cannot write the output file");
    out = &file;
  }
  *out << "id,hit,x,y,z,t_oneway_s,path_m,theta_deg" << (objects_file ? ",object\n" : "\n");
  char buf[256];
  std::size_t n_hit = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const core::Hit& h = hits[i];
    if (h.ok()) {
      ++n_hit;
      std::snprintf(buf, sizeof buf, "1,%.6f,%.6f,%.6f,%.12g,%.6f,%.9f", h.p_ned.x(), h.p_ned.y(),
                    h.p_ned.z(), h.t_oneway_s, h.path_m, h.theta.rad() * 180.0 / M_PI);
      *out << rays[i].id << ',' << buf;
      if (objects_file)
        *out << ',' << (h.object < objects.size() ? objects[h.object].spec.name : std::string());
      *out << '\n';
    } else {
      *out << rays[i].id << ",0,,,,,," << (objects_file ? ",\n" : "\n");
    }
  }
  std::cerr << "mbemu trace: " << rays.size() << " rays, " << n_hit << " hits (" << tracer->name()
            << ") on " << terrain.description() << '\n';
  return 0;
}

const Registrar kTrace({
    "trace",
    "trace rays (CSV id,x0,y0,z0,dx,dy,dz) to the seabed of a terrain raster through an SVP",
    "",
    {{"terrain", "FILE", "terrain raster (GeoTIFF, BAG, ESRI ASCII, netCDF/GMT)", true},
     {"svp", "FILE", "sound velocity profile (CSV depth_m,speed_m_s; .asvp; CARIS .svp)", true},
     {"rays", "FILE", "rays CSV with header id,x0,y0,z0,dx,dy,dz", true},
     {"method", "NAME", "hasrm (default), dasrm, bvh or embree (if built with Embree)"},
     {"out", "FILE", "output CSV (default: standard output)"},
     {"threads", "N", "worker threads (default: all cores)"},
     {"objects", "FILE", "objects on the seabed: a YAML file with a scene.objects section"},
     {"depth-positive", "", "the raster holds depth (positive down) instead of elevation"}},
    run_trace,
});

}  // namespace
}  // namespace mbemu::tools
