#include "src/sim/scene_objects.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <set>
#include <stdexcept>

#include <Eigen/Geometry>

#include "src/core/mesh_shapes.hpp"
#include "src/model/config_error.hpp"
#include "src/sim/frames.hpp"
#include "src/sim/yaml_reader.hpp"

namespace mbemu::sim {
namespace {

using detail::YamlMap;
using model::ConfigError;

// Representative levels (dB re 1 m^2 per m^2): metal is strong and specular, concrete and rock
// rough, sediments weaker (sand as the presets' default seabed).
constexpr BackscatterClass kClasses[] = {
    {"steel", -2.0, -12.0, 4.0},  {"concrete", -6.0, -16.0, 8.0}, {"rock", -8.0, -18.0, 15.0},
    {"wood", -12.0, -24.0, 8.0},  {"sand", -15.0, -30.0, 10.0},   {"mud", -22.0, -38.0, 10.0},
};

const std::vector<std::string> kObjectKeys = {
    "name",     "mesh_file", "mesh_up_axis", "scale",       "box_m",      "sphere_radius_m",
    "cylinder_radius_m",     "path_deg",     "path_m",      "max_span_m", "lat_deg",
    "lon_deg",  "x_north_m", "y_east_m",     "heading_deg", "pitch_deg",  "roll_deg",
    "on_seabed", "burial_m", "depth_m",      "backscatter", "visible"};

int node_line(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

/// A sequence of `n` numbers (n = 0: any length) under key.
std::vector<double> numbers(const YAML::Node& entry, const YamlMap& m, const std::string& key,
                            std::size_t n) {
  const YAML::Node s = entry[key];
  if (!s.IsSequence() || (n > 0 && s.size() != n))
    m.fail(key, n > 0 ? "expected a list of " + std::to_string(n) + " numbers" : "expected a list");
  std::vector<double> v;
  for (const YAML::Node& x : s) {
    double d = 0.0;
    try {
      d = x.as<double>();
    } catch (const YAML::Exception&) {
      m.fail(key, "expected numbers");
    }
    if (!std::isfinite(d)) m.fail(key, "expected finite numbers");
    v.push_back(d);
  }
  return v;
}

std::vector<std::array<double, 2>> points(const YAML::Node& entry, const YamlMap& m,
                                          const std::string& key) {
  const YAML::Node s = entry[key];
  if (!s.IsSequence() || s.size() < 2) m.fail(key, "expected a list of at least 2 [a, b] points");
  std::vector<std::array<double, 2>> out;
  for (const YAML::Node& p : s) {
    if (!p.IsSequence() || p.size() != 2) m.fail(key, "each point is a list of 2 numbers");
    try {
      out.push_back({p[0].as<double>(), p[1].as<double>()});
    } catch (const YAML::Exception&) {
      m.fail(key, "expected numbers");
    }
    if (!std::isfinite(out.back()[0]) || !std::isfinite(out.back()[1]))
      m.fail(key, "expected finite numbers");
  }
  return out;
}

double positive(const YamlMap& m, const std::string& key, double fallback) {
  const double v = m.number(key, fallback);
  if (!(v > 0.0)) m.fail(key, "must be > 0");
  return v;
}

ObjectSpec read_object(const YAML::Node& entry, const std::string& file,
                       const std::string& base_dir, std::size_t index) {
  ObjectSpec o;
  o.file = file;
  o.key = "scene.objects[" + std::to_string(index) + "]";
  const YamlMap m(entry, file, o.key);
  o.line = m.line();
  if (!entry.IsMap()) m.fail("", "expected a map of keys");
  o.name = m.text("name", "");
  if (o.name.empty()) m.fail("name", "every object needs a name");

  // Shape: exactly one of the shape keys.
  int shapes = 0;
  for (const char* k : {"mesh_file", "box_m", "sphere_radius_m", "cylinder_radius_m"})
    shapes += m.has(k) ? 1 : 0;
  if (shapes != 1)
    m.fail("", "give exactly one of mesh_file, box_m, sphere_radius_m, cylinder_radius_m");
  if (m.has("mesh_file")) {
    o.shape = ObjectShape::mesh;
    const std::filesystem::path p(m.text("mesh_file", ""));
    o.mesh_file = p.is_absolute() || base_dir.empty()
                      ? p.string()
                      : (std::filesystem::path(base_dir) / p).lexically_normal().string();
    const std::string up = m.text("mesh_up_axis", "z");
    if (up == "z") o.mesh_up_axis = geo::MeshUpAxis::z;
    else if (up == "y") o.mesh_up_axis = geo::MeshUpAxis::y;
    else m.fail("mesh_up_axis", "expected z or y");
    o.scale = positive(m, "scale", 1.0);
  } else if (m.has("box_m")) {
    o.shape = ObjectShape::box;
    const std::vector<double> b = numbers(entry, m, "box_m", 3);
    if (!(b[0] > 0.0 && b[1] > 0.0 && b[2] > 0.0))
      m.fail("box_m", "length, width and height must be > 0");
    o.box_m = {b[0], b[1], b[2]};
  } else if (m.has("sphere_radius_m")) {
    o.shape = ObjectShape::sphere;
    o.radius_m = positive(m, "sphere_radius_m", 1.0);
  } else {
    o.shape = ObjectShape::cylinder;
    o.radius_m = positive(m, "cylinder_radius_m", 1.0);
  }
  for (const char* k : {"mesh_up_axis", "scale"})
    if (m.has(k) && o.shape != ObjectShape::mesh) m.fail(k, "only for a mesh_file object");

  // Position.
  if (o.shape == ObjectShape::cylinder) {
    for (const char* k : {"lat_deg", "lon_deg", "x_north_m", "y_east_m", "heading_deg",
                          "pitch_deg", "roll_deg", "depth_m", "on_seabed"})
      if (m.has(k)) m.fail(k, "a cylinder is placed by path_deg or path_m and lies on the seabed");
    if (m.has("path_deg") == m.has("path_m")) m.fail("", "a cylinder needs path_deg or path_m");
    o.geographic = m.has("path_deg");
    o.path = points(entry, m, o.geographic ? "path_deg" : "path_m");
    o.max_span_m = m.number("max_span_m", 30.0);
    if (o.max_span_m < 0.0) m.fail("max_span_m", "must be >= 0");
  } else {
    for (const char* k : {"path_deg", "path_m", "max_span_m"})
      if (m.has(k)) m.fail(k, "only for a cylinder");
    const bool geo = m.has("lat_deg") || m.has("lon_deg");
    const bool grid = m.has("x_north_m") || m.has("y_east_m");
    if (geo == grid) m.fail("", "give lat_deg and lon_deg, or x_north_m and y_east_m");
    o.geographic = geo;
    if (geo) {
      if (!m.has("lat_deg") || !m.has("lon_deg")) m.fail("", "give both lat_deg and lon_deg");
      o.lat_deg = m.number("lat_deg", 0.0);
      o.lon_deg = m.number("lon_deg", 0.0);
      if (std::abs(o.lat_deg) > 90.0) m.fail("lat_deg", "must be in -90 .. 90");
      if (std::abs(o.lon_deg) > 180.0) m.fail("lon_deg", "must be in -180 .. 180");
    } else {
      if (!m.has("x_north_m") || !m.has("y_east_m")) m.fail("", "give both x_north_m and y_east_m");
      o.x_north_m = m.number("x_north_m", 0.0);
      o.y_east_m = m.number("y_east_m", 0.0);
    }
    o.heading_deg = m.number("heading_deg", 0.0);
    o.pitch_deg = m.number("pitch_deg", 0.0);
    o.roll_deg = m.number("roll_deg", 0.0);
    if (std::abs(o.pitch_deg) > 90.0) m.fail("pitch_deg", "must be in -90 .. 90");
    if (std::abs(o.roll_deg) > 180.0) m.fail("roll_deg", "must be in -180 .. 180");
    if (m.has("depth_m")) {
      if (m.boolean("on_seabed", false)) m.fail("on_seabed", "give on_seabed or depth_m, not both");
      o.on_seabed = false;
      o.depth_m = m.number("depth_m", 0.0);
      if (o.depth_m < 0.0) m.fail("depth_m", "must be >= 0 (below the water surface)");
    } else {
      o.on_seabed = m.boolean("on_seabed", true);
      if (!o.on_seabed) m.fail("on_seabed", "an object not on the seabed needs depth_m");
    }
  }
  o.burial_m = m.number("burial_m", 0.0);
  if (o.burial_m < 0.0) m.fail("burial_m", "must be >= 0");
  if (m.has("burial_m") && !o.on_seabed) m.fail("burial_m", "only for an object on the seabed");
  const std::string bs = m.text("backscatter", "steel");
  o.surface_class = surface_class_of(bs);
  if (o.surface_class == 0) {
    std::string list;
    for (const BackscatterClass& c : kClasses) list += (list.empty() ? "" : ", ") + std::string(c.name);
    m.fail("backscatter", "'" + bs + "' is not one of: " + list);
  }
  o.visible = m.boolean("visible", true);
  m.only(kObjectKeys);
  return o;
}

[[noreturn]] void fail(const ObjectSpec& o, const std::string& key, const std::string& msg) {
  throw ConfigError(o.file, o.line, key.empty() ? o.key : o.key + "." + key, msg);
}

/// Deepest seabed (m) over the north-east box [lo, hi], sampled at half a cell (at most 400
/// samples a side) and at the given points; NaN when every sample is off the grid or in a hole.
double deepest_seabed_m(const core::HeightField& field, const Eigen::Vector2d& lo,
                        const Eigen::Vector2d& hi, std::span<const Eigen::Vector3d> points) {
  double deepest = std::numeric_limits<double>::quiet_NaN();
  auto take = [&](double x, double y) {
    const double z = field.depth_at(x, y);
    if (std::isfinite(z) && !(z <= deepest)) deepest = z;
  };
  const Eigen::Vector2d size = hi - lo;
  const int nx = std::clamp(static_cast<int>(std::ceil(size.x() / (0.5 * field.cell_m()))), 1, 400);
  const int ny = std::clamp(static_cast<int>(std::ceil(size.y() / (0.5 * field.cell_m()))), 1, 400);
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j) take(lo.x() + size.x() * i / nx, lo.y() + size.y() * j / ny);
  for (const Eigen::Vector3d& p : points) take(p.x(), p.y());
  return deepest;
}

Eigen::Vector2d grid_position(const ObjectSpec& o, const geo::Terrain& terrain, double a, double b) {
  return o.geographic ? terrain.to_grid(a, b) : Eigen::Vector2d(a, b);
}

/// The pipeline's axis: stations along the path, its bottom on the seabed's lower envelope.
std::vector<Eigen::Vector3d> pipeline_axis(const ObjectSpec& o, const geo::Terrain& terrain) {
  const core::HeightField& field = terrain.height_field();
  const double step_m = std::min(2.0, 0.5 * field.cell_m());
  std::vector<Eigen::Vector2d> xy;
  std::vector<double> s_m;
  for (std::size_t k = 0; k + 1 < o.path.size(); ++k) {
    const Eigen::Vector2d a = grid_position(o, terrain, o.path[k][0], o.path[k][1]);
    const Eigen::Vector2d b = grid_position(o, terrain, o.path[k + 1][0], o.path[k + 1][1]);
    const double len = (b - a).norm();
    if (!(len > 0.0)) fail(o, o.geographic ? "path_deg" : "path_m", "consecutive points coincide");
    const int n = std::max(1, static_cast<int>(std::ceil(len / step_m)));
    for (int i = k == 0 ? 0 : 1; i <= n; ++i) {
      xy.push_back(a + (b - a) * (static_cast<double>(i) / n));
      s_m.push_back((s_m.empty() ? 0.0 : s_m.back()) + (xy.size() > 1 ? (xy.back() - xy[xy.size() - 2]).norm() : 0.0));
    }
  }
  std::vector<double> z(xy.size());
  for (std::size_t i = 0; i < xy.size(); ++i) {
    z[i] = field.depth_at(xy[i].x(), xy[i].y());
    if (!std::isfinite(z[i]))
      fail(o, o.geographic ? "path_deg" : "path_m",
           "the pipeline leaves the terrain (or crosses a no-data cell) at grid (" +
               std::to_string(xy[i].x()) + ", " + std::to_string(xy[i].y()) + ")");
  }
  // Free spans: rest on the chord between two supports when the seabed between them is deeper.
  std::vector<double> bottom = z;
  for (std::size_t a = 0; a < z.size(); ++a) {
    for (std::size_t c = a + 2; c < z.size() && s_m[c] - s_m[a] <= o.max_span_m; ++c) {
      for (std::size_t i = a + 1; i < c; ++i) {
        const double f = (s_m[i] - s_m[a]) / (s_m[c] - s_m[a]);
        bottom[i] = std::min(bottom[i], z[a] + f * (z[c] - z[a]));
      }
    }
  }
  std::vector<Eigen::Vector3d> axis;
  axis.reserve(xy.size());
  for (std::size_t i = 0; i < xy.size(); ++i)
    axis.emplace_back(xy[i].x(), xy[i].y(), bottom[i] + o.burial_m - o.radius_m);
  return axis;
}

}  // namespace

std::span<const BackscatterClass> backscatter_classes() noexcept { return kClasses; }

BackscatterClass surface_backscatter(std::uint16_t surface_class, const SonarPreset& p) noexcept {
  if (surface_class >= 1 && surface_class <= std::size(kClasses)) return kClasses[surface_class - 1];
  return {"seabed", p.bs_normal_db, p.bs_oblique_db, p.specular_width_deg};
}

std::uint16_t surface_class_of(std::string_view name) noexcept {
  for (std::size_t i = 0; i < std::size(kClasses); ++i)
    if (kClasses[i].name == name) return static_cast<std::uint16_t>(i + 1);
  return 0;
}

SceneConfig parse_scene_config(const std::string& document_text, const std::string& file,
                               const std::string& base_dir) {
  const YAML::Node doc = detail::parse_document(document_text, file);
  SceneConfig c;
  const YAML::Node scene = doc["scene"];
  if (!scene.IsDefined() || scene.IsNull()) return c;
  const YamlMap m(scene, file, "scene");
  m.only({"objects"});
  const YAML::Node list = scene["objects"];
  if (!list.IsDefined() || list.IsNull()) return c;
  if (!list.IsSequence()) m.fail("objects", "expected a list of objects");
  if (list.size() > kMaxSceneObjects)
    m.fail("objects", "at most " + std::to_string(kMaxSceneObjects) + " objects");
  std::set<std::string> names;
  for (std::size_t i = 0; i < list.size(); ++i) {
    ObjectSpec o = read_object(list[i], file, base_dir, i);
    if (!names.insert(o.name).second)
      throw ConfigError(file, node_line(list[i]), o.key + ".name", "duplicate name '" + o.name + "'");
    c.objects.push_back(std::move(o));
  }
  return c;
}

SceneConfig load_scene_config(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, "", "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene_config(text.str(), path, std::filesystem::path(path).parent_path().string());
}

core::TriangleMesh place_object(const ObjectSpec& o, const geo::Terrain& terrain) {
  const core::HeightField& field = terrain.height_field();
  if (o.shape == ObjectShape::cylinder) {
    const std::vector<Eigen::Vector3d> axis = pipeline_axis(o, terrain);
    return core::tube_mesh(axis, o.radius_m, 16);
  }
  // The shape in its own frame.
  core::TriangleMesh local;
  try {
    switch (o.shape) {
      case ObjectShape::mesh: {
        local = geo::load_mesh_file(o.mesh_file, o.mesh_up_axis);
        if (const std::size_t open = core::open_edge_count(local); open > 0)
          fail(o, "mesh_file", o.mesh_file + " is not a closed mesh (" + std::to_string(open) +
                                   " edges not shared by exactly two triangles)");
        break;
      }
      case ObjectShape::box: local = core::box_mesh(o.box_m[0], o.box_m[1], o.box_m[2]); break;
      case ObjectShape::sphere: local = core::sphere_mesh(o.radius_m, 3); break;
      case ObjectShape::cylinder: break;
    }
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const ConfigError*>(&e) != nullptr) throw;
    fail(o, "mesh_file", e.what());
  }
  // Rotate (true heading to grid heading) and move horizontally.
  const Eigen::Vector2d xy = o.geographic ? terrain.to_grid(o.lat_deg, o.lon_deg)
                                          : Eigen::Vector2d(o.x_north_m, o.y_east_m);
  const double grid_heading_deg = o.heading_deg - terrain.convergence_deg(xy.x(), xy.y());
  const Eigen::Matrix3d R =
      o.scale * body_to_ned(deg2rad(o.roll_deg), deg2rad(o.pitch_deg), deg2rad(grid_heading_deg));
  core::TriangleMesh turned = core::transformed(local, R, Eigen::Vector3d(xy.x(), xy.y(), 0.0));
  // On the terrain at all?
  const Eigen::Vector2d lo = turned.bounds_lo().head<2>();
  const Eigen::Vector2d hi = turned.bounds_hi().head<2>();
  const double deepest = deepest_seabed_m(field, lo, hi, turned.vertices());
  if (!std::isfinite(deepest))
    fail(o, o.geographic ? "lat_deg" : "x_north_m",
         "the object lies off the terrain (its footprint, grid north " + std::to_string(lo.x()) +
             " .. " + std::to_string(hi.x()) + " m, east " + std::to_string(lo.y()) + " .. " +
             std::to_string(hi.y()) + " m, meets no seabed)");
  const double dz = o.on_seabed ? deepest + o.burial_m - turned.bounds_hi().z() : o.depth_m;
  return core::transformed(turned, Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, dz));
}

PlacedObject place(ObjectSpec spec, const geo::Terrain& terrain) {
  core::TriangleMesh mesh = place_object(spec, terrain);
  PlacedObject p{std::move(spec), core::make_object_tracer(std::move(mesh))};
  return p;
}

std::vector<PlacedObject> place_all(const SceneConfig& scene, const geo::Terrain& terrain) {
  std::vector<PlacedObject> v;
  v.reserve(scene.objects.size());
  for (const ObjectSpec& o : scene.objects) v.push_back(place(o, terrain));
  return v;
}

std::shared_ptr<const core::SceneTracer> make_scene(std::shared_ptr<const core::Tracer> terrain,
                                                    std::span<const PlacedObject> objects) {
  std::vector<core::SceneObject> visible;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (!objects[i].spec.visible) continue;
    visible.push_back({objects[i].tracer, static_cast<std::uint32_t>(i), objects[i].spec.surface_class});
  }
  return std::make_shared<const core::SceneTracer>(std::move(terrain), std::move(visible));
}

}  // namespace mbemu::sim
