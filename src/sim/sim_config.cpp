#include "src/sim/sim_config.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "src/sim/water_column_yaml.hpp"
#include "src/sim/yaml_reader.hpp"

namespace mbemu::sim {

namespace {

using detail::YamlMap;

ErrorSpec read_spec(const YamlMap& parent, const std::string& key) {
  ErrorSpec s;
  if (!parent.has(key)) return s;
  const YamlMap m = parent.map(key);
  s.bias = m.number("bias", s.bias);
  s.white_sigma = m.number("white_sigma", s.white_sigma);
  s.gauss_markov_sigma = m.number("gauss_markov_sigma", s.gauss_markov_sigma);
  s.gauss_markov_tau_s = m.number("gauss_markov_tau_s", s.gauss_markov_tau_s);
  s.random_walk_sigma_per_sqrt_s =
      m.number("random_walk_sigma_per_sqrt_s", s.random_walk_sigma_per_sqrt_s);
  s.sine_amplitude = m.number("sine_amplitude", s.sine_amplitude);
  s.sine_period_s = m.number("sine_period_s", s.sine_period_s);
  s.sine_phase_deg = m.number("sine_phase_deg", s.sine_phase_deg);
  if (s.white_sigma < 0.0) m.fail("white_sigma", "must not be negative");
  if (s.gauss_markov_sigma < 0.0) m.fail("gauss_markov_sigma", "must not be negative");
  if (!(s.gauss_markov_tau_s > 0.0)) m.fail("gauss_markov_tau_s", "must be positive");
  if (s.random_walk_sigma_per_sqrt_s < 0.0)
    m.fail("random_walk_sigma_per_sqrt_s", "must not be negative");
  if (!(s.sine_period_s > 0.0)) m.fail("sine_period_s", "must be positive");
  m.only({"bias", "white_sigma", "gauss_markov_sigma", "gauss_markov_tau_s",
          "random_walk_sigma_per_sqrt_s", "sine_amplitude", "sine_period_s", "sine_phase_deg"});
  return s;
}

ErrorConfig read_errors(const YamlMap& m) {
  ErrorConfig e;
  e.roll_deg = read_spec(m, "roll_deg");
  e.pitch_deg = read_spec(m, "pitch_deg");
  e.heading_deg = read_spec(m, "heading_deg");
  e.roll_scale_factor = m.number("roll_scale_factor", 0.0);
  e.pitch_scale_factor = m.number("pitch_scale_factor", 0.0);
  e.mount_roll_deg = read_spec(m, "mount_roll_deg");
  e.mount_pitch_deg = read_spec(m, "mount_pitch_deg");
  e.mount_heading_deg = read_spec(m, "mount_heading_deg");
  e.north_m = read_spec(m, "north_m");
  e.east_m = read_spec(m, "east_m");
  e.height_m = read_spec(m, "height_m");
  e.heave_m = read_spec(m, "heave_m");
  e.latency_s = m.number("latency_s", 0.0);
  e.svp_offset_m_s = m.number("svp_offset_m_s", 0.0);
  e.svp_gradient_per_s = m.number("svp_gradient_per_s", 0.0);
  e.surface_sound_speed_m_s = read_spec(m, "surface_sound_speed_m_s");
  e.twtt_noise_scale = m.number("twtt_noise_scale", 0.0);
  e.speckle = m.boolean("speckle", false);
  if (std::abs(e.latency_s) > 10.0) m.fail("latency_s", "must be within +-10 s");
  if (std::abs(e.roll_scale_factor) > 0.5) m.fail("roll_scale_factor", "must be within +-0.5");
  if (std::abs(e.pitch_scale_factor) > 0.5) m.fail("pitch_scale_factor", "must be within +-0.5");
  if (std::abs(e.svp_offset_m_s) > 200.0) m.fail("svp_offset_m_s", "must be within +-200 m/s");
  if (std::abs(e.svp_gradient_per_s) > 1.0) m.fail("svp_gradient_per_s", "must be within +-1 /s");
  if (e.twtt_noise_scale < 0.0) m.fail("twtt_noise_scale", "must not be negative");
  m.only({"roll_deg", "pitch_deg", "heading_deg", "roll_scale_factor", "pitch_scale_factor",
          "mount_roll_deg", "mount_pitch_deg", "mount_heading_deg", "north_m", "east_m",
          "height_m", "heave_m", "latency_s", "svp_offset_m_s", "svp_gradient_per_s",
          "surface_sound_speed_m_s", "twtt_noise_scale", "speckle"});
  return e;
}

model::Offsets read_offsets(const YamlMap& parent, const std::string& key) {
  model::Offsets o;
  if (!parent.has(key)) return o;
  const YamlMap m = parent.map(key);
  o.x_m = m.number("x_m", 0.0);
  o.y_m = m.number("y_m", 0.0);
  o.z_m = m.number("z_m", 0.0);
  o.roll_deg = m.number("roll_deg", 0.0);
  o.pitch_deg = m.number("pitch_deg", 0.0);
  o.heading_deg = m.number("heading_deg", 0.0);
  o.latency_s = m.number("latency_s", 0.0);
  m.only({"x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "heading_deg", "latency_s"});
  return o;
}

model::Installation read_installation(const YamlMap& m, const SonarPreset& preset) {
  model::Installation in;
  in.model_number = static_cast<std::uint16_t>(m.integer("model_number", preset.model_number, 0, 65535));
  in.model_name = m.text("model_name", preset.model_name);
  in.system_id = static_cast<std::uint8_t>(m.integer("system_id", 1, 0, 255));
  in.serial_number = static_cast<std::uint32_t>(m.integer("serial_number", 100, 0, 4294967295L));
  in.secondary_serial = static_cast<std::uint32_t>(m.integer("secondary_serial", 0, 0, 4294967295L));
  in.software_version = m.text("software_version", in.software_version);
  in.tx = read_offsets(m, "tx");
  in.rx = read_offsets(m, "rx");
  in.motion_sensor = read_offsets(m, "motion_sensor");
  in.position_antenna = read_offsets(m, "position_antenna");
  in.waterline_z_m = m.number("waterline_z_m", 0.0);
  in.survey_line = static_cast<std::uint16_t>(m.integer("survey_line", 0, 0, 65535));
  in.ship_name = m.text("ship_name", in.ship_name);
  m.only({"model_number", "model_name", "system_id", "serial_number", "secondary_serial",
          "software_version", "tx", "rx", "motion_sensor", "position_antenna", "waterline_z_m",
          "survey_line", "ship_name"});
  return in;
}

std::string read_text(const std::string& path, const char* what) {
  std::ifstream in(path);
  if (!in) throw model::ConfigError(path, 0, "", std::string("cannot open the ") + what);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

SimulationConfig parse_simulation_config(const std::string& text, const std::string& name,
                                         const std::string& base_dir) {
  const YAML::Node doc = detail::parse_document(text, name);
  const YamlMap m(doc, name, "");
  SimulationConfig c;
  c.file = name;
  if (!m.has("sonar")) m.fail("sonar", "missing: a preset name (em2040, ...) or a preset file");
  const std::string sonar = m.text("sonar", "");
  std::vector<std::string> dirs{base_dir};
  if (!base_dir.empty()) dirs.push_back((std::filesystem::path(base_dir) / ".." / "config").string());
  try {
    c.preset_file = find_preset(sonar, dirs, name);
  } catch (const model::ConfigError& e) {
    m.fail("sonar", "no preset file or preset name '" + sonar + "' found (" + e.what() + ")");
  }
  SonarPreset preset = load_preset(c.preset_file);
  // Per-simulation overrides of the preset.
  preset.rays_per_beam = static_cast<int>(m.integer("rays_per_beam", preset.rays_per_beam, 1, 1024));
  preset.beams_per_swath =
      static_cast<int>(m.integer("beams_per_swath", preset.beams_per_swath, 1, 1024));
  preset.frequency_hz = m.number("frequency_hz", preset.frequency_hz);
  if (preset.frequency_hz < preset.min_frequency_hz || preset.frequency_hz > preset.max_frequency_hz)
    m.fail("frequency_hz", "outside the preset's " + std::to_string(preset.min_frequency_hz) +
                               " .. " + std::to_string(preset.max_frequency_hz) + " Hz");
  if (m.has("detection")) {
    const std::string d = m.text("detection", "auto");
    if (d == "auto") preset.detection = DetectionMode::automatic;
    else if (d == "first_arrival") preset.detection = DetectionMode::first_arrival;
    else if (d == "energy_weighted") preset.detection = DetectionMode::energy_weighted;
    else if (d == "centre_ray") preset.detection = DetectionMode::centre_ray;
    else m.fail("detection", "expected auto, first_arrival, energy_weighted or centre_ray");
  }
  c.sonar.preset = preset;
  c.sonar.seed = static_cast<std::uint64_t>(m.integer("seed", 1, 0, 9'007'199'254'740'992L));
  c.sonar.trace_threads = static_cast<unsigned>(m.integer("trace_threads", 1, 1, 256));
  c.sonar.installation = read_installation(m.map("installation"), preset);
  const YamlMap w = m.map("water");
  c.sonar.water.temperature_c = w.number("temperature_c", 10.0);
  c.sonar.water.salinity_psu = w.number("salinity_psu", 35.0);
  c.sonar.water.ph = w.number("ph", 8.0);
  if (c.sonar.water.temperature_c < -2.0 || c.sonar.water.temperature_c > 35.0)
    w.fail("temperature_c", "must be in -2 .. 35");
  if (c.sonar.water.salinity_psu < 0.0 || c.sonar.water.salinity_psu > 45.0)
    w.fail("salinity_psu", "must be in 0 .. 45");
  if (c.sonar.water.ph < 7.0 || c.sonar.water.ph > 9.0) w.fail("ph", "must be in 7 .. 9");
  w.only({"temperature_c", "salinity_psu", "ph"});
  c.sonar.errors = read_errors(m.map("errors"));
  c.sonar.water_column = read_water_column(doc["water_column"], name);
  validate_water_column(c.sonar.water_column, c.sonar.preset, name);
  m.only({"sonar", "rays_per_beam", "beams_per_swath", "frequency_hz", "detection", "seed",
          "trace_threads", "installation", "water", "errors", "description", "scene",
          "water_column"});
  c.scene = parse_scene_config(text, name, base_dir);
  return c;
}

SimulationConfig load_simulation_config(const std::string& path) {
  const std::string text = read_text(path, "simulation config");
  return parse_simulation_config(text, path, std::filesystem::path(path).parent_path().string());
}

ErrorConfig parse_error_config(const std::string& text, const std::string& name) {
  const YAML::Node doc = detail::parse_document(text, name);
  return read_errors(YamlMap(doc, name, ""));
}

model::Installation parse_installation(const std::string& text, const std::string& name,
                                       const SonarPreset& preset) {
  const YAML::Node doc = detail::parse_document(text, name);
  return read_installation(YamlMap(doc, name, ""), preset);
}

}  // namespace mbemu::sim
