#include "src/sim/water_column_yaml.hpp"

#include "src/sim/yaml_reader.hpp"

namespace mbemu::sim {

namespace {

using detail::YamlMap;

int line_of(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

/// The maps of a sequence key (absent: none).
std::vector<YamlMap> items(const YAML::Node& parent, const YamlMap& m, const std::string& key) {
  std::vector<YamlMap> out;
  if (!m.has(key)) return out;
  const YAML::Node seq = parent[key];
  if (!seq.IsSequence()) m.fail(key, "expected a list");
  for (std::size_t i = 0; i < seq.size(); ++i)
    out.emplace_back(seq[i], m.file(), m.key_path(key) + "[" + std::to_string(i) + "]");
  return out;
}

}  // namespace

WaterColumnConfig read_water_column(const YAML::Node& node, const std::string& file) {
  WaterColumnConfig c;
  const YamlMap m(node, file, "water_column");
  if (!node.IsDefined() || node.IsNull()) return c;
  c.line = line_of(node);
  c.enabled = m.boolean("enabled", c.enabled);
  const std::string phase = m.text("phase", "off");
  if (phase == "off") {
    c.phase = model::WaterColumnPhase::off;
  } else if (phase == "8bit") {
    c.phase = model::WaterColumnPhase::bits8;
  } else if (phase == "16bit") {
    c.phase = model::WaterColumnPhase::bits16;
  } else {
    m.fail("phase", "expected off, 8bit or 16bit");
  }
  c.decimation = static_cast<int>(m.integer("decimation", c.decimation, 1, 64));
  c.max_range_m = m.number("max_range_m", c.max_range_m);
  c.range_after_bottom_percent = m.number("range_after_bottom_percent", c.range_after_bottom_percent);
  c.tvg_function_x = static_cast<std::uint8_t>(m.integer("tvg_function_x", c.tvg_function_x, 10, 40));
  c.tvg_offset_db = m.number("tvg_offset_db", c.tvg_offset_db);
  c.side_lobe_db = m.number("side_lobe_db", c.side_lobe_db);
  c.tx_side_lobe_db = m.number("tx_side_lobe_db", c.tx_side_lobe_db);
  c.speckle = m.boolean("speckle", c.speckle);
  if (m.has("sv_profile")) {
    c.sv_profile.clear();
    for (const YamlMap& p : items(node, m, "sv_profile")) {
      c.sv_profile.push_back(SvPoint{p.number("depth_m", 0.0), p.number("sv_db", -90.0)});
      p.only({"depth_m", "sv_db"});
    }
  }
  for (const YamlMap& p : items(node, m, "points")) {
    PointTarget t;
    t.lat_deg = p.number("lat_deg", t.lat_deg);
    t.lon_deg = p.number("lon_deg", t.lon_deg);
    t.depth_m = p.number("depth_m", t.depth_m);
    t.ts_db = p.number("ts_db", t.ts_db);
    p.only({"lat_deg", "lon_deg", "depth_m", "ts_db"});
    c.points.push_back(t);
  }
  for (const YamlMap& p : items(node, m, "schools")) {
    FishSchool s;
    s.lat_deg = p.number("lat_deg", s.lat_deg);
    s.lon_deg = p.number("lon_deg", s.lon_deg);
    s.depth_m = p.number("depth_m", s.depth_m);
    s.length_m = p.number("length_m", s.length_m);
    s.width_m = p.number("width_m", s.width_m);
    s.height_m = p.number("height_m", s.height_m);
    s.heading_deg = p.number("heading_deg", s.heading_deg);
    s.density_per_m3 = p.number("density_per_m3", s.density_per_m3);
    s.ts_db = p.number("ts_db", s.ts_db);
    p.only({"lat_deg", "lon_deg", "depth_m", "length_m", "width_m", "height_m", "heading_deg",
            "density_per_m3", "ts_db"});
    c.schools.push_back(s);
  }
  for (const YamlMap& p : items(node, m, "plumes")) {
    GasPlume g;
    g.lat_deg = p.number("lat_deg", g.lat_deg);
    g.lon_deg = p.number("lon_deg", g.lon_deg);
    g.source_depth_m = p.number("source_depth_m", g.source_depth_m);
    g.top_depth_m = p.number("top_depth_m", g.top_depth_m);
    g.rise_speed_m_s = p.number("rise_speed_m_s", g.rise_speed_m_s);
    g.drift_north_m_s = p.number("drift_north_m_s", g.drift_north_m_s);
    g.drift_east_m_s = p.number("drift_east_m_s", g.drift_east_m_s);
    g.bubbles_per_m = p.number("bubbles_per_m", g.bubbles_per_m);
    g.radius_m = p.number("radius_m", g.radius_m);
    g.ts_db = p.number("ts_db", g.ts_db);
    p.only({"lat_deg", "lon_deg", "source_depth_m", "top_depth_m", "rise_speed_m_s",
            "drift_north_m_s", "drift_east_m_s", "bubbles_per_m", "radius_m", "ts_db"});
    c.plumes.push_back(g);
  }
  m.only({"enabled", "phase", "decimation", "max_range_m", "range_after_bottom_percent",
          "tvg_function_x", "tvg_offset_db", "side_lobe_db", "tx_side_lobe_db", "speckle",
          "sv_profile", "points", "schools", "plumes"});
  return c;
}

}  // namespace mbemu::sim
